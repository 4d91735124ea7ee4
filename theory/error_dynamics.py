"""The error dynamics of Theorem 3.3 with python-control, continuous and sampled.

Continuous time: e^(l) + λ1 e^(l-1) + … + λl e = w (w = 0 is the free system).

Sampled data (the *idealised* loop): the plant is a chain of l integrators
y^(l) = v; at t_k = kT the law computes

    v_k = y*^(l)(t_k) + Σ_i λ_i (y*^(l-i)(t_k) − y^(l-i)(t_k))

and holds it on [t_k, t_{k+1}). This is the best a zero-order-hold controller can
do when the plant's l-th derivative is exactly what is commanded; the robot's hold
modes (holding the torque Q, or θ̈) differ from it and are simulated in
:mod:`robot.simulate`.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import factorial
from typing import TYPE_CHECKING

import numpy as np
from scipy import linalg, optimize

from .hurwitz import check_hurwitz

if TYPE_CHECKING:               # python-control loads where a method needs it
    import control

__all__ = ["ErrorDynamics", "SteadyStateCircle", "SampledDesign", "sampled_design"]


@dataclass(frozen=True)
class SteadyStateCircle:
    """Steady tracking error of the idealised sampled loop on a circle of radius R, speed ω.

    ``tau`` samples one period [0, T]; ``magnitude[i]`` is ‖e‖ at t_k + tau[i] (the
    same for every k: the error vector rotates with the target).
    """

    period: float
    radius: float
    omega: float
    tau: np.ndarray
    magnitude: np.ndarray

    @property
    def at_samples(self) -> float:
        return float(self.magnitude[0])

    @property
    def min(self) -> float:
        return float(self.magnitude.min())

    @property
    def max(self) -> float:
        return float(self.magnitude.max())


class ErrorDynamics:
    """e^(l) + λ1 e^(l-1) + … + λl e = w as python-control models.

    Parameters
    ----------
    gains : sequence (λ1, …, λl)
        Hurwitz (checked).
    dim : int
        Dimension of the error vector; the model is block-diagonal, one companion
        block per axis (the robot's error is 3-D). States are ordered axis by axis:
        (e_1, ė_1, …, e_1^(l-1), e_2, …).
    delay : {0, 1}
        Computation delay of the sampled loop in periods: with 1, the command computed
        from the samples at t_k is applied on [t_{k+1}, t_{k+2}) (the sampled models then
        carry the held command as one more state per axis). The continuous model is the
        same for both.
    """

    def __init__(self, gains, dim: int = 1, delay: int = 0):
        self.gains = tuple(float(g) for g in check_hurwitz(gains))
        if not isinstance(dim, (int, np.integer)) or dim < 1:
            raise ValueError(f"dim must be a positive integer, got {dim!r}")
        if delay not in (0, 1):
            raise ValueError(f"delay must be 0 or 1 (periods), got {delay!r}")
        self.delay = int(delay)
        self.order = l = len(self.gains)
        self.dim = dim
        A1 = np.zeros((l, l))
        A1[:-1, 1:] = np.eye(l - 1)
        A1[-1, :] = -np.array(self.gains[::-1])
        B1 = np.zeros((l, 1))
        B1[-1, 0] = 1.0
        C1 = np.zeros((1, l))
        C1[0, 0] = 1.0
        I = np.eye(dim)
        self.A, self.B, self.C = np.kron(I, A1), np.kron(I, B1), np.kron(I, C1)
        self._block = (A1, B1, C1)

    # -- continuous time ---------------------------------------------------------
    @property
    def model(self) -> control.StateSpace:
        """The continuous-time model, input w, output e."""
        import control        # python-control is loaded where it is used (it takes a second)
        return control.ss(self.A, self.B, self.C, np.zeros((self.dim, self.dim)))

    def characteristic_polynomial(self) -> np.ndarray:
        """Coefficients of s^l + λ1 s^(l-1) + … + λl, highest power first.

        Returns
        -------
        ndarray (l + 1,)
        """
        return np.array((1.0,) + self.gains)

    def poles(self) -> np.ndarray:
        """The roots of :meth:`characteristic_polynomial`: the continuous error equation's poles.

        Returns
        -------
        ndarray of complex
            Sorted.
        """
        return np.sort_complex(np.roots(self.characteristic_polynomial()))

    def damping(self):
        """(natural frequencies, damping ratios, poles) of one axis, as ``control.damp``.

        Returns
        -------
        (wn, zeta, poles)
            Arrays of the continuous error equation's poles.
        """
        import control
        wn, zeta, poles = control.damp(control.ss(*self._block, 0), doprint=False)
        return wn, zeta, poles

    def free_response(self, initial_error, t_final=None, n_points=501):
        """Free response from the initial error jet, as ``control.TimeResponseData``.

        ``initial_error`` has shape (l, dim) (rows e, ė, …) or (l,) for dim = 1.

        Parameters
        ----------
        initial_error : array (l, dim) or (l,)
            The error jet at t = 0.
        t_final : float, optional
            Horizon (default 8 divided by the smallest absolute real part of the poles).
        n_points : int
            Number of time points.

        Returns
        -------
        control.TimeResponseData
        """
        e0 = np.asarray(initial_error, dtype=float)
        if e0.shape == (self.order,) and self.dim == 1:
            e0 = e0[:, None]
        if e0.shape != (self.order, self.dim):
            raise ValueError(f"initial_error has shape {e0.shape}; expected "
                             f"({self.order}, {self.dim}) (rows e, ė, … per axis)")
        if t_final is None:
            t_final = 8.0 / min(abs(self.poles().real))
        t = np.linspace(0.0, float(t_final), n_points)
        x0 = e0.T.reshape(-1)        # axis by axis
        import control
        return control.initial_response(self.model, T=t, X0=x0)

    def free_error(self, initial_error, t):
        """Closed form e(t) = C exp(A t) x0 of the free system, shape (len(t), dim).

        Parameters
        ----------
        initial_error : array (l, dim) or (l,)
            The error jet e(0), ė(0), …
        t : array
            Times.

        Returns
        -------
        ndarray (len(t), dim)
            e(t).
        """
        e0 = np.asarray(initial_error, dtype=float).reshape(self.order, self.dim)
        x0 = e0.T.reshape(-1)
        return np.array([self.C @ linalg.expm(self.A * ti) @ x0 for ti in np.atleast_1d(t)])

    # -- the idealised sampled-data loop ------------------------------------------
    def _integrator_chain(self, T):
        """Exact discretisation of y^(l) = v with v held: (Ad, Bd) for one axis."""
        l = self.order
        Ad = np.array([[T ** (j - i) / factorial(j - i) if j >= i else 0.0 for j in range(l)]
                       for i in range(l)])
        Bd = np.array([[T ** (l - i) / factorial(l - i)] for i in range(l)])
        return Ad, Bd

    def _check_period(self, T):
        if not (isinstance(T, (int, float, np.floating)) and np.isfinite(T) and T > 0):
            raise ValueError(f"sampling period T must be a positive number, got {T!r}")

    def sampled_closed_loop(self, T) -> control.StateSpace:
        """The sampled loop's discrete closed-loop model, x_{k+1} = (Ad − Bd K) x_k + Bd r_k.

        x = (y, ẏ, …, y^(l-1)) at t_k per axis; r_k = y*^(l)(t_k) + Σ λ_i y*^(l-i)(t_k).
        The same matrix propagates the error jet when the target is polynomial of
        degree < l + 1 over a period; in general the target adds a forcing term. With
        ``delay=1`` the state per axis is (x_k, u_k), u_k the command held on
        [t_k, t_{k+1}), computed at t_{k-1}: x_{k+1} = Ad x_k + Bd u_k, u_{k+1} = r_k − K x_k.

        Parameters
        ----------
        T : float
            The sampling period.

        Returns
        -------
        control.StateSpace
            Discrete-time, ``dt = T``.
        """
        self._check_period(T)
        Acl, Bcl, Ccl = self._loop(T)
        I = np.eye(self.dim)
        import control
        return control.ss(np.kron(I, Acl), np.kron(I, Bcl), np.kron(I, Ccl),
                          np.zeros((self.dim, self.dim)), dt=T)

    def _loop(self, T):
        """One axis of the sampled loop: (A, B, C) with input r_k. With a delay the state is
        (x_k, u_k), u_k the command held on [t_k, t_{k+1}), computed at t_{k-1}."""
        Ad, Bd = self._integrator_chain(T)
        K = np.array([self.gains[::-1]])
        C = self._block[2]
        if self.delay == 0:
            return Ad - Bd @ K, Bd, C
        l = self.order
        A = np.block([[Ad, Bd], [-K, np.zeros((1, 1))]])
        B = np.zeros((l + 1, 1))
        B[-1, 0] = 1.0
        return A, B, np.hstack([C, np.zeros((1, 1))])

    def sampled_poles(self, T) -> np.ndarray:
        """Eigenvalues of the sampled loop's matrix at period ``T`` (:meth:`sampled_closed_loop`).

        Parameters
        ----------
        T : float
            The sampling period.

        Returns
        -------
        ndarray of complex
        """
        return np.linalg.eigvals(self._loop(T)[0])

    def spectral_radius(self, T) -> float:
        """The largest modulus of :meth:`sampled_poles`: below 1 the sampled loop is stable.

        Parameters
        ----------
        T : float
            The sampling period.

        Returns
        -------
        float
        """
        return float(np.max(np.abs(self.sampled_poles(T))))

    def is_stable(self, T) -> bool:
        """Whether the idealised sampled loop is stable at period ``T`` (spectral radius below 1).

        Parameters
        ----------
        T : float
            The sampling period.

        Returns
        -------
        bool
        """
        self._check_period(T)
        return self.spectral_radius(T) < 1.0

    def critical_sampling_period(self, t_max: float = 100.0) -> float:
        """T_c: the sampled loop is stable for 0 < T < T_c (inf if stable up to ``t_max``).

        For small T the poles are ≈ exp(s_i T) inside the unit circle; the first
        crossing of the spectral radius through 1 is bracketed on a log grid and
        located with Brent's method.

        Parameters
        ----------
        t_max : float
            The largest period searched.

        Returns
        -------
        float
            T_c, or inf.

        Examples
        --------
        With θ̈ held the sampled loop of ë + λ1 ė + μ1 e = 0 is stable for
        T < min(2/λ1, 2λ1/μ1) (the Jury conditions, by hand):

        >>> round(ErrorDynamics((3, 2)).critical_sampling_period(), 6), round(2 / 3, 6)
        (0.666667, 0.666667)
        >>> round(ErrorDynamics((5, 6)).critical_sampling_period(), 6)   # 2/5, not 2·5/6
        0.4
        """
        grid = np.geomspace(1e-4 / max(1.0, max(abs(self.poles()))), t_max, 4000)
        rho = np.array([self.spectral_radius(T) for T in grid]) - 1.0
        idx = np.nonzero(rho >= 0)[0]
        if idx.size == 0:
            return np.inf
        i = idx[0]
        return float(optimize.brentq(lambda T: self.spectral_radius(T) - 1.0,
                                     grid[i - 1], grid[i], xtol=1e-14, rtol=1e-13))

    def steady_state_circle(self, T, radius=4.0, omega=np.pi / 2, n_points=201):
        """Steady error of the idealised sampled loop on a circle (the paper's by default).

        The target in the plane is the phasor R e^{jωt}; each axis is the same real
        linear system, so the error is the phasor E(τ) e^{jω t_k} on [t_k, t_k + T]:
        the error vector rotates with the target and its length ‖E(τ)‖ repeats every
        period. Exact (no simulation): x_k = X e^{jω k T} with
        X = (zI − Ad + Bd K)⁻¹ Bd ρ, z = e^{jωT}, ρ = R[(jω)^l + Σ λ_i (jω)^(l-i)].

        Parameters
        ----------
        T : float
            The sampling period.
        radius : float
            R (the paper's 4 m).
        omega : float
            ω (the paper's π/2 rad/s).
        n_points : int
            Points τ over one period.

        Returns
        -------
        SteadyStateCircle
            τ over one period and ‖E(τ)‖.
        """
        if not self.is_stable(T):
            raise ValueError(f"the sampled loop is unstable at T = {T} "
                             f"(T_c = {self.critical_sampling_period():.6g}); no steady state")
        l = self.order
        s = 1j * omega
        rho = radius * (s ** l + sum(self.gains[i - 1] * s ** (l - i) for i in range(1, l + 1)))
        z = np.exp(s * T)
        Acl, Bcl, _ = self._loop(T)
        W = np.linalg.solve(z * np.eye(len(Acl)) - Acl, Bcl[:, 0] * rho)
        X = W[:l]
        # the command held over [t_k, t_k + T): computed now, or one period earlier
        V = rho - (np.array([self.gains[::-1]]) @ X)[0] if self.delay == 0 else W[l]
        tau = np.linspace(0.0, T, n_points)
        y = sum(X[j] * tau ** j / factorial(j) for j in range(l)) + V * tau ** l / factorial(l)
        E = y - radius * np.exp(s * tau)
        return SteadyStateCircle(float(T), float(radius), float(omega), tau, np.abs(E))

    def __repr__(self):
        delay = f", delay={self.delay}" if self.delay else ""
        return f"ErrorDynamics(gains={self.gains}, dim={self.dim}{delay})"


@dataclass(frozen=True)
class SampledDesign:
    """What one choice of gains and sampling period gives (:func:`sampled_design`)."""

    gains: tuple
    period: float
    poles: np.ndarray            # continuous poles of the error equation
    sampled_poles: np.ndarray    # eigenvalues of the idealised sampled loop
    spectral_radius: float
    critical_period: float       # T_c
    steady_lag: float | None     # ‖e‖ at the samples on the paper's circle; None if unstable

    @property
    def stable(self) -> bool:
        return self.spectral_radius < 1.0


def sampled_design(gains, T) -> SampledDesign:
    """Poles, sampled poles, spectral radius, T_c and the steady lag on the paper's circle
    for ``gains`` = (λ1, …, λl) and the sampling period ``T`` (the quantities notebook 02's
    sliders show).

    Parameters
    ----------
    gains : sequence of float
        Hurwitz gains (checked).
    T : float
        Sampling period in seconds, > 0.

    Returns
    -------
    SampledDesign
        ``steady_lag`` is None when the sampled loop is unstable (T ≥ T_c).
    """
    ed = ErrorDynamics(gains)
    ed._check_period(T)
    rho = ed.spectral_radius(T)
    lag = ed.steady_state_circle(T).at_samples if rho < 1.0 else None
    return SampledDesign(ed.gains, float(T), ed.poles(), ed.sampled_poles(T), rho,
                         ed.critical_sampling_period(), lag)

