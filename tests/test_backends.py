"""robot.backends: one Dynamics interface, four backends that agree, a plant that differs."""

import dataclasses

import numpy as np
import pytest

from robot import BACKENDS, Dynamics, make_dynamics, paper_robot
from robot.backends import NumpyDynamics
from robot.controller import VelocityAccelerationController
from robot.model import Link
from robot.simulate import simulate

MODEL = paper_robot()
RNG = np.random.default_rng(7)
STATES = [(RNG.uniform(-np.pi, np.pi, 6), RNG.normal(0, 1.5, 6), RNG.normal(0, 500, 6))
          for _ in range(5)]


def available(name):
    if name == "llvm":
        pytest.importorskip("symengine")
    if name == "pinocchio":
        pytest.importorskip("pinocchio")
    return make_dynamics(MODEL, name)


@pytest.mark.parametrize("name", BACKENDS)
def test_every_backend_agrees_with_the_numpy_reference(name):
    dyn, ref = available(name), NumpyDynamics(MODEL)
    assert isinstance(dyn, Dynamics) and dyn.name == name
    for th, dth, Q in STATES:
        A, B = dyn.mass_and_bias(th, dth)
        A0, B0 = ref.mass_and_bias(th, dth)
        np.testing.assert_allclose(A, A0, rtol=1e-9, atol=1e-9 * np.abs(A0).max())
        np.testing.assert_allclose(B, B0, rtol=1e-9, atol=1e-9 * np.abs(B0).max())
        dd0 = ref.forward_dynamics(th, dth, Q)
        np.testing.assert_allclose(dyn.forward_dynamics(th, dth, Q), dd0, rtol=1e-9,
                                   atol=1e-9 * np.abs(dd0).max())
        np.testing.assert_allclose(dyn.forward_dynamics_unchecked(th, dth, Q), dd0, rtol=1e-9,
                                   atol=1e-9 * np.abs(dd0).max())
        # (4.1) closes: A θ̈ + B = Q
        np.testing.assert_allclose(A0 @ dd0 + B0, Q, rtol=1e-10, atol=1e-8)


@pytest.mark.parametrize("name", BACKENDS)
def test_a_controller_on_each_backend_runs_the_same_loop(name):
    dyn = available(name)
    ref = simulate(VelocityAccelerationController(MODEL), 0.5)
    run = simulate(VelocityAccelerationController(MODEL, backend=dyn), 0.5)
    assert run.ok and ref.ok
    np.testing.assert_allclose(run.theta, ref.theta, rtol=0, atol=1e-9)
    np.testing.assert_allclose(run.Q, ref.Q, rtol=1e-8, atol=1e-8)


@pytest.mark.parametrize("name", BACKENDS)
def test_the_held_torque_right_hand_side_is_the_forward_dynamics(name):
    """The period's right-hand side gives (θ̇, θ̈) of forward_dynamics_unchecked bit for bit
    on every backend (the LLVM one from its compiled form on a buffer that holds Q); two
    periods' right-hand sides keep their own Q, called in any order; a user's plant with
    neither a compiled form nor ``quiet`` gets the plain one."""
    from robot.backends import held_torque_rhs
    if name == "pinocchio":
        pytest.importorskip("pinocchio")
    dyn = make_dynamics(MODEL, name)
    rng = np.random.default_rng(3)
    s, Q1, Q2 = rng.normal(size=12), rng.normal(size=6), rng.normal(size=6)
    rhs1, rhs2 = held_torque_rhs(dyn, Q1), held_torque_rhs(dyn, Q2)
    for Q, rhs in ((Q2, rhs2), (Q1, rhs1), (Q2, rhs2)):
        plain = np.concatenate([s[6:], dyn.forward_dynamics_unchecked(s[:6], s[6:], Q)])
        assert (rhs(0.0, s) == plain).all()
    assert not np.allclose(rhs1(0.0, s), rhs2(0.0, s))       # Q is not lost or shared

    class Own:                       # a user's plant: the protocol's methods only
        model = MODEL
        name = "own"
        forward_dynamics_unchecked = staticmethod(dyn.forward_dynamics_unchecked)
    assert (held_torque_rhs(Own(), Q1)(0.0, s) == rhs1(0.0, s)).all()


