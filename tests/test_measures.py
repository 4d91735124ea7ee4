"""Every function that turns a run into a claim's value, on small synthetic inputs whose
answer is worked out by hand in each test (never taken from the code under test, never from
claims.json): the Fig. 2 and Fig. 3 measures, the excursions behind Fig. 3, the loss rules of
the degradation and robustness studies, the time-to-grasp, and the Theorem 3.1/3.2/3.3
measures on closed-loop responses with a known deviation, infimum and decay."""
from types import SimpleNamespace

import numpy as np
import pytest

from paper_figures.claims import paper as P
from robot.studies.degradation import LOSS_FACTOR, tracking_lost
from robot.studies.mechanism import excursions
from robot.studies.metrics import (GraspCriterion, SweepPoint, accuracy, approach,
                                   kept_fraction, late_direction_error, time_to_grasp)
from robot.studies.robustness import losses

T = np.round(np.arange(0, 201) * 0.05, 10)          # 0 … 10 s at 0.05 s, 201 samples


def _at(t):
    return int(round(t / 0.05))


def _run(**columns):
    n = len(T)
    base = dict(t=T, err=np.full(n, 0.05), d_a=np.full(n, 0.06), active=np.ones(n, bool),
                status="ok", message="", grasp_time=None)
    base.update(columns)
    return SimpleNamespace(**base)


# --- Fig. 2: approach ----------------------------------------------------------------------

def _fig2_log():
    """1 m until 3 s; 0.05 m after, with 0.5 m at 7.95 s (just outside the last 2 s) and
    0.095 m at 8.0 s (the window's first sample) and 0.07 m at 9.0 s inside it."""
    err = np.where(T < 3.0, 1.0, 0.05)
    err[_at(7.95)] = 0.5
    err[_at(8.0)] = 0.095
    err[_at(9.0)] = 0.07
    return _run(err=err)


def test_approach_takes_the_worst_error_of_the_window_and_not_beyond_it():
    a = approach(_fig2_log(), 0.1, 2.0)
    assert a.late_max == 0.095           # the window [8, 10] s includes 8.0, not 7.95
    assert a.first == 3.0                # the first sample below 0.1 m
    assert a.exceedances == 1            # 7.95 s, after the first approach
    assert a.settled == 8.0              # below for good from the sample after 7.95 s
    assert (a.window, a.bound) == (2.0, 0.1)


def test_approach_with_a_shorter_window_and_a_tighter_bound():
    a = approach(_fig2_log(), 0.06, 1.0)
    assert a.late_max == 0.07            # [9, 10] s
    assert a.first == 3.0 and a.exceedances == 3          # 7.95, 8.0 and 9.0 s
    assert a.settled == pytest.approx(9.05)


def test_approach_of_a_run_that_never_comes_within_the_bound():
    a = approach(_run(err=np.linspace(2.0, 1.0, len(T))), 0.1)
    assert a.first is None and a.settled is None and a.exceedances == 0
    assert a.late_max == pytest.approx(1.0 + 2.0 * 1.0 / 10.0)      # the value at 8 s
    assert "never below 0.1 m" in a.describe()


def test_approach_of_a_run_that_ends_above_the_bound_has_not_settled():
    err = np.where(T < 3.0, 1.0, 0.05)
    err[-1] = 0.2
    a = approach(_run(err=err), 0.1)
    assert a.settled is None and a.exceedances == 1 and a.late_max == 0.2


def test_the_fig2_claim_measures_the_approach_and_refuses_a_stopped_run():
    results = SimpleNamespace(robot=SimpleNamespace(runs={"torque": _fig2_log()}))
    value, detail = P._approach(results, "torque")
    assert value == 0.095 and "first below 0.1 m at 3 s" in detail and "1 samples" in detail
    stopped = _fig2_log()
    stopped.status, stopped.message = "diverged", "joint speed"
    results.robot.runs["torque"] = stopped
    assert P._approach(results, "torque")[0] is None


# --- Fig. 3: the late maximum and the excursions -------------------------------------------

def _fig3_log():
    """d_a: 0.6 falling to 0.12 at 2.5 s and 0.11 at 2.55 s (the transient's tail, whose
    first sample after 2.5 s is 2.55 s), back at 0.06; a single sample 0.13 at 4.0 s after a
    sample in the dead zone; three samples 0.15, 0.2, 0.1 (at the level) from 6.0 s; 0.0999
    at 8.0 s (below the level)."""
    d = np.full(len(T), 0.06)
    d[: _at(2.5) + 1] = np.linspace(0.6, 0.12, _at(2.5) + 1)
    d[_at(2.55)] = 0.11
    d[_at(4.0)] = 0.13
    d[_at(6.0):_at(6.1) + 1] = [0.15, 0.2, 0.1]
    d[_at(8.0)] = 0.0999
    active = np.ones(len(T), bool)
    active[_at(3.95)] = False
    return _run(d_a=d, active=active)


