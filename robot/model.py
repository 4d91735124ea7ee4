"""The arm description (a parameter object) and the reconstruction of the paper's robot.

The paper's Figure 1 is lost and no geometry, mass or gravity is given. The
constraints the text sets (docs/reproduction.md, "The robot (reconstruction)"):

* 6 revolute arm joints from a fixed base to the gripper root p;
* p at distance l from the axis of the last arm joint, perpendicular to it, so that
  Δ = (0, …, 0, π) moves p by exactly 2l for every θ (Section 4);
* the circle x = 4 sin(πt/2), y = 4 cos(πt/2), z = 4 reachable with J of full row rank;
* θ0 = (0, 0, π/4, π/4, π/4, π/2), φ0 = 0 a sensible start;
* a massless 3-DOF gripper at p that sets the pointing direction n.

:func:`paper_robot` chooses an elbow arm of the classic anthropomorphic kind
(waist yaw, shoulder and elbow pitch, forearm roll, wrist pitch, and a last pitch
joint carrying a short link to p), lengths in metres: shoulder 1 m above the base,
upper arm 3.5, forearm 3.0, wrist 0.8, last link l = 0.5 (reach 7.8 m from the
shoulder). The lengths follow one stated rule, not the figures: in continuous time
the error obeys (4.5) whatever the robot, so the path p(t) = p*(t) − e(t) is known
from p(θ0) alone; the arm must reach it with a margin (10 %). With the paper's gains
and ṗ*(0) = (2π, 0, 0) that path overshoots outwards to 7.0 m from the shoulder. A
first candidate with reach 5.9 m (path 6.2 m) runs into the stretched singularity
within 1.3 s under every hold mode. Links are light uniform boxes (density
300 kg/m³) with their centres of mass off the joint axes. Gravity is 9.81 m/s² along −z.
None of this is tuned to the paper's figures; every choice is a field of
:class:`ArmModel`, so a user can pass another arm.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Joint", "Link", "ArmModel", "paper_robot", "random_arm", "rotation_rpy",
           "rpy_from_rotation", "box_inertia", "GRIPPERS"]


def rotation_rpy(rpy) -> np.ndarray:
    """Rotation matrix of URDF roll-pitch-yaw angles: R = Rz(yaw) Ry(pitch) Rx(roll).

    Parameters
    ----------
    rpy : 3 floats
        Roll, pitch, yaw [rad].

    Returns
    -------
    (3, 3) array
    """
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def rpy_from_rotation(R) -> tuple:
    """URDF roll-pitch-yaw angles of a rotation matrix (the inverse of :func:`rotation_rpy`;
    at pitch = ±π/2 the roll is set to 0 and the yaw takes the whole turn).

    Parameters
    ----------
    R : (3, 3) array
        A rotation matrix.

    Returns
    -------
    tuple
        (roll, pitch, yaw) [rad].
    """
    R = np.asarray(R, dtype=float)
    pitch = float(np.arctan2(-R[2, 0], np.hypot(R[0, 0], R[1, 0])))
    if np.hypot(R[0, 0], R[1, 0]) < 1e-12:
        return 0.0, pitch, float(np.arctan2(-R[0, 1], R[1, 1]))
    return (float(np.arctan2(R[2, 1], R[2, 2])), pitch, float(np.arctan2(R[1, 0], R[0, 0])))


def box_inertia(mass, size) -> np.ndarray:
    """Inertia tensor of a uniform box about its centre, in its own axes.

    Parameters
    ----------
    mass : float
        [kg].
    size : 3 floats
        The box's edges along its x, y, z [m].

    Returns
    -------
    (3, 3) array
        Diagonal [kg m²].
    """
    a, b, c = size
    return mass / 12.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])


@dataclass(frozen=True)
class Joint:
    """A revolute joint: fixed transform from the parent frame, then a rotation about ``axis``."""

    name: str
    xyz: tuple            # origin in the parent frame
    rpy: tuple            # fixed rotation from the parent frame (URDF convention)
    axis: tuple           # unit rotation axis in the joint's own frame
    lower: float = -np.inf   # joint limits (rad), from a URDF's <limit>; ±inf: none
    upper: float = np.inf

    def __post_init__(self):
        a = np.asarray(self.axis, dtype=float)
        if a.shape != (3,) or not np.isclose(np.linalg.norm(a), 1.0):
            raise ValueError(f"joint {self.name}: axis must be a unit 3-vector, got {self.axis}")
        if not self.lower < self.upper:
            raise ValueError(f"joint {self.name}: lower limit {self.lower} must be below the "
                             f"upper limit {self.upper}")


@dataclass(frozen=True)
class Link:
    """A rigid link: mass, centre of mass and inertia about the COM, in the link frame."""

    name: str
    mass: float
    com: tuple
    inertia: np.ndarray = field(compare=False)

    def __post_init__(self):
        I = np.asarray(self.inertia, dtype=float)
        if self.mass < 0 or I.shape != (3, 3) or not np.allclose(I, I.T):
            raise ValueError(f"link {self.name}: mass >= 0 and a symmetric 3×3 inertia needed")
        scale = max(1.0, float(np.abs(I).max()))
        if np.min(np.linalg.eigvalsh(I)) < -1e-12 * scale:
            # positive semi-definite: a point mass (inertia 0 about its centre) is allowed
            raise ValueError(f"link {self.name}: inertia must be positive semi-definite, "
                             f"eigenvalues {np.linalg.eigvalsh(I).tolist()}")


@dataclass(frozen=True)
class ArmModel:
    """An open chain of revolute joints with a massless gripper at the point p.

    Attributes
    ----------
    joints, links : tuples of N arm joints and the N links they move
    tool_xyz : p in the frame of the last link
    gripper_joints : the m massless gripper joints at p (their xyz are offsets between
        them: they move the gripper's frames, never n, which is a direction)
    pointing_axis : n in the frame of the last gripper link (+x by convention)
    gravity : the gravity vector (m/s²)
    last_link_length : l, the distance of p from the last joint's axis
    """

    joints: tuple
    links: tuple
    tool_xyz: tuple
    gripper_joints: tuple
    pointing_axis: tuple = (1.0, 0.0, 0.0)
    gravity: tuple = (0.0, 0.0, -9.81)
    name: str = "arm"
    notes: tuple = field(default=(), compare=False)   # e.g. what a URDF import left out

    def __post_init__(self):
        if len(self.joints) != len(self.links) or not self.joints:
            raise ValueError("joints and links must be non-empty and of equal length")

    @property
    def dof(self) -> int:
        return len(self.joints)

    @property
    def gripper_dof(self) -> int:
        return len(self.gripper_joints)

    @property
    def last_link_length(self) -> float:
        """Distance of p from the last arm joint's axis (the paper's l)."""
        axis = np.asarray(self.joints[-1].axis, dtype=float)
        p = np.asarray(self.tool_xyz, dtype=float)
        return float(np.linalg.norm(p - axis * (axis @ p)))

    def workspace_bound(self, shift) -> float | None:
        """a of Theorem 3.2 for Δ = (0, …, 0, π): 2l (p turns by π about the last axis).

        Parameters
        ----------
        shift : array (N,)
            Δ.

        Returns
        -------
        float or None
            2l (``last_link_length``) for Δ = (0, …, 0, π); None for any other Δ.
        """
        delta = np.asarray(shift, dtype=float)
        e = np.zeros(self.dof)
        e[-1] = np.pi
        if np.allclose(delta, e):
            return 2.0 * self.last_link_length
        return None


def _box_link(name, length, width, density, along):
    """A box link of given length along axis ``along`` (0, 1, 2), COM at its middle."""
    size = [width, width, width]
    size[along] = length
    mass = density * np.prod(size)
    com = [0.0, 0.0, 0.0]
    com[along] = length / 2
    return Link(name, float(mass), tuple(com), box_inertia(mass, size))


GRIPPERS = {
    # φ1 about z, φ2 about y, φ3 about x = n: the third joint rolls n about itself
    "zyx": ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0)),
    # φ3 about z again: at φ = 0 every gripper joint turns n
    "zyz": ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
}


def paper_robot(density: float = 300.0, gravity: float = 9.81,
                lengths=(1.0, 3.5, 3.0, 0.8, 0.5), gripper: str = "zyx") -> ArmModel:
    """The reconstructed 6-joint arm with a 3-DOF gripper (see the module docstring).

    Joint axes (in the frames at θ = 0): waist z; shoulder, elbow and wrist pitch about
    −y (so positive angles raise the arm); forearm roll along the forearm (x);
    last joint z, perpendicular to the 0.5 m link to p. The links are boxes of
    ``density`` kg/m³ (300: a light,
    hollow-ish structure, about 66 kg for the upper arm), 0.25 m thick, with the
    COM of the forearm and wrist also offset sideways by 0.05 m (a motor housing), so
    that no inertia tensor is diagonal in the joint frames along the chain.

    ``gripper`` names the axes of the three gripper joints (:data:`GRIPPERS`): "zyx"
    (the reconstruction; φ3 rolls about n, so only φ1, φ2 point it) or "zyz" (every
    joint turns n). ``lengths`` = (shoulder height, upper arm, forearm, wrist, l).

    Parameters
    ----------
    density : float
        Of the box links [kg/m³].
    gravity : float
        g along −z [m/s²] (0 for a run without gravity).
    lengths : 5 floats
        Shoulder height, upper arm, forearm, wrist and l [m].
    gripper : {"zyx", "zyz"}
        The gripper joints' axes.

    Returns
    -------
    ArmModel

    Examples
    --------
    Six arm joints and the gripper's three; turning the last joint by π moves p by 2l,
    twice p's 0.5 m from that joint's axis (Theorem 3.2's a):

    >>> import numpy as np
    >>> from robot.kinematics import gripper_root
    >>> from robot.paper import THETA0
    >>> arm = paper_robot()
    >>> arm.dof, arm.gripper_dof, arm.last_link_length
    (6, 3, 0.5)
    >>> turned = THETA0 + np.r_[0, 0, 0, 0, 0, np.pi]
    >>> round(float(np.linalg.norm(gripper_root(arm, turned) - gripper_root(arm, THETA0))), 12)
    1.0
    """
    if gripper not in GRIPPERS:
        raise ValueError(f"gripper must be one of {sorted(GRIPPERS)}, got {gripper!r}")
    w = 0.25
    h0, a2, a3, a5, l6 = lengths
    joints = (
        Joint("theta1", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
        Joint("theta2", (0.0, 0.0, h0), (0.0, 0.0, 0.0), (0.0, -1.0, 0.0)),
        Joint("theta3", (a2, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, -1.0, 0.0)),
        Joint("theta4", (0.3, 0.0, 0.0), (0.0, 0.0, 0.0), (1.0, 0.0, 0.0)),
        Joint("theta5", (a3 - 0.3, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, -1.0, 0.0)),
        Joint("theta6", (a5, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    )
    rot = rotation_rpy((0.3, 0.2, 0.1))   # tilted principal axes of the housings
    def housing(link, offset):
        I = rot @ np.asarray(link.inertia) @ rot.T
        com = tuple(np.asarray(link.com) + np.asarray(offset))
        return Link(link.name, link.mass, com, I)
    base = _box_link("link1", h0, 0.4, density, 2)
    links = (
        base,
        _box_link("link2", a2, w, density, 0),
        housing(_box_link("link3", 0.3, w, density, 0), (0.0, 0.05, 0.0)),
        housing(_box_link("link4", a3 - 0.3, w * 0.8, density, 0), (0.0, 0.0, 0.05)),
        housing(_box_link("link5", a5, w * 0.6, density, 0), (0.0, 0.05, 0.0)),
        _box_link("link6", l6, w * 0.5, density, 0),
    )
    gripper = tuple(Joint(f"phi{i + 1}", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), axis)
                    for i, axis in enumerate(GRIPPERS[gripper]))
    return ArmModel(joints, links, (l6, 0.0, 0.0), gripper, (1.0, 0.0, 0.0),
                    (0.0, 0.0, -gravity), name="zhang-huang-1985 reconstruction")


def random_arm(n: int, seed: int = 0, gripper: str = "zyx") -> ArmModel:
    """A random serial chain of ``n`` revolute joints (for scaling studies and tests): unit
    axes, offsets of 0.1–0.4 m, tilted joint frames, masses 0.5–5 kg with their centres off
    the axes and random positive definite inertias.

    Parameters
    ----------
    n : int
        The number of joints.
    seed : int
        Of numpy's random generator.
    gripper : {"zyx", "zyz"}
        The gripper joints' axes.

    Returns
    -------
    ArmModel
    """
    if not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n must be a positive number of joints, got {n!r}")
    rng = np.random.default_rng(seed)
    joints, links = [], []
    for i in range(n):
        axis = rng.normal(size=3)
        xyz = rng.normal(size=3)
        xyz *= rng.uniform(0.1, 0.4) / np.linalg.norm(xyz)
        joints.append(Joint(f"q{i + 1}", tuple(xyz) if i else (0.0, 0.0, 0.0),
                            tuple(rng.uniform(-0.5, 0.5, 3)), tuple(axis / np.linalg.norm(axis))))
        mass = rng.uniform(0.5, 5.0)
        M = rng.normal(size=(3, 3))
        links.append(Link(f"link{i + 1}", float(mass), tuple(rng.uniform(-0.1, 0.2, 3)),
                          0.01 * mass * (M @ M.T + np.eye(3))))
    grip = tuple(Joint(f"phi{i + 1}", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), axis)
                 for i, axis in enumerate(GRIPPERS[gripper]))
    return ArmModel(tuple(joints), tuple(links), (0.1, 0.0, 0.0), grip,
                    name=f"random {n}-joint chain (seed {seed})")

