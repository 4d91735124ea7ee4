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

A system in the arm's form (4.1), A x^(l) + B = u (:meth:`TrackingSystem.from_dynamics`),
has P = A⁻¹: the law is u = A Jᵀ M⁻¹(r − φ) + B and the numerator, multiplied by
det A · det M, is

.. math::

    N = J \\operatorname{adj}(A)\\big(A J^T \\operatorname{adj}(M)(r - \\varphi)
        + \\det M\\,B - \\det M\\,B\\big) + \\det A \\det M\\,(\\varphi - r),

polynomial in the entries of A, B, J and φ: with sin and cos of each angle as
independent symbols, real trigonometric dynamics stay in the polynomial ring. N is
linear in r − φ, so it is formed as C (r − φ) with the coefficient matrix
C = J adj(A) A Jᵀ adj(M) − det A det M · I computed first (it depends on the angles only),
as C = det A · E_M + J E_A Jᵀ adj(M) with E_A = adj(A) A − det A · I and
E_M = M adj(M) − det M · I: an exact rearrangement that checks the two inverses one at a
time, the products of large polynomials being those of A with its adjugate.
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
    """N of the module docstring for ``system`` and ``gains``.

    Parameters
    ----------
    system : TrackingSystem
        Either form: P and f̃, or A and B (:meth:`TrackingSystem.from_dynamics`).
    gains : sequence (λ1, …, λl)

    Returns
    -------
    (list, str)
        The m entries of N (ring or field elements; the check holds when every entry is
        zero) and the domain used, "ring" or "field".
    """
    l = system.order
    r = sp.Matrix(system.y_star[l])
    for i in range(1, l + 1):
        r += gains[i - 1] * (sp.Matrix(system.y_star[l - i]) - system.g[l - i])
    mechanical = system.input_inverse is not None
    exprs = [system.J, system.input_inverse, system.bias] if mechanical else [
        system.J, system.P, system.drift]
    exprs += [system.phi, r]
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
    r_phi = [[a[0] - b[0]] for a, b in zip(ref, phi)]
    if mechanical:
        # P = A and f = B here. det M · u = A Jᵀ adj(M)(r − φ) + det M · B, and the loop
        # A x^(l) + B = u gives det A det M · x^(l) = adj(A)(det M · u − det M · B): the
        # law's B and the plant's cancel term by term, and N = C (r − φ), where the
        # coefficient matrix C = J adj(A) A Jᵀ adj(M) − det A det M · I depends on the
        # angles alone. It is formed as det A · E_M + J E_A Jᵀ adj(M), E_A = adj(A) A −
        # det A · I, E_M = M adj(M) − det M · I: the two inverses are checked one at a
        # time, and the products with E_A and E_M cost nothing once these are zero (the
        # paper's arm to joint 3: 1 s, against 26 s for the products with r − φ)
        A = P
        dA, aA = _det(A), _adj(A)
        E_A, E_M = _mul(aA, A), _mul(M, aM)
        for E, d in ((E_A, dA), (E_M, dM)):
            for i in range(len(E)):
                E[i][i] -= d
        C = _mul(_mul(J, _mul(E_A, Jt)), aM)
        C = [[C[i][k] + dA * E_M[i][k] for k in range(len(C))] for i in range(len(C))]
        N = [sum((C[i][k] * r_phi[k][0] for k in range(len(C))), K.zero)
             for i in range(len(C))]
        return N, domain
    dP, aP = _det(P), _adj(P)
    v = [[a[0] - dM * b[0]] for a, b in zip(_mul(Jt, _mul(aM, r_phi)), f)]
    Jx = _mul(J, _mul(P, _mul(aP, v)))
    Jf = _mul(J, f)
    N = [dP * dM * (Jf[i][0] + phi[i][0] - ref[i][0]) + Jx[i][0] for i in range(len(J))]
    return N, domain
