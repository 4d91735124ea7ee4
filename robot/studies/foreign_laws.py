"""Theorem 3.1 against a law of another library: Modern Robotics' ``ComputedTorque``.

Lynch & Park's computed-torque law (pip ``modern_robotics``, called through its own
function, not re-written) is, with e = θ_d − θ,

    τ = M(θ) (θ̈_d + K_p e + K_i ∫e + K_d ė) + h(θ, θ̇).

With ``ddthetalistd = 0`` and ``Ki = 0`` it uses the target θ_d only up to its first
derivative: a law of the form (3.2) for the arm seen in joint space (x = θ, y = θ, l = 2).
Theorem 3.1 then builds a target it never catches: the error stays at its start value
g(x0) − y0 for ever. Given the target's acceleration (``ddthetalistd`` = θ̈_d) the same
function is the Theorem 3.3 law for this output, and tracks that very target.

``Ki ≠ 0`` gives the law a state z = ∫e, which puts it outside the class (3.2): the
theorem does not apply as stated. Its construction extends, though: append the law's state
to the augmented ODE (3.5), ż = y − θ, and start on Γ with z(0) = 0
(:func:`mr_pid_theorem31`). The error then still never moves, while the integral grows
linearly and the target becomes a cubic in t whose acceleration grows without bound: with
e = y* − θ ≡ offset the law commands θ̈ = (K_p + K_i)·offset + K_i·offset·t (Modern
Robotics adds the current error to the integral it is given, K_i·(eint + e), a
discrete-time convention that adds K_i to K_p here). So the PID law too has a target it
never catches, but only an ever faster one: in linear-control terms the loop has a finite
jerk error constant, as the PD law has a finite acceleration error constant; on the PD law's
target (a parabola) the integral removes the error.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from theory import SolverSettings, untrackable_target
from theory.integrate import integrate
from theory.closed_loop import Confirmation, confirm_untrackable
from theory.counterexamples import UntrackableTarget
from theory.numeric import FeedbackLaw, NumericSystem

from ..backends import make_dynamics
from ..model import ArmModel
from .screw_form import screw_form
from ..tracking_system import LastState

__all__ = ["joint_space_system", "mr_computed_torque", "MRTheorem31", "mr_theorem31",
           "PIDTarget", "mr_pid_theorem31", "mr_pid_run"]


def joint_space_system(model: ArmModel, backend=None) -> NumericSystem:
    """The arm as a system (3.1) with the joint angles as output: x = θ, u = Q, y = θ, l = 2
    (f̃ = −A⁻¹B, P = A⁻¹, g = θ, J = 1, φ = 0).

    Parameters
    ----------
    model : ArmModel
        The arm.
    backend : str or Dynamics
        The backend of A and B (:func:`robot.backends.make_dynamics`).

    Returns
    -------
    NumericSystem
        n = m = N, l = 2.
    """
    last = LastState(make_dynamics(model, backend))    # one A, B per state, as arm_system
    N = model.dof

    def drift(x_jet):
        A, B = last.mass_and_bias(x_jet[0], x_jet[1])
        return -np.linalg.solve(A, B)

    return NumericSystem(
        n=N, m=N, order=2, drift=drift,
        input_matrix=lambda th: np.linalg.inv(last.mass_matrix(th)),
        output=lambda th: np.asarray(th, dtype=float).copy(),
        jacobian=lambda th: np.eye(N),
        output_drift=lambda x_jet: np.zeros(N),
        name=f"{model.name} (joint space)")


def mr_computed_torque(model: ArmModel, Kp=2.0, Kd=3.0, feedforward=False) -> FeedbackLaw:
    """Modern Robotics' ``ComputedTorque`` on ``model`` as a numeric law u(t, x_jet, y*_jet).

    Parameters
    ----------
    model : robot.model.ArmModel
    Kp, Kd : float
        The law's gains (Ki = 0); the error then obeys ë + K_d ė + K_p e = 0 when the
        feedforward is on, the paper's (λ1, μ1) = (3, 2) by default.
    feedforward : bool
        False: ``ddthetalistd = 0``, a law of the form (3.2) (target order 1). True:
        ``ddthetalistd`` = the target's acceleration (target order 2).

    Returns
    -------
    theory.numeric.FeedbackLaw
    """
    import modern_robotics as mr
    sf = screw_form(model)
    N = model.dof
    zero = np.zeros(N)

    def law(t, x_jet, y_star_jet):
        acc = y_star_jet[2] if feedforward else zero
        return np.asarray(mr.ComputedTorque(x_jet[0], x_jet[1], zero, sf.g, sf.Mlist, sf.Glist,
                                            sf.Slist, y_star_jet[0], y_star_jet[1], acc,
                                            Kp, 0.0, Kd), dtype=float)

    name = "Modern Robotics ComputedTorque" + (" with θ̈_d" if feedforward else ", θ̈_d = 0")
    return FeedbackLaw(law, 2 if feedforward else 1, name)


@dataclass(frozen=True)
class MRTheorem31:
    """The untrackable target of ``ComputedTorque`` without θ̈_d, and its confirmation."""

    counterexample: UntrackableTarget
    confirmation: Confirmation


def mr_theorem31(model: ArmModel, theta0, offset, t_final, Kp=2.0, Kd=3.0,
                 settings: SolverSettings | None = None,
                 confirm_settings: SolverSettings | None = None) -> MRTheorem31:
    """Build the Theorem 3.1 target for Modern Robotics' law and confirm it.

    Parameters
    ----------
    model : robot.model.ArmModel
        A small arm (each call of ``ComputedTorque`` costs about 1 ms for 2 joints, 9 ms
        for 6).
    theta0 : array (N,)
        The arm's start, at rest.
    offset : array (N,)
        y0 = θ0 + offset: the error g(x0) − y0 = −offset that the law never removes.
    t_final : float
        Horizon in seconds.
    Kp, Kd : float
        The law's gains.
    settings : theory.SolverSettings, optional
        For the construction (default DOP853, rtol = atol = 1e-10).
    confirm_settings : theory.SolverSettings, optional
        For the confirmation (default LSODA, rtol = atol = 1e-10: another family of
        methods, and three times faster here than Radau with its finite-difference
        Jacobians).

    Returns
    -------
    MRTheorem31
        The confirmation re-runs the law without θ̈_d against the built target in a
        separate solve, from the same and a perturbed start, and the law with θ̈_d,
        which tracks it.
    """
    system = joint_space_system(model)
    theta0 = np.asarray(theta0, dtype=float)
    x0 = np.vstack([theta0, np.zeros_like(theta0)])
    y0 = theta0 + np.asarray(offset, dtype=float)
    without = mr_computed_torque(model, Kp, Kd, feedforward=False)
    settings = settings or SolverSettings(method="DOP853", rtol=1e-10, atol=1e-10)
    cx = untrackable_target(system, without, x0, y0, t_final, settings=settings,
                            n_points=201)
    conf = confirm_untrackable(system, cx, without, mr_computed_torque(model, Kp, Kd, True),
                               settings=confirm_settings or SolverSettings(
                                   method="LSODA", rtol=1e-10, atol=1e-10))
    return MRTheorem31(cx, conf)


def _pid_acceleration(model, sf, dyn, th, dth, z, yd, dyd, Kp, Ki, Kd):
    """θ̈ of the arm under ComputedTorque with the integral state z (Ki ≠ 0)."""
    import modern_robotics as mr
    N = model.dof
    tau = mr.ComputedTorque(th, dth, z, sf.g, sf.Mlist, sf.Glist, sf.Slist, yd, dyd,
                            np.zeros(N), Kp, Ki, Kd)
    A, B = dyn.mass_and_bias(th, dth)
    return np.linalg.solve(A, np.asarray(tau, dtype=float) - B)


@dataclass(frozen=True)
class PIDTarget:
    """The extended Theorem 3.1 construction for the PID law (:func:`mr_pid_theorem31`):
    sample times, the arm's θ, the target y* and ÿ*, the integral z and the error θ − y*."""

    t: np.ndarray
    theta: np.ndarray
    target: np.ndarray
    target_acceleration: np.ndarray
    integral: np.ndarray
    error: np.ndarray
    status: str


