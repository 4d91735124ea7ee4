"""Changes of the paper's law that the studies try, each a subclass of the paper's controller.

None of these is in the paper; the paper's law is :class:`robot.controller.
VelocityAccelerationController` with its defaults. Each variant replaces one hook of it:

=========================  ============================================================
:class:`NullSpaceDamping`  θ̈ of (4.4) − k (I − J⁺J) θ̇: damps the self-motion J does not
                           see (the ``null_damping`` field)
:class:`NoFeedforward`     (4.4) without p̈*: a law of the form (3.2) (``reference``)
:class:`MidFeedforward`    p̈* of (4.4) taken at t_k + T/2 (``reference``)
:class:`MidGripper`        (4.9) from the state the law's model predicts at t_k + T/2
                           (``__call__``)
:class:`Hysteresis`        the dead zone left only when D ≥ D_on > D_s (``dead_zone_level``)
:class:`DriftDeadZone`     inside the dead zone φ̇ cancels the drift, Ḋ = 0
                           (``dead_zone_rate``)
:class:`PrintedStart`      φ̇(0) = 0, as Section 5 prints the initial state (``sampled``)
:class:`GraspRadius`       n* frozen once p is within r of p* (``sampled``)
=========================  ============================================================

:func:`variant_of` builds a controller with several of them at once (the remedy pairs of
:mod:`robot.studies.remedies`): a dataclass that inherits from each, so every hook
chains through ``super()``.
"""
from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

import numpy as np

from .. import kinematics
from ..controller import VelocityAccelerationController
from ..sampling import SampledLaw

__all__ = ["NullSpaceDamping", "NoFeedforward", "MidFeedforward", "MidGripper", "Hysteresis",
           "DriftDeadZone", "PrintedStart", "GraspRadius", "variant_of", "compose"]


def _need_period(period, who):
    if period is None or not period > 0:
        raise ValueError(f"{who} needs the sampling period: call the controller with "
                         f"period=T (robot.simulate.simulate does), got {period!r}")
    return float(period)


@dataclass(frozen=True)
class NullSpaceDamping(VelocityAccelerationController):
    """(4.4) with null-space damping: θ̈ = θ̈_(4.4) − k (I − J⁺J) θ̇ (the controller's
    ``null_damping``, made a field).

    The added term lies in the null space of J, so p̈ and the error equation (4.5) do not
    change; it damps the joint motion that (4.4) leaves free (the self-motion of a
    six-joint arm following a 3-D point).

    Parameters
    ----------
    null_damping : float
        k ≥ 0 (1/s); 0 is the paper's law.
    """

    null_damping: float = 2.0

    def __post_init__(self):
        super().__post_init__()
        if not self.null_damping >= 0:
            raise ValueError(f"null_damping must be >= 0, got {self.null_damping}")

    # the term itself is the controller's (its commanded_acceleration and the compiled
    # sample apply it where null_damping > 0): this class makes k a field


@dataclass(frozen=True)
class NoFeedforward(VelocityAccelerationController):
    """(4.4) without p̈*: a law of the form (3.2), which Theorem 3.1 says cannot track every
    target (law (b) of :mod:`robot.studies.alternatives`)."""

    def reference(self, t, period=None):
        ps, dps, _ = super().reference(t, period)
        return ps, dps, np.zeros(3)


@dataclass(frozen=True)
class MidFeedforward(VelocityAccelerationController):
    """(4.4) with p̈* of t_k + T/2: the held command carries the feedforward of the middle
    of the period (law (e) of the comparison, a remedy of the Fig. 3 study)."""

    def reference(self, t, period=None):
        ps, dps, _ = super().reference(t, period)
        return ps, dps, self.target.jet(t + 0.5 * _need_period(period, "MidFeedforward"))[2]


@dataclass(frozen=True)
class MidGripper(VelocityAccelerationController):
    """(4.9) computed from the state the law's own model predicts at t_k + T/2 (θ̈ as
    commanded, φ̇ from t_k): still causal."""

    def __call__(self, t, theta, dtheta, phi, n_star=None, period=None, was_active=True):
        out = super().__call__(t, theta, dtheta, phi, n_star, period, was_active)
        h = 0.5 * _need_period(period, "MidGripper")
        dd = out.ddtheta
        th_m = theta + h * dtheta + 0.5 * h * h * dd
        dphi, _, active = self.gripper_rates(t + h, th_m, dtheta + h * dd, phi + h * out.dphi,
                                             n_star=n_star, was_active=was_active)
        return dataclasses.replace(out, dphi=dphi, active=active)


