"""The paper's two laws, each one function over plain arrays (Section 4, corrected forms).

Conventions: N arm joints and three gripper angles φ. The position p(θ) and the target's
jet p*, ṗ*, p̈* are (3,), in m, m/s, m/s²; J = ∂p/∂θ is (3, N) and h1 = J̇θ̇ is (3,), so
that p̈ = Jθ̈ + h1; θ̇ is (N,) in rad/s; A(θ) (N, N) and B(θ, θ̇) (N,) are those of the
dynamics A θ̈ + B = Q (4.1). The gripper points along the unit vector n(θ, φ) (3,), the
target direction is n* (3,) with rate ṅ*, ∂n/∂θ is (3, N) and ∂n/∂φ (3, 3), and
D = ½‖n* − n‖². The error is e = p* − p, as in (4.5).

:class:`robot.controller.VelocityAccelerationController` computes these arrays at a state
and calls the two functions; the generic law (3.8) applied to the arm
(:mod:`robot.tracking_system`) is an independent route to :func:`position_law`, and their
agreement is a test.
"""

from __future__ import annotations

import numpy as np

from .kinematics import least_norm

__all__ = ["position_law", "gripper_law", "direction_drift", "GripperSingularity", "MIN_GAIN"]

#: ‖(∂n/∂φ)ᵀ n*‖ below which (4.9) is declared singular (n* = ±n with the law active, or a
#: gimbal configuration of the gripper)
MIN_GAIN = 1e-9


class GripperSingularity(ArithmeticError):
    """(4.9) divides by ‖(∂n/∂φ)ᵀ n*‖², which vanished: ``.gain`` is that norm, ``.D``
    the D at which it happened."""

    def __init__(self, gain, D):
        super().__init__(f"‖(∂n/∂φ)ᵀ n*‖ = {gain:.3g}, D = {D:.4g}")
        self.gain, self.D = gain, D


def position_law(J, h1, p, dtheta, p_star, dp_star, ddp_star, lam1, mu1):
    """(4.4) in acceleration form: θ̈ = J⁺(p̈* + λ1(ṗ* − Jθ̇) + μ1(p* − p) − h1), J⁺ = Jᵀ(JJᵀ)⁻¹;
    the torques are then Q = A(θ) θ̈ + B(θ, θ̇), the dynamics (4.1) solved for Q.

    With it, in continuous time, ë + λ1 ė + μ1 e = 0 (4.5). The print writes the bracket
    with ṗ and p̈* terms that do not give (4.5), and A⁻¹ where A belongs (docs/errata.md,
    errata 3 and 4); this is the corrected form.

    Parameters
    ----------
    J, h1, p, dtheta : arrays (3, N), (3,), (3,), (N,)
        At the state, as the module's conventions say.
    p_star, dp_star, ddp_star : array (3,)
        The target's jet.
    lam1, mu1 : float
        The gains; z² + λ1 z + μ1 must be Hurwitz for (4.5) to converge.

    Returns
    -------
    ndarray (N,)
        The commanded θ̈: the least-norm joint acceleration that gives the wanted p̈.

    Examples
    --------
    An arm whose first three joints move p along x, y and z, and a fourth that does not
    move it, at rest at p = 0, with the target at rest at (1, 0, 0): the wanted p̈ is
    μ1 (p* − p), and the fourth joint gets none of it.

    >>> import numpy as np
    >>> J = np.hstack([np.eye(3), np.zeros((3, 1))])
    >>> position_law(J, np.zeros(3), np.zeros(3), np.zeros(4), np.array([1.0, 0, 0]),
    ...              np.zeros(3), np.zeros(3), lam1=3.0, mu1=2.0)
    array([2., 0., 0., 0.])
    """
    return least_norm(J, ddp_star + lam1 * (dp_star - J @ dtheta) + mu1 * (p_star - p) - h1)


