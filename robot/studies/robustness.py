"""The degradation study on five laws, so that a loss can be told apart from the ordinary
price of a model-based law (not in the paper).

Every imperfection of :mod:`robot.studies.degradation` (plant masses scaled, a payload at
p, torque limits, measured θ with differenced θ̇, a target known by its samples) and a
one-period delay (:class:`robot.studies.imperfect.Delayed`) runs on the paper's scenario
(Q held, T = 0.05 s) with five laws tuned to the same poles:

* ``paper``: (4.4) and (4.9), the paper's law;
* ``paper_damped``: the same with null-space damping k = 2
  (:class:`robot.studies.variants.NullSpaceDamping`);
* ``resolved_rate``, ``joint_space``, ``mid_feedforward``: laws (c), (d) and (e) of
  :mod:`robot.studies.alternatives`.

Each run is judged by two rules side by side: the **absolute** one, the package's Fig. 2 bound (the
worst ‖p* − p‖ over the last 2 s below :data:`robot.paper.APPROACH_BOUND`), and the
**relative** one of the degradation study (that error at most
:data:`~robot.studies.degradation.LOSS_FACTOR` times the same law's nominal run). A run
that stops loses under both. Each loss carries what caused it: the self-motion speed
‖(I − J⁺J)θ̇‖ and cond J where the run stopped, or the late error of a run that finished.
"""
from __future__ import annotations

import functools

import dataclasses

import numpy as np

from ..controller import VelocityAccelerationController
from ..paper import APPROACH_BOUND, APPROACH_WINDOW, PERIOD, T_FINAL, THETA0
from ..simulate import simulate
from .alternatives import make_alternative
from .degradation import IMPERFECTIONS, LOSS_FACTOR, payload_plant, scaled_plant
from .imperfect import Delayed, Measured, TorqueLimited
from .metrics import approach
from .sensing import JointSensor, SampledTarget
from .variants import NullSpaceDamping, variant_of

__all__ = ["LAWS", "LAW_LABELS", "MASS_FACTORS", "robustness_cases", "law_controller",
           "robustness_run", "robustness_study", "losses", "operational_mass", "NULL_DAMPING"]

#: the laws compared
LAWS = ("paper", "paper_damped", "resolved_rate", "joint_space", "mid_feedforward")
#: the null-space damping of ``paper_damped`` (1/s)
NULL_DAMPING = 2.0
LAW_LABELS = {"paper": "(a) the paper's law", "paper_damped": "(a) with null-space damping "
              "k = 2", "resolved_rate": "(c) resolved rate", "joint_space":
              "(d) joint-space computed torque", "mid_feedforward": "(e) p̈* at mid-period"}
#: the plant masses tried (factors of the model's)
MASS_FACTORS = (0.7, 0.8, 0.9, 0.95, 1.05, 1.1, 1.2, 1.3)


def robustness_cases() -> list:
    """The imperfections, as ``(family, variant, level)``: every mass factor, payload and
    torque limit of the degradation study, each estimate noise-free and with the study's
    noise (one seed), and the delay.

    Returns
    -------
    list of tuple
    """
    g = IMPERFECTIONS
    return ([("mass", "", f) for f in MASS_FACTORS]
            + [("payload", "", f) for f in g["payload"]]
            + [("torque", "", f) for f in g["torque"]]
            + [(fam, var, s) for fam in ("joint", "target") for var in ("raw", "filtered")
               for s in g["noise"]]
            + [("delay", "", 1)])


def law_controller(name: str, controller: VelocityAccelerationController, t_final=T_FINAL):
    """The controller of one law of :data:`LAWS`, from the paper's ``controller``.

    Parameters
    ----------
    name : str
        One of :data:`LAWS`.
    controller : VelocityAccelerationController
        The paper's controller.
    t_final : float
        The horizon (the reference of law (d) covers it).

    Returns
    -------
    VelocityAccelerationController
    """
    if name == "paper_damped":
        return variant_of(controller, NullSpaceDamping, null_damping=NULL_DAMPING)
    if name not in LAWS:
        raise ValueError(f"name must be one of {LAWS}, got {name!r}")
    return make_alternative(name, controller, THETA0, t_final)


def _imperfect(case, ctrl, peak):
    """The controller and plant of one case."""
    family, variant, level = case
    tau = IMPERFECTIONS["filter_tau"] if variant == "filtered" else None
    model = ctrl.model
    if family == "mass":
        return ctrl, scaled_plant(model, level)
    if family == "payload":
        return ctrl, payload_plant(model, level * sum(link.mass for link in model.links))
    if family == "torque":
        return TorqueLimited(ctrl, level * np.asarray(peak, dtype=float)), None
    if family == "joint":
        return Measured(ctrl, JointSensor(noise=level, filter_tau=tau, seed=0)), None
    if family == "target":
        return Measured(dataclasses.replace(ctrl, target=SampledTarget(
            ctrl.target, PERIOD, noise=level, filter_tau=tau, seed=0))), None
    if family == "delay":
        return Delayed(ctrl), None
    raise ValueError(f"case: unknown family {family!r}")


