"""What would make the Fig. 3 claim hold at T = 0.05 s: the paper's law with one change (a
remedy) or two, in both holds. Computing only; :mod:`paper_figures.studies` gathers the
values for the claims registry.

A remedy is a set of variants of the law (:mod:`robot.studies.variants`) and changed
fields of the paper's own (λ2); its name is the slug of its claims.
"""
from __future__ import annotations

import functools

import itertools
from dataclasses import dataclass

import numpy as np

from ..controller import VelocityAccelerationController
from ..paper import CLAIM_TIME, D_S, PERIOD, T_FINAL
from ..simulate import simulate
from .mechanism import dense_d_a
from .metrics import late_direction_error
from .variants import (DriftDeadZone, Hysteresis, MidFeedforward, MidGripper, NullSpaceDamping,
                       PrintedStart, variant_of)

__all__ = ["Remedy", "REMEDIES", "PAIR_BASIS", "remedy_list", "remedy_run", "remedy_runs"]


@dataclass(frozen=True)
class Remedy:
    """A change to the paper's law: variants of it and fields set."""

    name: str
    variants: tuple = ()         # classes of robot.studies.variants
    fields: tuple = ()           # ((field, value), …)

    def apply(self, controller: VelocityAccelerationController):
        """``controller`` with this change.

        Parameters
        ----------
        controller : VelocityAccelerationController
            The paper's controller.

        Returns
        -------
        VelocityAccelerationController
        """
        return variant_of(controller, *self.variants, **dict(self.fields))


REMEDIES = (
    [Remedy(f"null-space damping k = {k:g}", (NullSpaceDamping,), (("null_damping", k),))
     for k in (0.5, 1, 2, 5)]
    + [Remedy(f"λ2 = {v:g}", (), (("lam2", v),)) for v in (3, 5, 10)]
    + [Remedy("feedforward at t_k + T/2", (MidFeedforward,)),
       Remedy("hysteresis D_on = 2 D_s", (Hysteresis,), (("D_on", 2 * D_S),)),
       Remedy("hysteresis D_on = 4 D_s", (Hysteresis,), (("D_on", 4 * D_S),)),
       Remedy("gripper rate from the mid-period prediction", (MidGripper,)),
       Remedy("dead zone cancels the drift", (DriftDeadZone,)),
       Remedy("φ̇(0) = 0 as printed", (PrintedStart,))])

#: one representative of each family, for the pairs
PAIR_BASIS = ("null-space damping k = 2", "λ2 = 3", "feedforward at t_k + T/2",
              "hysteresis D_on = 2 D_s", "gripper rate from the mid-period prediction",
              "dead zone cancels the drift", "φ̇(0) = 0 as printed")


def _combine(a: Remedy, b: Remedy) -> Remedy:
    return Remedy(f"{a.name} + {b.name}", a.variants + b.variants, a.fields + b.fields)


def remedy_list(pairs=True):
    """:data:`REMEDIES` alone, and (``pairs``) every pair of the :data:`PAIR_BASIS`.

    Parameters
    ----------
    pairs : bool
        Also the pairs.

    Returns
    -------
    list of Remedy
    """
    by_name = {r.name: r for r in REMEDIES}
    out = list(REMEDIES)
    if pairs:
        out += [_combine(by_name[a], by_name[b]) for a, b in
                itertools.combinations(PAIR_BASIS, 2)]
    return out


def remedy_run(controller: VelocityAccelerationController, remedy: Remedy, hold,
               t_final=T_FINAL, period=PERIOD, dense_points=10):
    """One run of the paper's scenario with ``remedy``: max d_a for t > 2.5 s at the samples
    and between them, final ‖p* − p‖, status.

    Parameters
    ----------
    controller : VelocityAccelerationController
        The paper's controller.
    remedy : Remedy
        The change.
    hold : {"torque", "acceleration"}
        What is held over a period.
    t_final, period : float
        The horizon and the sampling period (s).
    dense_points : int
        Points per period at which d_a is also evaluated (0: the samples only).

    Returns
    -------
    dict
        ``name``, ``hold``, ``status``, ``t_end``, ``max_d_a``, ``max_d_a_dense`` and
        ``final_error``.
    """
    ctrl = remedy.apply(controller)
    r = simulate(ctrl, t_final, period=period, hold=hold)
    late = late_direction_error(r)
    dense = np.nan
    if late is not None and dense_points:
        t, d = dense_d_a(ctrl, r, dense_points)
        inner = d[t > CLAIM_TIME]
        dense = max(late.max, float(inner.max()) if inner.size else late.max)
    return {"name": remedy.name, "hold": hold, "status": r.status, "t_end": float(r.t[-1]),
            "max_d_a": late.max if late else np.nan, "max_d_a_dense": dense,
            "final_error": float(r.err[-1])}


def remedy_runs(controller, holds=("acceleration", "torque"), pairs=True, mapper=map,
                **kw):
    """:func:`remedy_run` for the paper's law and every remedy of :func:`remedy_list`.

    Parameters
    ----------
    controller : VelocityAccelerationController
        The paper's controller (its model, gains and target).
    holds : tuple of str
        The holds to run each case in.
    pairs : bool
        Also the pairs of remedies of :func:`remedy_list`.
    mapper : callable
        ``mapper(func, items)``: runs the calls and gives their results in order (default
        the builtin :func:`map`, here; ``paper_figures.parallel.pmap`` spreads them over
        processes).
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
    return list(mapper(functools.partial(_remedy_case, controller=controller, **kw), cases))


def _remedy_case(case, controller, **kw):
    remedy, hold = case
    return remedy_run(controller, remedy, hold, **kw)
