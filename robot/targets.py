"""Targets p*(t): objects that give p*, ṗ*, p̈* at time t."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .paper import CIRCLE

__all__ = ["CircleTarget", "PAPER_CIRCLE"]


@dataclass(frozen=True)
class CircleTarget:
    """The paper's target (Section 5): x = R sin(ωt), y = R cos(ωt), z = h.

    ``centre`` (c_x, c_y) and ``phase`` β place it elsewhere (defaults: the paper's):
    x = c_x + R sin(ωt − β), y = c_y + R cos(ωt − β). ``jet(t)`` returns the (3, 3) array
    (p*, ṗ*, p̈*).
    """

    radius: float = 4.0
    omega: float = np.pi / 2
    height: float = 4.0
    centre: tuple = (0.0, 0.0)
    phase: float = 0.0

    def __post_init__(self):
        for name in ("radius", "omega", "height", "phase"):
            if not np.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be a finite number, got {getattr(self, name)!r}")
        if np.shape(self.centre) != (2,) or not np.all(np.isfinite(self.centre)):
            raise ValueError(f"centre must be two finite numbers (c_x, c_y), got "
                             f"{self.centre!r}")

    def jet(self, t) -> np.ndarray:
        """p*, ṗ* and p̈* at ``t``: the point on the horizontal circle and its derivatives.

        Parameters
        ----------
        t : float
            The time (s).

        Returns
        -------
        ndarray (3, 3)
            Rows p*, ṗ*, p̈*.

        Examples
        --------
        The paper's circle (R = 4 m, ω = π/2 rad/s): at t = 0 the speed is Rω and the
        acceleration Rω², towards the centre:

        >>> import numpy as np
        >>> p, dp, ddp = CircleTarget().jet(0.0)
        >>> p
        array([0., 4., 4.])
        >>> bool(np.isclose(np.linalg.norm(dp), 4 * np.pi / 2))
        True
        >>> bool(np.allclose(ddp, -(np.pi / 2) ** 2 * (p - [0, 0, 4])))
        True
        """
        R, w = self.radius, self.omega
        s, c = np.sin(w * t - self.phase), np.cos(w * t - self.phase)
        cx, cy = self.centre
        return np.array([[cx + R * s, cy + R * c, self.height],
                         [R * w * c, -R * w * s, 0.0],
                         [-R * w * w * s, -R * w * w * c, 0.0]])

    def positions(self, times) -> np.ndarray:
        """p* at each of ``times`` at once (what a reach check over a run reads).

        Parameters
        ----------
        times : array (K,)
            Times (s).

        Returns
        -------
        ndarray (K, 3)
        """
        a = self.omega * np.asarray(times, dtype=float) - self.phase
        cx, cy = self.centre
        return np.stack([cx + self.radius * np.sin(a), cy + self.radius * np.cos(a),
                         np.full_like(a, self.height)], axis=1)

    def __call__(self, t):
        return self.jet(t)


#: the target of Section 5 (:data:`robot.paper.CIRCLE`)
PAPER_CIRCLE = CircleTarget(**CIRCLE)
