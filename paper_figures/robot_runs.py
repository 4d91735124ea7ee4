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
from robot.paper import CLAIM_TIME, HOLDS, THETA0
from robot.simulate import simulate
from robot.studies.mechanism import direction_budget
from robot.studies.metrics import sweep
from robot.studies.variants import GraspRadius, NullSpaceDamping, variant_of
from robot.tracking_system import Theorem32Demo, theorem32_demo
from theory.error_dynamics import ErrorDynamics, SteadyStateCircle

from .parallel import Runner, Task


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


@dataclass(frozen=True)
class Planned:
    """The tasks :func:`plan` declared: ``results`` (the :class:`RobotResults`), and the
    runs by name, for what needs one run only (the animation) or names them (the
    benchmark's table)."""

    controller: VelocityAccelerationController
    results: Task
    runs: dict                       # "torque", "acceleration", "continuous", "grasp"
    long: dict                       # LONG_RUNS name → task
    choices: dict                    # CHOICES name → task


def plan(run: Runner, t_final=10.0, controller=None, variants=True, sweep_periods=True,
         theorem32=True, report_runs=True, mechanism=True, long_runs=None) -> Planned:
    """Declare on ``run`` the runs of the paper's scenario: Q held and θ̈ held always; with
    ``variants`` the continuous-time and grasp-radius runs, with ``sweep_periods`` the
    sampling-period sweep, with ``theorem32`` the robot's Theorem 3.2 demo, with
    ``report_runs`` the reconstruction variants, with ``long_runs`` the long horizon
    (default: with ``report_runs`` when t_final ≥ 10 s), with ``mechanism`` the split of
    ΔD per period (:func:`robot.studies.mechanism.direction_budget`) once the held runs
    are in; then
    their :class:`RobotResults`. ``controller`` defaults to the paper's (on
    :func:`robot.model.paper_robot`). Each ``cost`` is the call's rough relative time
    (measured once): the pool starts the longest first."""
    ctrl = controller or VelocityAccelerationController(paper_robot())
    runs = {"torque": run.submit(simulate, ctrl, t_final, hold="torque", cost=0.4),
            "acceleration": run.submit(simulate, ctrl, t_final, hold="acceleration", cost=0.1)}
    choices, long, table, demo = {}, {}, {}, None
    if variants:
        runs["continuous"] = run.submit(simulate_continuous, ctrl, t_final, cost=5.0)
        runs["grasp"] = run.submit(simulate, variant_of(ctrl, GraspRadius,
                                                        grasp_radius=GRASP_RADIUS),
                                   t_final, hold="torque", cost=0.4)
    if report_runs:
        choices = {name: run.submit(simulate, dataclasses.replace(ctrl, model=paper_robot(**kw)),
                                    t_final, hold="torque", cost=0.5)
                   for name, kw in CHOICES.items()}
    if (report_runs and t_final >= 10.0) if long_runs is None else long_runs:
        damped = variant_of(ctrl, NullSpaceDamping, null_damping=NULL_DAMPING)
        long = {name: run.submit(simulate, c, LONG_HORIZON, hold=hold, cost=1.5)
                for name, (c, hold) in _long_cases(ctrl, damped).items()}
    if sweep_periods and t_final > CLAIM_TIME:
        table = {hold: [run.submit(sweep, ctrl, "period", [T], t_final=t_final, hold=hold,
                                   cost=0.9) for T in SWEEP_PERIODS]
                 for hold in ("torque", "acceleration")}
    if theorem32:
        demo = run.submit(theorem32_demo, ctrl.model, min(t_final, 4.0), cost=5.0)
    budgets = ({hold: run.submit(direction_budget, ctrl, runs[hold])
                for hold in ("torque", "acceleration")} if mechanism else {})
    results = run.submit(assemble, ctrl, runs, table, demo, choices, long, budgets, here=True)
    return Planned(ctrl, results, runs, long, choices)


def _long_cases(ctrl, damped):
    return dict(zip(LONG_RUNS, ((ctrl, "torque"), (ctrl, "acceleration"), (damped, "torque"))))


def assemble(ctrl, runs, sweep_table, theorem32, choices, long, budgets) -> RobotResults:
    """:class:`RobotResults` from the results :func:`plan` declared (each point of the
    sweep a one-point sweep), with the prediction of (4.5) and the steady lag."""
    model = ctrl.model
    ed = ErrorDynamics((ctrl.lam1, ctrl.mu1), dim=3)
    jet0 = ctrl.target.jet(0.0)
    e0 = np.vstack([jet0[0] - kinematics.gripper_root(model, THETA0), jet0[1]])
    prediction = np.linalg.norm(ed.free_error(e0, runs["torque"].t), axis=1)
    steady = ErrorDynamics((ctrl.lam1, ctrl.mu1)).steady_state_circle(
        0.05, ctrl.target.radius, ctrl.target.omega)
    table = {hold: [pts[0] for pts in points] for hold, points in sweep_table.items()}
    return RobotResults(model, ctrl, runs, prediction, steady, e0, table, theorem32, choices,
                        long, budgets)


def write_csvs(results: RobotResults, out) -> None:
    """The runs' samples as CSV: Q held, θ̈ held and continuous time (where present)."""
    for key, file in (("torque", "simulation.csv"),
                      ("acceleration", "simulation_hold_acceleration.csv"),
                      ("continuous", "simulation_continuous.csv")):
        if key in results.runs:
            results.runs[key].write_csv(out / file)


def compute(t_final=10.0, controller=None, variants=True, sweep_periods=True, theorem32=True,
            report_runs=True, mechanism=True, executor=None, cache=None,
            progress=None) -> RobotResults:
    """The runs of :func:`plan` (with its options), run on ``executor`` (default the local
    process pool) with ``cache`` (:class:`paper_figures.parallel.RunCache`, default none).

    Parameters
    ----------
    t_final : float
        The horizon (s).
    controller : VelocityAccelerationController, optional
        The paper's by default.
    variants, sweep_periods, theorem32, report_runs, mechanism : bool
        What to run besides the two held runs (see :func:`plan`).
    executor : concurrent.futures.Executor, optional
        Where the runs go.
    cache : paper_figures.parallel.RunCache, optional
        The run cache.
    progress : bool, optional
        A progress bar (None: only on a terminal).

    Returns
    -------
    RobotResults
    """
    run = Runner(executor, cache, progress, desc="robot runs")
    planned = plan(run, t_final, controller, variants, sweep_periods, theorem32, report_runs,
                   mechanism)
    run.run()
    return planned.results.result()
