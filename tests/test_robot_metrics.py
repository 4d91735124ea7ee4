"""robot.studies.metrics: time-to-grasp on hand-made runs, and the sweep."""
import dataclasses

import numpy as np
import pytest

from robot.controller import VelocityAccelerationController
from robot.studies.metrics import (GraspCriterion, SweepPoint, accuracy, kept_fraction, sweep,
                           sweep_table, time_to_grasp)
from robot.preflight import StopOutOfReach
from robot.model import paper_robot
from robot.simulate import simulate

MODEL = paper_robot()
CTRL = VelocityAccelerationController(MODEL)


@pytest.fixture(scope="module")
def base():
    return simulate(CTRL, 1.0, hold="acceleration")


def _fake(base, err, d_a):
    """The run ``base`` with the err and d_a series replaced (t = 0, 0.05, …, 1)."""
    return dataclasses.replace(base, err=np.asarray(err, float), d_a=np.asarray(d_a, float))


def test_time_to_grasp_needs_both_conditions_for_the_whole_dwell(base):
    n = len(base.t)                      # 21 samples, 0.05 s apart
    err = np.full(n, 0.01)
    d_a = np.full(n, 0.05)
    crit = GraspCriterion(radius=0.05, direction=0.1, dwell=0.2)
    assert time_to_grasp(_fake(base, err, d_a), crit) == 0.0
    err[:4] = 1.0                        # position reached at t = 0.2
    d_a[6] = 0.2                         # pointing lost for one sample at t = 0.3
    assert time_to_grasp(_fake(base, err, d_a), crit) == pytest.approx(0.35)
    # a dwell longer than what is left of the run: no grasp
    assert time_to_grasp(_fake(base, err, d_a), dataclasses.replace(crit, dwell=0.7)) is None
    assert time_to_grasp(_fake(base, err, d_a), dataclasses.replace(crit, dwell=0.65)) \
        == pytest.approx(0.35)
    assert time_to_grasp(_fake(base, np.ones(n), d_a), crit) is None


def test_accuracy_window(base):
    err = np.linspace(1.0, 0.0, len(base.t))
    e, _ = accuracy(_fake(base, err, np.zeros(len(base.t))), window=0.25)
    assert e == pytest.approx(0.25)
    with pytest.raises(ValueError, match="window"):
        accuracy(base, window=0)


def test_sweep_over_period_and_a_gain():
    pts = sweep(CTRL, "period", [0.05, 0.025], t_final=3.0)
    assert [p.value for p in pts] == [0.05, 0.025] and all(p.status == "ok" for p in pts)
    direct = simulate(CTRL, 3.0, period=0.025, hold="acceleration")
    assert pts[1].final_error == accuracy(direct)[0]
    pts = sweep(CTRL, "lam1", [3.0, 4.0], t_final=2.0, window=0.5)
    direct = simulate(dataclasses.replace(CTRL, lam1=4.0), 2.0, hold="acceleration")
    assert pts[1].final_error == accuracy(direct, 0.5)[0] != pts[0].final_error
    with pytest.raises(ValueError, match="parameter must be"):
        sweep(CTRL, "gravity", [1.0])
    with pytest.raises(ValueError, match="dwell"):
        GraspCriterion(dwell=-1)


def test_kept_fraction_counts_the_samples_after_the_grasp(base):
    n = len(base.t)
    crit = GraspCriterion(radius=0.05, direction=0.1, dwell=0.2)
    d_a = np.full(n, 0.05)
    d_a[[15, 17]] = 0.2                  # two misses after a grasp at t = 0.25 s (k = 5)
    d_a[:5] = 0.5
    run = _fake(base, np.full(n, 0.01), d_a)
    assert time_to_grasp(run, crit) == pytest.approx(0.25)
    assert kept_fraction(run, crit) == pytest.approx(1 - 2 / (n - 5))
    assert kept_fraction(_fake(base, np.full(n, 1.0), d_a), crit) is None


def _point(value, status="ok", ttg=1.0, t_end=2.0):
    return SweepPoint(value, ttg, 0.01 * value, 0.1, status, t_end=t_end)


def test_sweep_table_shows_outcomes_and_no_numbers_for_stopped_runs():
    rows = sweep_table([_point(1.0), _point(2.0, ttg=None), _point(3.0, "diverged", None, 1.25)],
                       "T", "s").splitlines()
    assert "T [s]" in rows[0] and "outcome" in rows[0]
    assert rows[2].split()[1:3] == ["grasped", "1.00"]
    assert "never grasped" in rows[3] and "0.0200" in rows[3]
    assert "diverged at 1.25 s" in rows[4] and rows[4].split()[-3:] == ["—", "—", "—"]


def test_plot_sweep_draws_only_finished_runs_and_marks_the_rest():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from paper_figures.fig_sweeps import plot_sweep
    pts = [_point(1.0), _point(2.0, ttg=None), _point(3.0), _point(4.0, "singular", None, 0.5)]
    fig, ax = plt.subplots(1, 2)
    shown = plot_sweep(pts, "$T$ [s]", ax, label="run")
    assert shown == {"finished": [1.0, 2.0, 3.0], "stopped": [4.0], "never_grasped": [2.0]}
    ttg_line, err_line = ax[0].lines[0], ax[1].lines[0]
    # the curves break at missing values rather than join across them
    np.testing.assert_array_equal(np.isnan(ttg_line.get_ydata()), [False, True, False, True])
    np.testing.assert_array_equal(np.isnan(err_line.get_ydata()), [False, False, False, True])
    legend = [t.get_text() for t in ax[0].get_legend().get_texts()]
    assert "run, 2: never grasped" in legend and "run, 4: singular at 0.50 s" in legend
    assert "run, 4: singular at 0.50 s" in [t.get_text() for t in ax[1].get_legend().get_texts()]
    # a second sweep on the same axes stacks its mark at x = 4 below the first one
    plot_sweep([_point(4.0, "diverged", None, 0.3)], "$T$ [s]", ax, label="other")
    ys = [ln.get_ydata()[0] for ln in ax[0].lines
          if list(ln.get_xdata()) == [4.0] and ln.get_linestyle() == "None"]    # the marks
    assert len(ys) == 2 and ys[1] < ys[0]
    # no mark sits on a run's point: every data point lies below the band of marks
    for a in ax:
        marks = [ln.get_ydata()[0] for ln in a.lines if ln.get_transform() != a.transData]
        data = np.concatenate([ln.get_ydata() for ln in a.lines
                               if ln.get_transform() == a.transData]).astype(float)
        frac = a.transAxes.inverted().transform(a.transData.transform(
            np.c_[np.ones_like(data), data]))[:, 1]
        assert marks and np.nanmax(frac) < min(marks) - 0.03
    plt.close(fig)


def test_sweep_over_a_target_field_and_its_errors():
    guarded = dataclasses.replace(CTRL, max_cond=10.0)
    pts = sweep(StopOutOfReach(guarded), "target.radius", [4.0, 5.0], t_final=1.0)
    assert [p.status for p in pts] == ["ok", "singular"]
    assert pts[1].outcome.startswith("singular at") and pts[1].t_end < 1.0
    with pytest.raises(ValueError, match="has no field 'size'"):
        sweep(CTRL, "target.size", [1.0])
    with pytest.raises(ValueError, match="parameter must be 'period', 'target.FIELD'"):
        sweep(CTRL, "speed", [1.0])
