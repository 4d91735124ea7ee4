"""The Hurwitz test of the gains λ1 … λl of (3.8): exact for numbers, skipped for symbols.

One small module that :mod:`theory.laws`, :mod:`theory.proofs`,
:mod:`theory.error_dynamics` and the robot's controller all use.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import sympy as sp

from .errors import NotHurwitzError, SymbolicSystemError

__all__ = ["check_hurwitz"]


def _hurwitz_minors(coeffs: Sequence) -> list:
    """Leading principal minors of the Hurwitz matrix of z^l + a_1 z^(l-1) + … + a_l."""
    a = [sp.Integer(1)] + list(coeffs)
    l = len(a) - 1
    H = sp.zeros(l, l)
    for i in range(l):
        for j in range(l):
            k = 2 * j - i + 1
            if 0 <= k <= l:
                H[i, j] = a[k]
    return [H[:k, :k].det() for k in range(1, l + 1)]


def check_hurwitz(gains, name: str = "gains") -> tuple:
    """Check that z^l + λ1 z^(l-1) + … + λl is Hurwitz; return the gains as sympy numbers.

    Numeric gains are tested exactly (Hurwitz determinants in rational arithmetic;
    a float enters as the rational it represents). Symbolic gains pass unchecked.

    Parameters
    ----------
    gains : sequence of numbers or sympy expressions
        (λ1, …, λl), the coefficients after the leading 1.
    name : str
        What the error message calls them.

    Returns
    -------
    tuple of sympy numbers
        The gains, as exact sympy numbers (a symbol stays a symbol).

    Raises
    ------
    NotHurwitzError
        Listing the roots with non-negative real part.

    Examples
    --------
    z² + 3z + 2 = (z + 1)(z + 2) is Hurwitz; z² − z + 2 has roots ½ ± j√7/2:

    >>> check_hurwitz((3, 2))
    (3, 2)
    >>> check_hurwitz((-1, 2), name="(lam1, mu1)")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    theory.errors.NotHurwitzError: (lam1, mu1) = (-1.0, 2.0): ... 0.5+1.32288j, 0.5-1.32288j
    """
    try:
        gains = tuple(sp.sympify(g) for g in gains)
    except TypeError:
        raise SymbolicSystemError(f"{name} must be a sequence (λ1, …, λl), got {gains!r}")
    if not gains:
        raise SymbolicSystemError(f"{name} is empty; expected l gains λ1 … λl")
    if any(g.free_symbols for g in gains):
        return gains
    for g in gains:
        if not g.is_real:
            raise SymbolicSystemError(f"{name}: gains must be real numbers, got {g}")
    exact = [sp.Rational(g) if g.is_Float else g for g in gains]
    if all(m > 0 for m in _hurwitz_minors(exact)):
        return gains
    roots = np.roots([1.0] + [float(g) for g in gains])
    bad = [complex(r) for r in roots if r.real >= -1e-12 * max(1.0, abs(r))]
    if not bad:  # a root exactly on the axis that floating point puts slightly left
        bad = [complex(r) for r in roots if r.real == max(roots.real)]
    raise NotHurwitzError(
        f"{name} = {tuple(float(g) for g in gains)}: z^{len(gains)} + λ1 z^{len(gains) - 1} + … "
        f"is not Hurwitz; roots with non-negative real part: "
        + ", ".join(f"{r.real:.6g}{r.imag:+.6g}j" for r in bad), roots=bad)
