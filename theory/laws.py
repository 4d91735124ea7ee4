"""Feedback laws for system (3.1): the Theorem 3.3 law (3.8) and its relatives.

Sign convention (Section 3): e = y − y*.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from .errors import SymbolicSystemError
from .hurwitz import check_hurwitz
from .numeric import FeedbackLaw, NumericSystem
from .symbolic import solve_opaque

__all__ = [
    "tracking_law",
    "printed_tracking_law",
    "drop_feedforward",
    "numeric_tracking_law",
    "damped_law",
    "check_gain_count",
]


def _reference_term(system, gains):
    """y*^(l) + Σ_i λ_i (y*^(l-i) − g_{l-i}), the bracket of (3.8)."""
    l = system.order
    acc = sp.Matrix(system.y_star[l])
    for i in range(1, l + 1):
        acc += gains[i - 1] * (sp.Matrix(system.y_star[l - i]) - system.g[l - i])
    return acc


def _solve_input(system, w, drift: bool = True) -> sp.Matrix:
    """P⁻¹(w − f̃) (``drift=True``) or P⁻¹w, exactly. For a system in the form (4.1)
    (:meth:`TrackingSystem.from_dynamics`) P⁻¹ = A and −P⁻¹f̃ = B: no inverse is formed."""
    if system.input_inverse is not None:
        u = system.input_inverse * w
        return u + system.bias if drift else u
    return solve_opaque(system.P, w - system.drift if drift else w)


def tracking_law(system, gains) -> sp.Matrix:
    """The Theorem 3.3 law, (3.8) in corrected form (docs/errata.md, erratum 2).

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

    Examples
    --------
    The double integrator ẍ = u, y = x: (3.8) is u = ÿ* + λ1(ẏ* − ẋ) + λ2(y* − x), as
    by hand.

    >>> from theory import TrackingSystem
    >>> s = TrackingSystem(["x"], drift=[0], input_matrix=[[1]], output=["x"], order=2)
    >>> tracking_law(s, (3, 2))
    Matrix([[-2*x - 3*x^(1) + 2*y*_1 + 3*y*_1^(1) + y*_1^(2)]])
    """
    gains = check_hurwitz(gains)
    check_gain_count(system, gains)
    return _solve_input(system, system.J1 * (_reference_term(system, gains) - system.phi))


def printed_tracking_law(system, gains, reading: str = "A") -> sp.Matrix:
    """(3.8) as printed: P⁻¹ J₁ [y*^(l) + Σ λ_i (y*^(l-i) − g_{l-i}) − f], under one of the
    two readings of its ``f`` (docs/errata.md, erratum 2).

    ``reading="A"`` (the package's reading): ``f`` is what the print defines just before
    (3.8), ``y^(l) = J x^(l) + f``, i.e. f = φ. The law then lacks −f̃ and leaves the
    residual J f̃ in the error equation: it tracks only when J f̃ ≡ 0.

    ``reading="B"``: ``f`` is J f̃ + φ, the part of y^(l) that u does not multiply
    (y^(l) = J P u + J f̃ + φ). The printed (3.8) is then exact, and the slip is in the
    definition line, which should read y^(l) = J P u + f. This law differs from
    :func:`tracking_law` by P⁻¹(I − J₁J) f̃, which J P maps to zero: the same error
    equation, another null-space motion (the two coincide when J is square).

    Parameters
    ----------
    system : TrackingSystem
    gains : sequence (λ1, …, λl)
        Hurwitz.
    reading : {"A", "B"}
        Which ``f`` the print means.

    Returns
    -------
    sympy.Matrix (n×1)
        u in the jet symbols, the target's jet and the parameters.
    """
    if reading not in ("A", "B"):
        raise ValueError(f"reading must be 'A' (f = φ) or 'B' (f = J f̃ + φ), got {reading!r}")
    gains = check_hurwitz(gains)
    check_gain_count(system, gains)
    f = system.phi if reading == "A" else system.J * system.drift + system.phi
    return _solve_input(system, system.J1 * (_reference_term(system, gains) - f), drift=False)


def drop_feedforward(system, law) -> sp.Matrix:
    """The law with y*^(l) set to zero: a law of the form (3.2) that Theorem 3.1 defeats.

    Parameters
    ----------
    system : TrackingSystem
    law : sympy Matrix (n×1)
        A law in the jet symbols and the target's jet y*, …, y*^(l).

    Returns
    -------
    sympy.Matrix (n×1)
        The same law with every y*^(l) symbol replaced by 0.

    Examples
    --------
    The same law without ÿ*, a law of the form (3.2):

    >>> from theory import TrackingSystem
    >>> s = TrackingSystem(["x"], drift=[0], input_matrix=[[1]], output=["x"], order=2)
    >>> drop_feedforward(s, tracking_law(s, (3, 2)))
    Matrix([[-2*x - 3*x^(1) + 2*y*_1 + 3*y*_1^(1)]])
    """
    return sp.Matrix(law).subs({s: 0 for s in system.y_star[system.order]})


def check_gain_count(system, gains) -> None:
    """Raise :class:`SymbolicSystemError` unless ``gains`` has l entries.

    Parameters
    ----------
    system : TrackingSystem or NumericSystem
        Anything with an ``order`` l.
    gains : sequence
        λ1 … λl.
    """
    if len(gains) != system.order:
        raise SymbolicSystemError(
            f"gains has {len(gains)} entries; expected l = {system.order} (λ1 … λl)")


def numeric_tracking_law(system: NumericSystem, gains, feedforward: bool = True) -> FeedbackLaw:
    """The Theorem 3.3 law (3.8, corrected) for a :class:`NumericSystem`.

    With ``feedforward=False`` the term y*^(l) is left out: the law is then of the
    form (3.2), ``target_order = l - 1``, and Theorems 3.1/3.2 defeat it.

    Parameters
    ----------
    system : NumericSystem
    gains : sequence (λ1, …, λl)
        Hurwitz (checked).
    feedforward : bool
        Use y*^(l) (Theorem 3.3) or leave it out (a law of the form (3.2)).

    Returns
    -------
    FeedbackLaw
        ``func(t, x_jet, y_star_jet) -> u`` with its target order (l or l − 1).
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

    Parameters
    ----------
    system : TrackingSystem
    gains : sequence (λ1, …, λl)
        Hurwitz.
    damping : sequence (c1, …, cl)
        Hurwitz.

    Returns
    -------
    sympy.Matrix (n×1)
        u in the jet symbols x … x^(l-1) and y* … y*^(l-1).
    """
    gains = check_hurwitz(gains)
    damping = check_hurwitz(damping, name="damping")
    check_gain_count(system, gains)
    check_gain_count(system, damping)
    l = system.order
    acc = sp.zeros(system.m, 1)
    for i in range(1, l + 1):
        acc += gains[i - 1] * (sp.Matrix(system.y_star[l - i]) - system.g[l - i])
    w = system.J.T * acc
    for i in range(1, l + 1):
        w -= damping[i - 1] * sp.Matrix(system.x[l - i])
    return _solve_input(system, w)
