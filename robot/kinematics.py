"""Kinematics of an :class:`~robot.model.ArmModel`: p (4.2), n (4.3), J, ∂n/∂θ, ∂n/∂φ, h1.

All quantities are in the base (world) frame, from one forward pass over the chain.

Conventions: the parameters that keep one meaning in every function here, and that the
functions' own Parameters do not repeat:

``model``
    The arm, an :class:`~robot.model.ArmModel` of N joints and a gripper of m.
``theta``
    θ, the joint angles (rad), an array (N,).
``dtheta``
    θ̇, the joint speeds (rad/s), an array (N,).
``phi``
    φ, the gripper's angles (rad), an array (m,).
``frames``
    The forward pass at θ (:func:`forward`), where it is already at hand; computed when
    None.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model import ArmModel, rotation_rpy

__all__ = ["Frames", "forward", "gripper_root", "gripper_frames", "jacobian", "h1", "pointing",
           "least_norm", "h1_hessian"]


def cross(a, b):
    """a × b along the last axis, with broadcasting (on these small arrays about a third
    faster than np.cross, which spends its time on argument handling)."""
    a, b = np.asarray(a), np.asarray(b)
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def _axis_angle(axis, angle):
    x, y, z = axis
    c, s = np.cos(angle), np.sin(angle)
    C = 1 - c
    return np.array([[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
                     [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
                     [z * x * C - y * s, z * y * C + x * s, c + z * z * C]])


@dataclass(frozen=True)
class Frames:
    """One forward pass: per joint i, its world origin ``o[i]``, world axis ``z[i]`` and the
    world rotation ``R[i]`` of link i (after the joint); ``p`` the gripper root."""

    R: np.ndarray      # (N, 3, 3)
    o: np.ndarray      # (N, 3)
    z: np.ndarray      # (N, 3)
    p: np.ndarray      # (3,)
    J: np.ndarray | None = None        # ∂p/∂θ, when the pass computed it (generated code)
    h1: np.ndarray | None = None       # J̇θ̇ at ``dtheta``, likewise
    dtheta: np.ndarray | None = None
    # n(θ, φ), ∂n/∂θ, ∂n/∂φ of (4.3) at ``phi``, when the pass computed them (generated code)
    phi: np.ndarray | None = None
    n: np.ndarray | None = None
    dn_dtheta: np.ndarray | None = None
    dn_dphi: np.ndarray | None = None


def _check(model, theta):
    theta = np.asarray(theta, dtype=float)
    if theta.shape != (model.dof,) or not np.all(np.isfinite(theta)):
        raise ValueError(f"theta must be {model.dof} finite joint angles, got shape "
                         f"{theta.shape}")
    return theta


def forward(model: ArmModel, theta) -> Frames:
    """Forward kinematics of the arm (without the gripper).

    Returns
    -------
    Frames
        Per joint its world origin, axis and link rotation, and p.
    """
    theta = _check(model, theta)
    N = model.dof
    R = np.empty((N, 3, 3))
    o = np.empty((N, 3))
    z = np.empty((N, 3))
    Rc, oc = np.eye(3), np.zeros(3)
    for i, (jt, q) in enumerate(zip(model.joints, theta)):
        oc = oc + Rc @ np.asarray(jt.xyz)
        Rc = Rc @ rotation_rpy(jt.rpy)
        z[i] = Rc @ np.asarray(jt.axis)
        Rc = Rc @ _axis_angle(jt.axis, q)
        R[i], o[i] = Rc, oc
    p = oc + Rc @ np.asarray(model.tool_xyz)
    return Frames(R, o, z, p)


def gripper_root(model: ArmModel, theta) -> np.ndarray:
    """p(θ), (4.2).

    Returns
    -------
    (3,) array
        The gripper's root p in the world [m].
    """
    return forward(model, theta).p


def jacobian(model: ArmModel, theta, frames: Frames | None = None) -> np.ndarray:
    """J = ∂p/∂θ (3×N): column i is z_i × (p − o_i).

    Returns
    -------
    (3, N) array

    Examples
    --------
    J = ∂p/∂θ, checked against a central difference of p:

    >>> import numpy as np
    >>> from robot import paper_robot
    >>> from robot.paper import THETA0
    >>> arm, h = paper_robot(), 1e-6
    >>> J = jacobian(arm, THETA0)
    >>> J.shape
    (3, 6)
    >>> p = lambda theta: gripper_root(arm, theta)
    >>> fd = np.column_stack([(p(THETA0 + h * e) - p(THETA0 - h * e)) / (2 * h)
    ...                       for e in np.eye(6)])
    >>> bool(np.allclose(J, fd, atol=1e-8))
    True
    """
    f = frames or forward(model, theta)
    if f.J is not None:
        return f.J
    return cross(f.z, f.p - f.o).T


def least_norm(J, v) -> np.ndarray:
    """J⁺v = Jᵀ(JJᵀ)⁻¹v, the least-norm x with Jx = v, for J of full row rank: (4.4)'s
    J⁺, and the task part J⁺Jθ̇ of a joint velocity.

    Parameters
    ----------
    J : array (m, N)
        A Jacobian of full row rank (m ≤ N).
    v : array (m,) or (m, k)
        The right-hand side (column by column for a matrix).

    Returns
    -------
    ndarray (N,) or (N, k)

    Examples
    --------
    The least-norm solution of J x = v: in J's row space, so the joint J does not move is 0:

    >>> import numpy as np
    >>> J = np.array([[1.0, 0, 0, 0], [0, 2.0, 0, 0], [0, 0, 0, 4.0]])
    >>> least_norm(J, np.array([1.0, 1.0, 1.0]))
    array([1.  , 0.5 , 0.  , 0.25])
    """
    return J.T @ np.linalg.solve(J @ J.T, v)


def h1(model: ArmModel, theta, dtheta, frames: Frames | None = None) -> np.ndarray:
    """h1(θ, θ̇) = J̇ θ̇, the velocity term of p̈ = J θ̈ + h1 (Section 4).

    Notes
    -----
    Computed recursively: with ω_i the angular velocity of the frame holding axis
    z_i, ż_i = ω_i × z_i, and J̇_i = ż_i × (p − o_i) + z_i × (ṗ − ȯ_i). The paper's
    Hessian form θ̇ᵀ ∂²p_k/∂θ² θ̇ is :func:`h1_hessian` (used to check this one).

    Returns
    -------
    (3,) array
        J̇θ̇ [m/s²].
    """
    f = frames or forward(model, theta)
    dtheta = np.asarray(dtheta, dtype=float)
    if f.h1 is not None and np.array_equal(f.dtheta, dtheta):
        return f.h1
    w = np.cumsum(f.z * dtheta[:, None], axis=0)          # ω after joint i
    w_before = np.vstack([np.zeros(3), w[:-1]])           # frame holding z_i (before joint i)
    dz = cross(w_before, f.z)
    v = f.z * dtheta[:, None]
    # ȯ_i = Σ_{k<i} v_k × (o_i − o_k) = (Σ_{k<i} v_k) × o_i − Σ_{k<i} v_k × o_k, and
    # ṗ likewise with all k: two cumulative sums instead of a loop over the joints
    V = np.cumsum(v, axis=0)
    W = np.cumsum(cross(v, f.o), axis=0)
    zero = np.zeros((1, 3))
    do = cross(np.vstack([zero, V[:-1]]), f.o) - np.vstack([zero, W[:-1]])
    dp = cross(V[-1], f.p) - W[-1]
    dJ = cross(dz, f.p - f.o) + cross(f.z, dp - do)
    return dJ.T @ dtheta


def h1_hessian(model: ArmModel, theta, dtheta, eps=1e-5) -> np.ndarray:
    """The paper's form of h1: (θ̇ᵀ ∂²p_k/∂θ² θ̇)_k, by central differences of J (a check).

    Parameters
    ----------
    eps : float
        The step of the central differences [rad].

    Returns
    -------
    (3,) array
        h1, to about eps² relative.
    """
    theta = _check(model, theta)
    dtheta = np.asarray(dtheta, dtype=float)
    dJ = (jacobian(model, theta + eps * dtheta) - jacobian(model, theta - eps * dtheta)) / (2 * eps)
    return dJ @ dtheta


def check_gripper_angles(model: ArmModel, phi) -> np.ndarray:
    """φ as a float array, or a ValueError naming ``phi`` and what was expected.

    Returns
    -------
    (m,) array
    """
    phi = np.asarray(phi, dtype=float)
    if phi.shape != (model.gripper_dof,) or not np.all(np.isfinite(phi)):
        raise ValueError(f"phi must be {model.gripper_dof} finite gripper angles, got shape "
                         f"{phi.shape}")
    return phi


def _gripper_frames(model, R_last, phi, p=None):
    """Rotation of the last gripper link, the gripper's world axes, and (given p) the
    world rotations and origins of every gripper link (the joints' xyz offsets honoured)."""
    phi = check_gripper_angles(model, phi)
    Rc, oc = R_last, p
    axes, rots, origins = [], [], []
    for jt, q in zip(model.gripper_joints, phi):
        if p is not None:
            oc = oc + Rc @ np.asarray(jt.xyz, dtype=float)
        Rc = Rc @ rotation_rpy(jt.rpy)
        axes.append(Rc @ np.asarray(jt.axis))
        Rc = Rc @ _axis_angle(jt.axis, q)
        rots.append(Rc)
        origins.append(oc)
    return Rc, np.array(axes), rots, origins


def gripper_frames(model: ArmModel, theta, phi, frames: Frames | None = None) -> Frames:
    """The gripper links' frames: ``R[k]`` and ``o[k]`` of gripper link k (after joint k),
    ``z[k]`` joint k's world axis, ``p`` the gripper's last origin. The joints' xyz
    offsets move these frames; they never change n, which is a direction (4.3).

    Returns
    -------
    Frames
        The gripper links' frames.
    """
    f = frames or forward(model, theta)
    _, axes, rots, origins = _gripper_frames(model, f.R[-1], phi, f.p)
    return Frames(np.array(rots), np.array(origins), axes, origins[-1] if origins else f.p)


def pointing(model: ArmModel, theta, phi, frames: Frames | None = None):
    """n(θ, φ) (4.3) and its derivatives: returns (n, ∂n/∂θ (3×N), ∂n/∂φ (3×m)).

    n is the gripper's pointing axis in the world; every joint upstream turns it
    rigidly, so ∂n/∂θ_i = z_i × n and ∂n/∂φ_j = w_j × n (w_j the gripper axes).

    Returns
    -------
    (array, array, array)
        n (3,), ∂n/∂θ (3×N) and ∂n/∂φ (3×m).
    """
    f = frames or forward(model, theta)
    Rg, w, _, _ = _gripper_frames(model, f.R[-1], phi)
    n = Rg @ np.asarray(model.pointing_axis, dtype=float)
    return n, cross(f.z, n).T, cross(w, n).T
