"""Symbolic checks of Theorem 3.3: substitute a law into (3.1) and compute the error equation."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .errors import SymbolicSystemError
from .hurwitz import check_hurwitz
from .laws import check_gain_count, tracking_law
from .symbolic import opaque_atoms

__all__ = ["VerificationResult", "verify_tracking_law", "simplify_exact"]


@dataclass(frozen=True)
class VerificationResult:
    """Outcome of :func:`verify_tracking_law`.

    Attributes
    ----------
    holds : bool
        True when the residual is identically zero.
    residual : sympy.Matrix (m×1)
        The simplified e^(l) + λ1 e^(l-1) + … + λl e along the closed loop, e = y − y*.
    law : sympy.Matrix
        The law that was substituted.
    gains : tuple
    """

    holds: bool
    residual: sp.Matrix
    law: sp.Matrix
    gains: tuple

    def __bool__(self):
        return self.holds


def _cancel(expr):
    # together first: cancel alone multiplies nested fractions out and can take minutes
    return sp.cancel(sp.together(expr))


def simplify_exact(expr):
    """Put a rational expression in symbols (and sin/cos of them) into canonical form.

    ``cancel`` decides zero exactly for rational functions; systems with
    trigonometric terms get an additional ``trigsimp``/``simplify`` pass.
    """
    expr = _cancel(expr)
    if expr != 0 and expr.has(sp.sin, sp.cos, sp.tan):
        expr = sp.cancel(sp.trigsimp(sp.expand_trig(expr)))
        if expr != 0:
            expr = sp.simplify(expr)
    return expr


def verify_tracking_law(system, gains, law=None) -> VerificationResult:
    """Check Theorem 3.3 symbolically for a law (default: the corrected (3.8)).

    Substitutes u into (3.1), differentiates g along the closed loop and returns
    the residual of the error equation

    .. math:: e^{(l)} + \\lambda_1 e^{(l-1)} + \\dots + \\lambda_l e, \\qquad e = y - y^*,

    which is zero for the Theorem 3.3 law. The printed (3.8) leaves ``J f̃``
    (NOTES.md, erratum 2).
    """
    gains = check_hurwitz(gains)
    check_gain_count(system, gains)
    l = system.order
    if law is None:
        law = tracking_law(system, gains)
    law = sp.Matrix(law)
    if law.shape != (system.n, 1):
        raise SymbolicSystemError(f"law has shape {law.shape}; expected ({system.n}, 1)")
    exprs = [law, system.drift, system.P, *system.g]
    forward, backward = opaque_atoms(exprs, all_functions=True)
    # x^(l) of the closed loop (3.3a); cancelled first so that P P^-1 disappears early
    closed = system.drift + system.P * law
    closed = closed.xreplace(forward).applyfunc(_cancel).xreplace(backward)
    y_l = system.g[l].subs(dict(zip(system.x[l], closed)))     # y^(l) along (3.3)
    residual = y_l - sp.Matrix(system.y_star[l])
    for i in range(1, l + 1):
        residual += gains[i - 1] * (system.g[l - i] - sp.Matrix(system.y_star[l - i]))
    # every function an independent symbol: zero here is zero (fast path) ...
    opaque = residual.xreplace(forward).applyfunc(_cancel).xreplace(backward)
    # ... a non-zero entry may still vanish by an identity of sin/cos: simplify it
    residual = opaque.applyfunc(lambda r: r if r == 0 else simplify_exact(r))
    holds = all(r == 0 for r in residual)
    return VerificationResult(holds, residual, law, gains)
