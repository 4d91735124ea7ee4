"""The paper's law on an imperfect machine: wrappers that change what the law sees or what
its output does, for :func:`robot.simulate.simulate` (none of this is in the paper).

* :class:`Measured`: the law computes from measured θ and estimated θ̇
  (:class:`robot.studies.sensing.JointSensor`) and, with a target that estimates another
  (:class:`robot.studies.sensing.SampledTarget`), from the estimate; the log keeps the true
  state, p, p*, ‖p* − p‖ and d_a.
* :class:`Delayed`: a computation delay of one period: the controls computed from the
  samples at t_k act on [t_{k+1}, t_{k+2}); on the first period the controls of t = 0 act
  at once. The log holds, per sample, the state at t_k and the controls that act in the
  period that follows.
* :class:`TorqueLimited`: ``|Q_i| ≤ limit_i``, applied to the torques the law computes, so the
  log holds the applied, saturated Q (a saturating plant would log the command instead).

Wrappers nest: ``Measured(Delayed(TorqueLimited(controller, limit)), sensor)`` measures,
then delays the saturated torques.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ..sampling import ControllerWrapper, WrappedLaw

__all__ = ["Measured", "Delayed", "TorqueLimited"]


class Measured(ControllerWrapper):
    """The law fed with measurements; the log against the truth.

    Parameters
    ----------
    controller : VelocityAccelerationController or ControllerWrapper
        The law (its target may be a :class:`~robot.studies.sensing.SampledTarget`, whose
        ``truth`` the log then uses).
    sensor : JointSensor, optional
        What the law sees of θ and θ̇ (default: the true state).
    """

    def __init__(self, controller, sensor=None):
        if sensor is not None and not hasattr(sensor, "stream"):
            raise ValueError(f"sensor must be a robot.studies.sensing.JointSensor, got "
                             f"{type(sensor).__name__}")
        super().__init__(controller)
        self.sensor = sensor

    @property
    def truth(self):
        """The true target (the law's own when it estimates nothing)."""
        return getattr(self.controller.target, "truth", None) or self.controller.target

    def sampled(self, period):
        return _MeasuredLaw(self.controller.sampled(period), self, period)


class _MeasuredLaw(WrappedLaw):
    def __init__(self, inner, wrapper, period):
        super().__init__(inner)
        self.wrapper, self.period, self.measure = wrapper, period, None

    def __call__(self, k, t, theta, dtheta, phi):
        sensor = self.wrapper.sensor
        if sensor is None:
            th_c, dth_c = theta, dtheta
        else:
            if k == 0:
                self.measure = sensor.stream(self.period, theta, dtheta)
            th_c, dth_c = self.measure(k, theta, dtheta)
        out = self.inner(k, t, th_c, dth_c, phi)
        return _as_true(self.wrapper.dynamics, self.wrapper.truth, out, t, theta, phi)


def _as_true(dynamics, target, out, t, theta, phi):
    """``out`` with p, J, D and p* of the true state and target, for the log."""
    f = dynamics.frames(theta, None, phi)
    J = dynamics.jacobian(theta, f)
    n = dynamics.pointing(theta, phi, f)[0]
    ps = target.jet(t)[0]
    d = np.asarray(ps) - f.p
    n_star = d / np.linalg.norm(d)
    D = 0.5 * float((n_star - n) @ (n_star - n))
    return dataclasses.replace(out, p=f.p, J=J, D=D, p_star=ps)


class Delayed(ControllerWrapper):
    """A computation delay of one period (module docstring).

    Parameters
    ----------
    controller : VelocityAccelerationController or ControllerWrapper
        The law.
    """

    def sampled(self, period):
        return _DelayedLaw(self.controller.sampled(period))


class _DelayedLaw(WrappedLaw):
    def __init__(self, inner):
        super().__init__(inner)
        self.pending = None

    def __call__(self, k, t, theta, dtheta, phi):
        out = self.inner(k, t, theta, dtheta, phi)
        acting = out if self.pending is None else self.pending
        self.pending = out
        # act with the previous sample's controls; what the log measures (p, p*, J, D,
        # cond J) is this sample's state
        return dataclasses.replace(out, Q=acting.Q, ddtheta=acting.ddtheta, dphi=acting.dphi,
                                   active=acting.active)


class TorqueLimited(ControllerWrapper):
    """Saturated torques, ``|Q_i| ≤ limit_i`` (held-torque runs only: a held-θ̈ run applies
    no torque).

    Parameters
    ----------
    controller : VelocityAccelerationController or ControllerWrapper
        The law.
    limit : float or array (N,)
        A positive number or one per joint (N·m).
    """

    holds = ("torque",)

    def __init__(self, controller, limit):
        dof = controller.model.dof
        lim = np.broadcast_to(np.asarray(limit, dtype=float), (dof,)) \
            if np.ndim(limit) == 0 else np.asarray(limit, dtype=float)
        if lim.shape != (dof,) or not np.all(np.isfinite(lim)) or not np.all(lim > 0):
            raise ValueError(f"limit must be a positive number or {dof} positive numbers "
                             f"(N·m), got {limit!r}")
        super().__init__(controller)
        self.limit = lim

    def sampled(self, period):
        return _LimitedLaw(self.controller.sampled(period), self.limit)


class _LimitedLaw(WrappedLaw):
    def __init__(self, inner, limit):
        super().__init__(inner)
        self.limit = limit

    def __call__(self, k, t, theta, dtheta, phi):
        out = self.inner(k, t, theta, dtheta, phi)
        return dataclasses.replace(out, Q=np.clip(out.Q, -self.limit, self.limit))
