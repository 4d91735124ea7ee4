"""robot.metrics: time-to-grasp on hand-made runs, and the sweep."""
import dataclasses

import numpy as np
import pytest

from robot.controller import VelocityAccelerationController
from robot.metrics import GraspCriterion, accuracy, sweep, time_to_grasp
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
