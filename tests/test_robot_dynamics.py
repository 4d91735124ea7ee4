"""robot.kinematics and robot.dynamics against Pinocchio (parsing `python -m robot urdf`)
and physics identities."""
import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from robot import dynamics as d
from robot import kinematics as k
from robot.backends import GeneratedDynamics
from robot.codegen import compiled_dynamics
from robot.model import paper_robot
from robot.paper import THETA0

pin = pytest.importorskip("pinocchio")
MODEL = paper_robot()
STATES = np.random.default_rng(7).normal(scale=1.5, size=(6, 3, 6))


@pytest.fixture(scope="module")
def pin_arm():
    text = subprocess.run([sys.executable, "-m", "robot", "urdf"], capture_output=True,
                          text=True, check=True).stdout
    full = pin.buildModelFromXML(text)
    assert [full.names[i] for i in range(1, full.njoints)] == \
        [f"theta{i}" for i in range(1, 7)] + ["phi1", "phi2", "phi3"]
    # massless gripper links make forward dynamics singular: compare on the arm only
    locked = [full.getJointId(n) for n in ("phi1", "phi2", "phi3")]
    red = pin.buildReducedModel(full, locked, pin.neutral(full))
    return full, red, red.createData()


def _rel(a, b):
    return np.max(np.abs(a - b)) / max(1.0, np.max(np.abs(b)))


