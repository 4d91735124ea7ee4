"""The sampled-data simulation of Section 5: the controller runs at t_k = kT, its outputs
are held until t_{k+1}, the continuous arm is integrated in between.

Hold modes
----------
``"torque"``
    Zero-order hold of Q and φ̇ (the natural reading of the paper): between samples
    θ̈ = A⁻¹(θ)(Q_k − B(θ, θ̇)) is integrated with :func:`theory.integrate.integrate`
    (Hairer's DOP853 in Fortran, rtol = atol = 1e-10, one first step of T, no dense
    output, by default; SciPy's Python-stepped DOP853 with ``ZH_INTEGRATOR=DOP853``;
    recorded); φ moves by φ̇_k (t − t_k). The right-hand side is the plant's forward
    dynamics: by default the controller's own :class:`~robot.backends.Dynamics`
    (``controller.dynamics``), or ``plant=`` (another backend, another model of the same
    sizes, any :class:`~robot.backends.Dynamics` object).
``"acceleration"``
    Hold of the commanded θ̈ (the idealised reading of "the control directly changes
    θ̈"): θ is exactly quadratic in each period, no integrator needed.

The third reading, continuous time with an explicit dead-zone rule, is
:func:`robot.continuous.simulate_continuous`; it returns the same
:class:`~robot.results.SimulationResult`.

What the loop does not do is the controller's: what the law sees and what its output does
(a sensor, a delay, a torque limit, a frozen n*, a reach policy) are variants and
wrappers of the controller (:mod:`robot.studies`, :class:`robot.preflight.StopOutOfReach`),
and the loop calls whatever it is given once per sample.
"""

from __future__ import annotations

import os

import numpy as np

from theory.integrate import SolverSettings, stepper

from .backends import BACKENDS, Dynamics, held_torque_rhs, make_dynamics
from .controller import ControllerSingularity, VelocityAccelerationController
from .model import ArmModel
from .paper import PERIOD, PHI0, T_FINAL, THETA0, check_hold
from .preflight import TargetUnreachable, check_run
from .results import Log
from .sampling import ControllerWrapper

__all__ = ["simulate", "period_settings", "INTEGRATORS"]

#: the integrators a held-Q period can use: Hairer's DOP853 stepped in Fortran (the
#: default) and SciPy's DOP853 stepped from Python (the reference); ``ZH_INTEGRATOR``
#: picks the default
INTEGRATORS = ("DOP853-Fortran", "DOP853")


def period_settings(period, method=None) -> SolverSettings:
    """The integrator of a held-Q period: DOP853 at rtol = atol = 1e-10, first step T.

    Parameters
    ----------
    period : float
        The sampling period T (the first step).
    method : {"DOP853-Fortran", "DOP853"}, optional
        Default the environment's ``ZH_INTEGRATOR``, else ``"DOP853-Fortran"``.

    Returns
    -------
    SolverSettings
    """
    method = method or os.environ.get("ZH_INTEGRATOR") or INTEGRATORS[0]
    if method not in INTEGRATORS:
        raise ValueError(f"ZH_INTEGRATOR (or method) must be one of {INTEGRATORS}, "
                         f"got {method!r}")
    return SolverSettings(method=method, rtol=1e-10, atol=1e-10, first_step=period)


def resolve_plant(controller, plant, hold) -> Dynamics:
    """The plant's :class:`~robot.backends.Dynamics` for ``simulate(..., plant=)``.

    Parameters
    ----------
    controller : VelocityAccelerationController
        The controller (its :attr:`dynamics` is the default plant).
    plant : None, str, ArmModel or Dynamics
        What the arm really is (see :func:`simulate`).
    hold : {"torque", "acceleration"}
        The run's hold (only a held-Q run has a plant to replace).

    Returns
    -------
    Dynamics
    """
    if plant is None:
        return controller.dynamics
    if hold != "torque":
        raise ValueError("plant: the held-θ̈ run (hold='acceleration') has no plant to "
                         "replace; pass plant only with hold='torque'")
    if isinstance(plant, str):
        plant = make_dynamics(controller.model, plant)
    elif isinstance(plant, ArmModel):
        kind = controller.dynamics.name          # a custom Dynamics may have another name
        plant = make_dynamics(plant, kind if kind in BACKENDS else None)
    elif not isinstance(plant, Dynamics):
        raise TypeError(f"plant must be None, a backend name, an ArmModel or a robot.Dynamics "
                        f"object, got {type(plant).__name__}")
    if plant.model.dof != controller.model.dof:
        raise ValueError(f"plant has {plant.model.dof} joints; the controller's model has "
                         f"{controller.model.dof}")
    return plant


def hold_period(plant: Dynamics, hold, t, theta, dtheta, out, period, settings, step=None):
    """One period of the held loop from (θ, θ̇) at t_k with the controls ``out`` of t_k:
    the plant's integration under held Q (an :class:`~theory.integrate.Integration`), or
    None for the held θ̈ (then θ is exactly quadratic over the period).

    Parameters
    ----------
    plant : Dynamics
        What the arm really is.
    hold : {"torque", "acceleration"}
        What is held.
    t : float
        The sample time t_k.
    theta, dtheta : array (N,)
        The state at t_k.
    out : ControlOutput
        The controls computed at t_k (its ``Q``).
    period : float
        The sampling period T.
    settings : SolverSettings
        The integrator of a held-Q period.
    step : callable, optional
        A :func:`theory.integrate.stepper` of ``settings``, kept over a run's periods
        (default: a new one).

    Returns
    -------
    Integration or None
    """
    if hold == "acceleration":
        return None
    step = step or stepper(settings)
    return step(held_torque_rhs(plant, out.Q), (t, t + period), np.concatenate([theta, dtheta]))


