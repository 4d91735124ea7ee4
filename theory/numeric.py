"""The sympy → numpy bridge, and the numeric form of system (3.1).

Everything symbolic in :mod:`theory` reaches numbers here: :func:`compile_expr`
(``lambdify`` with common-subexpression elimination, cached) is the one place that
decides how expressions are evaluated, and :func:`numeric_system` and :func:`numeric_law`
turn a symbolic system or law into its numeric form (one converter per direction; each
passes a numeric input through).

:class:`NumericSystem` is the numeric counterpart of
:class:`theory.system.TrackingSystem`: system (3.1) given by callables. The
Theorem 3.1/3.2 machinery (:mod:`theory.counterexamples`) and the closed-loop
simulation (:mod:`theory.closed_loop`) accept it, so that systems too large for
symbolic work (the robot of Section 4) use the same code.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
import sympy as sp

from .errors import InputShapeError, LawOrderError, SymbolicSystemError
from .symbolic import target_order_of

__all__ = ["compile_expr", "NumericSystem", "FeedbackLaw", "jet_array", "numeric_system",
           "numeric_law"]


def _freeze(expr):
    if isinstance(expr, sp.MatrixBase):
        return sp.ImmutableMatrix(expr)
    if isinstance(expr, (list, tuple)):
        return sp.ImmutableMatrix(expr)
    return sp.sympify(expr)


@functools.lru_cache(maxsize=256)
def _compile_frozen(args: tuple, expr):
    undefined = expr.atoms(sp.core.function.AppliedUndef)
    if undefined:
        names = ", ".join(sorted(str(f) for f in undefined))
        raise SymbolicSystemError(
            f"cannot evaluate numerically: the expression contains undefined functions "
            f"({names}); give them explicit formulas first"
        )
    free = expr.free_symbols - set(args)
    if free:
        names = ", ".join(sorted(str(s) for s in free))
        raise SymbolicSystemError(
            f"cannot evaluate numerically: symbols {names} have no value; pass them as "
            f"parameters (with values) or substitute them"
        )
    return sp.lambdify(args, expr, modules="numpy", cse=True)


def compile_expr(args: Sequence[sp.Symbol], expr) -> Callable:
    """Compile a sympy expression or matrix into a numpy function of ``args``.

    ``lambdify(..., cse=True)``, cached on the (immutable) expression, so calling it
    twice with the same expression costs one compilation. Raises
    :class:`~theory.errors.SymbolicSystemError` if the expression holds undefined
    functions or symbols not in ``args``.

    Parameters
    ----------
    args : sequence of sympy.Symbol
        The function's arguments, in order.
    expr : sympy expression or Matrix
        What to compile.

    Returns
    -------
    callable
        ``f(*values) -> float or ndarray``.
    """
    return _compile_frozen(tuple(args), _freeze(expr))


def jet_array(values, order: int, width: int, name: str) -> np.ndarray:
    """Coerce ``values`` into a finite ``(order, width)`` array (a jet, row k = k-th derivative).

    A flat array of length ``order * width`` is accepted too, and for ``order == 1``
    a vector of length ``width``.

    Parameters
    ----------
    values : array_like
        The jet.
    order : int
        Number of rows (derivatives 0 … order − 1).
    width : int
        Number of columns.
    name : str
        The argument's name, for the error message.

    Returns
    -------
    ndarray (order, width)
        Float, finite; otherwise an ``InputShapeError`` naming ``name``.
    """
    arr = np.asarray(values, dtype=float)
    if arr.shape == (order, width):
        pass
    elif arr.ndim == 1 and arr.size == order * width:
        arr = arr.reshape(order, width)
    else:
        raise InputShapeError(
            f"{name} has shape {arr.shape}; expected ({order}, {width}) "
            f"(rows: the value and its derivatives up to order {order - 1})"
        )
    if not np.all(np.isfinite(arr)):
        raise InputShapeError(f"{name} contains non-finite values: {arr.tolist()}")
    return arr


@dataclass(frozen=True)
class FeedbackLaw:
    """A numeric feedback law ``u = func(t, x_jet, y_star_jet)``.

    ``x_jet`` has shape ``(l, n)`` (x and its derivatives up to l-1) and
    ``y_star_jet`` shape ``(target_order + 1, m)``: the law declares the highest
    derivative of the target it uses. Laws of the form (3.2), the subject of
    Theorems 3.1 and 3.2, have ``target_order = l - 1``; the Theorem 3.3 law
    (3.8) has ``target_order = l``.
    """

    func: Callable
    target_order: int
    name: str = "law"

    def __call__(self, t, x_jet, y_star_jet):
        return self.func(t, x_jet, y_star_jet)


def _callable_law(law, order: int) -> FeedbackLaw:
    """A plain callable as a law of the form (3.2) (target derivatives up to l-1)."""
    if isinstance(law, FeedbackLaw):
        return law
    if not callable(law):
        raise TypeError(f"law must be callable law(t, x_jet, y_star_jet) or a FeedbackLaw, "
                        f"got {type(law).__name__}")
    return FeedbackLaw(law, order - 1, getattr(law, "__name__", "law"))


@dataclass(frozen=True)
class NumericSystem:
    """System (3.1) given by numeric callables.

    Parameters
    ----------
    n, m, order : int
        Dimensions of x and y, and the order l of the system.
    drift : callable ``x_jet -> (n,)``
        f̃(x, ẋ, …, x^(l-1)); ``x_jet`` is an ``(l, n)`` array.
    input_matrix : callable ``x -> (n, n)``
        P(x), invertible.
    output : callable ``x -> (m,)``
        g(x).
    jacobian : callable ``x -> (m, n)``
        J(x) = ∂g/∂x.
    output_drift : callable ``x_jet -> (m,)``
        φ, with y^(l) = J x^(l) + φ(x, …, x^(l-1)).
    output_jet : callable ``x_jet -> (l, m)``, optional
        g_0, …, g_{l-1} (the output and its derivatives). Needed for l ≥ 3; for
        l ≤ 2 it is built from ``output`` and ``jacobian`` (g_1 = J ẋ).
    name : str
    max_condition : float
        Condition-number bound for P and J Jᵀ beyond which numeric runs stop.
    """

    n: int
    m: int
    order: int
    drift: Callable
    input_matrix: Callable
    output: Callable
    jacobian: Callable
    output_drift: Callable
    output_jet: Callable | None = None
    name: str = "system"
    max_condition: float = 1e10

    def __post_init__(self):
        for field in ("n", "m", "order"):
            value = getattr(self, field)
            if not isinstance(value, (int, np.integer)) or value < 1:
                raise ValueError(f"{field} must be a positive integer, got {value!r}")
        if self.m > self.n:
            raise ValueError(f"m (output dimension {self.m}) must not exceed n ({self.n})")
        if self.output_jet is None and self.order > 2:
            raise ValueError(
                "output_jet (g_0 … g_{l-1}) must be given for order l >= 3; "
                "it is derived automatically only for l <= 2"
            )

    def output_derivatives(self, x_jet: np.ndarray) -> np.ndarray:
        """(l, m) array g_0 … g_{l-1} at the jet ``x_jet``.

        Parameters
        ----------
        x_jet : array (l, n)
            x, ẋ, …, x^(l-1).

        Returns
        -------
        ndarray (l, m)
        """
        if self.output_jet is not None:
            return np.asarray(self.output_jet(x_jet), dtype=float).reshape(self.order, self.m)
        rows = [np.asarray(self.output(x_jet[0]), dtype=float)]
        if self.order == 2:
            rows.append(np.asarray(self.jacobian(x_jet[0]), dtype=float) @ x_jet[1])
        return np.array(rows)

    def shifted(self, shift) -> "NumericSystem":
        """The system with output g̃(x) = g(x + Δ) (Theorem 3.2), same dynamics.

        Parameters
        ----------
        shift : array (n,)
            Δ.

        Returns
        -------
        NumericSystem
        """
        delta = np.asarray(shift, dtype=float)
        if delta.shape != (self.n,):
            raise InputShapeError(f"shift has shape {delta.shape}; expected ({self.n},)")

        def moved(jet):
            jet = np.array(jet, dtype=float)
            jet[0] = jet[0] + delta
            return jet

        return NumericSystem(
            n=self.n, m=self.m, order=self.order, drift=self.drift,
            input_matrix=self.input_matrix,
            output=lambda x: self.output(np.asarray(x) + delta),
            jacobian=lambda x: self.jacobian(np.asarray(x) + delta),
            output_drift=lambda jet: self.output_drift(moved(jet)),
            output_jet=None if self.output_jet is None else (
                lambda jet: self.output_jet(moved(jet))),
            name=f"{self.name} (output shifted by {delta.tolist()})",
            max_condition=self.max_condition,
        )


# -- from sympy: systems and laws -------------------------------------------------
def _values(system, parameter_values):
    values = dict(parameter_values or {})
    missing = [p for p in system.parameters if p not in values]
    if missing:
        raise SymbolicSystemError(
            f"parameter_values: no value for {', '.join(map(str, missing))}")
    return {k: sp.sympify(v) for k, v in values.items()}


def _lambdify_system(system, parameter_values=None) -> NumericSystem:
    """The symbolic system as a :class:`NumericSystem` (lambdified with cse, cached)."""
    values = _values(system, parameter_values)
    l, n, m = system.order, system.n, system.m
    x0 = list(system.x[0])
    jet = [s for k in range(l) for s in system.x[k]]

    def sub(expr):
        return sp.ImmutableMatrix(expr).subs(values)

    f_drift = compile_expr(jet, sub(system.drift))
    f_P = compile_expr(x0, sub(system.P))
    f_g = compile_expr(x0, sub(system.output))
    f_J = compile_expr(x0, sub(system.J))
    f_phi = compile_expr(jet, sub(system.phi))
    f_gjet = compile_expr(jet, sub(sp.Matrix.vstack(*[system.g[i].T for i in range(l)])))

    def flat(x_jet):
        return np.asarray(x_jet, dtype=float).reshape(-1)

    return NumericSystem(
        n=n, m=m, order=l,
        drift=lambda xj: np.asarray(f_drift(*flat(xj)), dtype=float).reshape(n),
        input_matrix=lambda x: np.asarray(f_P(*np.asarray(x, float)), dtype=float).reshape(n, n),
        output=lambda x: np.asarray(f_g(*np.asarray(x, float)), dtype=float).reshape(m),
        jacobian=lambda x: np.asarray(f_J(*np.asarray(x, float)), dtype=float).reshape(m, n),
        output_drift=lambda xj: np.asarray(f_phi(*flat(xj)), dtype=float).reshape(m),
        output_jet=lambda xj: np.asarray(f_gjet(*flat(xj)), dtype=float).reshape(l, m),
        name=system.name,
    )


def _lambdify_law(system, law, parameter_values=None, name="law") -> FeedbackLaw:
    """A sympy law u(x(0, l-1), y*(0, k)) as a numeric :class:`FeedbackLaw` whose
    ``target_order`` is the highest target derivative it contains."""
    law = sp.Matrix(law)
    if law.shape != (system.n, 1):
        raise SymbolicSystemError(f"law has shape {law.shape}; expected ({system.n}, 1)")
    values = _values(system, parameter_values)
    l, n = system.order, system.n
    k = max(target_order_of(system, law), l - 1)
    if k > l:
        raise LawOrderError(f"law uses y* derivatives beyond order l = {l}")
    if set().union(*system.x[l:]) & law.free_symbols:
        raise LawOrderError(f"law uses x^({l}); a feedback law may use x … x^({l - 1}) only")
    args = [s for j in range(l) for s in system.x[j]] + \
        [s for j in range(k + 1) for s in system.y_star[j]]
    f = compile_expr(args, sp.ImmutableMatrix(law).subs(values))

    def func(t, x_jet, y_star_jet):
        xa = np.asarray(x_jet, dtype=float).reshape(-1)
        ya = np.asarray(y_star_jet, dtype=float)[: k + 1].reshape(-1)
        return np.asarray(f(*xa, *ya), dtype=float).reshape(n)

    return FeedbackLaw(func, k, name)


def _symbolic(system) -> bool:
    """Whether ``system`` is a :class:`~theory.system.TrackingSystem` (by what it offers:
    this module stays below :mod:`theory.system` in the import graph)."""
    return all(hasattr(system, a) for a in ("x", "y_star", "g", "J", "phi", "drift", "P"))


def numeric_system(system, parameter_values=None) -> NumericSystem:
    """The numeric form of a system: a :class:`~theory.system.TrackingSystem` lambdified
    (with common subexpressions, cached), a :class:`NumericSystem` as it is.

    Parameters
    ----------
    system : TrackingSystem or NumericSystem
        The system.
    parameter_values : dict, optional
        Values of the system's symbolic parameters (symbol or name → number).

    Returns
    -------
    NumericSystem
        The same object when already numeric.
    """
    if isinstance(system, NumericSystem):
        return system
    if not _symbolic(system):
        raise TypeError(f"system must be a TrackingSystem or NumericSystem, got "
                        f"{type(system).__name__}")
    return _lambdify_system(system, parameter_values)


def numeric_law(system, law, parameter_values=None, name="law") -> FeedbackLaw:
    """The numeric form of a law: a sympy matrix in the system's jet symbols lambdified
    (its ``target_order`` the highest target derivative it contains), a callable
    ``law(t, x_jet, y_star_jet)`` as a law of the form (3.2) (``target_order = l − 1``), a
    :class:`FeedbackLaw` as it is.

    Parameters
    ----------
    system : TrackingSystem or NumericSystem
        The law's system (a sympy law needs the symbolic one).
    law : sympy Matrix, callable or FeedbackLaw
        The law.
    parameter_values : dict, optional
        Values of the system's symbolic parameters (symbol or name → number).
    name : str
        The law's name (in messages), for a sympy law.

    Returns
    -------
    FeedbackLaw
    """
    if isinstance(law, FeedbackLaw) or callable(law):
        return _callable_law(law, system.order)
    if _symbolic(system):
        return _lambdify_law(system, law, parameter_values, name)
    raise TypeError("law must be a callable law(t, x_jet, y_star_jet) or a FeedbackLaw "
                    "for a numeric system")