def test_excursions_are_every_run_of_samples_at_or_above_the_level_after_2_5_s():
    ev = excursions(_fig3_log(), 0.1, 2.5)
    assert [(e.start, e.samples) for e in ev] == [(2.55, 1), (4.0, 1), (6.0, 3)]
    assert [e.peak for e in ev] == [0.11, 0.13, 0.2]
    assert [e.after_dead_zone for e in ev] == [False, True, False]


def test_excursions_from_another_time_and_level():
    ev = excursions(_fig3_log(), 0.14, 2.0)
    # from 2.05 s the transient is above 0.14 until d_a crosses it
    transient = np.linspace(0.6, 0.12, _at(2.5) + 1)
    above = [k for k in range(_at(2.05), _at(2.5) + 1) if transient[k] >= 0.14]
    assert ev[0].start == 2.05 and ev[0].samples == len(above)
    assert [(e.start, e.samples, e.peak) for e in ev[1:]] == [(6.0, 2, 0.2)]
    assert excursions(_run(), 0.1, 2.5) == []


def test_the_late_direction_error_is_the_max_and_fraction_after_2_5_s():
    late = late_direction_error(_fig3_log())
    assert late.max == 0.2
    n_late = len(T) - _at(2.5) - 1                      # samples with t > 2.5 s: 150
    assert late.fraction_above == pytest.approx(4 / n_late)   # 0.11, 0.13, 0.15, 0.2 (> 0.1)
    assert late_direction_error(_run(t=T[:40], d_a=np.zeros(40))) is None


def test_the_excursion_claim_counts_and_describes_them():
    results = SimpleNamespace(robot=SimpleNamespace(runs={"torque": _fig3_log()}))
    n, detail = P._excursions(results, "torque")
    assert n == 3
    assert detail.startswith("5 samples above 0.1 in 3 excursions of 1–3 samples (peak 0.200)")
    assert "1 of 3 start after a sample in the dead zone" in detail


def test_the_fig3_claim_measures_the_late_maximum():
    results = SimpleNamespace(robot=SimpleNamespace(runs={"torque": _fig3_log()}))
    value, detail = P._late_max(results, "torque")
    assert value == 0.2 and "fraction of samples above 0.1: 0.03" in detail


# --- the loss rules ------------------------------------------------------------------------

def _point(final_error, status="ok"):
    return SweepPoint(1.0, None, final_error, 0.0, status)


def test_tracking_is_lost_past_ten_times_the_nominal_or_by_a_stop():
    nominal = _point(0.03)
    assert LOSS_FACTOR == 10.0
    assert not tracking_lost(_point(0.299), nominal)
    assert not tracking_lost(_point(0.3), nominal)       # 10 × exactly: kept
    assert tracking_lost(_point(0.301), nominal)
    assert tracking_lost(_point(0.01, status="diverged"), nominal)


@pytest.mark.parametrize("late, nominal, expected", [
    (0.05, 0.03, (False, False)),        # below 0.1 m and within 10 × 0.03
    (0.12, 0.03, (True, False)),         # above the bound, within 10 × nominal
    (0.12, 0.01, (True, True)),          # above both
    (0.08, 0.005, (False, True)),        # below the bound, past 10 × 0.005 = 0.05
    (0.1, 0.01, (True, False)),          # at the bound: not below it; 10 × 0.01 = 0.1 kept
    (float("inf"), 0.03, (True, True)),  # a run that stopped
])
def test_the_robustness_study_loses_a_run_under_each_rule_as_worked_out(late, nominal,
                                                                        expected):
    assert losses({"late": late}, {"late": nominal}) == expected


# --- the time-to-grasp and the accuracy window ---------------------------------------------

