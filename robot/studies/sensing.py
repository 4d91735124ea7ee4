"""What the controller knows of the arm and of the target, when it is not the truth
(not in the paper).

The paper's law takes θ, θ̇ and the target's p*, ṗ*, p̈* as exact. A real controller
samples them:

* :class:`JointSensor`: θ measured at each sample with additive Gaussian noise (σ rad per
  joint, a fixed seed), and θ̇ either exact or estimated by the backward difference of the
  measured θ, (θ_m,k − θ_m,k−1)/T, raw or through a first-order filter
  θ̇_f,k = a θ̇_f,k−1 + (1 − a) θ̇_d,k, a = e^(−T/τ). Passed to
  the law through :class:`robot.studies.imperfect.Measured`; the log keeps the true state.
* :class:`SampledTarget`: a target known only by its samples p*(t_j) (with additive noise
  of σ metres, fixed seed; between samples, the last one): ṗ* and p̈* are the backward
  differences
  (p*_k − p*_k−1)/T and (p*_k − 2p*_k−1 + p*_k−2)/T², raw or through the same filter.
  Used as the controller's ``target``; its noise-free samples are the true target.

Every noise sample is drawn from ``numpy.random.default_rng((seed, k))`` for sample k, so
a run is reproducible and independent of the order in which runs are made.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["JointSensor", "SampledTarget"]


def _filter_gain(period, tau):
    if tau is None:
        return 0.0
    if not (np.isfinite(tau) and tau > 0):
        raise ValueError(f"filter_tau must be None or a positive number of seconds, got {tau!r}")
    return float(np.exp(-period / tau))


def _check_noise(noise, seed):
    if not (np.isfinite(noise) and noise >= 0):
        raise ValueError(f"noise must be a non-negative number, got {noise!r}")
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")


@dataclass(frozen=True)
class JointSensor:
    """The joint measurements the controller gets (module docstring).

    Parameters
    ----------
    noise : float
        σ of the additive Gaussian noise on each measured joint angle (rad).
    rate : {"exact", "difference"}
        θ̇ as it is, or the backward difference of the measured θ.
    filter_tau : float, optional
        τ (s) of the first-order filter on the differenced θ̇ (None: raw).
    seed : int
        The noise seed.
    """

    noise: float = 0.0
    rate: str = "difference"
    filter_tau: float | None = None
    seed: int = 0

    def __post_init__(self):
        _check_noise(self.noise, self.seed)
        if self.rate not in ("exact", "difference"):
            raise ValueError(f"rate must be 'exact' or 'difference', got {self.rate!r}")
        if self.rate == "exact" and self.filter_tau is not None:
            raise ValueError("filter_tau filters the differenced rate: use it with "
                             "rate='difference'")
        if self.filter_tau is not None:
            _filter_gain(1.0, self.filter_tau)

    def stream(self, period, theta0, dtheta0):
        """A fresh measurement stream for one run (the state of the difference and filter).

        Parameters
        ----------
        period : float
            The sampling period T (s).
        theta0, dtheta0 : array (N,)
            The initial state; the rate estimate starts at the known θ̇(0).

        Returns
        -------
        callable
            ``measure(k, theta, dtheta) -> (theta_m, dtheta_m)`` for samples k = 0, 1, …
            in order.
        """
        a = _filter_gain(period, self.filter_tau)
        state = {"k": -1, "theta": None, "rate": np.array(dtheta0, dtype=float)}

        def measure(k, theta, dtheta):
            if k != state["k"] + 1:
                raise ValueError(f"a sensor stream reads samples in order: expected "
                                 f"{state['k'] + 1}, got {k}")
            noise = (np.random.default_rng((self.seed, k)).normal(0.0, self.noise, len(theta))
                     if self.noise else 0.0)
            th_m = np.asarray(theta, dtype=float) + noise
            if self.rate == "exact":
                rate = np.asarray(dtheta, dtype=float)
            elif state["theta"] is None:
                rate = state["rate"]
            else:
                rate = a * state["rate"] + (1 - a) * (th_m - state["theta"]) / period
            state.update(k=k, theta=th_m, rate=rate)
            return th_m, rate

        return measure


@dataclass(frozen=True)
class SampledTarget:
    """A target known only by its samples (module docstring); ``jet(t)`` at a sample time.

    Parameters
    ----------
    target : object with ``jet(t)``
        The true target; only its positions at t_j = jT are read.
    period : float
        The sampling period T (s).
    noise : float
        σ of the additive Gaussian noise on each sampled position (m).
    filter_tau : float, optional
        τ (s) of the first-order filter on the differenced ṗ* and p̈* (None: raw).
    seed : int
        The noise seed.
    """

    target: object
    period: float
    noise: float = 0.0
    filter_tau: float | None = None
    seed: int = 0

    def __post_init__(self):
        _check_noise(self.noise, self.seed)
        if not (np.isfinite(self.period) and self.period > 0):
            raise ValueError(f"period must be a positive number of seconds, got "
                             f"{self.period!r}")
        _filter_gain(self.period, self.filter_tau)
        object.__setattr__(self, "_estimates", {})     # sample k → its estimated jet

    @property
    def truth(self):
        """The true target (what :func:`robot.simulate.simulate` logs p* from)."""
        return self.target

    def sample(self, j) -> np.ndarray:
        """The measured p*(t_j) (the first sample is j = 0).

        Parameters
        ----------
        j : int
            The sample index.

        Returns
        -------
        ndarray (3,)
        """
        p = np.asarray(self.target.jet(j * self.period)[0], dtype=float)
        if self.noise:
            p = p + np.random.default_rng((self.seed, j)).normal(0.0, self.noise, 3)
        return p

    def jet(self, t) -> np.ndarray:
        """The estimated p*, ṗ*, p̈* at ``t``, from the samples up to t (between samples,
        the estimate of the last one: nothing newer is known).

        Parameters
        ----------
        t : float
            The time (s), ≥ 0.

        Returns
        -------
        ndarray (3, 3)
            Rows p*_k, the estimated ṗ* and p̈* (zero before two and three samples), k the
            last sample at or before ``t``.
        """
        if not t >= -1e-12:
            raise ValueError(f"a sampled target starts at t = 0; asked at t = {t}")
        k = int(np.floor(t / self.period + 1e-9))
        # the estimates are made once per sample, in order, and kept: the controller asks
        # for the same sample several times
        memo, a, T = self._estimates, _filter_gain(self.period, self.filter_tau), self.period
        for i in range(max(memo, default=-1) + 1, k + 1):
            p, vel, acc = self.sample(i), np.zeros(3), np.zeros(3)
            if i >= 1:
                prev = memo[i - 1]
                vel = a * prev[1] + (1 - a) * (p - prev[0]) / T
                raw_a = (p - 2 * prev[0] + memo[i - 2][0]) / T**2 if i >= 2 else np.zeros(3)
                acc = a * prev[2] + (1 - a) * raw_a
            memo[i] = np.vstack([p, vel, acc])
        return memo[k].copy()
