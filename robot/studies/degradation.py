"""How the paper's law degrades on an imperfect arm (not in the paper).

* **Model mismatch** (:func:`scaled_plant`, :func:`mismatch_sweep`): the law keeps the
  nominal masses and inertias while the plant's are all scaled by one factor; and
  (:func:`payload_plant`) a payload at p that the law does not know.
* **Estimates** (:mod:`robot.studies.sensing`, through
  :class:`robot.studies.imperfect.Measured`): θ measured with noise and θ̇ from its backward
  differences, raw or filtered; the target known only by its samples, ṗ* and p̈* from
  their differences, raw or filtered.
* **Torque limits**: every ``|Q_i|`` saturated at a fraction of the nominal run's peak of
  that joint (:class:`robot.studies.imperfect.TorqueLimited`).
* **Computation delay**: :class:`robot.studies.imperfect.Delayed` applies each period's
  controls one period late; ``theory.ErrorDynamics(gains, delay=1)`` is the idealised
  sampled loop with the same delay.

Tracking is **lost** (:func:`tracking_lost`) when the run stops (diverged, singular, …) or
its worst ‖p* − p‖ over the last 2 s exceeds ten times the nominal run's.
:func:`imperfection_study` runs the payloads, the estimates (fixed seeds, several noise
levels) and the torque limits on the paper's scenario (Q held), each measured as the
comparison measures a law (:func:`robot.studies.comparison.measure`).
"""
from __future__ import annotations

import functools

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..model import ArmModel
from ..paper import PERIOD, T_FINAL
from ..simulate import simulate
from .imperfect import Measured, TorqueLimited
from .metrics import GraspCriterion, SweepPoint, measure_point
from .sensing import JointSensor, SampledTarget

__all__ = ["scaled_plant", "tracking_lost", "MismatchPoint", "mismatch_sweep", "LOSS_FACTOR",
           "payload_plant", "IMPERFECTIONS", "imperfection_cases", "imperfection_run",
           "imperfection_study"]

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
    return measure_point(factor, run, criterion, window)


def mismatch_sweep(controller, factors, t_final=T_FINAL, hold="torque",
                   criterion: GraspCriterion = GraspCriterion(), window=2.0,
                   mapper=map) -> list:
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
    mapper : callable
        ``mapper(func, items)``: runs the calls and gives their results in order (default
        the builtin :func:`map`, here; ``paper_figures.parallel.pmap`` spreads them over
        processes).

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
    run = functools.partial(_mismatch_run, criterion=criterion, window=window)
    points = list(mapper(run, [(f, controller, t_final, hold) for f in factors]))
    nominal = points[factors.index(1.0)]
    return [MismatchPoint(f, p, tracking_lost(p, nominal)) for f, p in zip(factors, points)]


#: the imperfection study's grid: noise σ on θ (rad) and on p* (m), the seeds, the filter's
#: τ (s, twice the paper's period), the torque limits (fractions of the nominal peak of
#: each joint) and the payloads at p (fractions of the arm's mass)
IMPERFECTIONS = {"noise": (0.0, 1e-3), "seeds": (0, 1, 2), "filter_tau": 0.1,
                 "torque": (0.99, 0.95, 0.9), "payload": (1e-4, 1e-3, 1e-2)}


def payload_plant(model: ArmModel, mass: float) -> ArmModel:
    """``model`` with a point mass at p, lumped into the last link (its mass, centre of
    mass and inertia about the new centre by the parallel-axis theorem).

    Parameters
    ----------
    model : ArmModel
        The nominal arm.
    mass : float
        The payload (kg, > 0).

    Returns
    -------
    ArmModel
        The arm with the payload; its mass matrix is the nominal one plus m JᵀJ (J of p).
    """
    if not (isinstance(mass, (int, float, np.floating)) and np.isfinite(mass) and mass > 0):
        raise ValueError(f"mass must be a positive number of kilograms, got {mass!r}")
    last = model.links[-1]
    c_link, c_load = np.asarray(last.com, dtype=float), np.asarray(model.tool_xyz, float)
    total = last.mass + mass
    com = (last.mass * c_link + mass * c_load) / total

    def shift(m, d):
        return m * (float(d @ d) * np.eye(3) - np.outer(d, d))

    inertia = np.asarray(last.inertia, float) + shift(last.mass, c_link - com) + \
        shift(mass, c_load - com)
    link = dataclasses.replace(last, mass=total, com=tuple(com), inertia=inertia)
    return dataclasses.replace(model, links=model.links[:-1] + (link,),
                               name=f"{model.name} + {mass:.3g} kg at p")


