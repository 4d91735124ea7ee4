"""The arm as a system (3.1) of :mod:`theory`: x = θ, u = Q, y = p, l = 2.

θ̈ = −A⁻¹B + A⁻¹Q (4.1), so f̃ = −A⁻¹(θ)B(θ, θ̇), P = A⁻¹(θ), g = p(θ), J = ∂p/∂θ and
φ = h1 = J̇θ̇. With it the Theorem 3.1/3.2 machinery runs on the robot: the law (4.4)
without p̈* and the target p*(t) = p(θ̃(t) + Δ), Δ = (0, …, 0, π), that it never
catches (the error stays exactly 2l). A and B come from the generated code of
:mod:`robot.codegen` (the same numbers as :mod:`robot.dynamics`, seven times faster).
"""
from __future__ import annotations

import numpy as np

from theory.numeric import NumericSystem

from . import kinematics
from .codegen import compiled_dynamics
from .model import ArmModel

__all__ = ["arm_system"]


def arm_system(model: ArmModel) -> NumericSystem:
    """The arm as a :class:`theory.NumericSystem` (n = N joints, m = 3, l = 2)."""
    N = model.dof
    gen = compiled_dynamics(model)

    def drift(x_jet):
        A, B = gen.mass_and_bias(x_jet[0], x_jet[1])
        return -np.linalg.solve(A, B)

    return NumericSystem(
        n=N, m=3, order=2, drift=drift,
        input_matrix=lambda th: np.linalg.inv(gen.mass_matrix(th)),
        output=lambda th: kinematics.gripper_root(model, th),
        jacobian=lambda th: kinematics.jacobian(model, th),
        output_drift=lambda x_jet: kinematics.h1(model, x_jet[0], x_jet[1]),
        name=model.name,
    )
