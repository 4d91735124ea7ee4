"""Pre-flight checks of a run: the initial state, the horizon, the target against the reach.

:func:`robot.simulate.simulate` and :func:`robot.continuous.simulate_continuous` call
:func:`check_run` before the first sample, so that a run that cannot mean anything is
refused with an error that names the argument, and :func:`preflight` gathers the same
checks, and the stability of the sampled error dynamics, into a report a user can read
before a long run.

The reach is a certificate, not an estimate: with o₁ the origin of the first joint
(fixed in the base), every point of the arm satisfies ‖p − o₁‖ ≤ R = Σ_{i≥2} ‖xyz_i‖ +
‖tool_xyz‖ (each joint only rotates the offsets after it), so a target farther than R
from o₁ is out of reach of every posture. A target inside the ball may still be out of
reach (a shoulder offset, joint limits); the run's singularity stop then speaks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from theory.error_dynamics import ErrorDynamics

from .sampling import ControllerWrapper, SampledLaw, WrappedLaw
from .model import ArmModel
from .paper import PERIOD, PHI0, T_FINAL, THETA0

__all__ = ["TargetUnreachable", "StopOutOfReach", "reach_ball", "whole_periods", "check_run",
           "preflight", "Preflight", "Check", "REACH_MODES"]

#: what to do when the target leaves the reach: refuse before the run, stop the run there,
#: or do not check
REACH_MODES = ("refuse", "stop", "off")


def reach_ball(model: ArmModel) -> tuple[np.ndarray, float]:
    """(o₁, R): the ball around the first joint's origin that holds every reachable p.

    Parameters
    ----------
    model : ArmModel
        The arm.

    Returns
    -------
    (ndarray (3,), float)
        The centre o₁ and the radius R.
    """
    centre = np.asarray(model.joints[0].xyz, dtype=float)
    radius = sum(float(np.linalg.norm(j.xyz)) for j in model.joints[1:])
    return centre, radius + float(np.linalg.norm(model.tool_xyz))


def _vector(name, value, size, what):
    arr = np.asarray(value, dtype=float) if value is not None else np.zeros(size)
    if arr.shape != (size,):
        raise ValueError(f"{name} must be {size} {what}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = [i for i, v in enumerate(arr) if not np.isfinite(v)]
        raise ValueError(f"{name} is non-finite at entries {bad}: {arr.tolist()}")
    return arr


def check_state(model: ArmModel, theta0, dtheta0=None, phi0=None):
    """θ0, θ̇0 (default 0) and φ0 (default 0) as finite arrays of the model's sizes.

    Parameters
    ----------
    model : ArmModel
        The arm (its number of joints and gripper joints).
    theta0 : array (N,)
        Joint angles.
    dtheta0 : array (N,), optional
        Joint rates.
    phi0 : array (3,), optional
        Gripper angles.

    Returns
    -------
    (theta0, dtheta0, phi0)
        Float arrays; an error names the argument and the entries at fault.
    """
    return (_vector("theta0", theta0, model.dof, "arm joint angles (rad)"),
            _vector("dtheta0", dtheta0, model.dof, "arm joint speeds (rad/s)"),
            _vector("phi0", phi0, model.gripper_dof, "gripper angles (rad)"))


def check_seconds(name, value) -> float:
    """``value`` as a positive finite number of seconds, or a ValueError naming ``name``.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    value : float
        The value to check.

    Returns
    -------
    float
    """
    if not (isinstance(value, (int, float, np.floating)) and not isinstance(value, bool)
            and np.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a positive number of seconds, got {value!r}")
    return float(value)


def check_horizon(t_final, period) -> int:
    """The number of periods in the horizon; refuses a horizon that is not a whole number
    of periods (the run would end elsewhere than asked).

    Parameters
    ----------
    t_final : float
        The horizon (s).
    period : float
        The sampling period (s).

    Returns
    -------
    int
        The number of periods.
    """
    check_seconds("t_final", t_final)
    check_seconds("period", period)
    steps = int(round(t_final / period))
    if steps < 1 or abs(steps * period - t_final) > 1e-9 * max(1.0, t_final):
        below = max(1, int(np.floor(t_final / period + 1e-9)))
        raise ValueError(
            f"t_final = {t_final} s is not a whole number of periods T = {period} s; the "
            f"samples are t_k = kT, so the run would end at {below * period:.6g} s: pass "
            f"t_final = {below * period:.6g} or {(below + 1) * period:.6g}")
    return steps


def whole_periods(t_final, period) -> float:
    """The last sample time kT ≤ ``t_final``: the horizon a sweep over T can honour
    (simulate refuses a horizon that is not a whole number of periods).

    Parameters
    ----------
    t_final : float
        The horizon asked for (s).
    period : float
        The sampling period (s).

    Returns
    -------
    float

    Examples
    --------
    >>> whole_periods(1.0, 0.4)          # two whole periods of 0.4 s fit in 1 s
    0.8
    >>> whole_periods(10.0, 0.05)
    10.0
    """
    check_seconds("period", period)
    k = int(np.floor(t_final / period + 1e-9))
    if k < 1:
        raise ValueError(f"t_final = {t_final} s is shorter than one period T = {period} s")
    return k * period


def target_distance(model: ArmModel, target, times) -> np.ndarray:
    """‖p*(t) − o₁‖ at ``times`` (o₁ the first joint's origin; a target with a
    ``positions(times)`` method gives them at once).

    Parameters
    ----------
    model : ArmModel
        The arm.
    target : Target
        The target (its ``jet``).
    times : array
        Times (s).

    Returns
    -------
    ndarray
        One distance per time.
    """
    centre, _ = reach_ball(model)
    if hasattr(target, "positions"):            # all times at once (robot.targets)
        d = np.linalg.norm(target.positions(times) - centre, axis=1)
    else:
        d = np.array([np.linalg.norm(np.asarray(target.jet(t)[0]) - centre) for t in times])
    if not np.all(np.isfinite(d)):
        i = int(np.argmax(~np.isfinite(d)))
        raise ValueError(f"target: p*(t) is non-finite at t = {times[i]:.6g} s")
    return d


def check_run(controller, t_final, period, theta0, dtheta0=None, phi0=None, reach="refuse"):
    """The checks every run makes before its first sample; returns (steps, θ0, θ̇0, φ0).

    Parameters
    ----------
    controller : VelocityAccelerationController
        The paper's controller (its model, gains and target).
    t_final : float
        Horizon in seconds.
    period : float
        The sampling period (s).
    theta0 : array (N,)
        Initial joint angles.
    dtheta0 : array (N,), optional
        Initial joint rates (default 0).
    phi0 : array (3,), optional
        Initial gripper angles (default 0).
    reach : {"refuse", "stop"}
        Refuse a target that leaves the reach, or let the run stop there.

    Returns
    -------
    tuple
        ``(steps, theta0, dtheta0, phi0)``: the number of periods and the checked
        state.
    """
    if reach not in REACH_MODES:
        raise ValueError(f"reach must be one of {REACH_MODES}, got {reach!r}")
    model = controller.model
    steps = check_horizon(t_final, period)
    state = check_state(model, theta0, dtheta0, phi0)
    if reach == "refuse":
        _, radius = reach_ball(model)
        times = np.linspace(0.0, t_final, 4 * steps + 1)
        d = target_distance(model, controller.target, times)
        if d.max() > radius:
            i, j = int(np.argmax(d > radius)), int(np.argmax(d))
            raise ValueError(
                f"target: p*(t) leaves the arm's reach at t = {times[i]:.4g} s, "
                f"{d[i]:.4g} m from the first joint's origin (farthest {d[j]:.4g} m at "
                f"t = {times[j]:.4g} s); the reach of {model.name!r} is {radius:.4g} m (the "
                f"sum of its link offsets), so no posture reaches it there. Move or scale the "
                f"target, or pass reach='stop' to run until it leaves the reach")
    return (steps,) + state


def unreachable_message(model, t, p_star) -> str | None:
    """The stop message when p*(t) is out of reach, else None (reach='stop').

    Parameters
    ----------
    model : ArmModel
        The arm.
    t : float
        The time (s).
    p_star : array (3,)
        The target's position at ``t``.

    Returns
    -------
    str or None
    """
    centre, radius = reach_ball(model)
    dist = float(np.linalg.norm(np.asarray(p_star) - centre))
    if dist <= radius:
        return None
    return (f"the target left the reach at t = {t:.4g} s: p* = {np.round(p_star, 4).tolist()} "
            f"is {dist:.4g} m from the first joint's origin, the reach is {radius:.4g} m")


class TargetUnreachable(ValueError):
    """The target left the arm's reach during a run (the run stops as ``unreachable``)."""


