"""The arm as a system (3.1) of :mod:`theory`: x = θ, u = Q, y = p, l = 2.

θ̈ = −A⁻¹B + A⁻¹Q (4.1), so f̃ = −A⁻¹(θ)B(θ, θ̇), P = A⁻¹(θ), g = p(θ), J = ∂p/∂θ and
φ = h1 = J̇θ̇. With it the Theorem 3.1/3.2 machinery runs on the robot: the law (4.4)
without p̈* and the target p*(t) = p(θ̃(t) + Δ), Δ = (0, …, 0, π), that it never
catches (the error stays exactly 2l). A and B come from the generated code of
:mod:`robot.codegen` (the same numbers as :mod:`robot.dynamics`, seven times faster).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from theory import SolverSettings, numeric_tracking_law, workspace_untrackable_target
from theory.closed_loop import Confirmation, confirm_untrackable
from theory.counterexamples import WorkspaceUntrackableTarget
from theory.numeric import NumericSystem

from .backends import make_dynamics
from .model import THETA0, ArmModel

__all__ = ["arm_system", "theorem32_demo", "Theorem32Demo"]


def arm_system(model: ArmModel, dynamics="generated") -> NumericSystem:
    """The arm as a :class:`theory.NumericSystem` (n = N joints, m = 3, l = 2), with A and B
    from ``dynamics`` (a backend name or a :class:`~robot.backends.Dynamics`)."""
    gen = make_dynamics(model, dynamics)

    def drift(x_jet):
        A, B = gen.mass_and_bias(x_jet[0], x_jet[1])
        return -np.linalg.solve(A, B)

    return NumericSystem(
        n=model.dof, m=3, order=2, drift=drift,
        input_matrix=lambda th: np.linalg.inv(gen.mass_matrix(th)),
        output=lambda th: gen.frames(th).p,
        jacobian=lambda th: gen.jacobian(th, gen.frames(th)),
        output_drift=lambda x_jet: gen.h1(x_jet[0], x_jet[1], gen.frames(x_jet[0], x_jet[1])),
        name=model.name,
    )


@dataclass(frozen=True)
class Theorem32Demo:
    """The robot's Theorem 3.2 demo: the target run, its separate confirmation, and a = 2l."""

    counterexample: WorkspaceUntrackableTarget
    confirmation: Confirmation
    bound: float


def theorem32_demo(model: ArmModel, t_final, gains=(3.0, 2.0), theta0=THETA0) -> Theorem32Demo:
    """The law (4.4) without p̈* against p*(t) = p(θ̃(t) + Δ), Δ = (0, …, 0, π), and the
    full law on the same target (a separate Radau solve)."""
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