def imperfection_cases() -> list:
    """The cases of :func:`imperfection_study`, as ``(family, variant, level, seed)``.

    Returns
    -------
    list of tuple
        ``("joint" | "target", "raw" | "filtered", σ, seed)`` (one seed where σ = 0),
        ``("torque", "", fraction, 0)`` and ``("payload", "", fraction, 0)``.
    """
    g = IMPERFECTIONS
    cases = [(family, variant, level, seed) for family in ("joint", "target")
             for variant in ("raw", "filtered") for level in g["noise"]
             for seed in (g["seeds"] if level else g["seeds"][:1])]
    return cases + [("torque", "", f, 0) for f in g["torque"]] + \
        [("payload", "", f, 0) for f in g["payload"]]


def imperfection_run(case, controller, t_final=T_FINAL, peak=None):
    """One run of :func:`imperfection_study` (Q held at T = 0.05 s), measured.

    Parameters
    ----------
    case : tuple
        One of :func:`imperfection_cases`.
    controller : VelocityAccelerationController
        The paper's controller (nominal model).
    t_final : float
        The horizon (s).
    peak : array (N,), optional
        The nominal run's peak ``|Q_i|`` per joint (needed by the torque limits).

    Returns
    -------
    robot.studies.comparison.ComparisonRun
    """
    from .comparison import measure
    family, variant, level, seed = case
    tau = IMPERFECTIONS["filter_tau"] if variant == "filtered" else None
    ctrl, kw = controller, {}
    if family == "joint":
        ctrl = Measured(controller, JointSensor(noise=level, filter_tau=tau, seed=seed))
    elif family == "target":
        ctrl = Measured(dataclasses.replace(controller, target=SampledTarget(
            controller.target, PERIOD, noise=level, filter_tau=tau, seed=seed)))
    elif family == "torque":
        if peak is None:
            raise ValueError("peak: the torque limits need the nominal run's peak torques")
        ctrl = TorqueLimited(controller, level * np.asarray(peak, dtype=float))
    elif family == "payload":
        total = sum(link.mass for link in controller.model.links)
        kw["plant"] = payload_plant(controller.model, level * total)
    else:
        raise ValueError(f"case: unknown family {family!r}")
    run = simulate(ctrl, t_final, period=PERIOD, hold="torque", **kw)
    return measure("paper", run)


def imperfection_study(controller, t_final=T_FINAL, mapper=map) -> dict:
    """The paper's law under every case of :func:`imperfection_cases`.

    Parameters
    ----------
    controller : VelocityAccelerationController
        The paper's controller.
    t_final : float
        The horizon (s).
    mapper : callable
        ``mapper(func, items)``: runs the calls and gives their results in order (default
        the builtin :func:`map`, here; ``paper_figures.parallel.pmap`` spreads them over
        processes).

    Returns
    -------
    dict
        ``nominal``: the unperturbed run's measures; ``cases``: a list of
        ``(case, measures, lost)`` with measures a dict of the scalar fields of
        :class:`robot.studies.comparison.ComparisonRun` and ``lost`` by :data:`LOSS_FACTOR`.
    """
    from .comparison import measure
    nominal_run = simulate(controller, t_final, period=PERIOD, hold="torque")
    nominal = measure("paper", nominal_run)
    peak = np.abs(nominal_run.Q).max(axis=0)
    cases = imperfection_cases()
    run = functools.partial(imperfection_run, controller=controller, t_final=t_final,
                            peak=peak)
    runs = list(mapper(run, cases))

    def scalars(r):
        return {k: v for k, v in vars(r).items() if k not in ("t", "err", "d_a")}

    return {"nominal": scalars(nominal),
            "cases": [(case, scalars(r), (not r.finished)
                       or r.steady_error > LOSS_FACTOR * nominal.steady_error)
                      for case, r in zip(cases, runs)]}
