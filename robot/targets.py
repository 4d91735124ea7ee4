"""Targets p*(t): objects that give p*, ṗ*, p̈* at time t."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["CircleTarget", "PAPER_CIRCLE"]


@dataclass(frozen=True)
class CircleTarget:
    """The paper's target (Section 5): x = R sin(ωt), y = R cos(ωt), z = h.

    ``jet(t)`` returns the (3, 3) array (p*, ṗ*, p̈*).
    """

    radius: float = 4.0
    omega: float = np.pi / 2
    height: float = 4.0

    def jet(self, t) -> np.ndarray:
        R, w = self.radius, self.omega
        s, c = np.sin(w * t), np.cos(w * t)
        return np.array([[R * s, R * c, self.height],
                         [R * w * c, -R * w * s, 0.0],
                         [-R * w * w * s, -R * w * w * c, 0.0]])

    def __call__(self, t):
        return self.jet(t)


PAPER_CIRCLE = CircleTarget()
