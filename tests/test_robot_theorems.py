"""Theorem 3.2 on the robot: the law (4.4) without p̈* never catches p*(t) = p(θ̃(t) + Δ)."""
import numpy as np

from robot import kinematics
from robot.model import paper_robot
from robot.paper import THETA0
from robot.tracking_system import arm_system
from theory import SolverSettings, numeric_tracking_law, workspace_untrackable_target

MODEL = paper_robot()
DELTA = np.r_[0, 0, 0, 0, 0, np.pi]


def test_arm_system_matches_robot_dynamics():
    ns = arm_system(MODEL)
    rng = np.random.default_rng(5)
    th, dth, Q = rng.normal(size=(3, 6))
    from robot.dynamics import forward_dynamics
    np.testing.assert_allclose(ns.drift(np.vstack([th, dth])) + ns.input_matrix(th) @ Q,
                               forward_dynamics(MODEL, th, dth, Q), rtol=1e-10, atol=1e-10)


def test_law_without_feedforward_keeps_error_2l():
    ns = arm_system(MODEL)
    law = numeric_tracking_law(ns, (3.0, 2.0), feedforward=False)
    assert law.target_order == 1           # uses p*, ṗ* only: a law of the form (3.2)
    cx = workspace_untrackable_target(ns, law, DELTA, np.vstack([THETA0, np.zeros(6)]), 2.0,
                                      known_bound=MODEL.workspace_bound(DELTA),
                                      settings=SolverSettings(rtol=1e-10, atol=1e-10),
                                      n_points=41)
    assert cx.ok
    assert cx.known_bound == 2 * MODEL.last_link_length == 1.0
    np.testing.assert_allclose(np.linalg.norm(cx.error, axis=1), 1.0, rtol=1e-9)
    assert cx.target_consistency < 1e-8
    # the target is a genuine motion inside the workspace: it is p of the shifted arm
    th_end = cx.x[-1, 0]
    np.testing.assert_allclose(cx.target[-1, 0], kinematics.gripper_root(MODEL, th_end + DELTA),
                               atol=1e-8)
    assert np.linalg.norm(cx.target[-1, 0] - cx.target[0, 0]) > 0.1