class StopOutOfReach(ControllerWrapper):
    """The controller with the reach policy "stop": instead of refusing a target that leaves
    the reach before the run (:func:`check_run`), the run goes on until the first sample
    at which p* is out of reach (:func:`unreachable_message`) and stops there with status
    ``unreachable``. A p*(0) already out of reach is refused (nothing to simulate).

    Parameters
    ----------
    controller : VelocityAccelerationController or ControllerWrapper
        The wrapped controller.
    """

    reach = "stop"

    def sampled(self, period) -> SampledLaw:      # the wrapped law, checked at every sample
        return _ReachChecked(self.controller.sampled(period), self.model, self.target)


class _ReachChecked(WrappedLaw):
    def __init__(self, inner, model, target):
        super().__init__(inner)
        self.model, self.target = model, target

    def __call__(self, k, t, theta, dtheta, phi):
        far = unreachable_message(self.model, t, self.target.jet(t)[0])
        if far and k == 0:
            raise ValueError(f"target: {far}; a run with reach='stop' needs p*(0) "
                             f"within reach (nothing was simulated)")
        if far:
            raise TargetUnreachable(far)
        return self.inner(k, t, theta, dtheta, phi)


@dataclass(frozen=True)
class Check:
    name: str
    ok: bool
    message: str


