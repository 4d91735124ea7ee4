"""Feedback laws for system (3.1): the Theorem 3.3 law (3.8) and its relatives.

Sign convention (Section 3): e = y − y*.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import sympy as sp

from .errors import LawOrderError, NotHurwitzError, SymbolicSystemError
from .numeric import FeedbackLaw, NumericSystem, compile_expr
from .system import solve_opaque

__all__ = [
    "check_hurwitz",
    "tracking_law",
    "printed_tracking_law",
    "drop_feedforward",
    "to_numeric",
    "numeric_law",
    "target_order_of",
    "numeric_tracking_law",
    "damped_law",
]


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

    Raises
    ------
    NotHurwitzError
        Listing the roots with non-negative real part.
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


def _reference_term(system, gains):
    """y*^(l) + Σ_i λ_i (y*^(l-i) − g_{l-i}), the bracket of (3.8)."""
    l = system.order
    acc = sp.Matrix(system.y_star[l])
    for i in range(1, l + 1):
        acc += gains[i - 1] * (sp.Matrix(system.y_star[l - i]) - system.g[l - i])
    return acc


def tracking_law(system, gains) -> sp.Matrix:
    """The Theorem 3.3 law, (3.8) in corrected form (NOTES.md, erratum 2).

    Parameters
    ----------
    system : TrackingSystem
    gains : sequence (λ1, …, λl)
        Hurwitz (checked when numeric); symbols are allowed.

    Returns
    -------
    sympy.Matrix (n×1)
        u in the symbols ``system.x[0..l-1]``, ``system.y_star[0..l]``, parameters, gains.

    Notes
    -----
    .. math::

        u = P^{-1}(x)\\Big\\{J_1(x)\\Big[y^{*(l)} + \\sum_{i=1}^{l} \\lambda_i
            \\big(y^{*(l-i)} - g_{l-i}\\big) - \\varphi\\Big] - \\tilde f\\Big\\},
        \\qquad J_1 = J^T (J J^T)^{-1}

    gives :math:`e^{(l)} + \\lambda_1 e^{(l-1)} + \\dots + \\lambda_l e = 0`. The
    print lacks the :math:`-\\tilde f`, which leaves :math:`J\\tilde f` in the error
    equation (see :func:`printed_tracking_law`).
    """
    gains = check_hurwitz(gains)
    _check_gain_count(system, gains)
    v = system.J1 * (_reference_term(system, gains) - system.phi) - system.drift
    return solve_opaque(system.P, v)


def printed_tracking_law(system, gains, reading: str = "A") -> sp.Matrix:
    """(3.8) as printed: P⁻¹ J₁ [y*^(l) + Σ λ_i (y*^(l-i) − g_{l-i}) − f], under one of the
    two readings of its ``f`` (NOTES.md, erratum 2).

    ``reading="A"`` (the package's reading): ``f`` is what the print defines just before
    (3.8), ``y^(l) = J x^(l) + f``, i.e. f = φ. The law then lacks −f̃ and leaves the
    residual J f̃ in the error equation: it tracks only when J f̃ ≡ 0.

    ``reading="B"``: ``f`` is J f̃ + φ, the part of y^(l) that u does not multiply
    (y^(l) = J P u + J f̃ + φ). The printed (3.8) is then exact, and the slip is in the
    definition line, which should read y^(l) = J P u + f. This law differs from
    :func:`tracking_law` by P⁻¹(I − J₁J) f̃, which J P maps to zero: the same error
    equation, another null-space motion (the two coincide when J is square).
    """
    if reading not in ("A", "B"):
        raise ValueError(f"reading must be 'A' (f = φ) or 'B' (f = J f̃ + φ), got {reading!r}")
    gains = check_hurwitz(gains)
    _check_gain_count(system, gains)
    f = system.phi if reading == "A" else system.J * system.drift + system.phi
    return solve_opaque(system.P, system.J1 * (_reference_term(system, gains) - f))


def drop_feedforward(system, law) -> sp.Matrix:
    """The law with y*^(l) set to zero: a law of the form (3.2) that Theorem 3.1 defeats."""
    return sp.Matrix(law).subs({s: 0 for s in system.y_star[system.order]})


def _check_gain_count(system, gains):
    if len(gains) != system.order:
        raise SymbolicSystemError(
            f"gains has {len(gains)} entries; expected l = {system.order} (λ1 … λl)")


def target_order_of(system, law) -> int:
    """The highest target derivative a sympy law uses (-1 if it uses none)."""
    free = sp.Matrix(law).free_symbols
    used = [k for k, row in enumerate(system.y_star) if free & set(row)]
    return max(used, default=-1)


def _values(system, parameter_values):
    values = dict(parameter_values or {})
    missing = [p for p in system.parameters if p not in values]
    if missing:
        raise SymbolicSystemError(
            f"parameter_values: no value for {', '.join(map(str, missing))}")
    return {k: sp.sympify(v) for k, v in values.items()}


def to_numeric(system, parameter_values=None) -> NumericSystem:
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


def numeric_law(system, law, parameter_values=None, name="law") -> FeedbackLaw:
    """A sympy law u(x(0, l-1), y*(0, k)) as a numeric :class:`FeedbackLaw`.

    The law's ``target_order`` is the highest target derivative it contains.
    """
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


def numeric_tracking_law(system: NumericSystem, gains, feedforward: bool = True) -> FeedbackLaw:
    """The Theorem 3.3 law (3.8, corrected) for a :class:`NumericSystem`.

    With ``feedforward=False`` the term y*^(l) is left out: the law is then of the
    form (3.2), ``target_order = l - 1``, and Theorems 3.1/3.2 defeat it.
    """
    lam = np.array([float(g) for g in check_hurwitz(gains)])
    l = system.order
    if lam.size != l:
        raise SymbolicSystemError(f"gains has {lam.size} entries; expected l = {l} (λ1 … λl)")

    def func(t, x_jet, y_star_jet):
        y_star_jet = np.asarray(y_star_jet, dtype=float)
        g_jet = system.output_derivatives(x_jet)
        r = y_star_jet[l].copy() if feedforward else np.zeros(system.m)
        for i in range(1, l + 1):
            r += lam[i - 1] * (y_star_jet[l - i] - g_jet[l - i])
        x = x_jet[0]
        J = system.jacobian(x)
        v = J.T @ np.linalg.solve(J @ J.T, r - system.output_drift(x_jet)) - system.drift(x_jet)
        return np.linalg.solve(system.input_matrix(x), v)

    name = "Theorem 3.3 law" if feedforward else "Theorem 3.3 law without y*^(l)"
    return FeedbackLaw(func, l if feedforward else l - 1, name)


def damped_law(system, gains, damping) -> sp.Matrix:
    """A law of the form (3.2) that keeps x bounded: output feedback plus state damping.

    .. math::

        u = P^{-1}\\Big\\{J^T \\sum_{i=1}^{l} \\lambda_i (y^{*(l-i)} - g_{l-i})
            - \\sum_{i=1}^{l} c_i x^{(l-i)} - \\tilde f\\Big\\}

    (a transpose-Jacobian law). It uses y* only up to order l-1, so Theorems 3.1
    and 3.2 defeat it; with Hurwitz ``damping`` (c_1 … c_l) x is a stable filter
    of the bounded Jᵀ(y* − g), so counter-example runs stay bounded and away from
    nothing singular, which makes it a good test case.
    """
    gains = check_hurwitz(gains)
    damping = check_hurwitz(damping, name="damping")
    _check_gain_count(system, gains)
    _check_gain_count(system, damping)
    l = system.order
    acc = sp.zeros(system.m, 1)
    for i in range(1, l + 1):
        acc += gains[i - 1] * (sp.Matrix(system.y_star[l - i]) - system.g[l - i])
    v = system.J.T * acc - system.drift
    for i in range(1, l + 1):
        v -= damping[i - 1] * sp.Matrix(system.x[l - i])
    return solve_opaque(system.P, v)
