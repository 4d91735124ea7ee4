"""Studies of the Fig. 2/3 claims beyond the paper's one run: convergence in the sampling
period, what would make the Fig. 3 claim hold at T = 0.05 s, and other reconstructions.

Computing only; :mod:`paper_figures.studies` gathers the values for the claims registry.
"""
from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass

import numpy as np

from theory.error_dynamics import ErrorDynamics

from . import kinematics
from .controller import VelocityAccelerationController
from .mechanism import dense_d_a
from .metrics import CLAIM_TIME, late_direction_error
from .model import THETA0, ArmModel
from .parallel import pmap
from .simulate import simulate

__all__ = ["observed_orders", "period_convergence", "Remedy", "REMEDIES", "remedy_runs",
           "path_reach", "ReachCheck"]


# --- convergence in T ---------------------------------------------------------------------

def observed_orders(periods, errors):
    """Successive observed orders log(e_i/e_{i+1}) / log(T_i/T_{i+1}) and the slope of a
    least-squares fit of log e against log T.

    Parameters
    ----------
    periods : sequence of float
        The periods T_i (≥ 2, positive).
    errors : sequence of float
        The errors e_i at those periods (positive).

    Returns
    -------
    (ndarray, float)
        The successive orders and the fitted slope.
    """
    T = np.asarray(periods, dtype=float)
    e = np.asarray(errors, dtype=float)
    if T.shape != e.shape or T.size < 2 or np.any(T <= 0) or np.any(e <= 0):
        raise ValueError("periods and errors must be equal-length positive sequences (≥ 2)")
    successive = np.log(e[:-1] / e[1:]) / np.log(T[:-1] / T[1:])
    slope = np.polyfit(np.log(T), np.log(e), 1)[0]
    return successive, float(slope)


def _convergence_run(T, controller, t_final, hold, theta0, e_c):
    r = simulate(controller, t_final, period=T, hold=hold, theta0=theta0)
    e_T = r.p_star[-1] - r.p[-1]
    return (float(np.linalg.norm(e_T - e_c)) if r.ok else np.nan), r.status


def period_convergence(controller, periods, t_final=10.0, hold="torque", theta0=THETA0,
                       executor=None):
    """How the sampled run approaches continuous time as T → 0: for each period the
    distance at ``t_final`` between the sampled error e_T = p* − p and the continuous-time
    error e_c of (4.5) (exact, from :class:`theory.ErrorDynamics`; a run that stops gives
    NaN), and the observed orders of that distance. The runs go to ``executor`` (default
    the local process pool).

    Parameters
    ----------
    controller : VelocityAccelerationController
        The paper's controller (its model, gains and target).
    periods : sequence of float
        The sampling periods, one run each.
    t_final : float
        Horizon in seconds.
    hold : {"torque", "acceleration"}
        What is held over a period.
    theta0 : array (N,)
        The arm's initial joint angles θ0 (default the paper's scenario's).
    executor : concurrent.futures.Executor, optional
        Where the runs go (default :func:`robot.parallel.default_executor`, the
        local process pool).

    Returns
    -------
    dict
        ``periods``, ``errors``, ``continuous`` (‖e_c(t_final)‖), ``status``,
        ``successive`` and ``slope``.
    """
    ed = ErrorDynamics((controller.lam1, controller.mu1), dim=3)
    jet0 = controller.target.jet(0.0)
    e0 = np.vstack([jet0[0] - kinematics.gripper_root(controller.model, theta0), jet0[1]])
    e_c = ed.free_error(e0, np.array([t_final]))[0]
    runs = pmap(_convergence_run, list(periods), executor, controller=controller,
                t_final=t_final, hold=hold, theta0=theta0, e_c=e_c)
    gaps = np.array([g for g, _ in runs])
    status = [st for _, st in runs]
    good = np.isfinite(gaps)
    successive, slope = (observed_orders(np.asarray(periods)[good], gaps[good])
                         if good.sum() >= 2 else (np.array([]), np.nan))
    return {"periods": list(map(float, periods)), "errors": gaps.tolist(),
            "continuous": float(np.linalg.norm(e_c)), "status": status,
            "successive": successive.tolist(), "slope": slope}


# --- what would make the Fig. 3 claim hold ------------------------------------------------

@dataclass(frozen=True)
class Remedy:
    """A change to the paper's law or run: controller fields and simulate arguments."""

    name: str
    controller: tuple = ()       # ((field, value), …)
    run: tuple = ()              # ((simulate argument, value), …)


REMEDIES = (
    [Remedy(f"null-space damping k = {k:g}", (("null_damping", k),)) for k in (0.5, 1, 2, 5)]
    + [Remedy(f"λ2 = {v:g}", (("lam2", v),)) for v in (3, 5, 10)]
    + [Remedy("feedforward at t_k + T/2", (("feedforward_at", "mid"),)),
       Remedy("hysteresis D_on = 2 D_s", (("D_on", 0.0036),)),
       Remedy("hysteresis D_on = 4 D_s", (("D_on", 0.0072),)),
       Remedy("gripper rate from the mid-period prediction", (("gripper_at", "mid"),)),
       Remedy("dead zone cancels the drift", (("dead_zone", "drift"),)),
       Remedy("φ̇(0) = 0 as printed", (), (("dphi0", (0.0, 0.0, 0.0)),))])

