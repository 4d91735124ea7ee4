"""Symbolic checks of Theorem 3.3: substitute a law into (3.1) and compute the error equation."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .errors import SymbolicSystemError
from .hurwitz import check_hurwitz
from .fraction_free import tracking_law_numerator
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
    law : sympy.Matrix or None
        The law that was substituted (None for the fraction-free check of (3.8), which
        never forms it).
    gains : tuple
    method : str
        "fraction-free (ring)", "fraction-free (field)" or "substitution".
    """

    holds: bool
    residual: sp.Matrix
    law: sp.Matrix | None
    gains: tuple
    method: str = "substitution"

    def __bool__(self):
        return self.holds


def _cancel(expr):
    # together first: cancel alone multiplies nested fractions out and can take minutes
    return sp.cancel(sp.together(expr))


def simplify_exact(expr):
    """Put a rational expression in symbols (and sin/cos of them) into canonical form.

    ``cancel`` decides zero exactly for rational functions; systems with
    trigonometric terms get an additional ``trigsimp``/``simplify`` pass.

    Parameters
    ----------
    expr : sympy expression

    Returns
    -------
    sympy expression
        Equal to ``expr``; 0 when the simplification proves it zero.
    """
    expr = _cancel(expr)
    if expr != 0 and expr.has(sp.sin, sp.cos, sp.tan):
        expr = sp.cancel(sp.trigsimp(sp.expand_trig(expr)))
        if expr != 0:
            expr = sp.simplify(expr)
    return expr


def verify_tracking_law(system, gains, law=None, method="auto") -> VerificationResult:
    """Check Theorem 3.3 symbolically for a law (default: the corrected (3.8)).

    ``method``: "fraction_free" (the corrected (3.8) only; polynomial identities, see
    :mod:`theory.fraction_free`: seconds where substitution takes minutes),
    "substitution" (any law: substitute it and cancel), or "auto" (fraction-free for the
    corrected law, substitution for a given ``law``; a non-zero fraction-free result is
    re-checked by substitution, which also gives the residual).

    Substitutes u into (3.1), differentiates g along the closed loop and returns
    the residual of the error equation

    .. math:: e^{(l)} + \\lambda_1 e^{(l-1)} + \\dots + \\lambda_l e, \\qquad e = y - y^*,

    which is zero for the Theorem 3.3 law. The printed (3.8) leaves ``J f̃``
    (docs/errata.md, erratum 2).

    Parameters
    ----------
    system : TrackingSystem
    gains : sequence (λ1, …, λl)
        Hurwitz (symbols allowed).
    law : sympy Matrix (n×1), optional
        The law to check; default the corrected (3.8).
    method : {"auto", "fraction_free", "substitution"}
        Fraction-free (the corrected (3.8) only), substitution (any law), or the first
        for the corrected law and the second for a given one.

    Returns
    -------
    VerificationResult
        ``holds``, the residual, the law substituted (None for the fraction-free check)
        and the method used.

    Examples
    --------
    On the double integrator the corrected (3.8) leaves no residual; without y*^(l) (the
    law of Theorem 3.1) the residual is the target's second derivative it dropped:

    >>> from theory import TrackingSystem, drop_feedforward, tracking_law
    >>> s = TrackingSystem(["x"], drift=[0], input_matrix=[[1]], output=["x"], order=2)
    >>> verify_tracking_law(s, (3, 2)).holds
    True
    >>> verify_tracking_law(s, (3, 2), drop_feedforward(s, tracking_law(s, (3, 2)))).residual
    Matrix([[-y*_1^(2)]])
    """
    gains = check_hurwitz(gains)
    check_gain_count(system, gains)
    if method not in ("auto", "fraction_free", "substitution"):
        raise ValueError(f"method must be 'auto', 'fraction_free' or 'substitution', got "
                         f"{method!r}")
    if method == "fraction_free" and law is not None:
        raise ValueError("method='fraction_free' checks the corrected law (3.8) itself; "
                         "pass law=None, or method='substitution' for another law")
    if law is None and method != "substitution":
        N, domain = tracking_law_numerator(system, gains)
        if all(entry == 0 for entry in N):
            return VerificationResult(True, sp.zeros(system.m, 1), None, gains,
                                      f"fraction-free ({domain})")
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
