"""The compiled sample of the law (robot/compiled_law.py, robot.controller.CompiledSampledLaw)
against the reference, the controller's own numpy path through robot/law.py: to 1e-12 on
the paper's arm, UR5 and Panda, with the law active and in its dead zone; the same
singularities, with the same messages; the runs the same within rounding."""
import dataclasses

import numpy as np
import pytest

from robot import arms
from robot.controller import (CompiledSampledLaw, ControllerSingularity,
                              VelocityAccelerationController, compiles_its_law)
from robot.model import paper_robot
from robot.sampling import SampledLaw
from robot.simulate import simulate
from robot.studies.alternatives import ResolvedRate
from robot.studies.variants import (DriftDeadZone, GraspRadius, Hysteresis, MidFeedforward,
                                    MidGripper, NoFeedforward, NullSpaceDamping, PrintedStart,
                                    variant_of)

pytestmark = pytest.mark.skipif(
    not __import__("robot.backends", fromlist=["x"]).llvm_available(),
    reason="the compiled law needs symengine's LLVM backend")

MODELS = {"paper": paper_robot, "ur5": arms.ur5, "panda": arms.panda}


def _controller(name):
    model = MODELS[name]()
    if name == "paper":
        return VelocityAccelerationController(model, backend="llvm")
    th0 = arms.START_POSTURES[name]
    return VelocityAccelerationController(model, target=arms.scaled_circle(model, th0),
                                          backend="llvm")


def _states(ctrl, rng, count):
    """Random states near the start posture, and where n is turned onto n*: D = 0."""
    N, m = ctrl.model.dof, ctrl.model.gripper_dof
    out = []
    for _ in range(count):
        th = rng.normal(scale=0.6, size=N)
        out.append((rng.uniform(0, 10), th, rng.normal(size=N), rng.normal(size=m)))
    return out


def _close(a, b, tol=1e-12):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = max(float(np.max(np.abs(b))), 1.0)
    return float(np.max(np.abs(a - b))) <= tol * scale


@pytest.mark.parametrize("name", sorted(MODELS))
def test_one_sample_is_the_reference_to_1e_12(name):
    ctrl = _controller(name)
    law = ctrl.sampled(0.05)
    assert isinstance(law, CompiledSampledLaw)
    rng = np.random.default_rng(3)
    modes = set()
    for t, th, dth, ph in _states(ctrl, rng, 8):
        for D_s in (1e-9, 10.0):                # the law active; everything in its dead zone
            c = dataclasses.replace(ctrl, D_s=D_s)
            law = c.sampled(0.05)
            got = law(0, t, th, dth, ph)
            ref = c(t, th, dth, ph)
            modes.add(ref.active)
            assert got.active == ref.active
            for field in ("Q", "ddtheta", "dphi", "J", "p", "p_star"):
                assert _close(getattr(got, field), getattr(ref, field)), (name, field)
            assert abs(got.D - ref.D) <= 1e-12 * max(ref.D, 1e-3)
            assert abs(got.cond_J - ref.cond_J) <= 1e-9 * ref.cond_J
    assert modes == {True, False}


def test_the_mode_carries_over_as_the_reference_does():
    """The sampled law keeps the previous sample's mode (was_active) as SampledLaw does."""
    ctrl = _controller("paper")
    a, b = ctrl.sampled(0.05), SampledLaw(ctrl, 0.05)
    for k, (t, th, dth, ph) in enumerate(_states(ctrl, np.random.default_rng(5), 6)):
        assert a(k, t, th, dth, ph).active == b(k, t, th, dth, ph).active
        assert a.was_active == b.was_active


def test_the_same_singularities_with_the_same_messages():
    from robot.paper import PHI0, THETA0
    ctrl = _controller("paper")
    th, dth, ph = np.array(THETA0), np.zeros(6), np.array(PHI0)
    cases = [dataclasses.replace(ctrl, max_cond=1.0001)]         # every J is "singular"
    for c in cases:
        with pytest.raises(ControllerSingularity) as ref:
            c(1.0, th, dth, ph)
        with pytest.raises(ControllerSingularity) as got:
            c.sampled(0.05)(0, 1.0, th, dth, ph)
        assert str(got.value) == str(ref.value)
    # p = p*: a target that sits at the arm's p
    p = ctrl.dynamics.frames(th).p

    class AtP:
        def jet(self, t):
            return p.copy(), np.zeros(3), np.zeros(3)
    c = dataclasses.replace(ctrl, target=AtP())
    with pytest.raises(ControllerSingularity) as ref:
        c(1.0, th, dth, ph)
    with pytest.raises(ControllerSingularity) as got:
        c.sampled(0.05)(0, 1.0, th, dth, ph)
    assert str(got.value) == str(ref.value) and "p = p*" in str(got.value)