def mr_pid_theorem31(model: ArmModel, theta0, offset, t_final, Kp=2.0, Ki=1.0, Kd=3.0,
                     settings: SolverSettings | None = None, n_points=201) -> PIDTarget:
    """The augmented ODE (3.5) with the PID law's state appended: (θ, θ̇, y, ẏ, z) with
    θ̈ = the closed loop, ÿ = θ̈ (the output is θ), ż = y − θ, from θ(0) = θ0 at rest,
    y(0) = θ0 + offset, ẏ(0) = 0 and z(0) = 0.

    Parameters
    ----------
    model : robot.model.ArmModel
    theta0, offset : array (N,)
    t_final : float
        Horizon in seconds.
    Kp, Ki, Kd : float
        The law's gains (Ki ≠ 0: the law has a state).
    settings : theory.SolverSettings, optional
        Default DOP853, rtol = atol = 1e-10.
    n_points : int
        Output samples.

    Returns
    -------
    PIDTarget
    """
    sf, dyn, N = screw_form(model), make_dynamics(model), model.dof

    def rhs(t, s):
        th, dth, y, dy, z = s[:N], s[N:2 * N], s[2 * N:3 * N], s[3 * N:4 * N], s[4 * N:]
        ddth = _pid_acceleration(model, sf, dyn, th, dth, z, y, dy, Kp, Ki, Kd)
        return np.concatenate([dth, ddth, dy, ddth, y - th])

    theta0 = np.asarray(theta0, dtype=float)
    s0 = np.concatenate([theta0, np.zeros(N), theta0 + np.asarray(offset, float), np.zeros(N),
                         np.zeros(N)])
    run = integrate(rhs, (0.0, t_final), s0, settings or SolverSettings(
        method="DOP853", rtol=1e-10, atol=1e-10))
    t = np.linspace(0.0, run.t_stop, n_points)
    S = run(t).T
    acc = np.array([rhs(ti, si)[N:2 * N] for ti, si in zip(t, S)])
    return PIDTarget(t, S[:, :N], S[:, 2 * N:3 * N], acc, S[:, 4 * N:],
                     S[:, :N] - S[:, 2 * N:3 * N], run.status)


