"""Theorems 3.1 and 3.2: targets that a law without y*^(l) can never track.

The augmented ODE (3.5) integrates the target as a state,

.. math::

    x^{(l)} = f[x(0, l-1), y(0, l-1)], \\qquad y^{(l)} = g_l[x(0, l-1), y(0, l-1)],

so that the target does exactly what the closed-loop output does, from initial
data in Γ (all derivatives equal, the values different). The error is then
constant (Theorem 3.1). With g replaced by g̃(x) = g(x + Δ) (3.7) the target stays
in the reachable set and its distance to the output stays ≥ a (Theorem 3.2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from .closed_loop import closed_loop_acceleration
from .errors import InputShapeError, LawOrderError
from .integrate import Integration, SolverSettings, integrate
from .numeric import jet_array, numeric_law, numeric_system
from .responses import jet_labels, time_response
from .symbolic import target_order_of

__all__ = ["TargetSignal", "UntrackableTarget", "WorkspaceUntrackableTarget",
           "untrackable_target", "workspace_untrackable_target"]


class TargetSignal:
    """A target known as a dense function of time: ``signal(t)`` is the (l+1, m) jet.

    Rows 0 … l-1 come from the dense interpolant of the augmented ODE; row l,
    y*^(l), is the right-hand side of (3.5) evaluated on it.
    """

    def __init__(self, integration: Integration, top, order, m, n):
        self._run, self._top, self.order, self.m, self._n = integration, top, order, m, n
        self.t_range = (float(integration.t[0]), integration.t_stop)

    def __call__(self, t):
        z = self._run(float(t))
        l, n, m = self.order, self._n, self.m
        yj = z[l * n:].reshape(l, m)
        return np.vstack([yj, self._top(float(t), z)])


class _RunStatus:
    """``status``, ``ok`` and ``to_time_response()`` of a counter-example run."""

    @property
    def status(self) -> str:
        return self.integration.status

    @property
    def ok(self) -> bool:
        return self.integration.ok

    def to_time_response(self, state_names=None):
        """The run as ``control.TimeResponseData``: states the jet of x, inputs the
        constructed target's jet y*, …, y*^(l), outputs y and e = y − y*."""
        N, l, n = self.x.shape
        m = self.output.shape[1]
        names = state_names or [f"x{i + 1}" for i in range(n)]
        return time_response(
            self.t, np.hstack([self.output, self.error]),
            [f"y{i + 1}" for i in range(m)] + [f"e{i + 1}" for i in range(m)],
            states=self.x.reshape(N, -1), state_labels=jet_labels(names, l),
            inputs=self.target.reshape(N, -1),
            input_labels=jet_labels([f"ystar{i + 1}" for i in range(m)], self.target.shape[1]),
            status=self.integration.status, message=self.integration.message,
            title=type(self).__name__)


@dataclass(frozen=True)
class UntrackableTarget(_RunStatus):
    """The counter-example of Theorem 3.1 (see :func:`untrackable_target`).

    Attributes
    ----------
    t : (N,) sample times
    x : (N, l, n) closed-loop jet of x
    target : (N, l+1, m) the untracked target y* and its derivatives up to l
    output : (N, m) g(x(t))
    error : (N, m) g(x(t)) − y*(t)
    expected_error : (m,) g(x0) − y0, the constant the error should equal
    max_deviation : max_t ‖error(t) − expected_error‖
    target_signal : TargetSignal, the target as a dense function of t
    integration : Integration (solver, settings, statistics, status)
    """

    t: np.ndarray
    x: np.ndarray
    target: np.ndarray
    output: np.ndarray
    error: np.ndarray
    expected_error: np.ndarray
    max_deviation: float
    target_signal: TargetSignal
    integration: Integration

    @property
    def relative_deviation(self) -> float:
        """max_deviation / max(1, ‖g(x0) − y0‖), the quantity of the 1e-8 bar."""
        return self.max_deviation / max(1.0, float(np.linalg.norm(self.expected_error)))


