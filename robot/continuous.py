"""The continuous-time closed loop of Section 4, with an explicit rule for the dead zone.

In continuous time the torques (4.4) make the arm's acceleration exactly the commanded
θ̈ (A θ̈ + B = Q = A θ̈_cmd + B), so the loop is θ̈ = θ̈_cmd(t, θ, θ̇) with no dynamics
left to integrate; the error then obeys (4.5) whatever the arm.

The orientation law (4.9) with the dead zone "φ̇ = 0 while D < D_s" is discontinuous
at D = D_s. With φ̇ = 0, D changes at the *drift* rate

    Ḋ₀ = −nᵀ ṅ* − n*ᵀ (∂n/∂θ) θ̇                          (from D = 1 − n*ᵀn),

and the law adds −bᵀφ̇ with b = (∂n/∂φ)ᵀ n*. When D reaches D_s from below while
Ḋ₀ > 0, the dead zone pushes D up and the law pushes it down: in continuous time
the state slides along D = D_s (Filippov). The rule used here, with three modes:

``active``
    D > D_s: (4.9), Ḋ = −λ2 D. Leaves when D falls to D_s, into ``sliding`` if Ḋ₀ > 0
    there, else into ``dead``.
``dead``
    D < D_s: φ̇ = 0, Ḋ = Ḋ₀. Leaves when D rises to D_s, into ``sliding``.
``sliding``
    D = D_s: the equivalent control bᵀφ̇ = Ḋ₀ + λ2 (D − D_s) (the second term only
    removes numerical drift), Ḋ = 0. Leaves into ``dead`` when Ḋ₀ ≤ 0.

The rule in each mode is the controller's own,
:meth:`robot.controller.VelocityAccelerationController.continuous_gripper_rates`.

So after D first reaches D_s it never exceeds it again: d_a ≤ √(2 D_s) from then on.
Switches are located on the integrator's dense output (guards checked at every
step, then a root solve) and recorded as events. A run that keeps switching (more than
``MAX_SWITCHES`` within one logging period) stops with status "chattering".
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.optimize import brentq

from theory.integrate import SolverSettings, StopIntegration, integrate

from .controller import (CONTINUOUS_MODES, ControllerSingularity, VelocityAccelerationController,
                         papers_rules)
from .paper import PERIOD, PHI0, T_FINAL, THETA0
from .preflight import check_run
from .results import Log

__all__ = ["MODES", "simulate_continuous"]

MODES = CONTINUOUS_MODES
#: a guard must fall below −GUARD_TOL to end a mode (so rounding at a switch is ignored)
GUARD_TOL = 1e-12
#: switches allowed within one logging period before the run stops as "chattering"
MAX_SWITCHES = 50


def _guard(mode, D, drift, D_s):
    """> 0 while the mode holds; the switch is where it crosses zero."""
    if mode == "active":
        return D - D_s
    if mode == "dead":
        return D_s - D
    return drift


def simulate_continuous(controller: VelocityAccelerationController, t_final=T_FINAL,
                        period=PERIOD, theta0=THETA0, dtheta0=None, phi0=PHI0,
                        settings: SolverSettings | None = None):
    """The continuous-time loop, logged at t_k = k·period like :func:`robot.simulate.simulate`.

    The logged ``Q`` and ``dphi`` are the continuous controls at t_k (nothing is held);
    ``active`` is True outside the ``dead`` mode; ``events`` lists (t, from, to). The
    orientation rule in each mode is the controller's own
    (:meth:`~robot.controller.VelocityAccelerationController.continuous_gripper_rates`);
    a controller that replaces the paper's (4.4) reference or (4.9) rule is refused.

    Parameters
    ----------
    controller : VelocityAccelerationController
        The paper's law (a variant that changes only θ̈, such as null-space damping, runs
        too).
    t_final : float
        The horizon (s), a whole number of logging periods.
    period : float
        The logging period (s).
    theta0, dtheta0, phi0 : arrays
        The initial state (defaults: the paper's scenario, at rest).
    settings : SolverSettings, optional
        The integrator (default DOP853, rtol = atol = 1e-10).

    Returns
    -------
    SimulationResult
        ``hold="continuous"``, with ``events``.
    """
    steps, theta0, dtheta0, phi0 = check_run(controller, t_final, period, theta0, dtheta0,
                                             phi0)
    replaced = [m for m in papers_rules(controller) if m != "commanded_acceleration"]
    if replaced:
        raise ValueError(f"simulate_continuous runs the paper's law only: the controller "
                         f"changes its rules {replaced}, which act on sampled runs "
                         f"(robot.simulate.simulate)")
    model = controller.model
    N = model.dof
    settings = settings or SolverSettings(rtol=1e-10, atol=1e-10, first_step=period)
    s = np.concatenate([theta0, dtheta0, phi0])
    D0 = controller.orientation_terms(0.0, s[:N], s[N:2 * N], s[2 * N:])[5]
    mode = "active" if D0 >= controller.D_s else "dead"
    events, log, nfev = [], Log(), 0
    status, message = "ok", f"reached t = {t_final} s"

    def rhs_for(mode):
        def rhs(t, y):
            th, dth, ph = y[:N], y[N:2 * N], y[2 * N:]
            try:
                dd, J, f, _ = controller.commanded_acceleration(
                    t, th, dth, controller.dynamics.frames(th, dth, ph))
                dphi = controller.continuous_gripper_rates(t, th, dth, ph, mode, J, f)[0]
            except ControllerSingularity as exc:
                raise StopIntegration("singular", str(exc)) from exc
            return np.concatenate([y[N:2 * N], dd, dphi])
        return rhs

    def guard(t, y, mode):
        th, dth, ph = y[:N], y[N:2 * N], y[2 * N:]
        f = controller.dynamics.frames(th, dth, ph)
        J = controller.dynamics.jacobian(th, f)
        D, drift, _ = controller.drift_and_gain(t, th, dth, ph, J, f)
        return _guard(mode, D, drift, controller.D_s)

    for k in range(steps + 1):
        t = k * period
        th, dth, ph = s[:N], s[N:2 * N], s[2 * N:]
        try:
            out = controller(t, th, dth, ph)
            dphi, D, _ = controller.continuous_gripper_rates(t, th, dth, ph, mode, out.J)
        except ControllerSingularity as exc:
            status, message = "singular", str(exc)
            break
        out = dataclasses.replace(out, dphi=dphi, D=D, active=mode != "dead")
        log.append(t, th, dth, ph, out)
        if k == steps:
            break
        t_now, t_end = t, t + period
        switches = 0
        while t_now < t_end - 1e-12:
            run = integrate(rhs_for(mode), (t_now, t_end), s, settings)
            nfev += run.nfev
            if not run.ok:
                status, message = run.status, f"continuous run: {run.message}"
                break
            # a mode ends where its guard goes below zero (beyond rounding)
            g = [guard(tt, yy, mode) for tt, yy in zip(run.t[1:], run.y[1:])]
            hit = next((i for i, gi in enumerate(g) if gi < -GUARD_TOL), None)
            if hit is None:
                t_now, s = t_end, run.y[-1]
                continue
            a, b = run.t[hit], run.t[hit + 1]
            ga = guard(a, run(a), mode)
            t_sw = brentq(lambda tt: guard(tt, run(tt), mode), a, b, xtol=1e-12) \
                if ga > 0 else a
            s = run(t_sw)
            th, dth, ph = s[:N], s[N:2 * N], s[2 * N:]
            D, drift, _ = controller.drift_and_gain(t_sw, th, dth, ph)
            new = {"active": "sliding" if drift > 0 else "dead", "dead": "sliding",
                   "sliding": "dead"}[mode]
            events.append((float(t_sw), mode, new))
            mode, t_now = new, t_sw
            switches += 1
            if switches > MAX_SWITCHES:
                status, message = "chattering", (
                    f"more than {MAX_SWITCHES} mode switches in [{t:.3f}, {t_end:.3f}] s "
                    f"(last at t = {t_sw:.6f} s, D = {D:.4g}, Ḋ₀ = {drift:.3g}): the "
                    f"dead-zone rule does not settle here")
                break
        if status != "ok":
            break
        if not np.max(np.abs(s[N:2 * N])) < controller.max_speed:
            status, message = "diverged", (
                f"joint speed ‖θ̇‖∞ = {np.max(np.abs(s[N:2 * N])):.3g} rad/s exceeded "
                f"{controller.max_speed:g} at t = {t_end:.3f} s")
            break
    return log.result(status=status, message=message, hold="continuous", period=period,
                   settings=settings, nfev=nfev, events=tuple(events))
