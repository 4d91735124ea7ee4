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
from robot.model import ArmModel, paper_robot
from robot.paper import CLAIM_LEVEL, CLAIM_TIME, HOLDS, THETA0
from .parallel import Job, run_jobs
from robot.simulate import simulate
from robot.studies.mechanism import direction_budget
from robot.studies.metrics import sweep
from robot.studies.variants import GraspRadius, NullSpaceDamping, variant_of
from robot.tracking_system import Theorem32Demo, theorem32_demo
from theory.error_dynamics import ErrorDynamics, SteadyStateCircle

__all__ = ["RobotResults", "compute", "jobs", "budget_jobs", "assemble", "sampling_sweep",
           "GRASP_RADIUS", "SWEEP_PERIODS", "CLAIM_LEVEL", "CLAIM_TIME"]

#: grasp radius of the variant run (m): about a gripper's size, far below the circle's 4 m
GRASP_RADIUS = 0.1
#: sampling periods of the sweep that asks when the paper's Fig. 3 claim holds
SWEEP_PERIODS = (0.05, 0.04, 0.03, 0.025, 0.02, 0.015, 0.01)
#: the long horizon of the report's last sampled runs (s), and the null-space damping tried
LONG_HORIZON = 40.0
NULL_DAMPING = 2.0
#: the long-horizon runs, by name
LONG_RUNS = (HOLDS["torque"], HOLDS["acceleration"],
             f"{HOLDS['torque']}, null-space damping k = {NULL_DAMPING:g}")


def sampling_sweep(ctrl, t_final, periods=SWEEP_PERIODS) -> dict:
    """:func:`robot.studies.metrics.sweep` of the period under both holds: hold → [SweepPoint]."""
    return {hold: sweep(ctrl, "period", periods, t_final=t_final, hold=hold)
            for hold in ("torque", "acceleration")}


#: reconstructed choices whose effect the report measures (Q held): name → paper_robot kwargs
CHOICES = {"paper reconstruction (density 300 kg/m³, g = 9.81 m/s²)": {},
           "density 100 kg/m³": {"density": 100.0},
           "density 1000 kg/m³": {"density": 1000.0},
           "no gravity": {"gravity": 0.0}}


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
    budgets: dict = field(default_factory=dict)    # run → robot.studies.mechanism.DirectionBudget


def jobs(t_final=10.0, controller=None, variants=True, sweep_periods=True, theorem32=True,
         report_runs=True) -> list:
    """The independent runs of :func:`compute` as jobs (:func:`paper_figures.parallel.run_jobs`)."""
    ctrl = controller or VelocityAccelerationController(paper_robot())
    out = [Job(f"robot:{hold}", simulate, (ctrl, t_final), {"hold": hold})
           for hold in ("torque", "acceleration")]
    if variants:
        out += [Job("robot:continuous", simulate_continuous, (ctrl, t_final)),
                Job("robot:grasp", simulate,
                    (variant_of(ctrl, GraspRadius, grasp_radius=GRASP_RADIUS), t_final),
                    {"hold": "torque"})]
    if report_runs:
        out += [Job(f"robot:choice:{name}", simulate,
                    (dataclasses.replace(ctrl, model=paper_robot(**kwargs)), t_final),
                    {"hold": "torque"}) for name, kwargs in CHOICES.items()]
        if t_final >= 10.0:
            damped = variant_of(ctrl, NullSpaceDamping, null_damping=NULL_DAMPING)
            for name, (c, hold) in _long_cases(ctrl, damped).items():
                out.append(Job(f"robot:long:{name}", simulate, (c, LONG_HORIZON), {"hold": hold}))
    if sweep_periods and t_final > CLAIM_TIME:
        for hold in ("torque", "acceleration"):
            out += [Job(f"robot:sweep:{hold}:{T}", sweep, (ctrl, "period", [T]),
                        {"t_final": t_final, "hold": hold})
                    for T in SWEEP_PERIODS]
    if theorem32:
        out.append(Job("robot:theorem32", theorem32_demo, (ctrl.model, min(t_final, 4.0))))
    return out


def _long_cases(ctrl, damped):
    return dict(zip(LONG_RUNS, ((ctrl, "torque"), (ctrl, "acceleration"), (damped, "torque"))))


def budget_jobs(ctrl, runs) -> list:
    """The second stage: ΔD split per period of the two held runs."""
    return [Job(f"robot:budget:{hold}", direction_budget, (ctrl, runs[hold]))
            for hold in ("torque", "acceleration")]


def assemble(ctrl, t_final, results: dict, budgets: dict) -> RobotResults:
    """:class:`RobotResults` from the results of :func:`jobs` and :func:`budget_jobs`."""
    model = ctrl.model
    # a fixed order, whatever order the jobs finished in: the figures' data, pickled, is part
    # of their cache key
    runs = {k: results[f"robot:{k}"] for k in ("torque", "acceleration", "continuous", "grasp")
            if f"robot:{k}" in results}
    choices = {name: results[f"robot:choice:{name}"] for name in CHOICES
               if f"robot:choice:{name}" in results}
    long = {name: results[f"robot:long:{name}"] for name in _long_cases(ctrl, ctrl)
            if f"robot:long:{name}" in results}
    table = {}
    for hold in ("torque", "acceleration"):
        pts = [results[f"robot:sweep:{hold}:{T}"][0] for T in SWEEP_PERIODS
               if f"robot:sweep:{hold}:{T}" in results]
        if pts:
            table[hold] = pts
    ed = ErrorDynamics((ctrl.lam1, ctrl.mu1), dim=3)
    jet0 = ctrl.target.jet(0.0)
    e0 = np.vstack([jet0[0] - kinematics.gripper_root(model, THETA0), jet0[1]])
    prediction = np.linalg.norm(ed.free_error(e0, runs["torque"].t), axis=1)
    steady = ErrorDynamics((ctrl.lam1, ctrl.mu1)).steady_state_circle(
        0.05, ctrl.target.radius, ctrl.target.omega)
    budgets = {k.rsplit(":", 1)[1]: v for k, v in budgets.items()}
    return RobotResults(model, ctrl, runs, prediction, steady, e0, table,
                        results.get("robot:theorem32"), choices, long, budgets)


def compute(t_final=10.0, controller=None, variants=True, sweep_periods=True, theorem32=True,
            report_runs=True, mechanism=True, executor=None, cache=None,
            progress=None) -> RobotResults:
    """Runs of the paper's scenario: Q held and θ̈ held always; with ``variants`` the
    continuous-time and grasp-radius runs, with ``sweep_periods`` the sampling-period sweep,
    with ``theorem32`` the robot's Theorem 3.2 demo, with ``report_runs`` the runs only
    the report uses (reconstruction variants; the long horizon when t_final ≥ 10 s), with
    ``mechanism`` the split of ΔD per period (:func:`robot.studies.mechanism.direction_budget`).
    ``controller`` defaults to the paper's (on :func:`robot.model.paper_robot`). The runs go
    to ``executor`` (default the local process pool) and ``cache``
    (:class:`paper_figures.parallel.RunCache`, default none)."""
    ctrl = controller or VelocityAccelerationController(paper_robot())
    results = run_jobs(jobs(t_final, ctrl, variants, sweep_periods, theorem32, report_runs),
                       executor, cache, progress, desc="robot runs")
    budgets = (run_jobs(budget_jobs(ctrl, {h: results[f"robot:{h}"] for h in
                                           ("torque", "acceleration")}),
                        executor, cache, progress, desc="ΔD per period")
               if mechanism else {})
    return assemble(ctrl, t_final, results, budgets)