@dataclass(frozen=True)
class WorkspaceUntrackableTarget(_RunStatus):
    """The counter-example of Theorem 3.2 (see :func:`workspace_untrackable_target`).

    Besides the fields of :class:`UntrackableTarget` (``expected_error`` is here
    the time series g(x̃) − g(x̃ + Δ)):

    Attributes
    ----------
    separation : (N,) array
        ‖g(x̃(t) + Δ) − g(x̃(t))‖, equal to ‖error‖ by the theorem.
    infimum : float
        The minimum of ``separation`` along the run.
    known_bound : float or None
        The global a of ‖g(x + Δ) − g(x)‖ ≥ a, when known.
    target_consistency : float
        max_t ‖y*(t) − g(x̃(t) + Δ)‖ (the integrated target stays on the shifted output:
        it lies in the reachable set Ω).
    """

    t: np.ndarray
    x: np.ndarray
    target: np.ndarray
    output: np.ndarray
    error: np.ndarray
    shift: np.ndarray
    separation: np.ndarray
    infimum: float
    known_bound: float | None
    target_consistency: float
    target_signal: TargetSignal
    integration: Integration

    @property
    def bound_holds(self) -> bool | None:
        """infimum ≥ a (to 1e-9 relative), when a is known."""
        if self.known_bound is None:
            return None
        return self.infimum >= self.known_bound * (1 - 1e-9)


def _refuse_feedforward(system, law, parameter_values=None):
    """Theorems 3.1/3.2 are about laws (3.2) that use y* only up to order l-1."""
    l = system.order
    if isinstance(law, (sp.MatrixBase, list, tuple)):
        k = target_order_of(system, law)
        if k >= l:
            raise LawOrderError(
                f"law uses y*^({k}); Theorem 3.1/3.2 concern laws (3.2) that use the target's "
                f"derivatives only up to order l-1 = {l - 1}; drop the feedforward first "
                f"(theory.drop_feedforward)")
    fl = numeric_law(system, law, parameter_values)
    if fl.target_order >= l:
        raise LawOrderError(
            f"law {fl.name!r} declares target_order {fl.target_order}; Theorems 3.1/3.2 need "
            f"a law using y* only up to order l-1 = {l - 1}")
    return fl


def _augmented_run(ns, target_ns, fl, x0, y_jet0, t_final, settings, n_points):
    """Integrate (3.5) (or (3.7) when ``target_ns`` has a shifted output)."""
    l, n, m = ns.order, ns.n, ns.m

    def split(z):
        return z[: l * n].reshape(l, n), z[l * n:].reshape(l, m)

    def highest(t, z):
        xj, yj = split(z)
        xl, _ = closed_loop_acceleration(ns, fl, t, xj, yj)
        yl = target_ns.jacobian(xj[0]) @ xl + target_ns.output_drift(xj)   # g_l of (3.5)/(3.7)
        return xj, yj, xl, yl

    def top(t, z):
        return highest(t, z)[3]

    def rhs(t, z):
        xj, yj, xl, yl = highest(t, z)
        return np.concatenate([xj[1:].reshape(-1), xl, yj[1:].reshape(-1), yl])

    z0 = np.concatenate([x0.reshape(-1), y_jet0.reshape(-1)])
    run = integrate(rhs, (0.0, t_final), z0, settings or SolverSettings())
    signal = TargetSignal(run, top, l, m, n)
    t = np.linspace(0.0, run.t_stop, n_points)
    zs = run(t).T
    xs = zs[:, : l * n].reshape(-1, l, n)
    target = np.array([signal(ti) for ti in t]) if run.t_stop > 0 else \
        np.array([np.vstack([y_jet0, top(0.0, z0)])])
    output = np.array([ns.output(xi[0]) for xi in xs])
    return t, xs, target, output, signal, run


