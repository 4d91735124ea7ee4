"""Convergence of the sampled run to continuous time as T → 0, and the reconstruction rule
(the predicted path within the arm's reach). Computing only; :mod:`paper_figures.studies`
gathers the values for the claims registry.
"""
from __future__ import annotations

import functools

from dataclasses import dataclass

import numpy as np

from theory.error_dynamics import ErrorDynamics

from .. import kinematics
from ..controller import VelocityAccelerationController
from ..model import ArmModel
from ..paper import APPROACH_WINDOW, T_FINAL, THETA0
from ..simulate import simulate

__all__ = ["observed_orders", "period_convergence", "path_reach", "ReachCheck"]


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


def _convergence_run(T, controller, t_final, hold, theta0, e0, window):
    r = simulate(controller, t_final, period=T, hold=hold, theta0=theta0)
    if not r.ok:
        return np.nan, r.status
    late = r.t >= r.t[-1] - window - 1e-12
    e_c = ErrorDynamics((controller.lam1, controller.mu1), dim=3).free_error(e0, r.t[late])
    gap = (r.p_star - r.p)[late] - e_c
    return float(np.sqrt(np.mean(np.sum(gap**2, axis=1)))), r.status


def period_convergence(controller, periods, t_final=T_FINAL, hold="torque", theta0=THETA0,
                       mapper=map, window=APPROACH_WINDOW):
    """How the sampled run approaches continuous time as T → 0: for each period the RMS,
    over the samples of the last ``window`` seconds, of the distance between the sampled
    error e_T = p* − p and the continuous-time error e_c of (4.5) (exact, from
    :class:`theory.ErrorDynamics`; a run that stops gives NaN), and the observed orders of
    that distance. A window, not one instant: the run is not stationary, and at a single
    time the distance can pass near zero.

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
    mapper : callable
        ``mapper(func, items)``: runs the calls and gives their results in order (default
        the builtin :func:`map`, here; ``paper_figures.parallel.pmap`` spreads them over
        processes).
    window : float
        The final window (s).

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
    run = functools.partial(_convergence_run, controller=controller, t_final=t_final,
                            hold=hold, theta0=theta0, e0=e0, window=window)
    runs = list(mapper(run, list(periods)))
    gaps = np.array([g for g, _ in runs])
    status = [st for _, st in runs]
    good = np.isfinite(gaps)
    successive, slope = (observed_orders(np.asarray(periods)[good], gaps[good])
                         if good.sum() >= 2 else (np.array([]), np.nan))
    return {"periods": [float(T) for T in periods], "errors": gaps.tolist(),
            "continuous": float(np.linalg.norm(e_c)), "status": status,
            "successive": successive.tolist(), "slope": slope}


# --- the reconstruction rule ----------------------------------------------------------------

@dataclass(frozen=True)
class ReachCheck:
    """The stated reconstruction rule: the arm reaches the predicted path with a margin."""

    needed: float        # max distance of the predicted path from the shoulder (m)
    reach: float         # the arm's reach from the shoulder (m)

    @property
    def margin(self) -> float:
        return self.reach / self.needed - 1.0


def path_reach(model: ArmModel, controller: VelocityAccelerationController, t_final=T_FINAL,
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
