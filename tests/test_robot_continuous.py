"""robot.continuous (the continuous-time loop with sliding at D = D_s) and the grasp radius."""
import numpy as np
import pytest

from robot import kinematics as k
from robot.continuous import simulate_continuous
from robot.studies.variants import GraspRadius, variant_of
from robot.controller import VelocityAccelerationController
from robot.model import paper_robot
from robot.paper import PHI0, THETA0
from robot.simulate import simulate
from theory.error_dynamics import ErrorDynamics

MODEL = paper_robot()
# distinct gains everywhere, so that no swap hides
CTRL = VelocityAccelerationController(MODEL, lam1=3.5, mu1=2.5, lam2=2.5, D_s=0.003)


@pytest.fixture(scope="module")
def run():
    return simulate_continuous(CTRL, 2.5)


def _D0():
    n, _, _ = k.pointing(MODEL, THETA0, PHI0)
    d = CTRL.target.jet(0.0)[0] - k.gripper_root(MODEL, THETA0)
    return 0.5 * np.sum((d / np.linalg.norm(d) - n) ** 2)


def test_first_switch_at_the_closed_form_time(run):
    """D = D(0) e^(−λ2 t) while active, so D reaches D_s at ln(D(0)/D_s)/λ2."""
    assert run.ok and run.events
    t_sw, before, after = run.events[0]
    assert before == "active" and after in ("sliding", "dead")
    assert t_sw == pytest.approx(np.log(_D0() / CTRL.D_s) / CTRL.lam2, abs=1e-7)


def test_direction_error_never_exceeds_dead_zone_after_switch(run):
    t_sw = run.events[0][0]
    after = run.t > t_sw
    assert np.all(run.d_a[after] <= np.sqrt(2 * CTRL.D_s) * (1 + 1e-7))
    before = run.t < t_sw
    np.testing.assert_allclose(run.d_a[before] ** 2 / 2,
                               _D0() * np.exp(-CTRL.lam2 * run.t[before]), rtol=1e-7)


def test_position_error_is_the_linear_prediction(run):
    ed = ErrorDynamics((CTRL.lam1, CTRL.mu1), dim=3)
    ps, dps, _ = CTRL.target.jet(0.0)
    e0 = np.vstack([ps - k.gripper_root(MODEL, THETA0), dps])
    pred = ed.free_error(e0, run.t)
    got = run.p_star - run.p
    assert np.max(np.abs(got - pred)) < 1e-7 * np.linalg.norm(e0[0])


def test_starting_in_the_dead_zone_then_sliding():
    """Gripper pointing exactly at the target at t = 0: D(0) = 0, mode "dead" until the
    drift brings D up to D_s, then sliding at D = D_s."""
    R_last = k.forward(MODEL, THETA0).R[-1]
    d = CTRL.target.jet(0.0)[0] - k.gripper_root(MODEL, THETA0)
    v = R_last.T @ (d / np.linalg.norm(d))
    phi0 = np.array([np.arctan2(v[1], v[0]), -np.arcsin(v[2]), 0.0])
    r = simulate_continuous(CTRL, 1.5, phi0=phi0)
    assert r.d_a[0] < 1e-12 and not r.active[0]
    assert r.events and r.events[0][1:] == ("dead", "sliding")
    t_sw = r.events[0][0]
    late = r.t > t_sw
    assert late.any()
    np.testing.assert_allclose(r.d_a[late], np.sqrt(2 * CTRL.D_s), rtol=1e-6)


def test_mode_rates_reproduce_4_9_when_active():
    th, dth, phi = THETA0, np.linspace(-0.3, 0.4, 6), np.array([0.2, -0.1, 0.3])
    got, D, _ = CTRL.continuous_gripper_rates(0.3, th, dth, phi, "active")
    want, D2, active = CTRL.gripper_rates(0.3, th, dth, phi)
    assert active and D == D2
    np.testing.assert_allclose(got, want, rtol=1e-12)
    assert np.all(CTRL.continuous_gripper_rates(0.3, th, dth, phi, "dead")[0] == 0)
    with pytest.raises(ValueError, match="mode must be"):
        CTRL.continuous_gripper_rates(0.3, th, dth, phi, "asleep")


def test_grasp_radius_freezes_the_orientation_target(monkeypatch):
    # both runs through the same implementation of the law (a variant runs the reference
    # one; the paper's law would run compiled), so that "the same" can mean bit for bit
    monkeypatch.setenv("ZH_LAW", "reference")
    free = simulate(CTRL, 4.0, hold="acceleration")
    grasp = simulate(variant_of(CTRL, GraspRadius, grasp_radius=0.5), 4.0, hold="acceleration")
    # the gripper is massless: the arm's motion is the same
    np.testing.assert_array_equal(free.theta, grasp.theta)
    first = free.t[np.argmax(free.err < 0.5)]
    assert grasp.grasp_time == first and free.grasp_time is None
    i = int(np.argmax(grasp.t == first))
    n_frozen = (grasp.p_star[i] - grasp.p[i]) / grasp.err[i]
    for j in (i, i + 7, len(grasp.t) - 1):
        n, _, _ = k.pointing(MODEL, grasp.theta[j], grasp.phi[j])
        assert grasp.d_a[j] == pytest.approx(np.linalg.norm(n_frozen - n), abs=1e-12)
    with pytest.raises(ValueError, match="grasp_radius"):
        variant_of(CTRL, GraspRadius, grasp_radius=-1.0)


def test_switch_budget_stops_with_a_reason(monkeypatch):
    """A run that switches more often than allowed stops, says where, and keeps its log."""
    import robot.continuous as rc
    monkeypatch.setattr(rc, "MAX_SWITCHES", 0)
    r = rc.simulate_continuous(CTRL, 2.5)
    assert r.status == "chattering" and "mode switches" in r.message
    t_sw = r.events[0][0]
    assert len(r.t) == int(t_sw / 0.05) + 1          # logged up to the interval of the stop