def simulate(controller: VelocityAccelerationController, t_final=T_FINAL, period=PERIOD,
             hold="torque", theta0=THETA0, dtheta0=None, phi0=PHI0,
             settings: SolverSettings | None = None, plant=None):
    """Run the sampled closed loop from (θ0, θ̇0, φ0) for ``t_final`` seconds.

    Parameters
    ----------
    controller : VelocityAccelerationController or ControllerWrapper
        The law (its model, gains, target and safety bounds), or the law seen through a
        wrapper (:mod:`robot.studies.imperfect`).
    t_final : float
        The horizon (s), a whole number of periods.
    period : float
        The sampling period T (s; the paper's 0.05).
    hold : {"torque", "acceleration"}
        Hold Q (the plant integrated over each period) or θ̈ (exact) between
        samples.
    theta0 : array (N,)
        Initial joint angles (default the paper's scenario's).
    dtheta0 : array (N,), optional
        Initial joint rates (default 0).
    phi0 : array (3,)
        Initial gripper angles.
    settings : SolverSettings, optional
        The integrator of a held-Q period (default :func:`period_settings`: DOP853 in
        Fortran, rtol = atol = 1e-10, first step T).
    plant : None, str, ArmModel or Dynamics
        Held-torque runs only: what the arm really is, when it differs from what the law
        assumes. None: the controller's dynamics; a backend name of
        :data:`robot.backends.BACKENDS` for the controller's model; an
        :class:`~robot.model.ArmModel` (a payload, other masses) with the controller's
        backend kind; or any :class:`~robot.backends.Dynamics` object.

    Returns
    -------
    SimulationResult
        The log, one row per sample, with ``status`` and ``message`` (a stopped run
        says when and why).

    Examples
    --------
    One second of the paper's scenario with θ̈ held: a sample every T = 0.05 s from t = 0,
    and the position error smaller at the end:

    >>> from robot import paper_robot
    >>> from robot.controller import VelocityAccelerationController
    >>> r = simulate(VelocityAccelerationController(paper_robot()), 1.0, hold="acceleration")
    >>> r.status, len(r.t), float(r.t[-1])
    ('ok', 21, 1.0)
    >>> bool(r.err[-1] < r.err[0])
    True
    """
    check_hold(hold)
    # a wrapper may narrow the holds (a torque limit) or let the run meet the reach's edge
    wrapped = isinstance(controller, ControllerWrapper)
    if wrapped and hold not in controller.holds:
        raise ValueError(f"hold: a {type(controller).__name__} runs with hold in "
                         f"{controller.holds} only (it applies torques), got {hold!r}")
    plant = resolve_plant(controller, plant, hold)
    steps, theta, dtheta, phi = check_run(controller, t_final, period, theta0, dtheta0, phi0,
                                          controller.reach if wrapped else "refuse")
    settings = settings or period_settings(period)
    step = stepper(settings)
    law, log, N = controller.sampled(period), Log(), controller.model.dof
    status, message, nfev = "ok", f"reached t = {t_final} s", 0
    for k in range(steps + 1):
        t = k * period
        try:
            out = law(k, t, theta, dtheta, phi)         # the controls computed at t_k
        except ControllerSingularity as exc:
            if k == 0:
                raise ControllerSingularity(f"theta0: the law is singular at the start "
                                            f"(t = 0, nothing was simulated): {exc}") from None
            status, message = "singular", str(exc)
            break
        except TargetUnreachable as exc:
            status, message = "unreachable", str(exc)
            break
        log.append(t, theta, dtheta, phi, out)
        if k == steps:
            break
        # zero-order hold over [t_k, t_k + T): Q (the plant integrated) or θ̈ (exact), and φ̇
        run = hold_period(plant, hold, t, theta, dtheta, out, period, settings, step)
        if run is not None:
            nfev += run.nfev
            if not run.ok:
                status, message = run.status, f"interval [{t:.3f}, {t + period:.3f}]: " \
                    f"{run.message}"
                break
            theta, dtheta = run.y[-1, :N], run.y[-1, N:]
        else:
            theta = theta + dtheta * period + 0.5 * out.ddtheta * period**2
            dtheta = dtheta + out.ddtheta * period
        phi = phi + out.dphi * period
        if not np.max(np.abs(dtheta)) < controller.max_speed:
            status, message = "diverged", (
                f"joint speed ‖θ̇‖∞ = {np.max(np.abs(dtheta)):.3g} rad/s exceeded "
                f"{controller.max_speed:g} at t = {t + period:.3f} s (cond J = {out.cond_J:.3g})")
            break
    return log.result(status=status, message=message, hold=hold, period=period,
                      settings=settings, nfev=nfev, grasp_time=law.grasp_time)