@pytest.mark.parametrize("i", range(len(STATES)))
def test_against_pinocchio(pin_arm, i):
    _, red, data = pin_arm
    th, dth, ddth = STATES[i]
    A = pin.crba(red, data, th)
    A = np.triu(A) + np.triu(A, 1).T
    assert _rel(d.mass_matrix(MODEL, th), A) < 1e-9
    assert _rel(d.bias_forces(MODEL, th, dth), pin.rnea(red, data, th, dth, np.zeros(6))) < 1e-9
    assert _rel(d.inverse_dynamics(MODEL, th, dth, ddth), pin.rnea(red, data, th, dth, ddth)) \
        < 1e-9
    fid = red.getFrameId("gripper_root")
    pin.forwardKinematics(red, data, th, dth, np.zeros(6))
    pin.updateFramePlacements(red, data)
    assert _rel(k.gripper_root(MODEL, th), data.oMf[fid].translation) < 1e-9
    J = pin.computeFrameJacobian(red, data, th, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
    assert _rel(k.jacobian(MODEL, th), J) < 1e-9
    acc = pin.getFrameClassicalAcceleration(red, data, fid, pin.LOCAL_WORLD_ALIGNED).linear
    assert _rel(k.h1(MODEL, th, dth), acc) < 1e-9
    assert _rel(d.forward_dynamics(MODEL, th, dth, np.zeros(6)),
                pin.aba(red, data, th, dth, np.zeros(6))) < 1e-8
    gen = compiled_dynamics(MODEL)
    A_gen, B_gen = gen.mass_and_bias(th, dth)
    assert _rel(A_gen, A) < 1e-9
    assert _rel(B_gen, pin.rnea(red, data, th, dth, np.zeros(6))) < 1e-9
    assert _rel(GeneratedDynamics(MODEL).forward_dynamics(th, dth, ddth),
                pin.aba(red, data, th, dth, ddth)) < 1e-8


def test_gripper_pointing_against_pinocchio(pin_arm):
    full, _, _ = pin_arm
    data = full.createData()
    th, phi = STATES[0][0], np.array([0.3, -0.7, 1.1])
    q = np.concatenate([th, phi])
    pin.forwardKinematics(full, data, q)
    pin.updateFramePlacements(full, data)
    R = data.oMf[full.getFrameId("gripper")].rotation
    n, _, _ = k.pointing(MODEL, th, phi)
    np.testing.assert_allclose(n, R[:, 0], atol=1e-12)


def test_mass_matrix_symmetric_positive_definite():
    for th, _, _ in STATES:
        A = d.mass_matrix(MODEL, th)
        np.testing.assert_allclose(A, A.T, atol=1e-12)
        assert np.linalg.eigvalsh(A).min() > 0


def test_h1_is_the_papers_hessian_form():
    for th, dth, _ in STATES:
        np.testing.assert_allclose(k.h1(MODEL, th, dth), k.h1_hessian(MODEL, th, dth),
                                   rtol=1e-6, atol=1e-7)


def test_pointing_derivatives_by_finite_differences():
    th, phi, h = STATES[1][0], np.array([0.2, 0.4, -0.3]), 1e-6
    n, dn_dth, dn_dphi = k.pointing(MODEL, th, phi)
    assert np.isclose(np.linalg.norm(n), 1.0)
    for i in range(6):
        e = np.zeros(6)
        e[i] = h
        fd = (k.pointing(MODEL, th + e, phi)[0] - k.pointing(MODEL, th - e, phi)[0]) / (2 * h)
        np.testing.assert_allclose(dn_dth[:, i], fd, atol=1e-8)
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        fd = (k.pointing(MODEL, th, phi + e)[0] - k.pointing(MODEL, th, phi - e)[0]) / (2 * h)
        np.testing.assert_allclose(dn_dphi[:, j], fd, atol=1e-8)
    np.testing.assert_allclose(n @ dn_dphi, 0, atol=1e-12)       # nᵀ ∂n/∂φ = 0 (Section 4)


def test_shift_by_pi_moves_p_by_2l():
    """Section 4: Δ = (0, …, 0, π) gives ‖p(θ + Δ) − p(θ)‖ = 2l for every θ."""
    assert MODEL.last_link_length == pytest.approx(0.5)
    delta = np.array([0, 0, 0, 0, 0, np.pi])
    for th, _, _ in STATES:
        dist = np.linalg.norm(k.gripper_root(MODEL, th + delta) - k.gripper_root(MODEL, th))
        assert dist == pytest.approx(2 * MODEL.last_link_length, rel=1e-12)
    assert MODEL.workspace_bound(delta) == pytest.approx(1.0)


def test_energy_is_conserved_without_torque():
    def rhs(t, s):
        return np.concatenate([s[6:], d.forward_dynamics(MODEL, s[:6], s[6:], np.zeros(6))])

    s0 = np.concatenate([THETA0, [0.5, -0.3, 0.8, 1.0, -0.6, 0.4]])
    sol = solve_ivp(rhs, (0, 2.0), s0, method="DOP853", rtol=1e-11, atol=1e-11,
                    t_eval=np.linspace(0, 2, 21))
    E = [d.kinetic_energy(MODEL, s[:6], s[6:]) + d.potential_energy(MODEL, s[:6])
         for s in sol.y.T]
    assert np.ptp(E) < 1e-7 * max(1.0, abs(E[0]))
    assert np.ptp([d.kinetic_energy(MODEL, s[:6], s[6:]) for s in sol.y.T]) > 1.0  # it moves


def test_power_balance_dA_minus_2C_skew():
    """θ̇ᵀ(Ȧ − 2C)θ̇ = 0, i.e. θ̇ᵀ(B − g) = ½ θ̇ᵀ Ȧ θ̇ (C θ̇ = B without gravity)."""
    for th, dth, _ in STATES:
        h = 1e-6
        dA = (d.mass_matrix(MODEL, th + h * dth) - d.mass_matrix(MODEL, th - h * dth)) / (2 * h)
        Cq = d.inverse_dynamics(MODEL, th, dth, np.zeros(6), gravity=False)
        assert dth @ Cq == pytest.approx(0.5 * dth @ dA @ dth, rel=1e-6, abs=1e-6)


def test_bad_input():
    with pytest.raises(ValueError, match="theta"):
        k.forward(MODEL, np.zeros(5))
    with pytest.raises(ValueError, match="phi"):
        k.pointing(MODEL, THETA0, [0.0, np.nan, 0.0])


def test_generated_code_is_per_arm():
    """The cache key holds every number of the arm, inertia tensors included."""
    import dataclasses
    heavier = dataclasses.replace(MODEL, links=MODEL.links[:-1] + (dataclasses.replace(
        MODEL.links[-1], inertia=2.0 * np.asarray(MODEL.links[-1].inertia)),))
    th = STATES[0][0]
    assert compiled_dynamics(heavier) is not compiled_dynamics(MODEL)
    np.testing.assert_allclose(compiled_dynamics(heavier).mass_and_bias(th, 0 * th)[0],
                               d.mass_matrix(heavier, th), rtol=1e-12, atol=1e-12)
    assert not np.allclose(compiled_dynamics(heavier).mass_and_bias(th, 0 * th)[0],
                           compiled_dynamics(MODEL).mass_and_bias(th, 0 * th)[0])
    assert "def arm_dynamics(theta, dtheta):" in compiled_dynamics(MODEL).source


def test_generated_code_rejects_bad_input():
    gen = compiled_dynamics(MODEL)
    with pytest.raises(ValueError, match="theta must be 6 finite numbers"):
        gen.mass_and_bias(np.zeros(5), np.zeros(6))
    with pytest.raises(ValueError, match="dtheta must be 6 finite numbers.*non-finite"):
        gen.mass_and_bias(np.zeros(6), np.r_[np.nan, np.zeros(5)])
    with pytest.raises(ValueError, match="Q must be 6 numbers"):
        GeneratedDynamics(MODEL).forward_dynamics(np.zeros(6), np.zeros(6), np.zeros(3))


def test_llvm_backend_against_pinocchio(pin_arm):
    """The same straight-line program compiled by symengine's LLVM (optional extra)."""
    pytest.importorskip("symengine")
    _, red, data = pin_arm
    fast = compiled_dynamics(MODEL, "llvm")
    for th, dth, ddth in STATES[:3]:
        A = pin.crba(red, data, th)
        A = np.triu(A) + np.triu(A, 1).T
        A_l, B_l = fast.mass_and_bias(th, dth)
        assert _rel(A_l, A) < 1e-9
        assert _rel(B_l, pin.rnea(red, data, th, dth, np.zeros(6))) < 1e-9
        Q = pin.rnea(red, data, th, dth, ddth)
        # the unrolled LDLᵀ solve gives back the acceleration
        assert _rel(fast.forward_dynamics_unchecked(th, dth, Q), ddth) < 1e-8
        assert _rel(GeneratedDynamics(MODEL, "llvm").forward_dynamics(th, dth, Q), ddth) < 1e-8


def test_llvm_backend_names_the_missing_extra(monkeypatch):
    import dataclasses
    import sys

    from robot import codegen
    other = dataclasses.replace(MODEL, gravity=(0.0, 0.0, -1.0))      # not cached yet
    monkeypatch.setitem(sys.modules, "symengine", None)
    with pytest.raises(ImportError, match="needs symengine"):
        codegen.compiled_dynamics(other, "llvm")
    with pytest.raises(ValueError, match="compiler must be"):
        codegen.compiled_dynamics(other, "fortran")