def test_time_to_grasp_waits_for_the_dwell():
    err = np.where(T < 4.0, 0.2, 0.01)
    d = np.where(T < 5.0, 0.2, 0.05)
    d[_at(5.2)] = 0.15                   # a break 0.2 s in: the dwell restarts after it
    run = _run(err=err, d_a=d)
    assert time_to_grasp(run, GraspCriterion(0.05, 0.1, 0.5)) == 5.25
    assert time_to_grasp(run, GraspCriterion(0.05, 0.1, 0.1)) == 5.0
    assert time_to_grasp(run, GraspCriterion(0.005, 0.1, 0.5)) is None
    # from 5.25 s every sample holds: all kept
    assert kept_fraction(run, GraspCriterion(0.05, 0.1, 0.5)) == 1.0
    # with the 0.1-s dwell the grasp at 5.0 s loses one sample of the 101 from 5.0 s on
    assert kept_fraction(run, GraspCriterion(0.05, 0.1, 0.1)) == pytest.approx(100 / 101)


def test_accuracy_is_the_worst_of_both_errors_over_the_window():
    err = np.full(len(T), 0.01)
    err[_at(7.95)] = 1.0
    err[_at(8.5)] = 0.04
    d = np.full(len(T), 0.05)
    d[_at(9.9)] = 0.09
    assert accuracy(_run(err=err, d_a=d), 2.0) == (0.04, 0.09)
    with pytest.raises(ValueError, match="window"):
        accuracy(_run(), 0.0)


# --- Theorems 3.1, 3.2 and 3.3 -------------------------------------------------------------

def _response(error):
    t = np.linspace(0.0, 2 * np.pi, 401)
    return SimpleNamespace(t=t, error=error(t))


def test_the_theorem31_deviation_of_a_response_with_a_known_bump():
    e0 = np.array([3.0, 4.0])                             # ‖e0‖ = 5
    run = _response(lambda t: e0 + np.outer(np.sin(t) ** 2, [0.0, 0.2]))
    assert P.constant_error_deviation(run, e0) == pytest.approx(0.2 / 5, rel=1e-12)
    small = np.array([0.3, 0.4])                          # ‖e0‖ < 1: divided by 1
    run = _response(lambda t: small + np.outer(np.sin(t) ** 2, [0.0, 0.2]))
    assert P.constant_error_deviation(run, small) == pytest.approx(0.2, rel=1e-12)
    still = _response(lambda t: np.tile(e0, (len(t), 1)))
    assert P.constant_error_deviation(still, e0) == 0.0


def test_the_theorem32_ratio_of_a_response_with_a_known_infimum():
    a = 1.2
    # ‖e‖ = a (1.5 + 0.5 cos t) along a fixed direction: its infimum a at t = π
    run = _response(lambda t: np.outer(a * (1.5 + 0.5 * np.cos(t)), [0.6, 0.8]))
    assert P.bound_ratio(run, a) == pytest.approx(1.0, rel=1e-12)
    closer = _response(lambda t: np.outer(a * (1.4 + 0.5 * np.cos(t)), [0.6, 0.8]))
    assert P.bound_ratio(closer, a) == pytest.approx(0.9, rel=1e-12)


def test_the_feedforward_decay_of_a_known_exponential():
    t = np.linspace(0, 10, 1001)
    cf = SimpleNamespace(t=t, error_norm=2.0 * np.exp(-0.8 * t))
    results = SimpleNamespace(theory={"confirmation": SimpleNamespace(with_feedforward=cf),
                                      "pendulum": SimpleNamespace(gains=(3.0, 2.0))})
    # the error equation s² + 3 s + 2: poles −1 and −2, the slowest decays at 1/s
    value, detail = P._feedforward_decay(results)
    assert value == pytest.approx(0.8, rel=1e-9)
    assert "slowest pole −1.000" in detail


# --- the boundaries: a value exactly at a level, a sample exactly at a window's edge -------

def test_a_sample_at_the_grasp_radius_or_level_is_outside():
    err = np.full(len(T), 0.01)
    d = np.full(len(T), 0.05)
    err[:_at(4.0)] = 0.2
    err[_at(4.2)] = 0.05                 # exactly r: not inside
    run = _run(err=err, d_a=d)
    assert time_to_grasp(run, GraspCriterion(0.05, 0.1, 0.5)) == 4.25
    d2 = d.copy()
    d2[_at(4.2)] = 0.1                   # exactly d: not inside
    run2 = _run(err=np.where(T < 4.0, 0.2, 0.01), d_a=d2)
    assert time_to_grasp(run2, GraspCriterion(0.05, 0.1, 0.5)) == 4.25
    # after the grasp a sample at exactly r counts as lost: 1 of the 116 from 4.25 s
    err3 = np.where(T < 4.0, 0.2, 0.01)
    err3[_at(9.0)] = 0.05
    kept = kept_fraction(_run(err=err3, d_a=d), GraspCriterion(0.05, 0.1, 0.5))
    assert kept == pytest.approx(1 - 1 / (len(T) - _at(4.0)))
    d3 = d.copy()
    d3[_at(9.0)] = 0.1
    kept = kept_fraction(_run(err=np.where(T < 4.0, 0.2, 0.01), d_a=d3),
                         GraspCriterion(0.05, 0.1, 0.5))
    assert kept == pytest.approx(1 - 1 / (len(T) - _at(4.0)))