@dataclass(frozen=True)
class Preflight:
    """The checks of one planned run; ``ok`` when all pass. ``str()`` is a readable list."""

    checks: tuple

    @property
    def ok(self) -> bool:
        return all(c.ok for c in self.checks)

    def __getitem__(self, name) -> Check:
        return next(c for c in self.checks if c.name == name)

    def __str__(self):
        return "\n".join(f"[{'ok' if c.ok else '!!'}] {c.name}: {c.message}"
                         for c in self.checks)


def preflight(controller, t_final=T_FINAL, period=PERIOD, theta0=None, dtheta0=None, phi0=None,
              hold="torque") -> Preflight:
    """Every pre-flight check of a planned run, as a report (nothing is raised).

    Checks: the initial state, the horizon, the target's path against the reach, and the
    sampled error dynamics of (4.4) under an exact θ̈ hold (the idealised loop of
    :class:`theory.ErrorDynamics`): a period beyond its critical value makes even that
    loop unstable.

    Parameters
    ----------
    controller : VelocityAccelerationController
        The paper's controller (its model, gains and target).
    t_final : float
        Horizon in seconds.
    period : float
        The sampling period (s).
    theta0 : array (N,), optional
        Initial joint angles (default the paper's).
    dtheta0 : array (N,), optional
        Initial joint rates.
    phi0 : array (3,), optional
        Initial gripper angles.
    hold : {"torque", "acceleration"}
        The hold of the planned run.

    Returns
    -------
    Preflight
        One :class:`Check` per check (``ok`` and a message); ``str()`` is a readable
        report.
    """
    model = controller.model
    theta0 = THETA0 if theta0 is None else theta0
    phi0 = PHI0 if phi0 is None and model.gripper_dof == 3 else phi0
    checks = []

    def attempt(name, func, ok_message):
        try:
            value = func()
        except ValueError as exc:
            checks.append(Check(name, False, str(exc)))
            return None
        checks.append(Check(name, True, ok_message(value)))
        return value

    attempt("initial state", lambda: check_state(model, theta0, dtheta0, phi0),
            lambda _: f"θ0, θ̇0, φ0 finite, sizes {model.dof} and {model.gripper_dof}")
    steps = attempt("horizon", lambda: check_horizon(t_final, period),
                    lambda n: f"{n} periods of {period} s")
    if steps:
        _, radius = reach_ball(model)
        times = np.linspace(0.0, t_final, 4 * steps + 1)
        d = target_distance(model, controller.target, times)
        j = int(np.argmax(d))
        checks.append(Check("reach", d[j] <= radius,
                            f"largest ‖p* − o₁‖ = {d[j]:.4g} m (t = {times[j]:.4g} s), reach "
                            f"{radius:.4g} m"))
    if hold != "continuous" and steps:
        ed = ErrorDynamics((controller.lam1, controller.mu1))
        rho, T_c = ed.spectral_radius(period), ed.critical_sampling_period()
        checks.append(Check("sampled error dynamics", rho < 1,
                            f"spectral radius {rho:.4g} at T = {period} s (critical T = "
                            f"{T_c:.4g} s for gains ({controller.lam1}, {controller.mu1}))"))
    return Preflight(tuple(checks))
