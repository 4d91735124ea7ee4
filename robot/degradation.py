"""How the paper's law degrades on an imperfect arm (not in the paper): first studies.

* **Model mismatch** (:func:`scaled_plant`, :func:`mismatch_sweep`): the law keeps the
  nominal masses and inertias while the plant's are all scaled by one factor.
* **Computation delay**: ``robot.simulate.simulate(..., delay=1)`` applies each period's
  controls one period late; ``theory.ErrorDynamics(gains, delay=1)`` is the idealised
  sampled loop with the same delay.

Tracking is **lost** (:func:`tracking_lost`) when the run stops (diverged, singular, …) or
its worst ‖p* − p‖ over the last 2 s exceeds ten times the nominal run's.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .metrics import GraspCriterion, SweepPoint, _measure
from .model import ArmModel
from .parallel import pmap
from .simulate import simulate

__all__ = ["scaled_plant", "tracking_lost", "MismatchPoint", "mismatch_sweep", "LOSS_FACTOR"]

#: tracking is lost when the late error exceeds this multiple of the nominal run's
LOSS_FACTOR = 10.0


def scaled_plant(model: ArmModel, factor: float) -> ArmModel:
    """``model`` with every link's mass and inertia multiplied by ``factor`` (> 0): A and B
    scale by the same factor, the kinematics do not change.

    Parameters
    ----------
    model : ArmModel
        The nominal arm.
    factor : float
        The scale of every mass and inertia (> 0).

    Returns
    -------
    ArmModel
        The scaled copy (name marked with the factor).
    """
    if not (isinstance(factor, (int, float, np.floating)) and np.isfinite(factor)
            and factor > 0):
        raise ValueError(f"factor must be a positive number, got {factor!r}")
    links = tuple(dataclasses.replace(link, mass=link.mass * factor,
                                      inertia=np.asarray(link.inertia, float) * factor)
                  for link in model.links)
    return dataclasses.replace(model, links=links, name=f"{model.name} × {factor:g} mass")


def tracking_lost(point: SweepPoint, nominal: SweepPoint) -> bool:
    """The run stopped, or its late error is above :data:`LOSS_FACTOR` × the nominal's.

    Parameters
    ----------
    point : SweepPoint
        The degraded run.
    nominal : SweepPoint
        The nominal run of the same scenario.

    Returns
    -------
    bool
        True when tracking is lost by that definition.
    """
    return (not point.finished) or point.final_error > LOSS_FACTOR * nominal.final_error


@dataclass(frozen=True)
class MismatchPoint:
    """One plant of :func:`mismatch_sweep`: its mass factor, measures and verdict."""

    factor: float
    point: SweepPoint
    lost: bool


def _mismatch_run(case, criterion, window):
    factor, ctrl, t_final, hold = case
    plant = None if factor == 1.0 else scaled_plant(ctrl.model, factor)
    run = simulate(ctrl, t_final, hold=hold, plant=plant)
    return _measure(factor, run, criterion, window)


def mismatch_sweep(controller, factors, t_final=10.0, hold="torque",
                   criterion: GraspCriterion = GraspCriterion(), window=2.0,
                   executor=None) -> list:
    """The paper's scenario with the law on the nominal model and the plant's masses and
    inertias scaled by each factor (Q held: θ̈ held would not see the plant at all).

    Parameters
    ----------
    controller : robot.controller.VelocityAccelerationController
    factors : sequence of float
        Mass factors of the plant (1.0, the nominal run, is added if missing).
    t_final : float
    hold : {"torque"}
        The only reading in which the plant's masses act.
    criterion : GraspCriterion
    window : float
        Accuracy window (s).
    executor : concurrent.futures.Executor, optional
        As in :func:`robot.metrics.sweep`.

    Returns
    -------
    list of MismatchPoint
        In the order of ``factors``, the nominal one included.
    """
    if hold != "torque":
        raise ValueError(f"hold must be 'torque' (with θ̈ held the plant's masses never act), "
                         f"got {hold!r}")
    factors = [float(f) for f in factors]
    if 1.0 not in factors:
        factors = [1.0] + factors
    points = pmap(_mismatch_run, [(f, controller, t_final, hold) for f in factors], executor,
                  criterion=criterion, window=window)
    nominal = points[factors.index(1.0)]
    return [MismatchPoint(f, p, tracking_lost(p, nominal)) for f, p in zip(factors, points)]