def test_a_grasp_from_the_first_or_in_the_last_samples():
    inside = _run(err=np.full(len(T), 0.01), d_a=np.full(len(T), 0.05))
    assert time_to_grasp(inside, GraspCriterion(0.05, 0.1, 0.5)) == 0.0
    # only the last sample inside, no dwell: the grasp is at 10 s
    err = np.full(len(T), 0.2)
    err[-1] = 0.01
    assert time_to_grasp(_run(err=err), GraspCriterion(0.05, 0.1, 0.0)) == 10.0
    # inside over the last 0.5 s exactly, dwell 0.5 s: the grasp is at 9.5 s
    err = np.where(T < 9.5, 0.2, 0.01)
    assert time_to_grasp(_run(err=err), GraspCriterion(0.05, 0.1, 0.5)) == 9.5


def test_a_dwell_that_floating_point_puts_a_hair_short_still_counts():
    """0.7 − 0.2 is 0.49999999999999994 in floating point: a dwell of 0.5 s from 0.2 s to
    0.7 s is met (the measure allows 1e-12)."""
    t = np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8])
    assert 0.7 - 0.2 < 0.5
    err = np.array([0.2, 0.2, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.2])
    run = SimpleNamespace(t=t, err=err, d_a=np.zeros(len(t)))
    assert time_to_grasp(run, GraspCriterion(0.05, 0.1, 0.5)) == 0.2


def test_accuracy_includes_the_window_s_first_sample_and_defaults_to_2_s():
    err = np.full(len(T), 0.01)
    err[_at(8.0)] = 0.3                  # t[-1] − 2 s exactly
    err[_at(7.0)] = 0.9                  # inside a 3-s window only
    assert accuracy(_run(err=err))[0] == 0.3
    assert accuracy(_run(err=err), 0.5) == (0.01, 0.06)


def test_approach_at_the_bound_and_its_argument_checks():
    err = np.where(T < 3.0, 1.0, 0.05)
    err[_at(6.0)] = 0.1                  # exactly the bound: above it
    a = approach(_run(err=err), 0.1)
    assert a.exceedances == 1 and a.settled == 6.05
    always = approach(_run(err=np.full(len(T), 0.01)), 0.1)
    assert always.first == 0.0 and always.settled == 0.0 and always.exceedances == 0
    for kw in ({"bound": 0.0}, {"bound": -1.0}):
        with pytest.raises(ValueError, match="bound"):
            approach(_run(), **kw)
    with pytest.raises(ValueError, match="window"):
        approach(_run(), 0.1, 0.0)
    assert approach(_run(), 0.1, 0.5).late_max == 0.05


def test_excursions_one_sample_apart_are_two_and_the_first_sample_has_no_predecessor():
    d = np.full(len(T), 0.06)
    d[_at(5.0)] = d[_at(5.1)] = 0.2      # one sample (5.05 s) below between them
    assert [(e.start, e.samples) for e in excursions(_run(d_a=d), 0.1, 2.5)] == \
        [(5.0, 1), (5.1, 1)]
    d = np.full(len(T), 0.06)
    d[0] = d[1] = 0.3
    active = np.ones(len(T), bool)
    active[-1] = False                    # not the sample before the first
    ev = excursions(_run(d_a=d, active=active), 0.1, -1.0)
    assert ev[0].start == 0.0 and ev[0].after_dead_zone is False
    d = np.full(len(T), 0.06)
    d[1] = 0.3
    active = np.ones(len(T), bool)
    active[0] = False
    ev = excursions(_run(d_a=d, active=active), 0.1, -1.0)
    assert ev[0].start == 0.05 and ev[0].after_dead_zone is True


def test_the_fig2_claim_s_detail_ends_with_the_run_s_last_sample():
    err = np.where(T < 3.0, 1.0, 0.05)
    err[0], err[-1] = 6.819, 0.0216
    value, detail = P._approach(SimpleNamespace(robot=SimpleNamespace(
        runs={"torque": _run(err=err)})), "torque")
    assert detail.endswith("from 6.819 m at 0 s, 0.0216 m at 10 s")


