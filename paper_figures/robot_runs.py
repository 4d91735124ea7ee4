"""The paper's scenario (Section 5), computed once for Figures 2 and 3, the CSV and the report."""
from __future__ import annotations

import numpy as np

from robot import kinematics
from robot.controller import VelocityAccelerationController
from robot.model import THETA0, paper_robot
from robot.simulate import simulate
from theory.error_dynamics import ErrorDynamics


def compute(t_final=10.0):
    model = paper_robot()
    ctrl = VelocityAccelerationController(model)
    runs = {hold: simulate(ctrl, t_final, hold=hold) for hold in ("torque", "acceleration")}
    ed = ErrorDynamics((ctrl.lam1, ctrl.mu1), dim=3)
    jet0 = ctrl.target.jet(0.0)
    e0 = np.vstack([jet0[0] - kinematics.gripper_root(model, THETA0), jet0[1]])
    t = runs["torque"].t
    prediction = np.linalg.norm(ed.free_error(e0, t), axis=1)
    steady = ErrorDynamics((ctrl.lam1, ctrl.mu1)).steady_state_circle(
        0.05, ctrl.target.radius, ctrl.target.omega)
    return {"model": model, "controller": ctrl, "runs": runs, "prediction": prediction,
            "steady": steady, "e0": e0}
