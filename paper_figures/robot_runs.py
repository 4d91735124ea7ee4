"""The paper's scenario (Section 5) and its variants, computed once for the figures, the CSV
and the report (computing only; the fig_* modules plot)."""
from __future__ import annotations

import dataclasses

import numpy as np

from robot import kinematics
from robot.continuous import simulate_continuous
from robot.controller import VelocityAccelerationController
from robot.model import THETA0, paper_robot
from robot.simulate import simulate
from robot.tracking_system import arm_system
from theory import SolverSettings, numeric_tracking_law, workspace_untrackable_target
from theory.closed_loop import confirm_untrackable
from theory.error_dynamics import ErrorDynamics

#: grasp radius of the variant run (m): about a gripper's size, far below the circle's 4 m
GRASP_RADIUS = 0.1
#: sampling periods of the sweep that asks when the paper's Fig. 3 claim holds
SWEEP_PERIODS = (0.05, 0.04, 0.03, 0.025, 0.02, 0.015, 0.01)
#: the long horizon of the report's last sampled runs (s), and the null-space damping tried
LONG_HORIZON = 40.0
NULL_DAMPING = 2.0
#: the claim: d_a < 0.1 for t > 2.5 s
CLAIM_TIME, CLAIM_LEVEL = 2.5, 0.1


def late_direction_error(run, t_from=CLAIM_TIME):
    """(max d_a, fraction of samples with d_a > 0.1) over t > t_from, or None if too short."""
    late = run.t > t_from
    if not late.any():
        return None
    return float(run.d_a[late].max()), float(np.mean(run.d_a[late] > CLAIM_LEVEL))


def sampling_sweep(ctrl, t_final, periods=SWEEP_PERIODS):
    """Max d_a after 2.5 s and the final ‖p* − p‖ against the sampling period, both holds."""
    rows = []
    for T in periods:
        row = {"period": T}
        for hold in ("torque", "acceleration"):
            r = simulate(ctrl, t_final, period=T, hold=hold)
            row[hold] = (late_direction_error(r), float(r.err[-1]), r.status)
        rows.append(row)
    return rows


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


def theorem32_demo(model, t_final, gains=(3.0, 2.0)):
    """The law (4.4) without p̈* against p*(t) = p(θ̃(t) + Δ), and the full law on the same
    target (a separate Radau solve), Δ = (0, …, 0, π)."""
    ns = arm_system(model)
    delta = np.zeros(model.dof)
    delta[-1] = np.pi
    law = numeric_tracking_law(ns, gains, feedforward=False)
    st = SolverSettings(rtol=1e-10, atol=1e-10)
    cx = workspace_untrackable_target(ns, law, delta, np.vstack([THETA0, np.zeros(model.dof)]),
                                      t_final, known_bound=model.workspace_bound(delta),
                                      settings=st, n_points=int(20 * t_final) + 1)
    cf = confirm_untrackable(ns, cx, law, numeric_tracking_law(ns, gains), settings=st)
    return {"counterexample": cx, "confirmation": cf, "bound": model.workspace_bound(delta)}


def compute(t_final=10.0, controller=None, variants=True, sweep=True, theorem32=True,
            report_runs=True):
    """Runs of the paper's scenario: Q held and θ̈ held always; with ``variants`` the
    continuous-time and grasp-radius runs, with ``sweep`` the sampling-period sweep,
    with ``theorem32`` the robot's Theorem 3.2 demo, with ``report_runs`` the runs only
    the report uses (reconstruction variants; the long horizon when t_final ≥ 10 s).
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
    table = sampling_sweep(ctrl, t_final) if sweep and t_final > CLAIM_TIME else []
    demo = theorem32_demo(model, min(t_final, 4.0)) if theorem32 else None
    return {"model": model, "controller": ctrl, "runs": runs, "prediction": prediction,
            "steady": steady, "e0": e0, "sweep": table, "theorem32": demo,
            "choices": choices, "long": long}
