"""Velocity–acceleration control (速度—加速度控制, Section 4): Q from (4.4), φ̇ from (4.9).

Sign convention as in (4.5): e = p* − p.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from theory.hurwitz import check_hurwitz

from .backends import Dynamics, make_dynamics
from .model import ArmModel
from .targets import PAPER_CIRCLE

__all__ = ["ControllerSingularity", "VelocityAccelerationController", "ControlOutput"]


class ControllerSingularity(ValueError):
    """The control law is undefined at this state (singular J, n* = ±n, gimbal lock, p = p*)."""


@dataclass(frozen=True)
class ControlOutput:
    """What the controller computes at one instant."""

    Q: np.ndarray            # joint torques (4.4)
    ddtheta: np.ndarray      # the commanded θ̈ = J⁺(…) (what (4.4) makes the arm do)
    dphi: np.ndarray         # gripper rates (4.9) or 0 in the dead zone
    D: float                 # ½ ‖n* − n‖²
    active: bool             # orientation law active (D ≥ D_s)
    cond_J: float
    J: np.ndarray            # ∂p/∂θ at this state
    p: np.ndarray            # p(θ)


@dataclass(frozen=True)
class VelocityAccelerationController:
    """The paper's controller with its parameters as defaults (Section 5).

    Parameters
    ----------
    model : ArmModel
    lam1, mu1 : float
        Gains of (4.4); z² + λ1 z + μ1 must be Hurwitz.
    lam2 : float
        Rate of (4.7), Ḋ + λ2 D = 0, λ2 > 0.
    D_s : float
        Dead zone: φ̇ = 0 while D < D_s.
    target : object with ``jet(t)`` → (p*, ṗ*, p̈*)
    null_damping : float
        Optional null-space damping k: adds −k (I − J⁺J) θ̇ to θ̈ (0 = the paper's law).
    max_cond : float
        cond(J) beyond which the law stops with :class:`ControllerSingularity`.
    min_gain : float
        ‖(∂n/∂φ)ᵀ n*‖ below which (4.9) is declared singular (n* = ±n with the law
        active, or a gimbal configuration of the gripper).
    dynamics : {"generated", "llvm", "numpy", "pinocchio"} or robot.Dynamics
        Where A, B and the kinematics of (4.4) come from (:mod:`robot.backends`); chosen
        once here: :func:`robot.simulate.simulate` integrates the same object as the
        plant unless given another. A :class:`~robot.backends.Dynamics` object of
        another model of the same sizes makes the law use that model (model error).

    Options not in the paper (for the study of what would make Fig. 3's claim hold at
    T = 0.05 s; the defaults are the paper's law). They act on the sampled runs of
    :func:`robot.simulate.simulate`, which passes the period:

    feedforward_at : {"sample", "mid", "none"}
        Evaluate p̈* of (4.4) at t_k ("sample") or at t_k + T/2 ("mid": the held
        command then carries the feedforward of the middle of the period), or leave it
        out ("none": a law of the form (3.2), which Theorem 3.1 says cannot track every
        target; the comparison of :mod:`robot.alternatives`).
    gripper_at : {"sample", "mid"}
        Compute (4.9) from the state at t_k, or from the state the controller's own
        model predicts at t_k + T/2 (θ̈ as commanded, φ̇ from t_k): still causal.
    D_on : float or None
        Hysteresis of the dead zone: once the law has switched off below D_s, it
        switches back on only when D ≥ D_on (> D_s). None: no hysteresis.
    dead_zone : {"hold", "drift"}
        Inside the dead zone hold φ̇ = 0 (the paper's), or apply the least-norm φ̇ that
        cancels the drift, bᵀφ̇ = Ḋ₀ (so Ḋ = 0 there; λ2 D is dropped, which is what
        the dead zone is for).
    """

    model: ArmModel
    lam1: float = 3.0
    mu1: float = 2.0
    lam2: float = 2.0
    D_s: float = 0.0018
    target: object = PAPER_CIRCLE
    null_damping: float = 0.0
    max_cond: float = 1e6
    min_gain: float = 1e-9
    dynamics: object = "generated"
    feedforward_at: str = "sample"
    gripper_at: str = "sample"
    D_on: float | None = None
    dead_zone: str = "hold"

    def __post_init__(self):
        check_hurwitz((self.lam1, self.mu1), name="(lam1, mu1)")
        if not self.lam2 > 0:
            raise ValueError(f"lam2 must be > 0 (4.7), got {self.lam2}")
        if not self.D_s > 0:
            raise ValueError(f"D_s must be > 0 (the dead zone), got {self.D_s}")
        if self.null_damping < 0:
            raise ValueError(f"null_damping must be >= 0, got {self.null_damping}")
        for name, allowed in (("feedforward_at", ("sample", "mid", "none")),
                              ("gripper_at", ("sample", "mid")), ("dead_zone", ("hold", "drift"))):
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name} must be one of {allowed}, got {getattr(self, name)!r}")
        if self.D_on is not None and not self.D_on > self.D_s:
            raise ValueError(f"D_on must be None or > D_s = {self.D_s}, got {self.D_on!r}")
        backend = make_dynamics(self.model, self.dynamics)
        if (backend.model.dof, backend.model.gripper_dof) != (self.model.dof,
                                                               self.model.gripper_dof):
            raise ValueError(
                f"dynamics: its model has {backend.model.dof} arm and "
                f"{backend.model.gripper_dof} gripper joints; the controller's model has "
                f"{self.model.dof} and {self.model.gripper_dof}")
        object.__setattr__(self, "_backend", backend)

    @property
    def backend(self) -> Dynamics:
        """The :class:`~robot.backends.Dynamics` object the law computes with."""
        return self._backend

    @property
    def is_papers_law(self) -> bool:
        """True when none of the options beyond the paper is set."""
        return (self.feedforward_at, self.gripper_at, self.D_on, self.dead_zone) == \
            ("sample", "sample", None, "hold")

    def task_jacobian(self, t, theta, dtheta, frames=None):
        """The forward pass and J at θ, with the singularity check every law here makes.

        Parameters
        ----------
        t : float
            The time (s), for the message.
        theta : array (N,)
            Joint angles θ (rad).
        dtheta : array (N,)
            Joint speeds θ̇ (the generated backends compute h1 in the same call).
        frames : Frames, optional
            The forward pass at θ, if already at hand.

        Returns
        -------
        (frames, J, cond)
            The forward pass, J (3, N) and cond J. A J with cond J above ``max_cond``
            raises :class:`ControllerSingularity` with the time and θ.
        """
        f = frames or self._backend.frames(theta, dtheta)
        J = self._backend.jacobian(theta, f)
        cond = np.linalg.cond(J)
        if not cond < self.max_cond:
            raise ControllerSingularity(
                f"J is singular at t = {t:.4f} s (cond J = {cond:.3g} > {self.max_cond:.3g}), "
                f"θ = {np.round(theta, 4).tolist()}")
        return f, J, cond

    def commanded_acceleration(self, t, theta, dtheta, frames=None, period=None):
        """θ̈ of (4.4): J⁺(p̈* + λ1(ṗ* − Jθ̇) + μ1(p* − p) − h1), J⁺ = Jᵀ(JJᵀ)⁻¹
        (p̈* taken at t + T/2 with ``feedforward_at="mid"``, left out with ``"none"``).

        Parameters
        ----------
        t : float
            The time (s).
        theta : array (N,)
            Joint angles θ (rad).
        dtheta : array (N,)
            Joint speeds θ̇ (rad/s).
        frames : Frames, optional
            The forward pass at θ, if already at hand.
        period : float, optional
            The sampling period (needed with ``feedforward_at="mid"``).

        Returns
        -------
        (dd, J, frames, cond)
            θ̈_cmd (N,), J (3, N), the forward pass and cond J. A J with cond J
            above ``max_cond`` raises :class:`ControllerSingularity` with the time
            and θ.
        """
        f, J, cond = self.task_jacobian(t, theta, dtheta, frames)
        ps, dps, ddps = self.target.jet(t)
        if self.feedforward_at == "mid":
            ddps = self.target.jet(t + 0.5 * _need_period(period, "feedforward_at"))[2]
        elif self.feedforward_at == "none":
            ddps = np.zeros(3)
        h = self._backend.h1(theta, dtheta, f)
        r = ddps + self.lam1 * (dps - J @ dtheta) + self.mu1 * (ps - f.p) - h
        JJt = J @ J.T
        dd = J.T @ np.linalg.solve(JJt, r)
        if self.null_damping:
            N = np.eye(self.model.dof) - J.T @ np.linalg.solve(JJt, J)
            dd = dd - self.null_damping * (N @ dtheta)
        return dd, J, f, cond

    def torques(self, t, theta, dtheta, period=None):
        """Q of (4.4, corrected; NOTES.md erratum 3): Q = A(θ) θ̈_cmd + B(θ, θ̇).

        A and B come from :attr:`backend` (by default the generated code of
        :mod:`robot.codegen`; every backend agrees with :mod:`robot.dynamics` to rounding).

        Parameters
        ----------
        t : float
            The time (s).
        theta : array (N,)
            Joint angles θ (rad).
        dtheta : array (N,)
            Joint speeds θ̇ (rad/s).
        period : float, optional
            As in :meth:`commanded_acceleration`.

        Returns
        -------
        (Q, dd, J, frames, cond)
            The torques, then what :meth:`commanded_acceleration` returns.
        """
        dd, J, f, cond = self.commanded_acceleration(t, theta, dtheta, period=period)
        A, B = self._backend.mass_and_bias(theta, dtheta)
        return A @ dd + B, dd, J, f, cond

    def orientation_terms(self, t, theta, dtheta, phi, J=None, frames=None, n_star=None):
        """n*, ṅ*, n, ∂n/∂θ, ∂n/∂φ and D at one instant (Section 4, (4.6)).

        ``n_star`` (a unit vector) replaces the paper's n* = (p* − p)/‖p* − p‖ by a fixed
        direction (ṅ* = 0): the grasp-radius option of :func:`robot.simulate.simulate`.

        Parameters
        ----------
        t : float
            The time (s).
        theta : array (N,)
            Joint angles θ (rad).
        dtheta : array (N,)
            Joint speeds θ̇ (rad/s).
        phi : array (3,)
            Gripper angles φ.
        J : array (3, N), optional
            The Jacobian at θ, if already at hand.
        frames : Frames, optional
            The forward pass at θ, if already at hand.
        n_star : array (3,), optional
            A fixed orientation target (the grasp-radius option); default n* = (p* −
            p)/‖p* − p‖.

        Returns
        -------
        (n_star, dn_star, n, dn_dtheta, dn_dphi, D)
            Arrays (3,), (3,), (3,), (3, N), (3, 3) and the float D = ½‖n* − n‖².
        """
        f = frames or self._backend.frames(theta)
        if J is None:
            J = self._backend.jacobian(theta, f)
        if n_star is None:
            ps, dps, _ = self.target.jet(t)
            d = ps - f.p
            dist = np.linalg.norm(d)
            if not dist > 1e-12:
                raise ControllerSingularity(
                    f"p = p* at t = {t:.4f} s: the direction n* is undefined")
            ns = d / dist
            dd = dps - J @ dtheta
            dns = dd / dist - (d @ dd) / dist**3 * d
        else:
            ns = np.asarray(n_star, dtype=float)
            if ns.shape != (3,) or not np.isclose(np.linalg.norm(ns), 1.0):
                raise ValueError(f"n_star must be a unit 3-vector, got {n_star!r}")
            dns = np.zeros(3)
        n, dn_dth, dn_dphi = self._backend.pointing(theta, phi, f)
        D = 0.5 * float((ns - n) @ (ns - n))
        return ns, dns, n, dn_dth, dn_dphi, D

    def gripper_rates(self, t, theta, dtheta, phi, J=None, frames=None, n_star=None,
                      was_active=True):
        """φ̇ of (4.9) with the dead zone: returns (φ̇, D, active).

        Parameters
        ----------
        t : float
            The time (s).
        theta : array (N,)
            Joint angles θ (rad).
        dtheta : array (N,)
            Joint speeds θ̇ (rad/s).
        phi : array (3,)
            Gripper angles φ.
        J : array (3, N), optional
            The Jacobian at θ, if already at hand.
        frames : Frames, optional
            The forward pass at θ, if already at hand.
        n_star : array (3,), optional
            A fixed orientation target (the grasp-radius option); default n* = (p* −
            p)/‖p* − p‖.
        was_active : bool
            Whether the orientation law was active at the previous sample (used by
            the hysteresis option ``D_on``).

        Returns
        -------
        (dphi, D, active)
            φ̇ (3,), D, and whether the law (not the dead zone) set φ̇.

        Notes
        -----
        .. math::

            \\dot\\varphi = \\frac{(\\partial n/\\partial\\varphi)^T n^*}
            {\\|(\\partial n/\\partial\\varphi)^T n^*\\|^2}
            \\Big(\\lambda_2 D - n^{*T}\\frac{\\partial n}{\\partial\\theta}\\dot\\theta
            - n^T \\dot n^*\\Big), \\quad D \\ge D_s; \\qquad \\dot\\varphi = 0, \\quad D < D_s.
        """
        D, drift, b = self.drift_and_gain(t, theta, dtheta, phi, J, frames, n_star)
        off = D < self.D_s or (self.D_on is not None and not was_active and D < self.D_on)
        if off:
            if self.dead_zone == "drift":
                return self.least_norm_rate(t, b, drift, D, phi), D, False
            return np.zeros(self.model.gripper_dof), D, False
        # (4.8): bᵀφ̇ = λ2 D − n*ᵀ(∂n/∂θ)θ̇ − nᵀṅ* = λ2 D + Ḋ₀
        return self.least_norm_rate(t, b, self.lam2 * D + drift, D, phi), D, True

    def drift_and_gain(self, t, theta, dtheta, phi, J=None, frames=None, n_star=None):
        """D, its rate with φ̇ = 0, Ḋ₀ = −nᵀṅ* − n*ᵀ(∂n/∂θ)θ̇, and b = (∂n/∂φ)ᵀ n*, so that
        (4.6) reads Ḋ = Ḋ₀ − bᵀφ̇.

        Parameters
        ----------
        t : float
            The time (s).
        theta : array (N,)
            Joint angles θ (rad).
        dtheta : array (N,)
            Joint speeds θ̇ (rad/s).
        phi : array (3,)
            Gripper angles φ.
        J : array (3, N), optional
            The Jacobian at θ, if already at hand.
        frames : Frames, optional
            The forward pass at θ, if already at hand.
        n_star : array (3,), optional
            A fixed orientation target (the grasp-radius option); default n* = (p* −
            p)/‖p* − p‖.

        Returns
        -------
        (D, drift, b)
            D, Ḋ₀ and b (3,).
        """
        ns, dns, n, dn_dth, dn_dphi, D = self.orientation_terms(t, theta, dtheta, phi, J, frames,
                                                                n_star)
        drift = -float(n @ dns) - float(ns @ (dn_dth @ dtheta))
        return D, drift, dn_dphi.T @ ns

    def least_norm_rate(self, t, b, rate, D, phi):
        """The least-norm φ̇ with bᵀφ̇ = ``rate``; stops where b vanishes (n* = −n, or a
        gimbal configuration of the gripper) instead of dividing by zero.

        Parameters
        ----------
        t : float
            The time (s).
        b : array (3,)
            (∂n/∂φ)ᵀ n*.
        rate : float
            The wanted bᵀφ̇.
        D : float
            D at t (in the message).
        phi : array (3,)
            Gripper angles φ.

        Returns
        -------
        ndarray (3,)
            φ̇ = b · rate / ‖b‖²; :class:`ControllerSingularity` where ‖b‖ falls
            below ``min_gain``.
        """
        nb = float(b @ b)
        if not nb > self.min_gain**2:
            what = "n* = −n" if D > 1.9 else "a gimbal configuration of the gripper"
            raise ControllerSingularity(
                f"(4.9) is singular at t = {t:.4f} s: ‖(∂n/∂φ)ᵀ n*‖ = {np.sqrt(nb):.3g} "
                f"({what}), D = {D:.4g}, φ = {np.round(phi, 4).tolist()}")
        return b * (rate / nb)

    def __call__(self, t, theta, dtheta, phi, n_star=None, period=None,
                 was_active=True) -> ControlOutput:
        """Q and φ̇ at one sample. ``period`` (T) is needed by the ``"mid"`` options;
        ``was_active`` (the law's mode at the previous sample) by the hysteresis."""
        Q, dd, J, f, cond = self.torques(t, theta, dtheta, period)
        dphi, D, active = self.gripper_rates(t, theta, dtheta, phi, J, f, n_star, was_active)
        if self.gripper_at == "mid":
            h = 0.5 * _need_period(period, "gripper_at")
            th_m = theta + h * dtheta + 0.5 * h * h * dd
            dphi, _, active = self.gripper_rates(t + h, th_m, dtheta + h * dd, phi + h * dphi,
                                                 n_star=n_star, was_active=was_active)
        return ControlOutput(Q, dd, dphi, D, active, cond, J, f.p)


def _need_period(period, option):
    if period is None or not period > 0:
        raise ValueError(f"{option}='mid' needs the sampling period: call the controller "
                         f"with period=T (robot.simulate.simulate does), got {period!r}")
    return float(period)
