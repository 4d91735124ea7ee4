"""The arm as a system (3.1) of :mod:`theory`: x = θ, u = Q, y = p, l = 2.

θ̈ = −A⁻¹B + A⁻¹Q (4.1), so f̃ = −A⁻¹(θ)B(θ, θ̇), P = A⁻¹(θ), g = p(θ), J = ∂p/∂θ and
φ = h1 = J̇θ̇. With it the Theorem 3.1/3.2 machinery runs on the robot: the law (4.4)
without p̈* and the target p*(t) = p(θ̃(t) + Δ), Δ = (0, …, 0, π), that it never
catches (the error stays exactly 2l). A and B come from the generated code of
:mod:`robot.codegen` (the same numbers as :mod:`robot.dynamics`, seven times faster).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import sympy as sp

from theory import (SolverSettings, TrackingSystem, jet_symbols, numeric_tracking_law,
                    workspace_untrackable_target)
from theory.closed_loop import Confirmation, confirm_untrackable
from theory.counterexamples import WorkspaceUntrackableTarget
from theory.numeric import NumericSystem

from .backends import make_dynamics
from .codegen import derive_dynamics, derive_kinematics, kinematics_layout
from .model import ArmModel
from .paper import THETA0

__all__ = ["LastState", "arm_system", "symbolic_arm_system", "sub_arm", "theorem32_demo",
           "Theorem32Demo"]


class LastState:
    """The last state's frames and A, B of a :class:`~robot.backends.Dynamics`: the
    NumericSystem interface asks for p, J, h1, f̃ and P of one state in separate calls, and
    each would redo the same forward pass.

    Parameters
    ----------
    dyn : Dynamics
        Where the frames and A, B come from.
    """

    def __init__(self, dyn):
        self.dyn, self.key_f, self.key_ab = dyn, None, None

    def frames(self, th, dth=None):
        """The frames at θ = ``th`` (θ̇ = ``dth``), from the last call if the same.

        Parameters
        ----------
        th, dth : array (N,)
            θ and, optionally, θ̇.

        Returns
        -------
        robot.kinematics.Frames
        """
        key = (np.asarray(th, float).tobytes(),
               None if dth is None else np.asarray(dth, float).tobytes())
        if self.key_f is None or key[0] != self.key_f[0] or (
                key[1] is not None and key[1] != self.key_f[1]):
            self.f, self.key_f = self.dyn.frames(th, dth), key
        return self.f

    def mass_and_bias(self, th, dth):
        """A and B at (θ, θ̇) = (``th``, ``dth``), from the last call if the same.

        Parameters
        ----------
        th, dth : array (N,)
            θ and θ̇.

        Returns
        -------
        (ndarray (N, N), ndarray (N,))
        """
        key = (np.asarray(th, float).tobytes(), np.asarray(dth, float).tobytes())
        if key != self.key_ab:
            self.ab, self.key_ab = self.dyn.mass_and_bias(th, dth), key
        return self.ab

    def mass_matrix(self, th):
        """A at θ = ``th`` (the last A if the last state had this θ).

        Parameters
        ----------
        th : array (N,)
            θ.

        Returns
        -------
        ndarray (N, N)
        """
        if self.key_ab is not None and np.asarray(th, float).tobytes() == self.key_ab[0]:
            return self.ab[0]
        return self.dyn.mass_matrix(th)


def arm_system(model: ArmModel, backend=None) -> NumericSystem:
    """The arm as a :class:`theory.NumericSystem` (n = N joints, m = 3, l = 2), with A, B and
    the kinematics from ``backend`` (a backend name or a :class:`~robot.backends.Dynamics`);
    one forward pass and one A, B per state however many of its terms are asked for.

    Parameters
    ----------
    model : ArmModel
        The arm.
    backend : str or Dynamics
        The backend (:func:`robot.backends.make_dynamics`).

    Returns
    -------
    NumericSystem
    """
    gen = make_dynamics(model, backend)
    last = LastState(gen)

    def drift(x_jet):
        A, B = last.mass_and_bias(x_jet[0], x_jet[1])
        return -np.linalg.solve(A, B)

    return NumericSystem(
        n=model.dof, m=3, order=2, drift=drift,
        input_matrix=lambda th: np.linalg.inv(last.mass_matrix(th)),
        output=lambda th: last.frames(th).p,
        jacobian=lambda th: gen.jacobian(th, last.frames(th)),
        output_drift=lambda x_jet: gen.h1(x_jet[0], x_jet[1], last.frames(x_jet[0], x_jet[1])),
        name=model.name,
    )


def sub_arm(model: ArmModel, joints: int) -> ArmModel:
    """The first ``joints`` joints of an arm and the links they move, with p at the origin of
    the next joint (the wrist, for the paper's arm cut after joint 3); no gripper.

    Parameters
    ----------
    model : ArmModel
    joints : int
        How many joints to keep, 1 … ``model.dof``.

    Returns
    -------
    ArmModel
    """
    if not isinstance(joints, int) or not 1 <= joints <= model.dof:
        raise ValueError(f"joints must be an integer in 1 … {model.dof}, got {joints!r}")
    tool = model.joints[joints].xyz if joints < model.dof else model.tool_xyz
    return replace(model, joints=model.joints[:joints], links=model.links[:joints],
                   tool_xyz=tuple(float(v) for v in tool), gripper_joints=(),
                   name=f"{model.name}, joints 1–{joints}")


def symbolic_arm_system(model: ArmModel) -> TrackingSystem:
    """The arm as a symbolic system (3.1) in its form (4.1): A(θ)θ̈ + B(θ, θ̇) = Q, y = p(θ).

    A, B and p are the generated programs of :mod:`robot.codegen` (composite rigid bodies,
    Newton–Euler, the forward pass), run on symbols, each line expanded, with the model's
    numbers read as exact decimals (the shortest repr of each float) and s_i, c_i replaced
    by sin θ_i, cos θ_i: rigid links with their full inertias, not point masses. The
    fraction-free check of Theorem 3.3 then runs on the arm itself
    (``symbolic_arm_system(sub_arm(paper_robot(), 3)).verify_tracking_law((3, 2))``).

    Parameters
    ----------
    model : ArmModel
        With at least three joints (y = p has three entries and needs m ≤ n).

    Returns
    -------
    theory.TrackingSystem
        States named after the joints, built by :meth:`TrackingSystem.from_dynamics`.
    """
    prog, s, c, dq, A, B = derive_dynamics(model)
    kprog, ks, kc, kdq, outs = derive_kinematics(model)
    names = [jt.name for jt in model.joints]
    theta, dtheta = jet_symbols(names, 1)

    def run(program, s, c, dq, wanted):
        values = {**{si: sp.sin(t) for si, t in zip(s, theta)},
                  **{ci: sp.cos(t) for ci, t in zip(c, theta)}, **dict(zip(dq, dtheta))}
        for sym, expr in program.lines:
            expr = expr.xreplace({f: sp.Rational(repr(float(f))) for f in expr.atoms(sp.Float)})
            values[sym] = sp.expand(expr.xreplace(values))
        return [sp.sympify(w).xreplace(values) for w in wanted]

    N = model.dof
    A = sp.Matrix(N, N, run(prog, s, c, dq, [x for row in A for x in row]))
    B = run(prog, s, c, dq, B)
    p = run(kprog, ks, kc, kdq, outs[kinematics_layout(N, model.gripper_dof)["p"]])
    return TrackingSystem.from_dynamics(names, A, B, p, order=2, name=model.name)


@dataclass(frozen=True)
class Theorem32Demo:
    """The robot's Theorem 3.2 demo: the target run, its separate confirmation, and a = 2l."""

    counterexample: WorkspaceUntrackableTarget
    confirmation: Confirmation
    bound: float


def theorem32_demo(model: ArmModel, t_final, gains=(3.0, 2.0), theta0=THETA0) -> Theorem32Demo:
    """The law (4.4) without p̈* against p*(t) = p(θ̃(t) + Δ), Δ = (0, …, 0, π), and the
    full law on the same target (a separate Radau solve).

    Parameters
    ----------
    model : ArmModel
        The arm; its last link gives a = 2l.
    t_final : float
        Horizon in seconds.
    gains : (float, float)
        λ1, μ1 of (4.4).
    theta0 : array (N,)
        The arm's initial joint angles θ0 (default the paper's scenario's).

    Returns
    -------
    Theorem32Demo
        The counter-example (its infimum of ‖p* − p‖), its separate confirmation
        with the full law on the same target, and the bound a = 2l.
    """
    ns = arm_system(model)
    delta = np.zeros(model.dof)
    delta[-1] = np.pi
    law = numeric_tracking_law(ns, gains, feedforward=False)
    st = SolverSettings(rtol=1e-10, atol=1e-10)
    bound = model.workspace_bound(delta)
    cx = workspace_untrackable_target(ns, law, delta, np.vstack([theta0, np.zeros(model.dof)]),
                                      t_final, known_bound=bound, settings=st,
                                      n_points=int(20 * t_final) + 1)
    cf = confirm_untrackable(ns, cx, law, numeric_tracking_law(ns, gains), settings=st)
    return Theorem32Demo(cx, cf, bound)