@dataclass(frozen=True)
class Hysteresis(VelocityAccelerationController):
    """A dead zone with hysteresis: once the law has switched off below D_s, it switches
    back on only when D ≥ D_on (> D_s).

    Parameters
    ----------
    D_on : float, optional
        The switch-on level; default 2·D_s.
    """

    D_on: float | None = None

    def __post_init__(self):
        super().__post_init__()
        if self.D_on is None:
            object.__setattr__(self, "D_on", 2 * self.D_s)
        if not self.D_on > self.D_s:
            raise ValueError(f"D_on must be None or > D_s = {self.D_s}, got {self.D_on!r}")

    def dead_zone_level(self, was_active):
        return self.D_s if was_active else self.D_on


@dataclass(frozen=True)
class DriftDeadZone(VelocityAccelerationController):
    """Inside the dead zone, the least-norm φ̇ that cancels the drift, bᵀφ̇ = Ḋ₀ (so Ḋ = 0
    there; λ2 D is dropped, which is what the dead zone is for)."""

    @property
    def dead_zone_rate(self):
        return 0.0


@dataclass(frozen=True)
class PrintedStart(VelocityAccelerationController):
    """φ̇ = 0 over the first period, as Section 5 prints the initial state (the paper's law
    itself gives φ̇(0) ≠ 0 where D(0) ≥ D_s)."""

    def sampled(self, period):
        return _PrintedStartLaw(self, period)


class _PrintedStartLaw(SampledLaw):
    def __call__(self, k, t, theta, dtheta, phi):
        out = super().__call__(k, t, theta, dtheta, phi)
        if k == 0:
            out = dataclasses.replace(out, dphi=np.zeros(self.controller.model.gripper_dof))
        return out


@dataclass(frozen=True)
class GraspRadius(VelocityAccelerationController):
    """A grasp radius r: at the first sample with ‖p* − p‖ < r the orientation target is
    frozen at that sample's n*, so the gripper keeps its approach direction instead of
    following the direction of a small, turning lag vector; d_a is then measured against
    the frozen n* and the run records the time (``SimulationResult.grasp_time``).

    Parameters
    ----------
    grasp_radius : float
        r (m), > 0.
    """

    grasp_radius: float = 0.1

    def __post_init__(self):
        super().__post_init__()
        if not self.grasp_radius > 0:
            raise ValueError(f"grasp_radius must be > 0 (metres), got {self.grasp_radius!r}")

    def sampled(self, period):
        return _GraspLaw(self, period)


class _GraspLaw(SampledLaw):
    def __call__(self, k, t, theta, dtheta, phi):
        c = self.controller
        if self.n_star is None:
            d = c.target.jet(t)[0] - kinematics.gripper_root(c.model, theta)
            if np.linalg.norm(d) < c.grasp_radius:
                self.n_star, self.grasp_time = d / np.linalg.norm(d), t
        return super().__call__(k, t, theta, dtheta, phi)


# --- several variants at once ---------------------------------------------------------

@functools.lru_cache(maxsize=None)
def compose(*parts: type) -> type:
    """One controller class with every variant of ``parts`` (a dataclass inheriting from
    each in order, so each hook chains through ``super()``); one part is returned as is.

    Parameters
    ----------
    *parts : subclasses of VelocityAccelerationController
        Variants of this module (at most one that replaces ``sampled``).

    Returns
    -------
    type
    """
    for p in parts:
        if not (isinstance(p, type) and issubclass(p, VelocityAccelerationController)):
            raise TypeError(f"parts must be controller classes, got {p!r}")
    if len(parts) == 1:
        return parts[0]
    if len(set(parts)) != len(parts):
        raise ValueError(f"parts: a variant appears twice in {[p.__name__ for p in parts]}")
    sampled = [p.__name__ for p in parts if p.sampled is not VelocityAccelerationController.sampled]
    if len(sampled) > 1:
        raise ValueError(f"parts: {sampled} each replace the sampled law and cannot be "
                         f"combined")
    name = "".join(p.__name__ for p in parts)
    cls = dataclass(frozen=True)(type(name, parts, {"__reduce__": _reduce, "_parts": parts}))
    cls.__doc__ = "The paper's law with " + ", ".join(p.__name__ for p in parts) + "."
    return cls


def _reduce(self):
    fields = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
    return _rebuild, (self._parts, fields)


def _rebuild(parts, fields):
    return compose(*parts)(**fields)


def variant_of(controller: VelocityAccelerationController, *parts: type, **fields):
    """``controller`` (its fields) as the variant made of ``parts``, with ``fields``
    replaced; no parts: ``dataclasses.replace(controller, **fields)``.

    Parameters
    ----------
    controller : VelocityAccelerationController
        The controller whose fields carry over (the paper's, usually).
    *parts : type
        Variants of this module.
    **fields
        Fields to set (the variants' own, such as ``null_damping``, or the paper's).

    Returns
    -------
    VelocityAccelerationController
    """
    if not parts:
        return dataclasses.replace(controller, **fields)
    base = {f.name: getattr(controller, f.name) for f in dataclasses.fields(controller)}
    return compose(*parts)(**{**base, **fields})
