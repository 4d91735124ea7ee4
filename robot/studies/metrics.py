"""Figures of merit of a run: time-to-grasp and accuracy, and parameter sweeps of them.

Time-to-grasp (not in the paper; defined here so that studies can compare runs):
the first sample time t_k from which, for a dwell time τ, every sample has

    ‖p* − p‖ < r   and   d_a = ‖n* − n‖ < d,

i.e. the gripper is at the target *and* pointing at it, and stays so for τ seconds.
Defaults r = 0.05 m, d = 0.1 (the paper's level; about 5.7°), τ = 0.5 s. A run that
never satisfies it, or ends before the dwell is over, has no time-to-grasp (None).
"""

from __future__ import annotations

import functools

import dataclasses
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..sampling import ControllerWrapper, replace
from ..preflight import whole_periods
from ..paper import CLAIM_LEVEL, CLAIM_TIME, PERIOD, T_FINAL
from ..results import SimulationResult
from ..simulate import simulate

__all__ = ["GraspCriterion", "time_to_grasp", "kept_fraction", "accuracy", "sweep",
           "SweepPoint", "sweep_table", "scenario",
           "LateDirection", "late_direction_error", "measure_point", "Approach", "approach"]

#: the paper's Fig. 3 claim (Section 5): d_a < 0.1 for t > 2.5 s


class LateDirection(NamedTuple):
    """d_a over t > t_from: its maximum and the fraction of samples above the level."""

    max: float
    fraction_above: float


def late_direction_error(result, t_from=CLAIM_TIME, level=CLAIM_LEVEL):
    """:class:`LateDirection` of a run's logged d_a over t > ``t_from`` (the samples only;
    :func:`robot.studies.mechanism.dense_direction_error` looks between them), or None when the
    run ends before ``t_from``.

    Parameters
    ----------
    result : SimulationResult
        A sampled run (:func:`robot.simulate.simulate`).
    t_from : float
        [s] (2.5: the Fig. 3 claim).
    level : float
        The level d_a is compared with (0.1: the paper's).

    Returns
    -------
    LateDirection or None
    """
    late = result.t > t_from
    if not late.any():
        return None
    return LateDirection(float(result.d_a[late].max()), float(np.mean(result.d_a[late] > level)))


@dataclass(frozen=True)
class GraspCriterion:
    """r (m), d (dimensionless, on d_a) and the dwell τ (s) of the time-to-grasp."""

    radius: float = 0.05
    direction: float = 0.1
    dwell: float = 0.5

    def __post_init__(self):
        for name in ("radius", "direction"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)!r}")
        if not self.dwell >= 0:
            raise ValueError(f"dwell must be >= 0 seconds, got {self.dwell!r}")


def time_to_grasp(result: SimulationResult, criterion: GraspCriterion = GraspCriterion()):
    """The first t_k with ‖p* − p‖ < r and d_a < d at every sample of [t_k, t_k + τ].

    Parameters
    ----------
    result : SimulationResult
        A sampled run (:func:`robot.simulate.simulate`).
    criterion : GraspCriterion
        Radius r, direction level d and dwell τ.

    Returns
    -------
    float or None
        t_k [s], or None when the run never grasps.
    """
    inside = (result.err < criterion.radius) & (result.d_a < criterion.direction)
    t = result.t
    # end[k]: the last sample time of the run of inside samples that contains k
    end = np.full(len(t), -np.inf)
    for k in range(len(t) - 1, -1, -1):
        if inside[k]:
            end[k] = end[k + 1] if k + 1 < len(t) and inside[k + 1] else t[k]
    ok = inside & (end - t >= criterion.dwell - 1e-12)
    return float(t[np.argmax(ok)]) if ok.any() else None


def kept_fraction(result: SimulationResult, criterion: GraspCriterion = GraspCriterion()):
    """The fraction of the samples from the time-to-grasp on that still meet the criterion
    (1.0: the grasp, once made, is never lost), or None when there is no grasp. A
    time-to-grasp is a first dwell, not a promise: this says how well it is kept.

    Parameters
    ----------
    result : SimulationResult
        A sampled run (:func:`robot.simulate.simulate`).
    criterion : GraspCriterion
        Radius r, direction level d and dwell τ.

    Returns
    -------
    float or None
    """
    ttg = time_to_grasp(result, criterion)
    if ttg is None:
        return None
    after = result.t >= ttg - 1e-12
    inside = (result.err < criterion.radius) & (result.d_a < criterion.direction)
    return float(inside[after].mean())


def accuracy(result: SimulationResult, window: float = 2.0):
    """(max ‖p* − p‖, max d_a) over the last ``window`` seconds of the run.

    Parameters
    ----------
    result : SimulationResult
        A sampled run (:func:`robot.simulate.simulate`).
    window : float
        [s].

    Returns
    -------
    (float, float)
        [m] and the dimensionless d_a.
    """
    if not window > 0:
        raise ValueError(f"window must be > 0 seconds, got {window!r}")
    late = result.t >= result.t[-1] - window
    return float(result.err[late].max()), float(result.d_a[late].max())