def test_the_fig3_claim_s_detail_for_the_continuous_and_the_grasp_runs():
    d = np.full(len(T), 0.06)
    d[0] = 0.603
    cont = _run(d_a=d)
    robot = SimpleNamespace(runs={"continuous": cont}, controller=SimpleNamespace(lam2=2.0))
    value, detail = P._late_max(SimpleNamespace(robot=robot), "continuous")
    assert value == 0.06
    # 0.1 e^(2 · 2.5 / 2) = 1.218
    assert "d_a(0) = 0.603" in detail and "= 1.218 it would fail" in detail
    grasp = _run(d_a=d, grasp_time=5.0)
    robot = SimpleNamespace(runs={"grasp": grasp}, controller=SimpleNamespace(lam2=2.0))
    assert P._late_max(SimpleNamespace(robot=robot), "grasp")[1].endswith(
        "n* frozen at t = 5 s")
    grasp.grasp_time = None
    assert P._late_max(SimpleNamespace(robot=robot), "grasp")[1].endswith(
        "never inside the radius")
    assert "d_a(0)" not in P._late_max(SimpleNamespace(robot=SimpleNamespace(
        runs={"torque": _run()})), "torque")[1]


def test_no_excursion_counts_zero():
    results = SimpleNamespace(robot=SimpleNamespace(runs={"torque": _run()}))
    assert P._excursions(results, "torque") == (0, "none")


def test_the_feedforward_decay_on_a_sum_of_two_exponentials():
    """e = e^−t + e^−3t from 0 to 10 s, gains (5, 6) (poles −2 and −3, the slowest 2/s): the
    rate over the second half [5, 10] s is −ln(e(10)/e(5))/5, worked out here, over 2."""
    import math
    t = np.linspace(0, 10, 1001)
    e = np.exp(-t) + np.exp(-3 * t)
    cf = SimpleNamespace(t=t, error_norm=e)
    results = SimpleNamespace(theory={"confirmation": SimpleNamespace(with_feedforward=cf),
                                      "pendulum": SimpleNamespace(gains=(5.0, 6.0))})
    rate = -math.log((math.exp(-10) + math.exp(-30)) / (math.exp(-5) + math.exp(-15))) / 5
    value, detail = P._feedforward_decay(results)
    assert value == pytest.approx(rate / 2, rel=1e-12)
    assert detail.startswith(f"‖e‖ = {math.exp(-10) + math.exp(-30):.1e} at t = 10 s")
    assert "slowest pole −2.000" in detail


def test_the_feedforward_decay_window_starts_at_the_first_sample_past_half_the_run():
    """On samples 0.3 s apart ending at 9.9 s the second half starts at 5.1 s (the first
    sample at or after 4.95 s)."""
    import math
    t = np.arange(34) * 0.3
    e = np.exp(-t) + np.exp(-3 * t)
    cf = SimpleNamespace(t=t, error_norm=e)
    results = SimpleNamespace(theory={"confirmation": SimpleNamespace(with_feedforward=cf),
                                      "pendulum": SimpleNamespace(gains=(5.0, 6.0))})

    def e_at(x):
        return math.exp(-x) + math.exp(-3 * x)
    rate = -math.log(e_at(t[-1]) / e_at(t[17])) / (t[-1] - t[17])
    assert t[17] == pytest.approx(5.1)
    assert P._feedforward_decay(results)[0] == pytest.approx(rate / 2, rel=1e-12)


def test_least_norm_is_the_pseudo_inverse_known_by_hand():
    """J⁺v for J = [1 1]: v/2 on each joint; for a J of full row rank, J(J⁺v) = v and
    J⁺v ⟂ the null space; a matrix right-hand side column by column."""
    from robot.kinematics import least_norm
    np.testing.assert_allclose(least_norm(np.array([[1.0, 1.0]]), np.array([2.0])), [1.0, 1.0])
    J = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    np.testing.assert_allclose(least_norm(J, np.array([3.0, 4.0])), [3.0, 2.0, 0.0])
    rng = np.random.default_rng(3)
    J = rng.normal(size=(3, 6))
    v = rng.normal(size=3)
    x = least_norm(J, v)
    np.testing.assert_allclose(J @ x, v, atol=1e-12)
    null = np.eye(6) - least_norm(J, J)
    np.testing.assert_allclose(null @ x, 0.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.pinv(J) @ v, x, atol=1e-12)