def untrackable_target(system, law, x0, y0, t_final, parameter_values=None,
                       settings: SolverSettings | None = None, n_points: int = 401):
    """Build and integrate the untrackable target of Theorem 3.1.

    Parameters
    ----------
    system : TrackingSystem or NumericSystem
    law : sympy Matrix or callable ``law(t, x_jet, y_star_jet)`` or FeedbackLaw
        A law of the form (3.2): it may use y*, …, y*^(l-1) only. A sympy law
        containing y*^(l) is refused (:class:`~theory.errors.LawOrderError`).
    x0 : array (l, n)
        x(0), ẋ(0), …, x^(l-1)(0).
    y0 : array (m,)
        y*(0), with y0 ≠ g(x0). The other initial target derivatives are put in Γ:
        y*^(i)(0) = g_i(x0, …, x_i).
    t_final : float
    parameter_values : dict, optional
        Values of the system's symbolic parameters (symbol or name → number).
    settings : SolverSettings
        Default DOP853, rtol = atol = 1e-12.
    n_points : int
        Number of logged time points.

    Returns
    -------
    UntrackableTarget
        With ``status`` "ok" or the reason and time of a stop.

    Examples
    --------
    Theorem 3.1 on a pendulum-like system: the law (3.8) without ÿ* (a law of the form (3.2))
    meets a target it never catches, the error staying at its initial g(x0) − y0:

    >>> import sympy as sp
    >>> from theory import TrackingSystem, drop_feedforward, jet_symbols
    >>> (x,), (dx,) = jet_symbols(["x"], 1)
    >>> s = TrackingSystem(["x"], drift=[-sp.sin(x) - 0.4 * dx], input_matrix=[[2 + sp.cos(x)]],
    ...                    output=[x + sp.sin(x) / 2], order=2)
    >>> law = drop_feedforward(s, s.tracking_law((3, 2)))
    >>> cx = untrackable_target(s, law, x0=[[0.3], [0]], y0=[0.2], t_final=2.0)
    >>> cx.status, bool(cx.max_deviation < 1e-9)
    ('ok', True)
    >>> e0 = 0.3 + float(sp.sin(0.3)) / 2 - 0.2
    >>> bool(abs(cx.error[0, 0] - e0) < 1e-12 and abs(cx.error[-1, 0] - e0) < 1e-9)
    True
    """
    ns = numeric_system(system, parameter_values)
    fl = _refuse_feedforward(system, law, parameter_values)
    l, n, m = ns.order, ns.n, ns.m
    x0 = jet_array(x0, l, n, "x0")
    y0 = np.asarray(y0, dtype=float).reshape(-1)
    if y0.shape != (m,) or not np.all(np.isfinite(y0)):
        raise InputShapeError(f"y0 must be {m} finite numbers, got {y0.tolist()}")
    _check_time(t_final)
    g_jet = ns.output_derivatives(x0)
    e0 = g_jet[0] - y0
    if not np.linalg.norm(e0) > 0:
        raise ValueError("y0 equals g(x0): Theorem 3.1 needs initial data in Γ, with g(x0) ≠ y0")
    y_jet0 = g_jet.copy()
    y_jet0[0] = y0
    t, xs, target, output, signal, run = _augmented_run(ns, ns, fl, x0, y_jet0, t_final,
                                                        settings, n_points)
    error = output - target[:, 0, :]
    dev = float(np.max(np.linalg.norm(error - e0, axis=-1)))
    return UntrackableTarget(t, xs, target, output, error, e0, dev, signal, run)


def _check_time(t_final):
    if not (isinstance(t_final, (int, float, np.floating)) and np.isfinite(t_final)
            and t_final > 0):
        raise ValueError(f"t_final must be a positive finite number, got {t_final!r}")


def workspace_untrackable_target(system, law, shift, x0, t_final, parameter_values=None,
                                 known_bound=None, settings: SolverSettings | None = None,
                                 n_points: int = 401):
    """Build and integrate the untrackable target of Theorem 3.2, y*(t) = g(x̃(t) + Δ).

    Parameters
    ----------
    system : TrackingSystem or NumericSystem
    law : sympy Matrix, callable or FeedbackLaw
        A law of the form (3.2).
    shift : array (n,)
        Δ, with ‖g(x + Δ) − g(x)‖ ≥ a for all x (e.g. (0, π) for the two-link
        arm, a = 2·l2).
    x0 : array (l, n)
        x̃(0), …, x̃^(l-1)(0).
    t_final : float
    parameter_values : dict, optional
        Values of the system's symbolic parameters (symbol or name → number).
    known_bound : float, optional
        The global a, when known; else the system's ``workspace_bound(shift)``
        if it has one.
    settings : SolverSettings
        Default DOP853, rtol = atol = 1e-12.
    n_points : int
        Number of logged time points.

    Returns
    -------
    WorkspaceUntrackableTarget
    """
    ns = numeric_system(system, parameter_values)
    fl = _refuse_feedforward(system, law, parameter_values)
    l, n = ns.order, ns.n
    x0 = jet_array(x0, l, n, "x0")
    _check_time(t_final)
    delta = np.asarray(shift, dtype=float).reshape(-1)
    if delta.shape != (n,) or not np.all(np.isfinite(delta)):
        raise InputShapeError(f"shift must be {n} finite numbers (Δ), got {delta.tolist()}")
    shifted = ns.shifted(delta)
    y_jet0 = shifted.output_derivatives(x0)      # initial data in Γ̃
    t, xs, target, output, signal, run = _augmented_run(ns, shifted, fl, x0, y_jet0, t_final,
                                                        settings, n_points)
    error = output - target[:, 0, :]
    on_shift = np.array([shifted.output(xi[0]) for xi in xs])
    separation = np.linalg.norm(on_shift - output, axis=-1)
    if known_bound is None and hasattr(system, "workspace_bound"):
        known_bound = system.workspace_bound(delta)
    consistency = float(np.max(np.linalg.norm(target[:, 0, :] - on_shift, axis=-1)))
    return WorkspaceUntrackableTarget(t, xs, target, output, error, delta, separation,
                                      float(separation.min()), known_bound, consistency,
                                      signal, run)