def _scalars(run) -> dict:
    return {"status": run.status, "t_end": float(run.t[-1]),
            "late": approach(run, APPROACH_BOUND, APPROACH_WINDOW).late_max if run.ok
            else float("inf"),
            "self_motion_end": float(run.null_speed[-1]),
            "self_motion_peak": float(run.null_speed.max()),
            "cond_end": float(run.cond_J[-1]), "cond_peak": float(run.cond_J.max()),
            "peak_torque": np.abs(run.Q).max(axis=0).tolist()}


def robustness_run(case, law, controller, t_final=T_FINAL, peak=None) -> dict:
    """One law under one imperfection (``case`` None: the nominal run), Q held at T, and
    its measures.

    Parameters
    ----------
    case : tuple or None
        One of :func:`robustness_cases`, or None.
    law : str
        One of :data:`LAWS`.
    controller : VelocityAccelerationController
        The paper's controller.
    t_final : float
        The horizon (s).
    peak : array (N,), optional
        The law's nominal peak ``|Q_i|`` (the torque limits need it).

    Returns
    -------
    dict
        ``status``, ``t_end``, ``late`` (the worst ‖p* − p‖ over the last 2 s, ∞ for a run
        that stopped), the self-motion speed and cond J at the end and their peaks, and the
        peak torque of each joint.
    """
    ctrl = law_controller(law, controller, t_final)
    plant = None
    if case is not None:
        if case[0] == "torque" and peak is None:
            raise ValueError("peak: the torque limits need the law's nominal peak torques")
        ctrl, plant = _imperfect(case, ctrl, peak)
    return _scalars(simulate(ctrl, t_final, period=PERIOD, hold="torque", plant=plant))


def _case_run(item, controller, t_final, peaks):
    law, case = item
    return robustness_run(case, law, controller, t_final, peaks.get(law))


def losses(record: dict, nominal: dict) -> tuple:
    """Whether a run lost tracking under the two rules: (absolute) its late error is not
    below the package's Fig. 2 bound, :data:`robot.paper.APPROACH_BOUND`; (relative) it is
    not within :data:`LOSS_FACTOR` × the same law's nominal late error. A run that stopped
    has late error ∞ and loses under both.

    Parameters
    ----------
    record : dict
        :func:`robustness_run`'s measures of the run (``late`` is read).
    nominal : dict
        The same law's nominal run.

    Returns
    -------
    (bool, bool)
        Lost under the absolute rule, lost under the relative rule.
    """
    late = record["late"]
    return bool(not late < APPROACH_BOUND), bool(not late <= LOSS_FACTOR * nominal["late"])


def operational_mass(controller: VelocityAccelerationController, theta) -> float:
    """The smallest operational-space mass at p, λ_min((J A⁻¹ Jᵀ)⁻¹) (kg): the inertia the
    arm shows at p in its lightest direction, the scale a payload at p is to be compared
    with.

    Parameters
    ----------
    controller : VelocityAccelerationController
        Its dynamics give A and J.
    theta : array (N,)
        The posture.

    Returns
    -------
    float
    """
    dyn = controller.dynamics
    A = dyn.mass_matrix(theta)
    J = dyn.jacobian(theta)
    lam = np.linalg.inv(J @ np.linalg.solve(A, J.T))
    return float(np.linalg.eigvalsh(0.5 * (lam + lam.T)).min())


def robustness_study(controller: VelocityAccelerationController, t_final=T_FINAL,
                     laws=LAWS, mapper=map) -> dict:
    """Every case of :func:`robustness_cases` on every law, and each law's nominal run.

    Parameters
    ----------
    controller : VelocityAccelerationController
        The paper's controller.
    t_final : float
        The horizon (s).
    laws : sequence of str
        Laws of :data:`LAWS`.
    mapper : callable
        ``mapper(func, items)``: runs the calls and gives their results in order (default
        the builtin :func:`map`, here; ``paper_figures.parallel.pmap`` spreads them over
        processes).

    Returns
    -------
    dict
        ``nominal`` (law → measures), ``cases`` (a list of ``(case, law, measures,
        lost_absolute, lost_relative)``), ``bound``, ``factor`` and, for the payloads,
        ``operational_mass`` (kg, the smallest over the paper's nominal run) and
        ``arm_mass`` (kg).
    """
    nominal = dict(zip(laws, mapper(functools.partial(
        _case_run, controller=controller, t_final=t_final, peaks={}),
        [(law, None) for law in laws])))
    peaks = {law: rec["peak_torque"] for law, rec in nominal.items()}
    items = [(law, case) for case in robustness_cases() for law in laws]
    runs = list(mapper(functools.partial(_case_run, controller=controller, t_final=t_final,
                                         peaks=peaks), items))
    cases = [(case, law, rec, *losses(rec, nominal[law]))
             for (law, case), rec in zip(items, runs)]
    paper_run = simulate(controller, t_final, period=PERIOD, hold="torque")
    lightest = min(operational_mass(controller, th) for th in paper_run.theta)
    return {"nominal": nominal, "cases": cases, "bound": APPROACH_BOUND,
            "factor": LOSS_FACTOR, "operational_mass": lightest,
            "arm_mass": float(sum(link.mass for link in controller.model.links))}
