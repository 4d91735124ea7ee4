"""The law as a sampled run calls it, and what may stand between the two.

:func:`robot.simulate.simulate` asks its controller for one :class:`SampledLaw` per run
(``controller.sampled(T)``) and calls it once per sample, ``law(k, t_k, θ, θ̇, φ)``. The
paper's law keeps nothing from one sample to the next but the orientation law's mode; the
variants and wrappers of :mod:`robot.studies` keep more (a frozen n*, a pending output, a
sensor's memory). A :class:`ControllerWrapper` is a controller seen through something
that is not the law (a sensor, a delay, a saturation, a reach policy): it behaves as the
controller it wraps except for the sampled law it returns.
"""
from __future__ import annotations

import dataclasses

from .paper import HOLDS

__all__ = ["SampledLaw", "WrappedLaw", "ControllerWrapper", "replace"]


class SampledLaw:
    """One run's law: ``law(k, t, θ, θ̇, φ)`` → the
    :class:`~robot.controller.ControlOutput` of sample k.

    It keeps what a run carries from one sample to the next (the orientation law's mode,
    and what variants and wrappers add: a frozen n*, a pending output, a sensor's
    memory). ``grasp_time`` is the time n* was frozen, if a variant froze it.
    """

    def __init__(self, controller, period, n_star=None):
        self.controller = controller
        self.period = period
        self.n_star = n_star
        self.grasp_time = None
        self.was_active = True

    def __call__(self, k, t, theta, dtheta, phi) :
        out = self.controller(t, theta, dtheta, phi, n_star=self.n_star, period=self.period,
                              was_active=self.was_active)
        self.was_active = out.active
        return out


class WrappedLaw(SampledLaw):
    """A sampled law that passes through another one, ``inner`` (the base of the laws of
    the wrappers: they change its input or its output)."""

    def __init__(self, inner: SampledLaw):
        self.inner = inner

    @property
    def grasp_time(self):
        return self.inner.grasp_time

    def __call__(self, k, t, theta, dtheta, phi) :
        return self.inner(k, t, theta, dtheta, phi)


class ControllerWrapper:
    """A controller seen through something that is not the law: the base of the sensors,
    delays, saturations and reach policies of the studies. It behaves as the wrapped
    ``controller`` (its model, target, gains, :attr:`dynamics`) except for
    :meth:`sampled`, which a wrapper replaces to change what the law sees or what its
    output does.

    Parameters
    ----------
    controller : VelocityAccelerationController or ControllerWrapper
        The wrapped controller.
    """

    def __init__(self, controller):
        self.controller = controller

    def __getattr__(self, name):
        if name == "controller":            # not yet set (unpickling)
            raise AttributeError(name)
        return getattr(self.controller, name)

    @property
    def law(self):
        """The innermost controller: the law itself."""
        inner = self.controller
        return inner.law if isinstance(inner, ControllerWrapper) else inner

    @property
    def reach(self) -> str:
        """What a run does when the target leaves the reach: the wrapped wrapper's policy,
        else "refuse" it before the run (:func:`robot.preflight.check_run`);
        :class:`robot.preflight.StopOutOfReach` says "stop"."""
        inner = self.controller
        return inner.reach if isinstance(inner, ControllerWrapper) else "refuse"

    @property
    def holds(self) -> tuple:
        """The holds of :func:`robot.simulate.simulate` the wrapped controller runs with
        (every hold, unless a wrapper narrows them)."""
        inner = self.controller
        return inner.holds if isinstance(inner, ControllerWrapper) else tuple(HOLDS)

    def sampled(self, period) -> "SampledLaw":
        """The wrapped controller's sampled law (see
        :meth:`robot.controller.VelocityAccelerationController.sampled`).

        Parameters
        ----------
        period : float
            The sampling period T (s).

        Returns
        -------
        SampledLaw
        """
        return self.controller.sampled(period)

    def __repr__(self):
        return f"{type(self).__name__}({self.controller!r})"


def replace(controller, **fields):
    """``dataclasses.replace`` for a controller (a wrapper passes the change to the law it
    wraps and keeps itself).

    Parameters
    ----------
    controller : VelocityAccelerationController or ControllerWrapper
    **fields
        The fields to replace.

    Returns
    -------
    The same kind of object.
    """
    if isinstance(controller, ControllerWrapper):
        clone = object.__new__(type(controller))
        clone.__dict__.update(controller.__dict__)
        clone.controller = replace(controller.controller, **fields)
        return clone
    return dataclasses.replace(controller, **fields)