def direction_drift(n, n_star, dn_star, dn_dtheta, dtheta):
    """Ḋ with φ̇ = 0, from (4.6): −nᵀṅ* − n*ᵀ(∂n/∂θ)θ̇ (so that Ḋ = drift − bᵀφ̇).

    Parameters
    ----------
    n, n_star, dn_star, dn_dtheta, dtheta : arrays (3,), (3,), (3,), (3, N), (N,)
        As the module's conventions say.

    Returns
    -------
    float
    """
    return -float(n @ dn_star) - float(n_star @ (dn_dtheta @ dtheta))


def gripper_law(n, n_star, dn_star, dn_dtheta, dn_dphi, dtheta, D, lam2, D_s, wanted=None,
                inside=None):
    """(4.9) with its dead zone: φ̇ = 0 while D < D_s, else

        φ̇ = b (λ2 D − n*ᵀ(∂n/∂θ)θ̇ − nᵀṅ*) / ‖b‖²,   b = (∂n/∂φ)ᵀ n*,

    the least-norm φ̇ that makes Ḋ = −λ2 D (4.7) in (4.6), Ḋ = −nᵀṅ* − n*ᵀ(∂n/∂θ)θ̇ − bᵀφ̇.

    ``wanted`` replaces the wanted Ḋ = −λ2 D (the continuous run's sliding rule asks
    −λ2 (D − D_s), with ``D_s=0``: it decides the mode itself); ``inside``, a wanted Ḋ in
    the dead zone instead of φ̇ = 0 (a remedy of the studies asks 0).

    Parameters
    ----------
    n, n_star, dn_star, dn_dtheta, dn_dphi, dtheta : arrays
        (3,), (3,), (3,), (3, N), (3, 3), (N,), as the module's conventions say.
    D : float
        ½‖n* − n‖².
    lam2 : float
        The rate of (4.7), > 0.
    D_s : float
        The dead zone's level.
    wanted, inside : float, optional
        The wanted Ḋ outside and inside the dead zone (defaults: −λ2 D, and φ̇ = 0).

    Returns
    -------
    (dphi, active)
        φ̇ (3,), and whether the law (not the dead zone) set it. Where b vanishes (n* = −n,
        or a gimbal configuration of the gripper) it raises :class:`GripperSingularity`
        instead of dividing by zero.

    Examples
    --------
    A gripper pointing along z whose first angle turns n towards x (∂n/∂φ's first row is
    (1, 0, 0)), a target direction tilted towards x, and the arm at rest: φ̇ turns n
    towards n* at the rate λ2 D asks, so that Ḋ = −bᵀφ̇ = −λ2 D.

    >>> import numpy as np
    >>> n, n_star = np.array([0.0, 0, 1]), np.array([0.6, 0, 0.8])
    >>> dn_dphi = np.array([[1.0, 0, 0], [0, 0, 1], [0, 0, 0]])
    >>> D = 0.5 * float((n_star - n) @ (n_star - n))
    >>> dphi, active = gripper_law(n, n_star, np.zeros(3), np.zeros((3, 6)), dn_dphi,
    ...                            np.zeros(6), D, lam2=2.0, D_s=0.0018)
    >>> round(D, 6), active, np.round(dphi, 6)
    (0.2, True, array([0.666667, 0.      , 0.      ]))
    >>> -float((dn_dphi.T @ n_star) @ dphi) + 2.0 * D      # Ḋ + λ2 D
    0.0

    Inside the dead zone nothing moves:

    >>> gripper_law(n, n, np.zeros(3), np.zeros((3, 6)), dn_dphi, np.zeros(6), 0.0,
    ...             lam2=2.0, D_s=0.0018)
    (array([0., 0., 0.]), False)
    """
    active = not D < D_s
    if not active and inside is None:
        return np.zeros(len(dn_dphi.T)), False
    b = dn_dphi.T @ n_star
    nb = float(b @ b)
    if not nb > MIN_GAIN**2:
        raise GripperSingularity(float(np.sqrt(nb)), D)
    rate = (-lam2 * D if wanted is None else wanted) if active else inside
    return b * ((direction_drift(n, n_star, dn_star, dn_dtheta, dtheta) - rate) / nb), active
