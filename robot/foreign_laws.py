"""Theorem 3.1 against a law of another library: Modern Robotics' ``ComputedTorque``.

Lynch & Park's computed-torque law (pip ``modern_robotics``, called through its own
function, not re-written) is, with e = θ_d − θ,

    τ = M(θ) (θ̈_d + K_p e + K_i ∫e + K_d ė) + h(θ, θ̇).

With ``ddthetalistd = 0`` and ``Ki = 0`` it uses the target θ_d only up to its first
derivative: a law of the form (3.2) for the arm seen in joint space (x = θ, y = θ, l = 2).
Theorem 3.1 then builds a target it never catches: the error stays at its start value
g(x0) − y0 for ever. Given the target's acceleration (``ddthetalistd`` = θ̈_d) the same
function is the Theorem 3.3 law for this output, and tracks that very target.

``Ki ≠ 0`` gives the law a state (the integral), which puts it outside the class (3.2);
that case is not handled here.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from theory import SolverSettings, untrackable_target
from theory.closed_loop import Confirmation, confirm_untrackable
from theory.counterexamples import UntrackableTarget
from theory.numeric import FeedbackLaw, NumericSystem

from .backends import make_dynamics
from .model import ArmModel
from .screw_form import screw_form

__all__ = ["joint_space_system", "mr_computed_torque", "MRTheorem31", "mr_theorem31"]


def joint_space_system(model: ArmModel, dynamics="generated") -> NumericSystem:
    """The arm as a system (3.1) with the joint angles as output: x = θ, u = Q, y = θ, l = 2
    (f̃ = −A⁻¹B, P = A⁻¹, g = θ, J = 1, φ = 0)."""
    dyn = make_dynamics(model, dynamics)
    N = model.dof

    def drift(x_jet):
        A, B = dyn.mass_and_bias(x_jet[0], x_jet[1])
        return -np.linalg.solve(A, B)

    return NumericSystem(
        n=N, m=N, order=2, drift=drift,
        input_matrix=lambda th: np.linalg.inv(dyn.mass_matrix(th)),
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
                 settings: SolverSettings | None = None) -> MRTheorem31:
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

    Returns
    -------
    MRTheorem31
        The confirmation re-runs the law without θ̈_d against the built target in a
        separate Radau solve, from the same and a perturbed start, and the law with
        θ̈_d, which tracks it.
    """
    system = joint_space_system(model)
    theta0 = np.asarray(theta0, dtype=float)
    x0 = np.vstack([theta0, np.zeros_like(theta0)])
    y0 = theta0 + np.asarray(offset, dtype=float)
    without = mr_computed_torque(model, Kp, Kd, feedforward=False)
    settings = settings or SolverSettings(method="DOP853", rtol=1e-10, atol=1e-10)
    cx = untrackable_target(system, without, x0, y0, t_final, settings=settings,
                            n_points=201)
    conf = confirm_untrackable(system, cx, without, mr_computed_torque(model, Kp, Kd, True))
    return MRTheorem31(cx, conf)
