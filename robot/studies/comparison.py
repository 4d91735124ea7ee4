"""The paper's law against its alternatives (:mod:`robot.studies.alternatives`) on the paper's
scenario, measured the same way (not in the paper).

Every law runs from the paper's θ0 at rest, sampled every T with Q held, for the same
horizon; :func:`measure` reads off each run: the tracking error ‖p* − p‖ (its value at the
end, and its maximum over the last ``window`` seconds, the steady error), the largest d_a
after 2.5 s (Fig. 3's claim), the peak and RMS joint torque, the peak joint speed, the
self-motion speed ‖(I − J⁺J)θ̇‖, the time-to-grasp of :func:`robot.studies.metrics.time_to_grasp`,
and how the run ended (``ok``, or ``diverged``/``singular`` with the time and the reason).
"""
from __future__ import annotations

import functools

from dataclasses import dataclass

import numpy as np

from .alternatives import ALTERNATIVES, make_alternative
from ..controller import VelocityAccelerationController
from .metrics import GraspCriterion, late_direction_error, time_to_grasp
from ..paper import PERIOD, T_FINAL, THETA0
from ..simulate import simulate

__all__ = ["LABELS", "ComparisonRun", "measure", "comparison_run", "compare"]

#: how each law is named in tables and figures
LABELS = {
    "paper": "(a) the paper's law (4.4)",
    "no_feedforward": "(b) (4.4) without p̈*",
    "resolved_rate": "(c) resolved-rate control",
    "joint_space": "(d) joint-space computed torque on IK",
    "mid_feedforward": "(e) (4.4), p̈* at mid-period",
}


@dataclass(frozen=True)
class ComparisonRun:
    """One law's run and its measures (:func:`measure`).

    Attributes
    ----------
    name, label : str
        The law (:data:`robot.studies.alternatives.ALTERNATIVES`) and its label.
    status, message : str
        How the run ended.
    t_end : float
        The last logged sample (s).
    end_error, steady_error : float
        ‖p* − p‖ at ``t_end``, and its maximum over the last ``window`` seconds (inf for a
        run that stopped).
    late_d_a : float or None
        Max d_a at the samples for t > 2.5 s (None: the run ended before).
    peak_torque, rms_torque : float
        max ``|Q_i|`` over the samples, and the RMS over the samples of ‖Q‖/√N (N·m).
    peak_speed : float
        max ``|θ̇_i|`` (rad/s).
    peak_self_motion, end_self_motion : float
        max and final ‖(I − J⁺J)θ̇‖ (rad/s).
    grasp_time : float or None
        :func:`robot.studies.metrics.time_to_grasp` (None: never).
    t, err, d_a : ndarray
        The logged times, ‖p* − p‖ and d_a (for the figure).
    """

    name: str
    label: str
    status: str
    message: str
    t_end: float
    end_error: float
    steady_error: float
    late_d_a: float | None
    peak_torque: float
    rms_torque: float
    peak_speed: float
    peak_self_motion: float
    end_self_motion: float
    grasp_time: float | None
    t: np.ndarray
    err: np.ndarray
    d_a: np.ndarray

    @property
    def finished(self) -> bool:
        """True when the run reached its horizon."""
        return self.status == "ok"


def measure(name: str, result, window=2.0,
            criterion: GraspCriterion = GraspCriterion()) -> ComparisonRun:
    """The measures of one run of the comparison.

    Parameters
    ----------
    name : str
        The law (a key of :data:`LABELS`).
    result : SimulationResult
        Its run.
    window : float
        The steady error is the largest ‖p* − p‖ over the last ``window`` seconds.
    criterion : GraspCriterion
        The definition of time-to-grasp.

    Returns
    -------
    ComparisonRun
    """
    r = result
    N = r.theta.shape[1]
    late = late_direction_error(r)
    self_motion = r.null_speed          # ‖(I − J⁺J)θ̇‖ as simulate logged it, at each sample
    steady = float(r.err[r.t >= r.t[-1] - window].max()) if r.status == "ok" else float("inf")
    return ComparisonRun(
        name, LABELS[name], r.status, r.message, float(r.t[-1]), float(r.err[-1]), steady,
        late.max if late is not None else None, float(np.abs(r.Q).max()),
        float(np.sqrt(np.mean(np.sum(r.Q**2, axis=1)) / N)), float(np.abs(r.dtheta).max()),
        float(self_motion.max()), float(self_motion[-1]), time_to_grasp(r, criterion),
        np.asarray(r.t), np.asarray(r.err), np.asarray(r.d_a))


def comparison_run(name: str, controller: VelocityAccelerationController, t_final=T_FINAL,
                   period=PERIOD, hold="torque", theta0=THETA0, blend_time=1.0,
                   window=2.0) -> ComparisonRun:
    """Build one law of the comparison from the paper's ``controller``, run and measure it.

    Parameters
    ----------
    name : str
        One of :data:`robot.studies.alternatives.ALTERNATIVES`.
    controller : VelocityAccelerationController
        The paper's controller (model, gains, target, gripper law, backend).
    t_final : float
        The horizon (s).
    period : float
        The sampling period T (s).
    hold : {"torque", "acceleration"}
        What is held over a period.
    theta0 : array (N,)
        The start posture (at rest, φ0 = 0).
    blend_time : float
        t_b of the joint-space reference (:class:`robot.studies.alternatives.BlendedTarget`).
    window : float
        See :func:`measure`.

    Returns
    -------
    ComparisonRun
    """
    law = make_alternative(name, controller, theta0, t_final, blend_time)
    run = simulate(law, t_final, period=period, hold=hold, theta0=theta0)
    return measure(name, run, window)


def compare(controller: VelocityAccelerationController | None = None, t_final=T_FINAL,
            period=PERIOD, hold="torque", names=ALTERNATIVES, mapper=map,
            **kwargs) -> list:
    """Run every law of the comparison on the same scenario.

    Parameters
    ----------
    controller : VelocityAccelerationController, optional
        The paper's controller (default on :func:`robot.model.paper_robot`).
    t_final : float
        The horizon (s).
    period : float
        The sampling period T (s).
    hold : {"torque", "acceleration"}
        What is held over a period.
    names : sequence of str
        The laws, from :data:`robot.studies.alternatives.ALTERNATIVES`.
    mapper : callable
        ``mapper(func, items)``: runs the calls and gives their results in order (default
        the builtin :func:`map`, here; ``paper_figures.parallel.pmap`` spreads them over
        processes).
    **kwargs
        Passed on to :func:`comparison_run` (``theta0``, ``blend_time``, ``window``).

    Returns
    -------
    list of ComparisonRun
        In the order of ``names``.
    """
    if controller is None:
        from ..model import paper_robot
        controller = VelocityAccelerationController(paper_robot())
    unknown = [n for n in names if n not in ALTERNATIVES]
    if unknown:
        raise ValueError(f"names must be among {ALTERNATIVES}, got {unknown}")
    run = functools.partial(comparison_run, controller=controller, t_final=t_final,
                            period=period, hold=hold, **kwargs)
    return list(mapper(run, list(names)))