#: the remedies whose changes the compiled sample honours (the reference hook, the dead
#: zone's rules, the null-space damping), alone and in pairs
COMPILED_VARIANTS = {
    "null-space damping": ((NullSpaceDamping,), dict(null_damping=2.0)),
    "no p̈*": ((NoFeedforward,), {}),
    "p̈* at t + T/2": ((MidFeedforward,), {}),
    "hysteresis": ((Hysteresis,), dict(D_on=4 * 0.0018)),
    "drift dead zone": ((DriftDeadZone,), {}),
    "damping + drift dead zone": ((NullSpaceDamping, DriftDeadZone), dict(null_damping=2.0)),
    "damping + hysteresis": ((NullSpaceDamping, Hysteresis), dict(null_damping=5.0)),
}


def test_only_what_the_compiled_sample_honours_compiles():
    ctrl = _controller("paper")
    assert compiles_its_law(ctrl)
    for parts, fields in COMPILED_VARIANTS.values():
        assert compiles_its_law(variant_of(ctrl, *parts, **fields)), parts
    for parts in ((MidGripper,), (PrintedStart,), (GraspRadius,), (NullSpaceDamping, MidGripper)):
        c = variant_of(ctrl, *parts)
        assert not compiles_its_law(c) and type(c.sampled(0.05)) is not CompiledSampledLaw
    assert not compiles_its_law(VelocityAccelerationController(ctrl.model, backend="llvm",
                                                             changes=(ResolvedRate(),)))
    assert not compiles_its_law(dataclasses.replace(ctrl, backend="numpy"))
    assert not compiles_its_law(dataclasses.replace(ctrl, backend="generated"))


@pytest.mark.parametrize("name", sorted(COMPILED_VARIANTS))
def test_a_compiled_remedy_is_its_reference_to_1e_12(name):
    parts, fields = COMPILED_VARIANTS[name]
    ctrl = variant_of(_controller("paper"), *parts, **fields)
    rng = np.random.default_rng(11)
    for t, th, dth, ph in _states(ctrl, rng, 4):
        for D_s, was_active in ((1e-9, True), (1e-9, False), (10.0, True), (10.0, False)):
            # a hysteresis' switch-on level stays above the D_s tried here
            c = dataclasses.replace(ctrl, D_s=D_s, changes=tuple(
                Hysteresis(20.0) if isinstance(ch, Hysteresis) else ch for ch in ctrl.changes))
            law = c.sampled(0.05)
            assert isinstance(law, CompiledSampledLaw)
            law.was_active = was_active
            got = law(0, t, th, dth, ph)
            ref = c(t, th, dth, ph, period=0.05, was_active=was_active)
            assert got.active == ref.active
            for field in ("Q", "ddtheta", "dphi", "J", "p", "p_star"):
                assert _close(getattr(got, field), getattr(ref, field)), (name, field)


def test_the_environment_chooses_the_reference(monkeypatch):
    ctrl = _controller("paper")
    monkeypatch.setenv("ZH_LAW", "reference")
    assert type(ctrl.sampled(0.05)) is SampledLaw
    monkeypatch.setenv("ZH_LAW", "numba")
    with pytest.raises(ValueError, match="ZH_LAW must be one of"):
        ctrl.sampled(0.05)


@pytest.mark.parametrize("hold", ["acceleration", "torque"])
def test_a_run_is_the_reference_run_within_rounding(hold, monkeypatch):
    """The paper's 10-s run both ways: the same samples, states within the rounding the
    held-Q loop amplifies (measured: 5e-15 rad with θ̈ held, 2.5e-12 rad with Q held)."""
    ctrl = _controller("paper")
    got = simulate(ctrl, 10.0, hold=hold)
    monkeypatch.setenv("ZH_LAW", "reference")
    ref = simulate(ctrl, 10.0, hold=hold)
    assert got.status == ref.status == "ok" and np.array_equal(got.t, ref.t)
    assert np.abs(got.theta - ref.theta).max() < (1e-13 if hold == "acceleration" else 1e-10)
    assert np.array_equal(got.active, ref.active)