def mr_pid_run(model: ArmModel, target, theta0, t_final, Kp=2.0, Ki=1.0, Kd=3.0,
               settings: SolverSettings | None = None, n_points=201):
    """The PID law driven by a given target ``target(t) -> (y*, ẏ*)`` from θ0 at rest, z = 0
    (Radau by default, a solve separate from any construction).

    Parameters
    ----------
    model : ArmModel
        The arm (in joint space, y = θ).
    target : callable
        ``target(t) -> (y*, ẏ*)``, two arrays (N,).
    theta0 : array (N,)
        The initial joint angles (the arm starts at rest).
    t_final : float
        Horizon in seconds.
    Kp, Ki, Kd : float
        The gains passed to Modern Robotics' ``ComputedTorque``.
    settings : SolverSettings, optional
        The solver (default Radau, rtol = atol = 1e-10).
    n_points : int
        Number of logged time points.

    Returns
    -------
    (t, error) : arrays (n_points,), (n_points, N)
        error = θ − y*.
    """
    sf, dyn, N = screw_form(model), make_dynamics(model), model.dof

    def rhs(t, s):
        th, dth, z = s[:N], s[N:2 * N], s[2 * N:]
        yd, dyd = target(t)
        ddth = _pid_acceleration(model, sf, dyn, th, dth, z, yd, dyd, Kp, Ki, Kd)
        return np.concatenate([dth, ddth, yd - th])

    s0 = np.concatenate([np.asarray(theta0, float), np.zeros(2 * N)])
    run = integrate(rhs, (0.0, t_final), s0, settings or SolverSettings(
        method="Radau", rtol=1e-10, atol=1e-10))
    t = np.linspace(0.0, run.t_stop, n_points)
    th = run(t).T[:, :N]
    return t, th - np.array([target(ti)[0] for ti in t])

