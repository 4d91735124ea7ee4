"""The Fig. 3 mechanism (robot.studies.mechanism), the variants of the remedy study
(robot.studies.variants), and the study helpers (robot.studies.remedies, .convergence)."""

import numpy as np
import pytest

from robot.continuous import simulate_continuous
from robot.controller import VelocityAccelerationController
from robot.studies.mechanism import TERMS, _terms_at, dense_d_a, direction_budget, period_states
from robot.model import paper_robot
from robot.simulate import simulate
from robot.studies.convergence import observed_orders, path_reach
from robot.studies.remedies import PAIR_BASIS, REMEDIES, remedy_list
from robot.studies.variants import (DriftDeadZone, GraspRadius, Hysteresis, MidFeedforward,
                                    MidGripper, PrintedStart, variant_of)


@pytest.fixture(scope="module")
def ctrl():
    return VelocityAccelerationController(paper_robot())


@pytest.fixture(scope="module", params=["torque", "acceleration"])
def run(request, ctrl):
    return simulate(ctrl, 3.5, hold=request.param)


def test_terms_add_up_to_the_change_of_D_over_every_period(ctrl, run):
    b = direction_budget(ctrl, run)
    assert b.terms.shape == (len(run.t) - 1, len(TERMS))
    assert np.max(np.abs(b.closure)) < 1e-8
    # the split is not trivial: the arm's task motion and the hold both matter
    assert np.max(np.abs(b.term("task"))) > 1e-3 and np.max(np.abs(b.term("hold"))) > 1e-3


def test_rebuilt_period_ends_at_the_next_logged_sample(ctrl, run):
    for k in (0, 20, len(run.t) - 2):
        th, dth, ph = period_states(ctrl, run, k, [run.t[k], run.t[k] + run.period])
        assert np.allclose(th[0], run.theta[k], atol=1e-14)
        assert np.allclose(th[1], run.theta[k + 1], rtol=1e-8, atol=1e-8)
        assert np.allclose(dth[1], run.dtheta[k + 1], rtol=1e-8, atol=1e-8)
        assert np.allclose(ph[1], run.phi[k + 1], atol=1e-12)


def test_terms_sum_to_a_finite_difference_of_D(ctrl, run):
    """Independent of (4.6): Ḋ by central differences of D along the rebuilt motion."""
    k = 30
    t = run.t[k] + 0.37 * run.period
    h = 1e-5
    th, dth, ph = period_states(ctrl, run, k, [t - h, t, t + h])
    D = [ctrl.orientation_terms(tt, th[i], dth[i], ph[i])[5] for i, tt in
         enumerate((t - h, t, t + h))]
    vals, _ = _terms_at(ctrl, t, th[1], dth[1], ph[1], run.dphi[k])
    assert vals.sum() == pytest.approx((D[2] - D[0]) / (2 * h), rel=1e-6, abs=1e-9)


def test_dense_d_a_tends_to_the_samples(ctrl, run):
    t, d = dense_d_a(ctrl, run, points=50)
    assert t.shape == d.shape == (len(run.t) - 1, 50)
    # the first and last interior points sit T/51 from the samples
    assert np.max(np.abs(d[:, 0] - run.d_a[:-1])) < 0.01
    assert np.max(np.abs(d[:, -1] - run.d_a[1:])) < 0.01


def test_frozen_target_runs_are_refused(ctrl):
    r = simulate(variant_of(ctrl, GraspRadius, grasp_radius=10.0), 0.2)
    with pytest.raises(ValueError, match="a grasp radius"):
        direction_budget(ctrl, r)


# --- the controller options ------------------------------------------------------------------

def test_mid_options_need_the_period(ctrl):
    from robot.paper import PHI0, THETA0
    for variant in (MidFeedforward, MidGripper):
        c = variant_of(ctrl, variant)
        with pytest.raises(ValueError, match="needs the sampling period"):
            c(0.0, THETA0, np.zeros(6), PHI0)
    with pytest.raises(ValueError, match="D_on must be None or > D_s"):
        variant_of(ctrl, Hysteresis, D_on=0.001)
    assert variant_of(ctrl, Hysteresis).D_on == 2 * ctrl.D_s


