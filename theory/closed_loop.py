"""The closed loop (3.3) driven by a given target, and the independent confirmation of
the counter-examples of Theorems 3.1 and 3.2.

.. math:: x^{(l)} = \\tilde f[x(0, l-1)] + P(x)\\,\\tilde h[x(0, l-1), y^*(0, k)]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InputShapeError
from .integrate import Integration, SolverSettings, StopIntegration, integrate
from .numeric import FeedbackLaw, NumericSystem, jet_array, numeric_law, numeric_system
from .responses import jet_labels, time_response

__all__ = ["closed_loop_acceleration", "ClosedLoopResponse", "simulate_closed_loop",
           "Confirmation", "confirm_untrackable"]


def _cond(A, limit=np.inf):
    """The 2-norm condition number, or any number below ``limit`` where it is below it
    (the closed loop asks at every right-hand side only whether it is).

    A 1×1 matrix needs no SVD (1, or inf at 0); a non-finite entry gives inf. For a 2×2 one,
    ‖A‖_F² / |det A| = (σ1² + σ2²)/(σ1 σ2) ≥ σ1/σ2 bounds the condition number from
    above: where the bound is below ``limit`` it is returned, and the SVD runs only where
    it is not (so the guard decides as the SVD would, without computing one).
    """
    if A.shape == (1, 1):
        a = abs(float(A[0, 0]))
        return 1.0 if 0.0 < a < np.inf else np.inf
    if A.shape == (2, 2):
        (a, b), (c, d) = A.tolist()
        det = abs(a * d - b * c)
        if det > 0:
            bound = (a * a + b * b + c * c + d * d) / det
            if bound < limit:
                return bound
    if not np.all(np.isfinite(A)):
        return np.inf               # as for 1×1 (the SVD would not converge)
    return np.linalg.cond(A)


def closed_loop_acceleration(system: NumericSystem, law: FeedbackLaw, t, x_jet, y_jet):
    """x^(l) of the closed loop (3.3a) at one instant, guarded.

    Raises :class:`StopIntegration` (status ``"singular"`` or ``"nonfinite"``) where
    P or J Jᵀ is numerically singular (condition number above
    ``system.max_condition``) or the law returns non-finite values.

    Parameters
    ----------
    system : NumericSystem
        The system (3.1).
    law : FeedbackLaw
        The feedback law.
    t : float
        The time.
    x_jet : array (l, n)
        x, ẋ, …, x^(l-1).
    y_jet : array (k, m)
        The target's jet, as many derivatives as the law uses.

    Returns
    -------
    ndarray (n,)
        x^(l).
    """
    x = x_jet[0]
    J = system.jacobian(x)
    cond_JJt = _cond(J @ J.T, system.max_condition)
    if not cond_JJt < system.max_condition:
        raise StopIntegration("singular", f"J Jᵀ is singular at t = {t:.6g} "
                              f"(cond = {cond_JJt:.3g} > {system.max_condition:.3g}), x = {x}")
    P = system.input_matrix(x)
    cond_P = _cond(P, system.max_condition)
    if not cond_P < system.max_condition:
        raise StopIntegration("singular", f"P(x) is singular at t = {t:.6g} "
                              f"(cond = {cond_P:.3g}), x = {x}")
    u = np.asarray(law(t, x_jet, y_jet[: law.target_order + 1]), dtype=float)
    if u.shape != (system.n,):
        raise InputShapeError(f"law returned shape {u.shape}; expected ({system.n},)")
    if not np.all(np.isfinite(u)):
        raise StopIntegration("nonfinite", f"the law returned non-finite u = {u} at t = {t:.6g}")
    return system.drift(x_jet) + P @ u, J


@dataclass(frozen=True)
class ClosedLoopResponse:
    """A run of the closed loop (3.3) against a given target.

    ``x[i]`` is the (l, n) jet at ``t[i]``, ``target[i]`` the target jet,
    ``output[i]`` = g(x(t_i)) and ``error[i]`` = y − y* (Section 3's sign).
    """

    t: np.ndarray
    x: np.ndarray
    output: np.ndarray
    target: np.ndarray
    error: np.ndarray
    integration: Integration

    @property
    def error_norm(self):
        return np.linalg.norm(self.error, axis=-1)

    @property
    def status(self) -> str:
        return self.integration.status

    def to_time_response(self, state_names=None):
        """This run as ``control.TimeResponseData``: states the jet of x, inputs the
        target's jet, outputs y and e; ``success``/``message`` from the integration.

        Parameters
        ----------
        state_names : list of str, optional
            Labels of x's components (default ``x1``, …).

        Returns
        -------
        control.TimeResponseData
        """
        N, l, n = self.x.shape
        m = self.output.shape[1]
        names = state_names or [f"x{i + 1}" for i in range(n)]
        k = self.target.shape[1]
        return time_response(
            self.t, np.hstack([self.output, self.error]),
            [f"y{i + 1}" for i in range(m)] + [f"e{i + 1}" for i in range(m)],
            states=self.x.reshape(N, -1), state_labels=jet_labels(names, l),
            inputs=self.target.reshape(N, -1),
            input_labels=jet_labels([f"ystar{i + 1}" for i in range(m)], k),
            status=self.integration.status, message=self.integration.message,
            title="closed loop (3.3)")


def simulate_closed_loop(system, law, target, x0, t_final, parameter_values=None,
                         settings: SolverSettings | None = None, n_points: int = 401):
    """Simulate (3.3) with the law ``law`` against the target ``target``.

    Parameters
    ----------
    system : TrackingSystem or NumericSystem
    law : sympy Matrix, callable ``law(t, x_jet, y_star_jet)`` or FeedbackLaw
        The law receives the target's derivatives up to its ``target_order``.
    target : callable ``t -> (k, m)``
        The target's jet (value and derivatives, k ≥ target_order + 1), e.g. the
        dense target of a counter-example.
    x0 : array (l, n)
        Initial jet of x.
    t_final : float
        Horizon.
    parameter_values : dict, optional
        Values of the system's symbolic parameters (symbol or name → number).
    settings : SolverSettings, optional
        Default DOP853, rtol = atol = 1e-12.
    n_points : int
        Number of logged time points.

    Returns
    -------
    ClosedLoopResponse
        Times, the jet of x, y, the target, the error e = y − y*, and the
        integration (status, settings).

    Examples
    --------
    The double integrator ẍ = u under (3.8) with (λ1, λ2) = (3, 2), tracking y* = sin t
    from x(0) = 1 at rest: e(0) = 1 and ė(0) = −1, so ë + 3ė + 2e = 0 gives e(t) = e⁻ᵗ:

    >>> import numpy as np
    >>> from theory import TrackingSystem, tracking_law
    >>> s = TrackingSystem(["x"], drift=[0], input_matrix=[[1]], output=["x"], order=2)
    >>> def target(t):
    ...     return np.array([[np.sin(t)], [np.cos(t)], [-np.sin(t)]])
    >>> run = simulate_closed_loop(s, tracking_law(s, (3, 2)), target, x0=[[1.0], [0.0]],
    ...                            t_final=2.0)
    >>> run.status, bool(np.allclose(run.error[:, 0], np.exp(-run.t), atol=1e-9))
    ('ok', True)
    """
    ns = numeric_system(system, parameter_values)
    fl = numeric_law(system, law, parameter_values)
    l, n, m = ns.order, ns.n, ns.m
    x0 = jet_array(x0, l, n, "x0")
    if not callable(target):
        raise TypeError("target must be a callable t -> (k, m) array of derivatives")
    probe = np.asarray(target(0.0), dtype=float)
    if probe.ndim != 2 or probe.shape[1] != m or probe.shape[0] < fl.target_order + 1:
        raise InputShapeError(f"target(0) has shape {probe.shape}; expected "
                              f"({fl.target_order + 1} or more, {m})")

    def rhs(t, z):
        xj = z.reshape(l, n)
        xl, _ = closed_loop_acceleration(ns, fl, t, xj, np.asarray(target(t), dtype=float))
        return np.concatenate([xj[1:].reshape(-1), xl])

    run = integrate(rhs, (0.0, t_final), x0.reshape(-1), settings or SolverSettings())
    t = np.linspace(0.0, run.t_stop, n_points)
    xs = run(t).T.reshape(-1, l, n)
    ys = np.array([ns.output(xi[0]) for xi in xs])
    tg = np.array([np.asarray(target(ti), dtype=float) for ti in t])
    return ClosedLoopResponse(t, xs, ys, tg, ys - tg[:, 0, :], run)


@dataclass(frozen=True)
class Confirmation:
    """Independent re-simulation of a counter-example (see :func:`confirm_untrackable`).

    Attributes
    ----------
    without_feedforward : ClosedLoopResponse
        The defeated law from the counter-example's own x0 (error stays at ``expected_error``).
    without_feedforward_perturbed : ClosedLoopResponse
        The same law from a perturbed x0.
    with_feedforward : ClosedLoopResponse or None
        The Theorem 3.3 law from x0 (error → 0).
    max_deviation : float
        max_t ‖e(t) − expected_error(t)‖ of the first run.
    """

    without_feedforward: ClosedLoopResponse
    without_feedforward_perturbed: ClosedLoopResponse
    with_feedforward: ClosedLoopResponse | None
    expected_error: np.ndarray
    max_deviation: float


def confirm_untrackable(system, counterexample, law_without, law_with=None, perturbation=1e-3,
                        parameter_values=None, settings: SolverSettings | None = None):
    """Drive (3.3) with the counter-example's target in solves separate from its own.

    The target is the counter-example's dense target (a function of t); the runs
    use a different integrator (Radau by default) from the one that built it. The
    law without y*^(l) keeps the error the counter-example predicts; from a
    perturbed start it stays near it; the Theorem 3.3 law (``law_with``) drives the
    error to zero.

    Parameters
    ----------
    system : TrackingSystem or NumericSystem
        The system of the counter-example.
    counterexample : UntrackableTarget or WorkspaceUntrackableTarget
        Its target (``target_signal``) drives the new solves.
    law_without : sympy Matrix, callable or FeedbackLaw
        The law without y*^(l) that built it.
    law_with : optional
        The Theorem 3.3 law (None: that run is skipped).
    perturbation : float
        Size of the perturbation of the initial state.
    parameter_values : dict, optional
        Values of the system's symbolic parameters (symbol or name → number).
    settings : SolverSettings, optional
        The integrator and its tolerances (default as stated above).

    Returns
    -------
    Confirmation
        The runs and how far each error stays from the prediction.
    """
    settings = settings or SolverSettings(method="Radau", rtol=1e-10, atol=1e-10)
    cx = counterexample
    t_final = float(cx.t[-1])
    x0 = cx.x[0]
    n_points = len(cx.t)
    run = simulate_closed_loop(system, law_without, cx.target_signal, x0, t_final,
                               parameter_values, settings, n_points)
    rng = np.random.default_rng(0)
    x0p = x0 + perturbation * rng.standard_normal(x0.shape)
    pert = simulate_closed_loop(system, law_without, cx.target_signal, x0p, t_final,
                                parameter_values, settings, n_points)
    good = None
    if law_with is not None:
        good = simulate_closed_loop(system, law_with, cx.target_signal, x0, t_final,
                                    parameter_values, settings, n_points)
    expected = np.column_stack([np.interp(run.t, cx.t, cx.error[:, j])
                                for j in range(cx.error.shape[1])])
    dev = float(np.max(np.linalg.norm(run.error - expected, axis=-1)))
    return Confirmation(run, pert, good, expected, dev)
