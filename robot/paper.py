"""The numbers of the paper's example (Section 5), written once.

Everything here is printed in the paper except where a comment says otherwise:

* the initial state θ(0) = (0, 0, π/4, π/4, π/4, π/2), φ(0) = 0, all rates zero;
* the gains λ1 = 3, μ1 = 2 of (4.4) and λ2 = 2 of (4.7);
* the dead zone D_s = 0.0018 of (4.9);
* the sampling period T = 0.05 s;
* the target x = 4 sin(πt/2), y = 4 cos(πt/2), z = 4 (:data:`robot.targets.PAPER_CIRCLE`
  is built from :data:`CIRCLE`);
* the claims of Figs. 2 and 3: p approaches p*, and d_a < 0.1 for t > 2.5 s (the bound on
  ‖p* − p‖ is the package's: the paper gives none).

The horizon of 10 s and the hold names below are the package's (the paper shows its
figures to 10 s and says nothing of what is held between samples).
"""
from __future__ import annotations

import numpy as np

__all__ = ["THETA0", "PHI0", "LAM1", "MU1", "LAM2", "D_S", "PERIOD", "T_FINAL", "CIRCLE",
           "CLAIM_TIME", "CLAIM_LEVEL", "APPROACH_BOUND", "APPROACH_WINDOW", "APPROACH_RATIO",
           "HOLDS", "HOLD_LABELS"]

#: θ(0) of Section 5 (rad)
THETA0 = np.array([0.0, 0.0, np.pi / 4, np.pi / 4, np.pi / 4, np.pi / 2])
#: φ(0) of Section 5 (rad)
PHI0 = np.zeros(3)

#: the gains of (4.4): z² + λ1 z + μ1 = (z + 1)(z + 2)
LAM1, MU1 = 3.0, 2.0
#: the rate of (4.7), Ḋ + λ2 D = 0
LAM2 = 2.0
#: the dead zone of (4.9): φ̇ = 0 while D = ½‖n* − n‖² < D_s
D_S = 0.0018

#: the sampling period (s)
PERIOD = 0.05
#: the horizon of Figs. 2 and 3 (s)
T_FINAL = 10.0

#: the target's circle: radius R (m), angular rate ω (rad/s), height h (m)
CIRCLE = {"radius": 4.0, "omega": np.pi / 2, "height": 4.0}

#: Fig. 3's claim: d_a = ‖n* − n‖ < CLAIM_LEVEL for t > CLAIM_TIME
CLAIM_TIME, CLAIM_LEVEL = 2.5, 0.1
#: Fig. 2's claim in numbers: the package's choice, not the paper's (which says only that p
#: "gradually approaches" p*, 渐趋于): p is within APPROACH_BOUND of p* over the final
#: APPROACH_WINDOW of the run. 0.1 m is about a gripper's size, 2.5 % of the circle's radius;
#: on a circle scaled to another arm the bound is APPROACH_RATIO × its radius.
APPROACH_BOUND, APPROACH_WINDOW = 0.1, 2.0
APPROACH_RATIO = APPROACH_BOUND / CIRCLE["radius"]

#: what the sampled loop holds between samples (the package's names), with the labels of
#: tables and figures: the torques Q (the plant integrated over each period) or the
#: commanded θ̈ (θ exactly quadratic)
HOLDS = {"torque": "Q held", "acceleration": "θ̈ held"}
#: the labels of every reading ("continuous": the continuous-time run)
HOLD_LABELS = {**HOLDS, "continuous": "continuous"}


def check_hold(hold) -> str:
    """``hold`` if it names a hold of the sampled loop, else a ValueError that says so.

    Parameters
    ----------
    hold : str
        The hold to check.

    Returns
    -------
    str
    """
    if hold not in HOLDS:
        raise ValueError(f"hold must be 'torque' or 'acceleration', got {hold!r}")
    return hold