def test_bad_inputs_name_the_argument():
    dyn = make_dynamics(MODEL, "numpy")
    with pytest.raises(ValueError, match="theta must be 6 numbers"):
        dyn.forward_dynamics(np.zeros(5), np.zeros(6), np.zeros(6))
    with pytest.raises(ValueError, match="Q has non-finite"):
        dyn.forward_dynamics(np.zeros(6), np.zeros(6), [0, 0, np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match="backend must be one of"):
        make_dynamics(MODEL, "fast")
    with pytest.raises(TypeError, match="robot.Dynamics"):
        make_dynamics(MODEL, 3.0)


def heavier_last_link(model, extra):
    """The arm with a point payload of ``extra`` kg at p, lumped into the last link."""
    last = model.links[-1]
    p = np.asarray(model.tool_xyz)
    m = last.mass + extra
    com = (last.mass * np.asarray(last.com) + extra * p) / m
    d1, d2 = np.asarray(last.com) - com, p - com
    shift = lambda mass, d: mass * (d @ d * np.eye(3) - np.outer(d, d))
    inertia = np.asarray(last.inertia) + shift(last.mass, d1) + shift(extra, d2)
    return dataclasses.replace(model, links=model.links[:-1] + (
        Link(last.name, m, tuple(com), inertia),))


def test_plant_other_than_the_law_model():
    ctrl = VelocityAccelerationController(MODEL)
    same = simulate(ctrl, 1.0, plant=MODEL)
    np.testing.assert_array_equal(same.theta, simulate(ctrl, 1.0).theta)
    payload = heavier_last_link(MODEL, 0.05)
    run = simulate(ctrl, 1.0, plant=payload)
    assert run.ok
    # the law's Q is computed without the 50 g at p: the motion differs
    assert np.max(np.abs(run.p - same.p)) > 1e-3
    # the plant integrated is the payload's: one period from a logged state agrees with
    # the payload's forward dynamics, not with the law's model
    plant = make_dynamics(payload, "numpy")
    from scipy.integrate import solve_ivp
    for dyn, close in ((plant, True), (NumpyDynamics(MODEL), False)):
        rhs = lambda t, s, d=dyn: np.concatenate([s[6:], d.forward_dynamics(s[:6], s[6:],
                                                                           run.Q[3])])
        ref = solve_ivp(rhs, (0, 0.05), np.concatenate([run.theta[3], run.dtheta[3]]),
                        rtol=1e-12, atol=1e-12).y[:6, -1]
        assert (np.max(np.abs(ref - run.theta[4])) < 1e-8) == close
    with pytest.raises(ValueError, match="hold='torque'"):
        simulate(ctrl, 1.0, hold="acceleration", plant=payload)
    with pytest.raises(TypeError, match="plant must be"):
        simulate(ctrl, 1.0, plant=3)


def test_controller_refuses_dynamics_of_another_size():
    other = paper_robot()
    small = dataclasses.replace(other, joints=other.joints[:5], links=other.links[:5])
    with pytest.raises(ValueError, match="5 arm and 3 gripper joints"):
        VelocityAccelerationController(MODEL, backend=make_dynamics(small, "numpy"))


@pytest.mark.parametrize("name", ["generated", "llvm", "pinocchio"])
def test_every_backends_frames_equal_the_numpy_pass(name):
    from robot import kinematics
    dyn = available(name)
    for th, dth, _ in STATES:
        f, ref = dyn.frames(th, dth), kinematics.forward(MODEL, th)
        for attr in ("R", "o", "z", "p"):
            np.testing.assert_allclose(getattr(f, attr), getattr(ref, attr), atol=1e-12)
        np.testing.assert_allclose(dyn.jacobian(th, f), kinematics.jacobian(MODEL, th, ref),
                                   atol=1e-12)
        np.testing.assert_allclose(dyn.h1(th, dth, f), kinematics.h1(MODEL, th, dth, ref),
                                   atol=1e-11)


@pytest.mark.parametrize("compiler", ["python", "llvm"])
@pytest.mark.parametrize("n", [1, 6, 9])
def test_generated_kinematics_equal_the_numpy_pass(compiler, n):
    """One generated call gives the frames, p, J and h1 of robot.kinematics to rounding."""
    from robot import kinematics
    from robot.codegen import compiled_kinematics
    from robot.model import random_arm
    if compiler == "llvm":
        pytest.importorskip("symengine")
    arm = random_arm(n, seed=n)
    code = compiled_kinematics(arm, compiler)
    rng = np.random.default_rng(n)
    for _ in range(3):
        th, dth = rng.uniform(-3, 3, n), rng.normal(0, 2, n)
        f, ref = code.frames(th, dth), kinematics.forward(arm, th)
        for name in ("R", "o", "z", "p"):
            np.testing.assert_allclose(getattr(f, name), getattr(ref, name), atol=1e-13)
        np.testing.assert_allclose(f.J, kinematics.jacobian(arm, th, ref), atol=1e-13)
        np.testing.assert_allclose(f.h1, kinematics.h1(arm, th, dth, ref), atol=1e-12)
        # h1 from the frames is reused only for the speeds it was computed at
        other = dth + 0.5
        np.testing.assert_allclose(kinematics.h1(arm, th, other, f),
                                   kinematics.h1(arm, th, other, ref), atol=1e-12)


def test_the_kinematics_layout_tiles_the_generated_outputs():
    """kinematics_layout's slices cover derive_kinematics's outputs end to end, without a
    gap or an overlap (the agreement tests above read each slice against numpy)."""
    from robot.codegen import derive_kinematics, kinematics_layout
    from robot.model import paper_robot
    arm = paper_robot()
    outs = derive_kinematics(arm)[4]
    spans = sorted(kinematics_layout(arm.dof, arm.gripper_dof).values(), key=lambda s: s.start)
    assert spans[0].start == 0 and spans[-1].stop == len(outs)
    assert all(a.stop == b.start for a, b in zip(spans, spans[1:]))


def _tilted_gripper(arm, seed):
    """``arm`` with a gripper whose joints have random rpy, axes and offsets, and whose n is
    not the last link's x axis: every term of the generated gripper has to be right."""
    from robot.model import Joint
    rng = np.random.default_rng(seed)
    grip = tuple(Joint(f"phi{k}", tuple(rng.normal(0, 0.05, 3)), tuple(rng.uniform(-1, 1, 3)),
                       tuple(a / np.linalg.norm(a)))
                 for k, a in enumerate(rng.normal(size=(3, 3))))
    axis = rng.normal(size=3)
    return dataclasses.replace(arm, gripper_joints=grip,
                               pointing_axis=tuple(axis / np.linalg.norm(axis)))


@pytest.mark.parametrize("compiler", ["python", "llvm"])
@pytest.mark.parametrize("n", [1, 6, 7])
def test_the_generated_pass_gives_the_grippers_n_and_its_derivatives(compiler, n):
    """Given φ, the same generated call gives n(θ, φ), ∂n/∂θ and ∂n/∂φ of
    robot.kinematics.pointing to rounding; the backend reuses them only for that φ."""
    from robot import kinematics
    from robot.backends import GeneratedDynamics
    from robot.codegen import compiled_kinematics
    from robot.model import random_arm
    if compiler == "llvm":
        pytest.importorskip("symengine")
    compiled_kinematics(random_arm(n, seed=n), compiler)    # the same arm, another gripper
    arm = _tilted_gripper(random_arm(n, seed=n), n)
    code, dyn = compiled_kinematics(arm, compiler), GeneratedDynamics(arm, compiler)
    rng = np.random.default_rng(n)
    for _ in range(3):
        th, dth, phi = rng.uniform(-3, 3, n), rng.normal(0, 2, n), rng.uniform(-3, 3, 3)
        f = code.frames(th, dth, phi)
        for got, want in zip((f.n, f.dn_dtheta, f.dn_dphi), kinematics.pointing(arm, th, phi)):
            np.testing.assert_allclose(got, want, atol=1e-13)
        other = phi + 0.3
        g = dyn.frames(th, dth, phi)
        for got, want in zip(dyn.pointing(th, other, g), kinematics.pointing(arm, th, other)):
            np.testing.assert_allclose(got, want, atol=1e-13)
    assert code.frames(th, dth).n is None
    with pytest.raises(ValueError, match="phi must be 3 finite gripper angles"):
        dyn.frames(th, dth, [0.0, np.nan, 0.0])
    with pytest.raises(ValueError, match="phi must be 3 finite gripper angles"):
        dyn.pointing(th, [0.0, 0.0], g)


def test_the_default_backend_is_llvm_where_it_loads_and_python_where_not(monkeypatch):
    import sys

    from robot import backends
    monkeypatch.delenv("ZH_BACKEND", raising=False)
    if backends.llvm_available():
        assert backends.default_backend() == "llvm"
        ctrl = VelocityAccelerationController(MODEL)
        assert ctrl.dynamics.name == "llvm" and ctrl.dynamics.quiet
    # without symengine: the pure-Python program
    monkeypatch.setattr(backends, "_LLVM", None)
    monkeypatch.setitem(sys.modules, "symengine", None)
    assert backends.default_backend() == "generated"
    assert VelocityAccelerationController(MODEL).dynamics.name == "generated"
    monkeypatch.setattr(backends, "_LLVM", None)
    monkeypatch.delitem(sys.modules, "symengine")
    # the environment overrides the choice, and a wrong name is named
    monkeypatch.setenv("ZH_BACKEND", "numpy")
    assert VelocityAccelerationController(MODEL).dynamics.name == "numpy"
    monkeypatch.setenv("ZH_BACKEND", "fortran")
    with pytest.raises(ValueError, match="ZH_BACKEND must be one of"):
        backends.default_backend()
