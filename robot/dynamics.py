"""Dynamics of the arm, (4.1): A(θ) θ̈ + B(θ, θ̇) = Q.

Two independent paths, so that each checks the other (and Pinocchio checks both in
the tests):

* :func:`mass_matrix` from the kinetic energy, A = Σ_i m_i J_{v,i}ᵀ J_{v,i} +
  J_{ω,i}ᵀ I_i J_{ω,i}, with J_{v,i}, J_{ω,i} the Jacobians of link i's centre of mass
  and angular velocity;
* :func:`inverse_dynamics`, the recursive Newton–Euler algorithm in world
  coordinates; B(θ, θ̇) = RNEA(θ, θ̇, 0) holds the Coriolis, centrifugal and gravity
  terms. The gripper is massless (Section 4), so it adds nothing.

Conventions: the parameters that keep one meaning in every function here, and that the
functions' own Parameters do not repeat:

``model``
    The arm, an :class:`~robot.model.ArmModel` of N joints.
``theta``
    θ, the joint angles (rad), an array (N,).
``dtheta``
    θ̇, the joint speeds (rad/s), an array (N,).
``frames``
    The forward pass at θ (:func:`robot.kinematics.forward`), where it is already at
    hand; computed when None.
"""

from __future__ import annotations

import numpy as np

from .kinematics import Frames, forward
from .model import ArmModel

__all__ = ["mass_matrix", "bias_forces", "inverse_dynamics", "forward_dynamics",
           "kinetic_energy", "potential_energy", "link_inertias"]


def link_inertias(model: ArmModel, frames: Frames):
    """World COM positions (N, 3) and world inertia tensors (N, 3, 3) about the COMs.

    Returns
    -------
    (array, array)
    """
    # link i's frame origin is joint i's origin (the joint rotation does not move it)
    com = np.array([o + R @ np.asarray(l.com) for o, R, l in
                    zip(frames.o, frames.R, model.links)])
    inert = np.array([R @ np.asarray(l.inertia) @ R.T for R, l in zip(frames.R, model.links)])
    return com, inert


def _cross(a, b):
    # np.cross costs ~10 µs on 3-vectors; RNEA makes ~100 of them per call
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def _masses(model):
    return np.array([l.mass for l in model.links])


def mass_matrix(model: ArmModel, theta, frames: Frames | None = None) -> np.ndarray:
    """A(θ), symmetric positive definite (N×N), from the kinetic energy.

    Returns
    -------
    (N, N) array

    Examples
    --------
    A(θ) is symmetric and positive definite; at rest the kinetic energy is ½ θ̇ᵀAθ̇:

    >>> import numpy as np
    >>> from robot import paper_robot
    >>> from robot.paper import THETA0
    >>> arm, w = paper_robot(), np.linspace(0.1, 0.6, 6)
    >>> A = mass_matrix(arm, THETA0)
    >>> bool(np.allclose(A, A.T)), bool(np.all(np.linalg.eigvalsh(A) > 0))
    (True, True)
    >>> bool(np.isclose(kinetic_energy(arm, THETA0, w), 0.5 * w @ A @ w))
    True
    """
    f = frames or forward(model, theta)
    com, inert = link_inertias(model, f)
    N = model.dof
    A = np.zeros((N, N))
    m = _masses(model)
    for i in range(N):
        Jv = np.zeros((3, N))
        Jw = np.zeros((3, N))
        Jv[:, : i + 1] = np.cross(f.z[: i + 1], com[i] - f.o[: i + 1]).T
        Jw[:, : i + 1] = f.z[: i + 1].T
        A += m[i] * Jv.T @ Jv + Jw.T @ inert[i] @ Jw
    return A


def inverse_dynamics(model: ArmModel, theta, dtheta, ddtheta, gravity=True,
                     frames: Frames | None = None) -> np.ndarray:
    """Q = A(θ) θ̈ + B(θ, θ̇) by recursive Newton–Euler (world frame).

    Parameters
    ----------
    ddtheta : (N,) array
        The joint accelerations θ̈ [rad/s²].
    gravity : bool
        Include the model's gravity (False: the torques without it).

    Returns
    -------
    (N,) array
        Q [N m].
    """
    f = frames or forward(model, theta)
    dtheta = np.asarray(dtheta, dtype=float)
    ddtheta = np.asarray(ddtheta, dtype=float)
    com, inert = link_inertias(model, f)
    m = _masses(model)
    N = model.dof
    g = np.asarray(model.gravity, dtype=float) if gravity else np.zeros(3)
    w = np.zeros(3)
    dw = np.zeros(3)
    a_o = -g                       # acceleration of the current joint origin, gravity folded in
    o_prev = np.zeros(3)
    F = np.empty((N, 3))
    T = np.empty((N, 3))
    for i in range(N):
        # origin of joint i moves with the previous link
        a_o = a_o + _cross(dw, f.o[i] - o_prev) + _cross(w, _cross(w, f.o[i] - o_prev))
        z = f.z[i]
        dw = dw + ddtheta[i] * z + dtheta[i] * _cross(w, z)
        w = w + dtheta[i] * z
        r = com[i] - f.o[i]
        a_c = a_o + _cross(dw, r) + _cross(w, _cross(w, r))
        F[i] = m[i] * a_c
        T[i] = inert[i] @ dw + _cross(w, inert[i] @ w)
        o_prev = f.o[i]
    Q = np.empty(N)
    f_next = np.zeros(3)
    n_next = np.zeros(3)
    for i in range(N - 1, -1, -1):
        f_i = F[i] + f_next
        # moment about joint i's origin
        n_i = T[i] + _cross(com[i] - f.o[i], F[i]) + n_next + (
            _cross(f.o[i + 1] - f.o[i], f_next) if i + 1 < N else 0.0)
        Q[i] = n_i @ f.z[i]
        f_next, n_next = f_i, n_i
    return Q


def bias_forces(model: ArmModel, theta, dtheta, frames: Frames | None = None) -> np.ndarray:
    """B(θ, θ̇): Coriolis, centrifugal and gravity torques (4.1).

    Returns
    -------
    (N,) array
        [N m].
    """
    return inverse_dynamics(model, theta, dtheta, np.zeros(model.dof), frames=frames)


def forward_dynamics(model: ArmModel, theta, dtheta, Q, frames: Frames | None = None):
    """θ̈ = A⁻¹(θ) (Q − B(θ, θ̇)), (4.1).

    Parameters
    ----------
    Q : (N,) array
        The joint torques [N m].

    Returns
    -------
    (N,) array
        θ̈ [rad/s²].
    """
    f = frames or forward(model, theta)
    A = mass_matrix(model, theta, f)
    return np.linalg.solve(A, np.asarray(Q, dtype=float) - bias_forces(model, theta, dtheta, f))


def kinetic_energy(model: ArmModel, theta, dtheta) -> float:
    """T = ½ θ̇ᵀ A(θ) θ̇.

    Returns
    -------
    float
        [J].
    """
    dtheta = np.asarray(dtheta, dtype=float)
    return 0.5 * float(dtheta @ mass_matrix(model, theta) @ dtheta)


def potential_energy(model: ArmModel, theta) -> float:
    """V(θ) = −Σ m_i g · c_i, with c_i the links' centres of mass.

    Returns
    -------
    float
        [J].
    """
    com, _ = link_inertias(model, forward(model, theta))
    return float(-np.sum(_masses(model)[:, None] * com @ np.asarray(model.gravity)))
