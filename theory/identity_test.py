"""A probabilistic identity test of Theorem 3.3 for a given law: exact values at random points.

The fraction-free check (:mod:`theory.fraction_free`) proves the corrected law (3.8)
from its formula; the substitution check proves any law but can take minutes on an arm
with real dynamics. This test is a third, cheaper route for the law as the package (or a
user) wrote it: it is **not a proof**, and says so in its result.

The residual of the error equation along the closed loop,

.. math::

    R = y^{(l)} - y^{*(l)} + \\sum_{i=1}^{l} \\lambda_i \\big(g_{l-i} - y^{*(l-i)}\\big),
    \\qquad x^{(l)} = \\tilde f + P u,

is a rational function N/D of the jet, the target's jet, the parameters and every
function value (sin x, cos x, … each an independent symbol, as in the fraction-free
check). Its value is computed exactly, in rationals, at points drawn uniformly from
{1, …, S}. If N is not the zero polynomial, a point where D ≠ 0 gives R = 0 with
probability at most deg N / S (Schwartz–Zippel), so k independent points all give zero
with probability at most (deg N / S)^k. ``deg N`` is bounded from the expression's tree
(a product adds degrees, a sum of fractions brings them to a common denominator, an
integer power multiplies them), so the stated bound is rigorous.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

import sympy as sp

from .errors import SymbolicSystemError
from .hurwitz import check_hurwitz
from .laws import check_gain_count, tracking_law
from .symbolic import opaque_atoms

__all__ = ["IdentityTestResult", "identity_test", "degree_bound"]

LABEL = "probabilistic identity test (Schwartz–Zippel), not a proof"


@dataclass(frozen=True)
class IdentityTestResult:
    """Outcome of :func:`identity_test`.

    Attributes
    ----------
    holds : bool
        True when the residual was exactly zero at every point.
    points : int
        The number of points where it was evaluated (points where a denominator
        vanished are drawn again and not counted).
    sample_size : int
        S: each coordinate is drawn from {1, …, S}.
    degree_bound : int
        An upper bound of the total degree of the residual's numerator.
    failure_probability : float
        (degree_bound / S)^points: the probability that a residual that is not
        identically zero passed every point.
    counterexample : dict or None
        When ``holds`` is False: the symbols' values at the first point with a non-zero
        residual, and that residual (``"residual"``, exact).
    method : str
        Always the label "probabilistic identity test (Schwartz–Zippel), not a proof".
    """

    holds: bool
    points: int
    sample_size: int
    degree_bound: int
    failure_probability: float
    counterexample: dict | None = None
    method: str = LABEL

    def __bool__(self):
        return self.holds


def degree_bound(expr) -> tuple[int, int]:
    """(numerator, denominator) total-degree bounds of a rational expression in symbols.

    Parameters
    ----------
    expr : sympy expression
        Built from numbers and symbols by +, × and integer powers (functions must have
        been replaced by symbols first).

    Returns
    -------
    (int, int)
        Bounds on the total degree of N and D for some way of writing expr = N/D.
    """
    memo: dict = {}

    def walk(e):
        if e in memo:
            return memo[e]
        if e.is_Number:
            out = (0, 0)
        elif e.is_Symbol:
            out = (1, 0)
        elif e.is_Add:
            parts = [walk(a) for a in e.args]
            den = sum(d for _, d in parts)
            out = (max(n + den - d for n, d in parts), den)
        elif e.is_Mul:
            parts = [walk(a) for a in e.args]
            out = (sum(n for n, _ in parts), sum(d for _, d in parts))
        elif e.is_Pow and e.exp.is_Integer:
            n, d = walk(e.base)
            k = int(e.exp)
            out = (k * n, k * d) if k >= 0 else (-k * d, -k * n)
        else:
            raise SymbolicSystemError(
                f"degree_bound: {type(e).__name__} {e} is not a number, a symbol, a sum, a "
                "product or an integer power; replace functions by symbols first")
        memo[e] = out
        return out

    return walk(sp.sympify(expr))


def _closed_loop_residual(system, gains, law):
    """R of the module docstring as a sympy column (not simplified)."""
    l = system.order
    closed = system.drift + system.P * law
    y_l = system.g[l].xreplace(dict(zip(system.x[l], closed)))
    residual = y_l - sp.Matrix(system.y_star[l])
    for i in range(1, l + 1):
        residual += gains[i - 1] * (system.g[l - i] - sp.Matrix(system.y_star[l - i]))
    return residual


def identity_test(system, gains, law=None, points: int = 3, sample_size: int = 2**31 - 1,
                  seed: int = 0, max_draws: int | None = None) -> IdentityTestResult:
    """Evaluate Theorem 3.3's residual for ``law`` exactly at random rational points.

    Parameters
    ----------
    system : TrackingSystem
    gains : sequence (λ1, …, λl)
        Hurwitz.
    law : sympy Matrix (n×1), optional
        The law to test; default the corrected (3.8) of :func:`theory.laws.tracking_law`.
    points : int
        k ≥ 1, the number of points where the residual must vanish.
    sample_size : int
        S ≥ 2: coordinates are drawn from {1, …, S}.
    seed : int
        Seed of the random points (the same seed gives the same points).
    max_draws : int, optional
        How many points may be drawn in all before giving up on points where no
        denominator vanishes (default 10 k).

    Returns
    -------
    IdentityTestResult
        ``holds`` with the number of points, the degree bound and the failure
        probability; a result labelled as what it is: a probabilistic test.
    """
    gains = check_hurwitz(gains)
    check_gain_count(system, gains)
    for name, value, low in (("points", points, 1), ("sample_size", sample_size, 2)):
        if not isinstance(value, int) or isinstance(value, bool) or value < low:
            raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    law = tracking_law(system, gains) if law is None else sp.Matrix(law)
    if law.shape != (system.n, 1):
        raise SymbolicSystemError(f"law has shape {law.shape}; expected ({system.n}, 1)")
    residual = _closed_loop_residual(system, gains, law)
    forward, back = opaque_atoms(list(residual), all_functions=True, powers=True)
    entries = [e.xreplace(forward) for e in residual]
    symbols = sorted(set().union(*(e.free_symbols for e in entries)), key=sp.default_sort_key)
    bound = max(degree_bound(e)[0] for e in entries)
    rng = random.Random(seed)
    max_draws = 10 * points if max_draws is None else max_draws
    passed = draws = 0
    while passed < points:
        if draws >= max_draws:
            raise SymbolicSystemError(
                f"identity_test: a denominator vanished at {draws - passed} of {draws} random "
                "points; the residual's denominator may be identically zero")
        draws += 1
        point = {s: sp.Integer(rng.randint(1, sample_size)) for s in symbols}
        values = [e.xreplace(point) for e in entries]
        if any(v.has(sp.zoo, sp.nan, sp.oo) or not v.is_Rational for v in values):
            continue
        if any(v != 0 for v in values):
            named = {str(back.get(s, s)): int(v) for s, v in point.items()}
            named["residual"] = [sp.Rational(v) for v in values]
            return IdentityTestResult(False, passed + 1, sample_size, bound,
                                      min(1.0, (bound / sample_size) ** passed), named)
        passed += 1
    return IdentityTestResult(True, passed, sample_size, bound,
                              min(1.0, (bound / sample_size) ** passed))
