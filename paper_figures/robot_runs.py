"""The paper's scenario (Section 5) and its variants, computed once for the figures, the CSV
and the report (computing only; the fig_* modules plot, :mod:`paper_figures.claims`
measures)."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from robot import kinematics
from robot.continuous import simulate_continuous
from robot.controller import VelocityAccelerationController
from robot.mechanism import direction_budget
from robot.metrics import CLAIM_LEVEL, CLAIM_TIME, sweep
from robot.model import THETA0, ArmModel, paper_robot
from robot.simulate import simulate
from robot.tracking_system import Theorem32Demo, theorem32_demo
from theory.error_dynamics import ErrorDynamics, SteadyStateCircle

__all__ = ["RobotResults", "compute", "sampling_sweep", "GRASP_RADIUS", "SWEEP_PERIODS",
           "CLAIM_LEVEL", "CLAIM_TIME"]

#: grasp radius of the variant run (m): about a gripper's size, far below the circle's 4 m
GRASP_RADIUS = 0.1
#: sampling periods of the sweep that asks when the paper's Fig. 3 claim holds
SWEEP_PERIODS = (0.05, 0.04, 0.03, 0.025, 0.02, 0.015, 0.01)
#: the long horizon of the report's last sampled runs (s), and the null-space damping tried
LONG_HORIZON = 40.0
NULL_DAMPING = 2.0


def sampling_sweep(ctrl, t_final, periods=SWEEP_PERIODS) -> dict:
    """:func:`robot.metrics.sweep` of the period under both holds: hold → [SweepPoint]."""
    return {hold: sweep(ctrl, "period", periods, t_final=t_final, hold=hold)
            for hold in ("torque", "acceleration")}


#: reconstructed choices whose effect the report measures (Q held): name → paper_robot kwargs
CHOICES = {"paper reconstruction (density 300 kg/m³, g = 9.81 m/s²)": {},
           "density 100 kg/m³": {"density": 100.0},
           "density 1000 kg/m³": {"density": 1000.0},
           "no gravity": {"gravity": 0.0}}


def choice_effects(ctrl, t_final):
    """The paper scenario (Q held) on variants of the reconstruction (:data:`CHOICES`)."""
    out = {}
    for name, kwargs in CHOICES.items():
        c = dataclasses.replace(ctrl, model=paper_robot(**kwargs))
        out[name] = simulate(c, t_final, hold="torque")
    return out


def long_horizon(ctrl, t_final=LONG_HORIZON):
    """Q held, θ̈ held, and Q held with null-space damping, over a long horizon."""
    damped = dataclasses.replace(ctrl, null_damping=NULL_DAMPING)
    return {"Q held": simulate(ctrl, t_final, hold="torque"),
            "θ̈ held": simulate(ctrl, t_final, hold="acceleration"),
            f"Q held, null-space damping k = {NULL_DAMPING:g}":
                simulate(damped, t_final, hold="torque")}


@dataclass(frozen=True)
class RobotResults:
    """Everything the robot figures, the CSVs and the claims use, computed once."""

    model: ArmModel
    controller: VelocityAccelerationController
    runs: dict                       # "torque", "acceleration", "continuous", "grasp"
    prediction: np.ndarray           # ‖e(t)‖ of (4.5) at the Q-held samples
    steady: SteadyStateCircle        # the idealised sampled loop's steady lag
    e0: np.ndarray                   # (e(0), ė(0))
    sweep: dict = field(default_factory=dict)      # hold → [SweepPoint] over SWEEP_PERIODS
    theorem32: Theorem32Demo | None = None
    choices: dict = field(default_factory=dict)    # reconstruction variants, Q held
    long: dict = field(default_factory=dict)       # long-horizon runs
    budgets: dict = field(default_factory=dict)    # run → robot.mechanism.DirectionBudget


def compute(t_final=10.0, controller=None, variants=True, sweep_periods=True, theorem32=True,
            report_runs=True, mechanism=True) -> RobotResults:
    """Runs of the paper's scenario: Q held and θ̈ held always; with ``variants`` the
    continuous-time and grasp-radius runs, with ``sweep_periods`` the sampling-period sweep,
    with ``theorem32`` the robot's Theorem 3.2 demo, with ``report_runs`` the runs only
    the report uses (reconstruction variants; the long horizon when t_final ≥ 10 s), with
    ``mechanism`` the split of ΔD per period (:func:`robot.mechanism.direction_budget`).
    ``controller`` defaults to the paper's (on :func:`robot.model.paper_robot`)."""
    ctrl = controller or VelocityAccelerationController(paper_robot())
    model = ctrl.model
    runs = {hold: simulate(ctrl, t_final, hold=hold) for hold in ("torque", "acceleration")}
    if variants:
        runs["continuous"] = simulate_continuous(ctrl, t_final)
        runs["grasp"] = simulate(ctrl, t_final, hold="torque", grasp_radius=GRASP_RADIUS)
    choices = choice_effects(ctrl, t_final) if report_runs else {}
    long = long_horizon(ctrl) if report_runs and t_final >= 10.0 else {}
    ed = ErrorDynamics((ctrl.lam1, ctrl.mu1), dim=3)
    jet0 = ctrl.target.jet(0.0)
    e0 = np.vstack([jet0[0] - kinematics.gripper_root(model, THETA0), jet0[1]])
    t = runs["torque"].t
    prediction = np.linalg.norm(ed.free_error(e0, t), axis=1)
    steady = ErrorDynamics((ctrl.lam1, ctrl.mu1)).steady_state_circle(
        0.05, ctrl.target.radius, ctrl.target.omega)
    table = sampling_sweep(ctrl, t_final) if sweep_periods and t_final > CLAIM_TIME else {}
    demo = theorem32_demo(model, min(t_final, 4.0)) if theorem32 else None
    budgets = ({hold: direction_budget(ctrl, runs[hold]) for hold in ("torque", "acceleration")}
               if mechanism else {})
    return RobotResults(model, ctrl, runs, prediction, steady, e0, table, demo, choices, long,
                        budgets)
