"""Why d_a leaves the dead zone when the loop is sampled: Ḋ split into its terms over each
sampling period (the mechanism behind the paper's Fig. 3 claim).

With unit vectors n and n*, D = ½‖n* − n‖² = 1 − n*ᵀn, and along any motion (4.6)

    Ḋ = −nᵀṅ* − n*ᵀ(∂n/∂θ)(θ̇_task + θ̇_null) − n*ᵀ(∂n/∂φ) φ̇_held,

with θ̇_task = J⁺Jθ̇ (the part that moves p) and θ̇_null = (I − J⁺J)θ̇ (the self-motion).
The held gripper rate is split once more into the rate the continuous law (4.9) would
apply at that instant, dead zone included, and what the hold adds:

    φ̇_held = φ̇_law(t) + (φ̇_held − φ̇_law(t)).

:func:`direction_budget` integrates each of the five terms over every period of a run
(Gauss–Legendre nodes, the state between samples rebuilt from the logged sample and the
held controls), so that their sum is the period's ΔD (a closure the tests check), and
it evaluates d_a at the nodes too: the maximum *between* samples, which the logged d_a
cannot see.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from theory.integrate import SolverSettings, integrate

from .. import kinematics
from ..backends import held_torque_rhs
from ..controller import VelocityAccelerationController
from ..paper import CLAIM_LEVEL, CLAIM_TIME

__all__ = ["TERMS", "DirectionBudget", "direction_budget", "dense_direction_error",
           "period_states", "Excursion", "excursions"]

#: the terms of Ḋ, in the order of the module docstring
TERMS = ("target", "task", "null", "law", "hold")

_TIGHT = SolverSettings(rtol=1e-12, atol=1e-12)


def period_states(controller: VelocityAccelerationController, result, k, times):
    """(θ, θ̇, φ) at ``times`` (inside [t_k, t_k + T]) rebuilt from logged sample ``k`` and
    the controls held from it: Q (integrated by DOP853 at 1e-12 on the generated
    dynamics) or θ̈ (exactly quadratic), and φ̇ (φ linear).

    Parameters
    ----------
    controller : VelocityAccelerationController
        The paper's controller (its model, gains and target).
    result : SimulationResult
        The run.
    k : int
        The index of the sample that starts the period.
    times : array
        Times inside [t_k, t_k + T].

    Returns
    -------
    (theta, dtheta, phi)
        Arrays with one row per time.
    """
    T = result.period
    t0 = result.t[k]
    times = np.asarray(times, dtype=float)
    if np.any(times < t0 - 1e-12) or np.any(times > t0 + T + 1e-12):
        raise ValueError(f"times must lie in the period [{t0}, {t0 + T}] of sample {k}")
    th0, dth0, ph0 = result.theta[k], result.dtheta[k], result.phi[k]
    s = (times - t0)[:, None]
    phi = ph0 + s * result.dphi[k]
    if result.hold == "acceleration":
        dd = result.ddtheta[k]
        return th0 + s * dth0 + 0.5 * s**2 * dd, dth0 + s * dd, phi
    if result.hold != "torque":
        raise ValueError(f"period_states needs a sampled run (hold 'torque' or "
                         f"'acceleration'), got hold {result.hold!r}")
    N = controller.model.dof
    run = integrate(held_torque_rhs(controller.dynamics, result.Q[k]),
                    (t0, t0 + T), np.concatenate([th0, dth0]), _TIGHT)
    if not run.ok:
        raise RuntimeError(f"period {k} (t = {t0:g} s) could not be rebuilt: {run.message}")
    y = run(times).T
    return y[:, :N], y[:, N:], phi


def _terms_at(controller, t, theta, dtheta, phi, dphi_held):
    """The five terms of Ḋ and d_a at one instant."""
    out = controller.orientation_terms(t, theta, dtheta, phi)
    ns, dns, n, dn_dth, dn_dphi, D = out
    J = kinematics.jacobian(controller.model, theta)
    task = kinematics.least_norm(J, J @ dtheta)
    b = dn_dphi.T @ ns
    law_rate, _, _ = controller.gripper_rates(t, theta, dtheta, phi)
    return (np.array([-float(n @ dns), -float(ns @ (dn_dth @ task)),
                      -float(ns @ (dn_dth @ (dtheta - task))), -float(b @ law_rate),
                      -float(b @ (dphi_held - law_rate))]), np.sqrt(2.0 * D))


class Excursion(NamedTuple):
    """A run of consecutive samples with d_a at or above a level."""

    start: float            # the first sample above (s)
    samples: int            # how many samples in a row
    peak: float             # the largest d_a among them
    after_dead_zone: bool   # the sample before it was in the dead zone (φ̇ = 0 held after it)


def excursions(result, level=CLAIM_LEVEL, t_from=CLAIM_TIME) -> list:
    """Every excursion of d_a to ``level`` or above after ``t_from``, at the samples of a run:
    the events behind Fig. 3's claim failing.

    Parameters
    ----------
    result : SimulationResult
        A run.
    level : float
        The d_a level (the claim's 0.1).
    t_from : float
        Only samples after this time (s).

    Returns
    -------
    list of Excursion
    """
    idx = np.nonzero((result.t > t_from) & (result.d_a >= level))[0]
    if not idx.size:
        return []
    out = []
    for group in np.split(idx, np.nonzero(np.diff(idx) > 1)[0] + 1):
        k = int(group[0])
        out.append(Excursion(float(result.t[k]), int(group.size),
                             float(result.d_a[group].max()),
                             bool(k > 0 and not result.active[k - 1])))
    return out


@dataclass(frozen=True)
class DirectionBudget:
    """ΔD of every period of a run, split into :data:`TERMS`.

    Attributes
    ----------
    t : (K,) start t_k of each period
    dD : (K,) D(t_{k+1}) − D(t_k) from the logged d_a
    terms : (K, 5) the integral of each term over the period
    active : (K,) the orientation law active at t_k (φ̇_held ≠ 0)
    t_nodes, d_a_nodes : (K, G) d_a at the quadrature nodes inside each period
    D_start : (K,) D(t_k)
    hold, period : the run's reading
    """

    t: np.ndarray
    dD: np.ndarray
    terms: np.ndarray
    active: np.ndarray
    t_nodes: np.ndarray
    d_a_nodes: np.ndarray
    D_start: np.ndarray
    hold: str
    period: float

    @property
    def closure(self) -> np.ndarray:
        """Σ terms − ΔD per period (zero up to quadrature and integrator error)."""
        return self.terms.sum(axis=1) - self.dD

    def term(self, name) -> np.ndarray:
        """The integrals of one term of (4.6) over every period.

        Parameters
        ----------
        name : str
            One of :data:`TERMS`.

        Returns
        -------
        ndarray (K,)
        """
        return self.terms[:, TERMS.index(name)]

    def exceeding(self, level=0.1, t_from=2.5) -> np.ndarray:
        """Periods after ``t_from`` in which d_a rises to or above ``level`` (at the end
        sample or between samples) from below it at t_k.

        Parameters
        ----------
        level : float
            The d_a level (the claim's 0.1).
        t_from : float
            Only periods starting after this time (s).

        Returns
        -------
        ndarray of int
            The indices of those periods.
        """
        d_a_start = np.sqrt(2.0 * np.maximum(self.D_start, 0.0))
        top = np.maximum(self.d_a_nodes.max(axis=1), np.sqrt(2.0 * np.maximum(
            self.D_start + self.dD, 0.0)))
        return (self.t >= t_from) & (d_a_start < level) & (top >= level)


def direction_budget(controller: VelocityAccelerationController, result,
                     nodes: int = 10) -> DirectionBudget:
    """Split ΔD over every period of a sampled run (Q or θ̈ held) into :data:`TERMS`.

    ``nodes`` Gauss–Legendre nodes per period serve both the quadrature and the dense
    look at d_a (10 by default). Runs with a frozen n* (the grasp-radius option) are
    refused: their n* is not the paper's.

    Parameters
    ----------
    controller : VelocityAccelerationController
        The paper's controller (its model, gains and target).
    result : SimulationResult
        A sampled run of that controller.
    nodes : int
        Gauss–Legendre nodes per period.

    Returns
    -------
    DirectionBudget
        Per period: ΔD, the integral of each term, and d_a at the nodes.
    """
    if result.grasp_time is not None:
        raise ValueError("direction_budget needs the paper's n* (a run without a grasp radius)")
    if not int(nodes) >= 2:
        raise ValueError(f"nodes must be an integer >= 2, got {nodes!r}")
    x, w = np.polynomial.legendre.leggauss(int(nodes))
    T = result.period
    K = len(result.t) - 1
    terms = np.zeros((K, len(TERMS)))
    t_nodes = np.zeros((K, len(x)))
    d_a_nodes = np.zeros((K, len(x)))
    for k in range(K):
        tau = result.t[k] + 0.5 * T * (x + 1.0)
        th, dth, ph = period_states(controller, result, k, tau)
        for i, t in enumerate(tau):
            vals, d_a = _terms_at(controller, t, th[i], dth[i], ph[i], result.dphi[k])
            terms[k] += 0.5 * T * w[i] * vals
            d_a_nodes[k, i] = d_a
        t_nodes[k] = tau
    D = 0.5 * result.d_a**2
    return DirectionBudget(result.t[:-1], np.diff(D), terms, np.asarray(result.active[:-1]),
                           t_nodes, d_a_nodes, D[:-1], result.hold, T)


def dense_d_a(controller: VelocityAccelerationController, result, points: int = 10):
    """d_a at ``points`` equally spaced instants inside every period (ends excluded):
    returns (t (K, points), d_a (K, points)). Cheaper than :func:`direction_budget` when
    only the between-sample maximum is wanted."""
    if result.grasp_time is not None:
        raise ValueError("dense_d_a needs the paper's n* (a run without a grasp radius)")
    K = len(result.t) - 1
    frac = (np.arange(1, int(points) + 1)) / (int(points) + 1)
    ts = result.t[:K, None] + result.period * frac[None, :]
    out = np.zeros_like(ts)
    dynamics = controller.dynamics      # the controller's kinematics: one pass gives p and n
    for k in range(K):
        th, _, ph = period_states(controller, result, k, ts[k])
        for i, t in enumerate(ts[k]):
            f = dynamics.frames(th[i], None, ph[i])
            d = controller.target.jet(t)[0] - f.p
            n = dynamics.pointing(th[i], ph[i], f)[0]
            out[k, i] = np.linalg.norm(d / np.linalg.norm(d) - n)
    return ts, out


def dense_direction_error(budget: DirectionBudget, result, t_from=2.5):
    """(max d_a at the samples, max d_a at samples and between them) over t > ``t_from``.

    Parameters
    ----------
    budget : DirectionBudget
        The split of the run (:func:`direction_budget`), which holds d_a at its
        nodes.
    result : SimulationResult
        The run.
    t_from : float
        Only t > ``t_from`` counts (the claim's 2.5 s).

    Returns
    -------
    (float, float)
        Max d_a at the samples, and at the samples and between them.
    """
    at_samples = float(result.d_a[result.t > t_from].max())
    inner = budget.d_a_nodes[budget.t_nodes > t_from]
    return at_samples, max(at_samples, float(inner.max()) if inner.size else at_samples)