class Approach(NamedTuple):
    """How p approaches p* (Fig. 2's "p gradually approaches p*", measured one way)."""

    late_max: float            # worst ‖p* − p‖ over the last ``window`` seconds (m)
    settled: float | None      # from this sample on ‖p* − p‖ stays below the bound (s)
    first: float | None        # the first sample below the bound (s)
    exceedances: int           # samples above the bound after ``first``
    window: float
    bound: float

    def describe(self) -> str:
        """The measure in words (for a claim's detail).

        Returns
        -------
        str
        """
        if self.first is None:
            return (f"worst over the last {self.window:g} s {self.late_max:.4g} m; never "
                    f"below {self.bound:g} m")
        tail = (f"first below {self.bound:g} m at {self.first:g} s, then {self.exceedances} "
                f"samples above it" if self.exceedances else
                f"below {self.bound:g} m from {self.first:g} s on")
        stays = ("" if self.settled is None or not self.exceedances
                 else f", below it for good from {self.settled:g} s")
        return f"worst over the last {self.window:g} s {self.late_max:.4g} m; {tail}{stays}"


def approach(result, bound, window: float = 2.0) -> Approach:
    """The one measure of "p approaches p*" that every Fig. 2 claim uses: the worst
    ‖p* − p‖ over the last ``window`` seconds of the run, with when it first and finally
    stays below ``bound`` and how many samples exceed it after the first approach.

    Parameters
    ----------
    result : SimulationResult
        A finished run.
    bound : float
        The bound (m).
    window : float
        The final window (s).

    Returns
    -------
    Approach
    """
    if not window > 0:
        raise ValueError(f"window must be > 0 seconds, got {window!r}")
    if not bound > 0:
        raise ValueError(f"bound must be > 0 (metres), got {bound!r}")
    t, err = np.asarray(result.t), np.asarray(result.err)
    late = t >= t[-1] - window - 1e-12
    below = err < bound
    first = int(np.argmax(below)) if below.any() else None
    above_after = 0 if first is None else int((~below[first:]).sum())
    if below[-1]:
        last_above = np.nonzero(~below)[0]
        settled = float(t[last_above[-1] + 1]) if last_above.size else float(t[0])
    else:
        settled = None
    return Approach(float(err[late].max()), settled, None if first is None else float(t[first]),
                    above_after, float(window), float(bound))


@dataclass(frozen=True)
class SweepPoint:
    """One point of a :func:`sweep`: the parameter value and what was measured."""

    value: float
    time_to_grasp: float | None
    final_error: float          # max ‖p* − p‖ over the accuracy window
    final_direction: float      # max d_a over the accuracy window
    status: str
    end_error: float = float("nan")     # ‖p* − p‖ at the last logged sample
    late_direction: LateDirection | None = None   # d_a over t > 2.5 s (the Fig. 3 claim)
    t_end: float = float("nan")         # the last logged sample (< t_final if it stopped)

    @property
    def finished(self) -> bool:
        """True when the run reached its horizon (status ok): only then are its accuracy
        numbers results; a stopped run's 'last 2 s' are the 2 s before it stopped."""
        return self.status == "ok"

    @property
    def outcome(self) -> str:
        """``'grasped'``, ``'never grasped'`` or the stop, e.g. ``'diverged at 6.20 s'``."""
        if not self.finished:
            return f"{self.status} at {self.t_end:.2f} s"
        return "grasped" if self.time_to_grasp is not None else "never grasped"


_SIMULATE_PARAMETERS = ("period",)


