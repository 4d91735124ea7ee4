"""The paper's controller against its alternatives, on the paper's scenario (not in the paper).

Five laws compute the joint torques Q of the same arm from the same samples (period T,
Q held), and all five turn the gripper with the paper's (4.9) and its dead zone:

(a) ``paper``: the law (4.4), θ̈ = J⁺(p̈* + λ1(ṗ* − Jθ̇) + μ1(p* − p) − h1);
(b) ``no_feedforward``: the same without p̈* (:class:`~robot.studies.variants.NoFeedforward`):
    a law of the form (3.2), the class Theorem 3.1 is about;
(c) ``resolved_rate``: resolved-rate (velocity) control, θ̇_ref = J⁺(ṗ* + K e), with the
    arm's joint-velocity loop modelled as Q = A(θ) K_v (θ̇_ref − θ̇) + B(θ, θ̇)
    (:class:`ResolvedRate`);
(d) ``joint_space``: joint-space computed torque on an inverse-kinematics reference,
    Q = A(θ)(θ̈_r + λ1(θ̇_r − θ̇) + μ1(θ_r − θ)) + B(θ, θ̇) (:class:`JointSpace`);
(e) ``mid_feedforward``: the paper's law with p̈* taken at t_k + T/2
    (:class:`~robot.studies.variants.MidFeedforward`, also a remedy).

Every law is tuned to the same linearised error poles as λ1 = 3, μ1 = 2 (the roots of
s² + λ1 s + μ1). For (c): with the velocity loop exact and J frozen, p̈ = Jθ̈ =
K_v(ṗ* + K e − ṗ), so e = p* − p obeys ë + K_v ė + K_v K e = p̈*: K_v = λ1 and
K = μ1/λ1 give the poles of (4.5), and the same forcing by p̈* as (b). For (d): the
joint error θ_r − θ obeys the error equation of (4.5) exactly in continuous time, and e
≈ J(θ_r − θ) to first order.

The reference of (d) is the least-norm inverse kinematics θ̇_r = J⁺(θ_r) ṗ_r integrated
from θ0 along p_r(t) = p*(t) + b(t)(p(θ0) − p*(0)): the target's path shifted to begin
at p(θ0) and blended onto the circle by the quintic b (b(0) = 1, b = 0 from
``blend_time`` on, b', b'' zero at both ends). θ̈_r is exact:
θ̈_r = J⁺(p̈_r − J̇θ̇_r) + (I − J⁺J) J̇ᵀ (JJᵀ)⁻¹ ṗ_r, the time derivative of J⁺ṗ_r.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from theory.integrate import SolverSettings, StopIntegration, integrate

from .. import kinematics
from ..controller import Change, VelocityAccelerationController
from ..model import ArmModel
from .variants import MidFeedforward, NoFeedforward

__all__ = ["ALTERNATIVES", "ResolvedRate", "BlendedTarget", "IKReference", "ik_reference",
           "JointSpace", "make_alternative"]

#: the five laws of the comparison, in the order of the module docstring
ALTERNATIVES = ("paper", "no_feedforward", "resolved_rate", "joint_space", "mid_feedforward")


@dataclass(frozen=True)
class ResolvedRate(Change):
    """(c) Resolved-rate control with a model-based inner joint-velocity loop, as a change of
    the paper's controller (its θ̈): θ̇_ref = J⁺(ṗ* + K (p* − p)) and θ̈_cmd = K_v (θ̇_ref − θ̇),
    applied as Q = A θ̈_cmd + B. The gains default to K_v = λ1, K = μ1/λ1 of the controller
    that holds it, which give the linearised error equation the poles of (4.5) (module
    docstring). The gripper, the dead zone and every other field are the paper's
    controller's.

    Parameters
    ----------
    rate_gain : float, optional
        K (1/s); default μ1/λ1.
    velocity_gain : float, optional
        K_v (1/s); default λ1.
    """

    rate_gain: float | None = None
    velocity_gain: float | None = None

    def __post_init__(self):
        for name in ("rate_gain", "velocity_gain"):
            value = getattr(self, name)
            if value is not None and not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be None or a positive number, got {value!r}")

    def gains(self, law) -> tuple[float, float]:
        """(K, K_v) as the controller ``law`` that holds the change uses them.

        Parameters
        ----------
        law : VelocityAccelerationController

        Returns
        -------
        (float, float)
        """
        K = law.mu1 / law.lam1 if self.rate_gain is None else self.rate_gain
        Kv = law.lam1 if self.velocity_gain is None else self.velocity_gain
        return float(K), float(Kv)

    def acceleration(self, law, t, theta, dtheta, frames, J, dd):
        # θ̈_cmd = K_v(J⁺(ṗ* + K e) − θ̇) of the velocity loop; (4.4)'s dd unused
        ps, dps, _ = law.target.jet(t)
        K, Kv = self.gains(law)
        rate = kinematics.least_norm(J, dps + K * (ps - frames.p))
        return Kv * (rate - dtheta)


def _blend(s):
    """b(s) = 1 − (10s³ − 15s⁴ + 6s⁵) on [0, 1] and its first two derivatives in s."""
    s = min(max(s, 0.0), 1.0)
    b = 1.0 - s**3 * (10.0 - 15.0 * s + 6.0 * s * s)
    db = -30.0 * s * s * (1.0 - s) ** 2
    ddb = -60.0 * s * (1.0 - s) * (1.0 - 2.0 * s)
    return b, db, ddb


@dataclass(frozen=True)
class BlendedTarget:
    """p_r(t) = p*(t) + b(t/t_b)(p_0 − p*(0)): ``target`` shifted to begin at ``p0``,
    blended onto it by ``blend_time`` t_b (module docstring).

    Parameters
    ----------
    target : object with ``jet(t)``
        The target p*, ṗ*, p̈*.
    p0 : array (3,)
        Where the path begins (p(θ0)).
    blend_time : float
        t_b (s): p_r = p* from then on.
    """

    target: object
    p0: tuple
    blend_time: float = 1.0

    def __post_init__(self):
        if not (np.isfinite(self.blend_time) and self.blend_time > 0):
            raise ValueError(f"blend_time must be a positive number of seconds, got "
                             f"{self.blend_time!r}")

    def jet(self, t) -> np.ndarray:
        """p_r, ṗ_r and p̈_r at ``t``.

        Parameters
        ----------
        t : float
            The time (s).

        Returns
        -------
        ndarray (3, 3)
            Rows p_r, ṗ_r, p̈_r.
        """
        jet = np.array(self.target.jet(t), dtype=float)
        offset = np.asarray(self.p0, dtype=float) - np.asarray(self.target.jet(0.0)[0])
        tb = self.blend_time
        b, db, ddb = _blend(t / tb)
        return jet + np.outer([b, db / tb, ddb / tb**2], offset)


@dataclass(frozen=True)
class IKReference:
    """θ_r(t) of the least-norm inverse kinematics along ``path`` (:func:`ik_reference`).

    ``solution`` is the dense solution of θ̇_r = J⁺(θ_r) ṗ_r(t); :meth:`jet` adds the
    exact θ̇_r and θ̈_r.
    """

    model: ArmModel
    path: BlendedTarget
    solution: object
    t_final: float

    def jet(self, t) -> np.ndarray:
        """θ_r, θ̇_r and θ̈_r at ``t``.

        Parameters
        ----------
        t : float
            The time (s), within [0, ``t_final``].

        Returns
        -------
        ndarray (3, N)
            Rows θ_r, θ̇_r, θ̈_r.
        """
        if not 0.0 <= t <= self.t_final * (1 + 1e-12):
            raise ValueError(f"the reference covers [0, {self.t_final}] s; asked at t = {t}")
        theta = np.asarray(self.solution(t), dtype=float)
        return np.vstack([theta, *_ik_rates(self.model, theta, self.path.jet(t))])


def _ik_rates(model, theta, path_jet):
    """θ̇ = J⁺ṗ and its derivative along the motion (module docstring)."""
    _, dp, ddp = path_jet
    J = kinematics.jacobian(model, theta)
    M = J @ J.T
    w = np.linalg.solve(M, dp)
    dtheta = J.T @ w
    # J̇ = dJ/dt along θ̇, by a central difference in θ (error ~ε², roundoff ~1e-16/ε)
    eps = 1e-6 / max(1.0, float(np.linalg.norm(dtheta)))
    dJ = (kinematics.jacobian(model, theta + eps * dtheta)
          - kinematics.jacobian(model, theta - eps * dtheta)) / (2 * eps)
    pinv_rhs = np.linalg.solve(M, ddp - dJ @ dtheta)
    null = dJ.T @ w
    null = null - kinematics.least_norm(J, J @ null)
    return dtheta, J.T @ pinv_rhs + null


def ik_reference(model: ArmModel, target, theta0, t_final, blend_time=1.0,
                 settings: SolverSettings | None = None) -> IKReference:
    """The joint-space reference of (d): least-norm inverse kinematics along the target's
    path shifted to begin at p(θ0).

    Parameters
    ----------
    model : ArmModel
        The arm.
    target : object with ``jet(t)``
        The target (the paper's circle).
    theta0 : array (N,)
        The start posture: θ_r(0) = θ0, so p_r(0) = p(θ0).
    t_final : float
        The horizon (s).
    blend_time : float
        t_b of :class:`BlendedTarget` (s).
    settings : SolverSettings, optional
        Default DOP853, rtol = atol = 1e-11.

    Returns
    -------
    IKReference
        A singular J on the way (cond JJᵀ above 1e10) raises a ValueError with the time.
    """
    theta0 = np.asarray(theta0, dtype=float)
    path = BlendedTarget(target, tuple(kinematics.gripper_root(model, theta0)), blend_time)

    def rhs(t, theta):
        J = kinematics.jacobian(model, theta)
        M = J @ J.T
        if not np.linalg.cond(M) < 1e10:
            raise StopIntegration("singular", f"J loses rank at t = {t:.4f} s")
        return kinematics.least_norm(J, path.jet(t)[1])

    run = integrate(rhs, (0.0, float(t_final)), theta0,
                    settings or SolverSettings(rtol=1e-11, atol=1e-11))
    if not run.ok:
        raise ValueError(f"the inverse-kinematics reference stopped ({run.status}) at "
                         f"t = {run.t_stop:.4g} s: {run.message}")
    return IKReference(model, path, run.solution, float(t_final))


@dataclass(frozen=True)
class JointSpace(Change):
    """(d) Joint-space computed torque on a reference θ_r(t), as a change of the paper's
    controller (its θ̈): θ̈_cmd = θ̈_r + λ1(θ̇_r − θ̇) + μ1(θ_r − θ), applied as
    Q = A θ̈_cmd + B, with the gains of the controller that holds it.

    The gripper, the dead zone and the singularity checks are the paper's controller's;
    its ``target`` is still the circle (n* and the error measures use it).

    Parameters
    ----------
    joint_reference : IKReference
        θ_r(t) (:func:`ik_reference`).
    """

    joint_reference: object = None

    def __post_init__(self):
        if not hasattr(self.joint_reference, "jet"):
            raise ValueError("joint_reference must be an IKReference (robot.studies."
                             f"alternatives.ik_reference), got "
                             f"{type(self.joint_reference).__name__}")

    def acceleration(self, law, t, theta, dtheta, frames, J, dd):
        # θ̈_cmd = θ̈_r + λ1(θ̇_r − θ̇) + μ1(θ_r − θ); (4.4)'s dd unused
        th_r, dth_r, ddth_r = self.joint_reference.jet(t)
        return ddth_r + law.lam1 * (dth_r - dtheta) + law.mu1 * (th_r - theta)


def make_alternative(name: str, controller: VelocityAccelerationController, theta0,
                     t_final, blend_time=1.0) -> VelocityAccelerationController:
    """The controller of one law of the comparison, built from the paper's ``controller``.

    Parameters
    ----------
    name : str
        One of :data:`ALTERNATIVES`.
    controller : VelocityAccelerationController
        The paper's controller (model, gains, target, gripper law, backend).
    theta0 : array (N,)
        The start posture (the reference of (d) begins there).
    t_final : float
        The horizon (s; the reference of (d) covers it).
    blend_time : float
        t_b of the reference of (d).

    Returns
    -------
    VelocityAccelerationController
        The paper's controller, or the paper's controller holding the law's change.
    """
    if name not in ALTERNATIVES:
        raise ValueError(f"name must be one of {ALTERNATIVES}, got {name!r}")
    base = {f.name: getattr(controller, f.name)
            for f in dataclasses.fields(VelocityAccelerationController)}
    if name == "paper":
        return VelocityAccelerationController(**base)
    if name == "no_feedforward":
        change = NoFeedforward()
    elif name == "mid_feedforward":
        change = MidFeedforward()
    elif name == "resolved_rate":
        change = ResolvedRate()
    else:
        change = JointSpace(ik_reference(controller.model, controller.target, theta0, t_final,
                                         blend_time))
    return VelocityAccelerationController(**{**base, "changes": base["changes"] + (change,)})
