"""Changes of the paper's law that the studies try, each a part the controller holds.

None of these is in the paper; the paper's law is :class:`robot.controller.
VelocityAccelerationController` with its defaults. Each change is a
:class:`robot.controller.Change` that replaces one of its rules (the method named below);
:func:`variant_of` gives a controller the changes it is asked for:

=========================  ============================================================
:class:`NullSpaceDamping`  θ̈ of (4.4) − k (I − J⁺J) θ̇: damps the self-motion J does not
                           see (sets the controller's ``null_damping``, 2 by default)
:class:`NoFeedforward`     (4.4) without p̈*: a law of the form (3.2) (``reference``)
:class:`MidFeedforward`    p̈* of (4.4) taken at t_k + T/2 (``reference``)
:class:`MidGripper`        (4.9) from the state the law's model predicts at t_k + T/2
                           (``output``)
:class:`Hysteresis`        the dead zone left only when D ≥ D_on > D_s (``dead_zone_level``)
:class:`DriftDeadZone`     inside the dead zone φ̇ cancels the drift, Ḋ = 0
                           (``dead_zone_rate``)
:class:`PrintedStart`      φ̇(0) = 0, as Section 5 prints the initial state (``sampled``)
:class:`GraspRadius`       n* frozen once p is within r of p* (``sampled``)
=========================  ============================================================

``variant_of(controller, Hysteresis, NullSpaceDamping, D_on=0.02, null_damping=5)`` is the
controller with both (the remedy pairs of :mod:`robot.studies.remedies`); a change's
parameters read as the controller's (``variant.D_on``).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .. import kinematics
from ..controller import Change, VelocityAccelerationController
from ..sampling import SampledLaw

__all__ = ["NullSpaceDamping", "NoFeedforward", "MidFeedforward", "MidGripper", "Hysteresis",
           "DriftDeadZone", "PrintedStart", "GraspRadius", "variant_of"]


def _need_period(period, who):
    if period is None or not period > 0:
        raise ValueError(f"{who} needs the sampling period: call the controller with "
                         f"period=T (robot.simulate.simulate does), got {period!r}")
    return float(period)


class NullSpaceDamping:
    """(4.4) with null-space damping: θ̈ = θ̈_(4.4) − k (I − J⁺J) θ̇. Not a rule of its own:
    k is the controller's ``null_damping`` (0 in the paper's law), which
    ``variant_of(controller, NullSpaceDamping)`` sets to :attr:`DEFAULT` unless told.

    The added term lies in the null space of J, so p̈ and the error equation (4.5) do not
    change; it damps the joint motion that (4.4) leaves free (the self-motion of a
    six-joint arm following a 3-D point).
    """

    #: k (1/s) when none is given
    DEFAULT = 2.0


@dataclass(frozen=True)
class NoFeedforward(Change):
    """(4.4) without p̈*: a law of the form (3.2), which Theorem 3.1 says cannot track every
    target (law (b) of :mod:`robot.studies.alternatives`)."""

    def reference(self, law, t, period, jet):
        ps, dps, _ = jet
        return ps, dps, np.zeros(3)


@dataclass(frozen=True)
class MidFeedforward(Change):
    """(4.4) with p̈* of t_k + T/2: the held command carries the feedforward of the middle
    of the period (law (e) of the comparison, a remedy of the Fig. 3 study)."""

    def reference(self, law, t, period, jet):
        ps, dps, _ = jet
        return ps, dps, law.target.jet(t + 0.5 * _need_period(period, "MidFeedforward"))[2]


@dataclass(frozen=True)
class MidGripper(Change):
    """(4.9) computed from the state the law's own model predicts at t_k + T/2 (θ̈ as
    commanded, φ̇ from t_k): still causal."""

    def output(self, law, out, t, theta, dtheta, phi, n_star, period, was_active):
        h = 0.5 * _need_period(period, "MidGripper")
        dd = out.ddtheta
        th_m = theta + h * dtheta + 0.5 * h * h * dd
        dphi, _, active = law.gripper_rates(t + h, th_m, dtheta + h * dd, phi + h * out.dphi,
                                            n_star=n_star, was_active=was_active)
        return dataclasses.replace(out, dphi=dphi, active=active)


@dataclass(frozen=True)
class Hysteresis(Change):
    """A dead zone with hysteresis: once the law has switched off below D_s, it switches
    back on only when D ≥ D_on (> D_s).

    Parameters
    ----------
    D_on : float, optional
        The switch-on level; default 2·D_s.
    """

    D_on: float | None = None

    def bound(self, law):
        D_on = 2 * law.D_s if self.D_on is None else self.D_on
        if not D_on > law.D_s:
            raise ValueError(f"D_on must be None or > D_s = {law.D_s}, got {self.D_on!r}")
        return dataclasses.replace(self, D_on=D_on)

    def dead_zone_level(self, law, was_active, level):
        return level if was_active else self.D_on


@dataclass(frozen=True)
class DriftDeadZone(Change):
    """Inside the dead zone, the least-norm φ̇ that cancels the drift, bᵀφ̇ = Ḋ₀ (so Ḋ = 0
    there; λ2 D is dropped, which is what the dead zone is for)."""

    def dead_zone_rate(self, law, rate):
        return 0.0


@dataclass(frozen=True)
class PrintedStart(Change):
    """φ̇ = 0 over the first period, as Section 5 prints the initial state (the paper's law
    itself gives φ̇(0) ≠ 0 where D(0) ≥ D_s)."""

    def sampled(self, law, period):
        return _PrintedStartLaw(law, period)


class _PrintedStartLaw(SampledLaw):
    def __call__(self, k, t, theta, dtheta, phi):
        out = super().__call__(k, t, theta, dtheta, phi)
        if k == 0:
            out = dataclasses.replace(out, dphi=np.zeros(self.controller.model.gripper_dof))
        return out


@dataclass(frozen=True)
class GraspRadius(Change):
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
        if not self.grasp_radius > 0:
            raise ValueError(f"grasp_radius must be > 0 (metres), got {self.grasp_radius!r}")

    def sampled(self, law, period):
        return _GraspLaw(law, period)


class _GraspLaw(SampledLaw):
    def __call__(self, k, t, theta, dtheta, phi):
        c = self.controller
        if self.n_star is None:
            d = c.target.jet(t)[0] - kinematics.gripper_root(c.model, theta)
            if np.linalg.norm(d) < c.grasp_radius:
                self.n_star, self.grasp_time = d / np.linalg.norm(d), t
        return super().__call__(k, t, theta, dtheta, phi)


# --- changes on a controller ----------------------------------------------------------

def variant_of(controller: VelocityAccelerationController, *parts: type, **fields):
    """``controller`` with the changes ``parts`` added (each made with the ``fields`` that
    are its parameters) and the other ``fields`` set on the controller; no parts:
    ``dataclasses.replace(controller, **fields)``.

    Parameters
    ----------
    controller : VelocityAccelerationController
        The controller whose fields carry over (the paper's, usually).
    *parts : type
        Changes of this module (:class:`NullSpaceDamping` sets ``null_damping``).
    **fields
        Parameters of the changes (``D_on``, ``grasp_radius``) or fields of the
        controller (``null_damping``, ``lam2``, …).

    Returns
    -------
    VelocityAccelerationController
    """
    changes = []
    for part in parts:
        if part is NullSpaceDamping:
            fields.setdefault("null_damping", NullSpaceDamping.DEFAULT)
            continue
        if not (isinstance(part, type) and issubclass(part, Change)):
            raise TypeError(f"parts must be changes of robot.studies.variants, got {part!r}")
        own = {f.name for f in dataclasses.fields(part)}
        changes.append(part(**{k: fields.pop(k) for k in list(fields) if k in own}))
    if len(set(parts)) != len(parts):
        raise ValueError(f"parts: a change appears twice in {[p.__name__ for p in parts]}")
    return dataclasses.replace(controller, changes=tuple(controller.changes) + tuple(changes),
                               **fields)
