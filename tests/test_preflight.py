"""Pre-flight checks and honest stops: every check refuses what it should, with its words."""

import numpy as np
import pytest

from robot import paper_robot
from robot.continuous import simulate_continuous
from robot.controller import VelocityAccelerationController
from robot.kinematics import gripper_root
from robot.paper import THETA0
from robot.preflight import StopOutOfReach, check_run, preflight, reach_ball
from robot.simulate import simulate
from robot.targets import CircleTarget
from theory.status import STATUSES, check_status

MODEL = paper_robot()
CTRL = VelocityAccelerationController(MODEL)


class Jump:
    """The paper's circle until t = 0.5 s, then the same circle scaled to 20 m: out of reach."""

    def jet(self, t):
        return CircleTarget().jet(t) * (1.0 if t < 0.5 else 5.0)


def test_reach_ball_bounds_every_posture():
    centre, radius = reach_ball(MODEL)
    rng = np.random.default_rng(3)
    d = [np.linalg.norm(gripper_root(MODEL, rng.uniform(-np.pi, np.pi, 6)) - centre)
         for _ in range(2000)]
    assert max(d) <= radius
    # and the bound is attained: the arm stretched upwards lines every offset up
    stretched = gripper_root(MODEL, [0, np.pi / 2, 0, 0, 0, 0])   # straight up
    assert np.linalg.norm(stretched - centre) == pytest.approx(radius, rel=1e-12)


def test_target_out_of_reach_is_refused_with_the_distance_and_the_reach():
    far = VelocityAccelerationController(MODEL, target=CircleTarget(radius=20.0))
    with pytest.raises(ValueError, match=r"leaves the arm's reach at t = 0 s, 20\.4 m .* "
                                         r"reach of .* is 8\.8 m"):
        simulate(far, 1.0)
    with pytest.raises(ValueError, match="reach"):
        simulate_continuous(far, 1.0)


def test_target_that_leaves_the_reach_stops_the_run_there():
    ctrl = VelocityAccelerationController(MODEL, target=Jump())
    with pytest.raises(ValueError, match=r"leaves the arm's reach at t = 0\.5 s"):
        simulate(ctrl, 2.0)
    run = simulate(StopOutOfReach(ctrl), 2.0)
    assert run.status == "unreachable" and run.t[-1] == pytest.approx(0.45)
    assert "left the reach at t = 0.5 s" in run.message and "8.8 m" in run.message
    ok = simulate(VelocityAccelerationController(MODEL), 0.45)
    np.testing.assert_array_equal(run.theta, ok.theta)      # nothing else changed


def test_horizon_must_be_whole_periods():
    with pytest.raises(ValueError, match=r"t_final = 1\.0 s is not a whole number of periods "
                                         r"T = 0\.3 s.* end at 0\.9 s: pass t_final = 0\.9 "
                                         r"or 1\.2"):
        simulate(CTRL, 1.0, period=0.3)
    run = simulate(CTRL, 0.9, period=0.3)
    assert run.t[-1] == pytest.approx(0.9) and "0.9" in run.message
    for bad in (0.0, -1.0, np.nan, "1"):
        with pytest.raises(ValueError, match="t_final must be a positive number"):
            simulate(CTRL, bad)
        with pytest.raises(ValueError, match="period must be a positive number"):
            simulate(CTRL, 1.0, period=bad)


def test_initial_state_non_finite_or_wrong_size():
    with pytest.raises(ValueError, match=r"theta0 is non-finite at entries \[2\]"):
        simulate(CTRL, 1.0, theta0=[0, 0, np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match=r"dtheta0 is non-finite at entries \[0\]"):
        simulate_continuous(CTRL, 1.0, dtheta0=[np.inf, 0, 0, 0, 0, 0])
    with pytest.raises(ValueError, match=r"phi0 must be 3 gripper angles .* shape \(2,\)"):
        simulate(CTRL, 1.0, phi0=[0, 0])
    with pytest.raises(ValueError, match="reach must be one of"):
        check_run(CTRL, 1.0, 0.05, THETA0, reach="maybe")


def test_preflight_report_lists_each_check():
    good = preflight(CTRL)
    assert good.ok and [c.name for c in good.checks] == [
        "initial state", "horizon", "reach", "sampled error dynamics"]
    far = VelocityAccelerationController(MODEL, target=CircleTarget(radius=20.0))
    bad = preflight(far, t_final=1.4, period=0.7, theta0=[np.nan] * 6)
    assert not bad.ok
    assert not bad["initial state"].ok and "non-finite" in bad["initial state"].message
    assert not bad["reach"].ok and "20.4 m" in bad["reach"].message
    # T = 0.7 s is beyond the critical period of z² + 3z + 2 under an exact hold (2/3 s)
    assert not bad["sampled error dynamics"].ok and "critical T = 0.6667" in str(bad)
    assert not preflight(CTRL, t_final=1.0, period=0.3)["horizon"].ok


def test_one_status_vocabulary():
    assert check_status("unreachable") == "unreachable"
    with pytest.raises(ValueError, match="status must be one of"):
        check_status("blowup")
    for run in (simulate(CTRL, 0.1), simulate_continuous(CTRL, 0.1)):
        assert run.status in STATUSES


def test_a_stop_at_the_first_sample_is_an_error_not_an_empty_run():
    """reach='stop' with p*(0) already out of reach, or a law singular at θ0, has nothing to
    simulate: a clear error naming the argument (it used to be an IndexError)."""
    far = VelocityAccelerationController(MODEL, target=CircleTarget(radius=9.0))
    with pytest.raises(ValueError, match=r"target: the target left the reach at t = 0 s.*"
                                         r"nothing was simulated"):
        simulate(StopOutOfReach(far), 1.0)
    from robot.controller import ControllerSingularity
    strict = VelocityAccelerationController(MODEL, max_cond=1.5)    # cond J(θ0) = 4.3
    with pytest.raises(ControllerSingularity, match=r"theta0: the law is singular at the start"):
        simulate(strict, 1.0)
