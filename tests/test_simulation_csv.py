"""The data of record round-trips: the CSV holds every float64 exactly, so the law can be
recomputed from the logged state (issue 8, item 8)."""
import numpy as np
import pytest

from robot.controller import VelocityAccelerationController
from robot.model import paper_robot
from robot.results import csv_columns, read_csv
from robot.simulate import simulate


@pytest.fixture(scope="module")
def run():
    return simulate(VelocityAccelerationController(paper_robot()), 1.0, hold="torque")


def _recompute(ctrl, data):
    Q, dphi = [], []
    for t, th, dth, ph in zip(data["t"], data["theta"], data["dtheta"], data["phi"]):
        out = ctrl(t, th, dth, ph)
        Q.append(out.Q)
        dphi.append(out.dphi)
    return np.array(Q), np.array(dphi)


def _rel(a, b):
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


def test_csv_round_trips_and_the_law_is_recomputed(run, tmp_path):
    path = run.write_csv(tmp_path / "simulation.csv")
    data = read_csv(path)
    for key in ("t", "theta", "dtheta", "phi", "Q", "dphi", "p", "p_star", "err", "d_a"):
        assert np.array_equal(data[key], getattr(run, key)), key
    assert data["theta"][0, 2] == np.pi / 4
    Q, dphi = _recompute(VelocityAccelerationController(paper_robot()), data)
    assert _rel(Q, data["Q"]) < 1e-12
    assert _rel(dphi, data["dphi"]) < 1e-12


def test_eleven_digits_would_not_round_trip(run, tmp_path):
    """The former format (%.10e) loses the bits the check above needs."""
    data = read_csv(run.write_csv(tmp_path / "short.csv", fmt="%.10e"))
    assert not np.array_equal(data["theta"], run.theta)
    Q, dphi = _recompute(VelocityAccelerationController(paper_robot()), data)
    # the bar of the test above, missed by a wide margin
    assert _rel(Q, data["Q"]) > 1e-11 and _rel(dphi, data["dphi"]) > 1e-11


def test_columns_follow_the_model_sizes():
    cols = csv_columns(7, 2)
    assert cols.count("theta7") == 1 and "theta8" not in cols and "phi3" not in cols
    assert len(cols) == 1 + 7 * 3 + 2 * 2 + 8
