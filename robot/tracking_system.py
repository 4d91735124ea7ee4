"""The arm as a system (3.1) of :mod:`theory`: x = θ, u = Q, y = p, l = 2.

θ̈ = −A⁻¹B + A⁻¹Q (4.1), so f̃ = −A⁻¹(θ)B(θ, θ̇), P = A⁻¹(θ), g = p(θ), J = ∂p/∂θ and
φ = h1 = J̇θ̇. With it the Theorem 3.1/3.2 machinery runs on the robot: the law (4.4)
without p̈* and the target p*(t) = p(θ̃(t) + Δ), Δ = (0, …, 0, π), that it never
catches (the error stays exactly 2l).
"""
from __future__ import annotations

import numpy as np

from theory.numeric import NumericSystem

from . import dynamics, kinematics
from .model import ArmModel

__all__ = ["arm_system"]


def arm_system(model: ArmModel) -> NumericSystem:
    """The arm as a :class:`theory.NumericSystem` (n = N joints, m = 3, l = 2)."""
    N = model.dof

    def drift(x_jet):
        th, dth = x_jet
        return -np.linalg.solve(dynamics.mass_matrix(model, th),
                                dynamics.bias_forces(model, th, dth))

    return NumericSystem(
        n=N, m=3, order=2, drift=drift,
        input_matrix=lambda th: np.linalg.inv(dynamics.mass_matrix(model, th)),
        output=lambda th: kinematics.gripper_root(model, th),
        jacobian=lambda th: kinematics.jacobian(model, th),
        output_drift=lambda x_jet: kinematics.h1(model, x_jet[0], x_jet[1]),
        name=model.name,
    )