def test_feedforward_at_mid_uses_the_target_acceleration_half_a_period_later(ctrl):
    from robot.paper import THETA0
    c = variant_of(ctrl, MidFeedforward)
    dd_mid = c.commanded_acceleration(1.0, THETA0, np.zeros(6), period=0.2)[0]
    dd_0 = ctrl.commanded_acceleration(1.0, THETA0, np.zeros(6))[0]
    J = ctrl.commanded_acceleration(1.0, THETA0, np.zeros(6))[1]
    jump = ctrl.target.jet(1.1)[2] - ctrl.target.jet(1.0)[2]
    assert np.allclose(J @ (dd_mid - dd_0), jump, atol=1e-10)


def test_hysteresis_follows_its_rule(ctrl):
    c = variant_of(ctrl, Hysteresis, D_on=0.02)     # a band wide enough to be entered
    r = simulate(c, 6.0, hold="acceleration")
    D = 0.5 * r.d_a**2
    for k in range(1, len(r.t)):
        expected = D[k] >= (c.D_s if r.active[k - 1] else c.D_on)
        assert r.active[k] == expected, r.t[k]
    assert (~r.active[1:] & (D[1:] >= c.D_s)).any()       # the band was used


def test_drift_dead_zone_holds_D_still_inside(ctrl):
    c = variant_of(ctrl, DriftDeadZone)
    r = simulate(c, 5.0, hold="acceleration")
    ks = np.where(~r.active)[0]
    assert ks.size
    for k in ks[:5]:
        D, drift, b = c.drift_and_gain(r.t[k], r.theta[k], r.dtheta[k], r.phi[k])
        assert float(b @ r.dphi[k]) == pytest.approx(drift, rel=1e-12)   # Ḋ = Ḋ₀ − bᵀφ̇ = 0


def test_gripper_at_mid_is_the_law_at_the_predicted_state(ctrl):
    """With θ̈ held the prediction of the state at t_k + T/2 is exact."""
    c = variant_of(ctrl, MidGripper)
    r = simulate(c, 1.0, hold="acceleration")
    k, T = 10, r.period
    first = ctrl.gripper_rates(r.t[k], r.theta[k], r.dtheta[k], r.phi[k])[0]
    th, dth, _ = period_states(c, r, k, [r.t[k] + T / 2])
    expected = ctrl.gripper_rates(r.t[k] + T / 2, th[0], dth[0], r.phi[k] + T / 2 * first)[0]
    assert np.allclose(r.dphi[k], expected, rtol=1e-12, atol=1e-14)


def test_initial_gripper_rate_as_printed(ctrl):
    r0 = simulate(ctrl, 0.2)
    r1 = simulate(variant_of(ctrl, PrintedStart), 0.2)
    assert np.all(r1.dphi[0] == 0) and np.any(r0.dphi[0] != 0)
    assert np.allclose(r1.phi[1], r1.phi[0]) and r1.d_a[1] > r0.d_a[1]


def test_continuous_run_refuses_the_sampled_options(ctrl):
    with pytest.raises(ValueError, match="runs the paper's law only"):
        simulate_continuous(variant_of(ctrl, MidGripper), 0.1)


# --- study helpers ----------------------------------------------------------------------------

def test_observed_orders_of_a_power_law():
    T = np.array([0.05, 0.02, 0.01, 0.001])
    succ, slope = observed_orders(T, 3.0 * T**1.5)
    assert np.allclose(succ, 1.5) and slope == pytest.approx(1.5)
    with pytest.raises(ValueError, match="positive sequences"):
        observed_orders([0.1, 0.05], [1.0, 0.0])


def test_reach_rule_of_the_paper_arm(ctrl):
    rc = path_reach(ctrl.model, ctrl)
    assert rc.reach == pytest.approx(3.5 + 3.0 + 0.8 + 0.5)
    assert 6.9 < rc.needed < 7.1 and rc.margin > 0.1


def test_remedy_list_singles_and_pairs():
    names = [r.name for r in remedy_list()]
    assert len(names) == len(REMEDIES) + len(PAIR_BASIS) * (len(PAIR_BASIS) - 1) // 2
    assert len(set(names)) == len(names)
