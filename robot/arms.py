"""Real arms from their URDFs (robot/arms/): UR5 and Franka Panda, with stated choices.

The two files come from the ``example-robot-data`` package (version 6.0.0); robot/arms/
README.md gives their provenance and licences. Everything the paper's scenario needs and
a URDF does not say is chosen here by a rule that also holds for the paper's arm:

* **the point p** sits at ``TOOL_OFFSET`` = 0.1 m along the tip frame's x axis, which is
  perpendicular to the last joint's axis on both arms (tool0 and panda_hand have z along
  it), so that Δ = (0, …, 0, π) moves p by a = 2 × 0.1 m (Theorem 3.2);
* **the gripper** is the paper's massless three-joint gripper ("zyx") at p, axes in the
  tip frame (neither URDF has one of the paper's kind);
* **the start posture** θ0 is stated per arm (:data:`START_POSTURES`): UR5's elbow-up
  posture with the wrist down, Panda's "ready" posture of its maker's examples;
* **the target** is the paper's circle moved to the arm (:func:`scaled_circle`): in the
  horizontal plane of p(θ0), centred on the first joint's (vertical) axis, radius
  ``CIRCLE_RATIO`` × the horizontal distance r₀ of p(θ0) from that axis, starting a
  quarter turn ahead of p(θ0) and moving towards it at the paper's ω = π/2 rad/s. For
  the paper's arm, p(θ0) = (5.49, −0.05, 4.05) and its circle (radius 4 at z = 4,
  starting at (0, 4, 4)) is 0.73 r₀, a quarter turn ahead: the rule's ratio is the
  paper's.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import kinematics
from .model import ArmModel
from .targets import CircleTarget
from .urdf import from_urdf

ARMS_DIR = Path(__file__).resolve().parent / "arms"

__all__ = ["ARMS_DIR", "ur5", "panda", "ARMS", "START_POSTURES", "TOOL_OFFSET", "CIRCLE_RATIO",
           "scaled_circle", "LimitViolation", "joint_limit_violations"]

#: p in the tip frame (m): perpendicular to the last joint's axis on both arms
TOOL_OFFSET = (0.1, 0.0, 0.0)
#: the paper's circle radius over the horizontal distance of its arm's p(θ0) from the axis
CIRCLE_RATIO = 4.0 / 5.488674156337399


def ur5() -> ArmModel:
    """Universal Robots UR5 (6 revolute joints, base_link → tool0) with the paper's gripper.

    Returns
    -------
    ArmModel
        From ``robot/arms/ur5.urdf``, p at 0.1 m from the last joint's axis.
    """
    return from_urdf(ARMS_DIR / "ur5_robot.urdf", tip="tool0", tool_offset=TOOL_OFFSET,
                     name="UR5")


def panda() -> ArmModel:
    """Franka Emika Panda (7 revolute joints, panda_link0 → panda_hand; the prismatic fingers
    are left out) with the paper's gripper: a 4-dimensional self-motion for p.

    Returns
    -------
    ArmModel
        From ``robot/arms/panda.urdf``, p at 0.1 m from the last joint's axis.
    """
    return from_urdf(ARMS_DIR / "panda.urdf", base="panda_link0", tip="panda_hand",
                     tool_offset=TOOL_OFFSET, name="Franka Panda")


ARMS = {"ur5": ur5, "panda": panda}

START_POSTURES = {
    "ur5": np.array([0.0, -np.pi / 2, np.pi / 2, -np.pi / 2, -np.pi / 2, 0.0]),
    "panda": np.array([0.0, -np.pi / 4, 0.0, -3 * np.pi / 4, 0.0, np.pi / 2, np.pi / 4]),
}


def scaled_circle(model: ArmModel, theta0, ratio=CIRCLE_RATIO, omega=np.pi / 2) -> CircleTarget:
    """The paper's circle moved to ``model`` by the rule of the module docstring.

    Parameters
    ----------
    model : ArmModel
        The arm.
    theta0 : array (N,)
        The start posture; the circle lies in the plane of p(θ0).
    ratio : float
        Radius over the horizontal distance of p(θ0) from the first joint's axis
        (default the paper's: 4 m over its arm's distance).
    omega : float
        Angular speed of the target on the circle (rad/s; the paper's π/2).

    Returns
    -------
    CircleTarget
        Centred on the first joint's axis, a quarter turn ahead of p(θ0).
    """
    axis = np.asarray(model.joints[0].axis, dtype=float)
    if not np.allclose(np.abs(axis), (0.0, 0.0, 1.0)) or model.joints[0].rpy != (0.0, 0.0, 0.0):
        raise ValueError(f"scaled_circle: the first joint of {model.name!r} must turn about "
                         f"the vertical (its axis is {axis.tolist()}); place the circle by hand")
    centre = np.asarray(model.joints[0].xyz, dtype=float)
    p0 = kinematics.gripper_root(model, theta0)
    r0 = float(np.hypot(*(p0[:2] - centre[:2])))
    if not r0 > 1e-6:
        raise ValueError(f"scaled_circle: p(θ0) of {model.name!r} lies on the first joint's "
                         f"axis; the rule needs a horizontal distance")
    beta = float(np.arctan2(p0[1] - centre[1], p0[0] - centre[0]))
    # x = c_x + R sin(ωt − β), y = c_y + R cos(ωt − β): at t = 0 the azimuth is π/2 + β
    return CircleTarget(radius=ratio * r0, omega=omega, height=float(p0[2]),
                        centre=(float(centre[0]), float(centre[1])), phase=beta)


@dataclass(frozen=True)
class LimitViolation:
    """A joint that left its URDF limits during a run."""

    joint: str
    first_time: float     # first logged sample beyond the limit (s)
    worst: float          # the largest excess beyond the limit (rad)
    limits: tuple = field(default=())


def joint_limit_violations(model: ArmModel, result) -> list:
    """The joints whose logged angles leave [lower, upper] (URDF limits; none: never).

    Parameters
    ----------
    model : ArmModel
        The arm, with its URDF joint limits.
    result : SimulationResult
        A run of that arm.

    Returns
    -------
    list of LimitViolation
        One per joint that left its limits: the joint's name, the first time and the
        worst excess (rad); empty when none did or the model has no limits.
    """
    out = []
    for i, jt in enumerate(model.joints):
        th = result.theta[:, i]
        excess = np.maximum(jt.lower - th, th - jt.upper)
        bad = excess > 0
        if np.any(bad):
            out.append(LimitViolation(jt.name, float(result.t[np.argmax(bad)]),
                                      float(excess.max()), (jt.lower, jt.upper)))
    return out