def sweep(controller, parameter: str, values, t_final=T_FINAL, hold="acceleration",
          criterion: GraspCriterion = GraspCriterion(), window=2.0, mapper=map,
          **simulate_kwargs):
    """Run :func:`robot.simulate.simulate` for each value of one parameter.

    ``parameter`` is ``"period"`` (the sampling period T), a field of the controller
    (``"lam1"``, ``"mu1"``, ``"lam2"``, ``"D_s"``, ``"max_cond"``, ``"null_damping"`` …, or
    a field an alternative law adds), replaced in a copy of ``controller``, or
    ``"target.FIELD"``, a field of the controller's (dataclass) target such as
    ``"target.radius"``. ``hold`` defaults to θ̈ held (about 0.1 s a run, no
    integrator); pass ``hold="torque"`` for the Q-held reading. Returns a list of
    :class:`SweepPoint`; a run that stopped keeps its ``status`` (display it with
    :func:`sweep_table` or :func:`paper_figures.fig_sweeps.plot_sweep`, never plot its
    numbers as if it had finished). Each run ends at the last whole period k·T ≤ ``t_final``
    (:func:`robot.preflight.whole_periods`), recorded as ``t_end``.

    ``mapper`` runs the calls: the builtin :func:`map` (default) here and in order,
    ``paper_figures.parallel.pmap`` over processes, or any map-like callable.

    Parameters
    ----------
    controller : VelocityAccelerationController
        The controller whose copies run.
    parameter : str
        What to vary (see above).
    values : sequence
        Its values, one run each.
    t_final : float
        Horizon in seconds.
    hold : {"acceleration", "torque"}
        What is held over a period.
    criterion : GraspCriterion
        The definition of time-to-grasp (:func:`time_to_grasp`).
    window : float
        The accuracy window: the last ``window`` seconds of each run.
    mapper : callable
        ``mapper(func, items)``: runs the calls and gives their results in order (default
        the builtin :func:`map`, here; ``paper_figures.parallel.pmap`` spreads them over
        processes).
    **simulate_kwargs
        Passed on to :func:`robot.simulate.simulate` (``theta0``, ``phi0``, …).

    Returns
    -------
    list of SweepPoint
        In the order of ``values``.
    """
    law = controller.law if isinstance(controller, ControllerWrapper) else controller
    fields = {f.name for f in dataclasses.fields(law)}
    target_field = parameter[len("target."):] if parameter.startswith("target.") else None
    if target_field is not None:
        target = law.target
        names = ({f.name for f in dataclasses.fields(target)}
                 if dataclasses.is_dataclass(target) else set())
        if target_field not in names:
            raise ValueError(f"parameter {parameter!r}: the target "
                             f"{type(target).__name__} has no field {target_field!r} "
                             f"(fields: {sorted(names)})")
    elif parameter not in fields and parameter not in _SIMULATE_PARAMETERS:
        raise ValueError(f"parameter must be 'period', 'target.FIELD' or a controller field "
                         f"({sorted(fields - {'model', 'target'})}), got {parameter!r}")
    cases = []
    for v in values:
        if parameter == "period":
            ctrl, kw = controller, {"period": float(v)}
        elif target_field is not None:
            ctrl = replace(controller, target=dataclasses.replace(law.target,
                                                                  **{target_field: v}))
            kw = {}
        else:
            ctrl, kw = replace(controller, **{parameter: v}), {}
        horizon = whole_periods(t_final, kw.get("period", simulate_kwargs.get("period", PERIOD)))
        cases.append((float(v), ctrl, horizon, dict(simulate_kwargs, hold=hold, **kw)))
    return list(mapper(functools.partial(_sweep_point, criterion=criterion, window=window),
                       cases))


def sweep_table(points, name="value", unit="") -> str:
    """A plain-text table of a sweep: one row per point with its outcome; the accuracy
    columns are filled only for runs that finished (a stopped run shows '—').

    Parameters
    ----------
    points : sequence of SweepPoint
        From :func:`sweep`.
    name : str
        The swept parameter's column heading.
    unit : str
        Its unit, shown in the heading.

    Returns
    -------
    str
    """
    head = f"{name + (f' [{unit}]' if unit else ''):>14}  {'outcome':<22}  " \
           f"{'time-to-grasp':>13}  {'max ‖p*−p‖ [m]':>15}  {'max d_a':>8}"
    rows = [head, "-" * len(head)]
    for p in points:
        ttg = "—" if p.time_to_grasp is None else f"{p.time_to_grasp:.2f} s"
        err, dirn = (f"{p.final_error:.4f}", f"{p.final_direction:.3f}") if p.finished \
            else ("—", "—")
        rows.append(f"{p.value:>14.6g}  {p.outcome:<22}  {ttg:>13}  {err:>15}  {dirn:>8}")
    return "\n".join(rows)


def measure_point(value, r, criterion, window) -> "SweepPoint":
    """The measures of one run as a :class:`SweepPoint` at ``value``.

    Parameters
    ----------
    value : float
        The swept value of this run.
    r : SimulationResult
        The run.
    criterion : GraspCriterion
        The definition of time-to-grasp.
    window : float
        The accuracy window (s).

    Returns
    -------
    SweepPoint
    """
    e, d = accuracy(r, window)
    return SweepPoint(value, time_to_grasp(r, criterion), e, d, r.status, float(r.err[-1]),
                      late_direction_error(r), float(r.t[-1]))


def _sweep_point(case, criterion, window) -> "SweepPoint":
    v, ctrl, horizon, kw = case
    return measure_point(v, simulate(ctrl, horizon, **kw), criterion, window)


def scenario(controller, period=PERIOD, t_final=T_FINAL, hold="acceleration",
             criterion: GraspCriterion = GraspCriterion(), window=2.0, **fields):
    """One run of the paper's scenario with some controller fields replaced, and its
    measures (what notebooks 04 and 05's sliders show).

    Parameters
    ----------
    controller : robot.controller.VelocityAccelerationController
    period : float
        Sampling period T in seconds.
    t_final : float
        Horizon in seconds (cut to the last whole period).
    hold : {"acceleration", "torque"}
        θ̈ held (default, about 0.1 s a 10-s run) or Q held.
    criterion : GraspCriterion
    window : float
        The accuracy window at the end of the run, in seconds.
    **fields
        Controller fields to replace, e.g. ``lam2=4.0, D_s=0.001``.

    Returns
    -------
    (SimulationResult, SweepPoint)
        The run and its measures (``value`` is the period).
    """
    ctrl = dataclasses.replace(controller, **fields) if fields else controller
    run = simulate(ctrl, whole_periods(t_final, period), period=period, hold=hold)
    return run, measure_point(float(period), run, criterion, window)