#: one representative of each family, for the pairs
PAIR_BASIS = ("null-space damping k = 2", "λ2 = 3", "feedforward at t_k + T/2",
              "hysteresis D_on = 2 D_s", "gripper rate from the mid-period prediction",
              "dead zone cancels the drift", "φ̇(0) = 0 as printed")


def _combine(a: Remedy, b: Remedy) -> Remedy:
    return Remedy(f"{a.name} + {b.name}", a.controller + b.controller, a.run + b.run)


def remedy_list(pairs=True):
    """:data:`REMEDIES` alone, and (``pairs``) every pair of the :data:`PAIR_BASIS`."""
    by_name = {r.name: r for r in REMEDIES}
    out = list(REMEDIES)
    if pairs:
        out += [_combine(by_name[a], by_name[b]) for a, b in
                itertools.combinations(PAIR_BASIS, 2)]
    return out


def remedy_run(controller: VelocityAccelerationController, remedy: Remedy, hold,
               t_final=10.0, period=0.05, dense_points=10):
    """One run of the paper's scenario with ``remedy``: max d_a for t > 2.5 s at the samples
    and between them (``dense_points`` per period), final ‖p* − p‖, status."""
    ctrl = dataclasses.replace(controller, **dict(remedy.controller))
    kw = {k: np.asarray(v, dtype=float) for k, v in remedy.run}
    r = simulate(ctrl, t_final, period=period, hold=hold, **kw)
    late = late_direction_error(r)
    dense = np.nan
    if late is not None and dense_points:
        t, d = dense_d_a(ctrl, r, dense_points)
        inner = d[t > CLAIM_TIME]
        dense = max(late.max, float(inner.max()) if inner.size else late.max)
    return {"name": remedy.name, "hold": hold, "status": r.status, "t_end": float(r.t[-1]),
            "max_d_a": late.max if late else np.nan, "max_d_a_dense": dense,
            "final_error": float(r.err[-1])}


def remedy_runs(controller, holds=("acceleration", "torque"), pairs=True, executor=None,
                **kw):
    """:func:`remedy_run` for the paper's law and every remedy of :func:`remedy_list`, on
    ``executor`` (default the local process pool, :func:`robot.parallel.default_executor`).

    Parameters
    ----------
    controller : VelocityAccelerationController
        The paper's controller (its model, gains and target).
    holds : tuple of str
        The holds to run each case in.
    pairs : bool
        Also the pairs of remedies of :func:`remedy_list`.
    executor : concurrent.futures.Executor, optional
        Where the runs go (default :func:`robot.parallel.default_executor`, the
        local process pool).
    **kw
        Passed on to :func:`remedy_run` (``t_final``, ``period``, ``dense_points``).

    Returns
    -------
    list of dict
        One row per case and hold, as :func:`remedy_run` returns it.
    """
    cases = [(Remedy("the paper's law"), h) for h in holds]
    for remedy in remedy_list(pairs):
        cases += [(remedy, h) for h in holds]
    return pmap(_remedy_case, cases, executor, controller=controller, **kw)


def _remedy_case(case, controller, **kw):
    remedy, hold = case
    return remedy_run(controller, remedy, hold, **kw)


# --- the reconstruction rule ----------------------------------------------------------------

@dataclass(frozen=True)
class ReachCheck:
    """The stated reconstruction rule: the arm reaches the predicted path with a margin."""

    needed: float        # max distance of the predicted path from the shoulder (m)
    reach: float         # the arm's reach from the shoulder (m)

    @property
    def margin(self) -> float:
        return self.reach / self.needed - 1.0


def path_reach(model: ArmModel, controller: VelocityAccelerationController, t_final=10.0,
               theta0=THETA0) -> ReachCheck:
    """In continuous time e obeys (4.5) whatever the robot, so the path p = p* − e is known
    from p(θ0) alone; measure how far it goes from the shoulder (joint 2's origin) against
    the reach (the chain's length from the shoulder to p).

    Parameters
    ----------
    model : ArmModel
        The arm.
    controller : VelocityAccelerationController
        The paper's controller (its model, gains and target).
    t_final : float
        Horizon in seconds.
    theta0 : array (N,)
        The arm's initial joint angles θ0 (default the paper's scenario's).

    Returns
    -------
    ReachCheck
        The path's largest distance from the shoulder (``needed``) and the
        ``reach``; ``margin`` = reach / needed − 1.
    """
    ed = ErrorDynamics((controller.lam1, controller.mu1), dim=3)
    jet0 = controller.target.jet(0.0)
    e0 = np.vstack([jet0[0] - kinematics.gripper_root(model, theta0), jet0[1]])
    t = np.linspace(0.0, t_final, 2001)
    e = ed.free_error(e0, t)
    p = np.array([controller.target.jet(tt)[0] for tt in t]) - e
    shoulder = kinematics.forward(model, theta0).o[1]
    needed = float(np.max(np.linalg.norm(p - shoulder, axis=1)))
    offsets = [np.linalg.norm(j.xyz) for j in model.joints[2:]]
    reach = float(np.sum(offsets) + np.linalg.norm(model.tool_xyz))
    return ReachCheck(needed, reach)
