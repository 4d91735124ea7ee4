"""Theorem 3.3 checked without fractions: polynomial identities instead of ``cancel``.

With M = J Jᵀ, the corrected law (3.8) is u = P⁻¹{Jᵀ M⁻¹(r − φ) − f̃},
r = y*^(l) + Σ λ_i (y*^(l−i) − g_{l−i}). Write P⁻¹ = adj(P)/det P and M⁻¹ = adj(M)/det M
and multiply the error equation's residual by det P · det M:

.. math::

    N = \\det P \\det M\\,(J\\tilde f + \\varphi - r)
        + J P \\operatorname{adj}(P)\\big(J^T \\operatorname{adj}(M)(r - \\varphi)
        - \\det M\\,\\tilde f\\big),

since y^(l) = J x^(l) + φ and x^(l) = f̃ + P u. N vanishes identically exactly when the
residual does (det P and det M are not identically zero: :class:`TrackingSystem` checks
both). Every function of the jet is an independent symbol (opaque), so N is computed in
a polynomial ring over ℚ when every entry is a polynomial in those symbols (generic
systems), and in its field of fractions otherwise (the worked examples' 1/(m l²) terms):
exact arithmetic with no rational-function simplification of large expressions.
"""

from __future__ import annotations

import sympy as sp
from sympy.polys.domains import QQ
from sympy.polys.fields import field
from sympy.polys.rings import ring

from .symbolic import opaque_atoms

__all__ = ["tracking_law_numerator"]


def _det(A):
    n = len(A)
    if n == 1:
        return A[0][0]
    if n == 2:
        return A[0][0] * A[1][1] - A[0][1] * A[1][0]
    total = A[0][0] * 0
    for j in range(n):
        if A[0][j]:
            minor = [row[:j] + row[j + 1:] for row in A[1:]]
            total += (-1) ** j * A[0][j] * _det(minor)
    return total


def _adj(A):
    n = len(A)
    if n == 1:
        return [[A[0][0] ** 0]]
    return [[(-1) ** (i + j) * _det([row[:i] + row[i + 1:] for k, row in enumerate(A) if k != j])
             for j in range(n)] for i in range(n)]


def _mul(A, B):
    zero = A[0][0] * 0
    return [[sum((A[i][k] * B[k][j] for k in range(len(B))), zero) for j in range(len(B[0]))]
            for i in range(len(A))]


def tracking_law_numerator(system, gains):
    """N of the module docstring for ``system`` and ``gains`` (list of m ring or field
    elements; the check holds when every entry is zero) and the domain used ("ring" or
    "field")."""
    l = system.order
    r = sp.Matrix(system.y_star[l])
    for i in range(1, l + 1):
        r += gains[i - 1] * (sp.Matrix(system.y_star[l - i]) - system.g[l - i])
    exprs = [system.J, system.P, system.drift, system.phi, r]
    forward, _ = opaque_atoms(exprs, all_functions=True)
    exprs = [sp.Matrix(e).xreplace(forward) for e in exprs]
    symbols = sorted(set().union(*(e.free_symbols for e in exprs)), key=sp.default_sort_key)
    try:
        K, *_ = ring(symbols, QQ)
        mats = [[[K.from_expr(e) for e in M.row(i)] for i in range(M.rows)] for M in exprs]
        domain = "ring"
    except (ValueError, sp.polys.polyerrors.PolynomialError):
        K, *_ = field(symbols, QQ)
        mats = [[[K.from_expr(e) for e in M.row(i)] for i in range(M.rows)] for M in exprs]
        domain = "field"
    J, P, f, phi, ref = mats
    Jt = [list(c) for c in zip(*J)]
    M = _mul(J, Jt)
    dM, aM = _det(M), _adj(M)
    dP, aP = _det(P), _adj(P)
    r_phi = [[a[0] - b[0]] for a, b in zip(ref, phi)]
    v = [[a[0] - dM * b[0]] for a, b in zip(_mul(Jt, _mul(aM, r_phi)), f)]
    Jx = _mul(J, _mul(P, _mul(aP, v)))
    Jf = _mul(J, f)
    N = [dP * dM * (Jf[i][0] + phi[i][0] - ref[i][0]) + Jx[i][0] for i in range(len(J))]
    return N, domain
