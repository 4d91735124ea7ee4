"""Worked examples of system (3.1), used by the tests, the notebooks and the figures.

Each function returns an :class:`Example`: the symbolic system, values for its
parameters, a start, gains with distinct values (the paper's μ1 = λ2 = 2 could
hide a swapped parameter) and, where Theorem 3.2 applies, the shift Δ with its
bound a.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from .numeric import numeric_system
from .system import TrackingSystem, jet_symbols

__all__ = ["generic_system", "Example", "pendulum", "two_link_arm", "three_link_arm", "first_order",
           "third_order", "point_mass_dynamics", "planar_arm", "spatial_arm", "ALL_EXAMPLES"]


def generic_system(n: int, m: int, l: int) -> TrackingSystem:
    """The most general system (3.1) of a size: f̃, every entry of P and g undefined functions.

    f̃_i(x, …, x^(l-1)), P_ij(x), g_k(x): a law verified on it holds for every
    system of that size (the proof of Theorem 3.3 uses no property of them).

    Parameters
    ----------
    n, m, l : int
        The number of states, of outputs (m ≤ n) and the order.

    Returns
    -------
    TrackingSystem
        Named "generic (n, m, l) = (…)".
    """
    names = [f"x{i + 1}" for i in range(n)]
    jet = jet_symbols(names, l - 1)
    flat = [s for row in jet for s in row]
    f = [sp.Function(f"f{i + 1}")(*flat) for i in range(n)]
    P = sp.Matrix(n, n, lambda i, j: sp.Function(f"P{i + 1}{j + 1}")(*jet[0]))
    g = [sp.Function(f"g{i + 1}")(*jet[0]) for i in range(m)]
    return TrackingSystem(names, f, P, g, l, name=f"generic (n, m, l) = ({n}, {m}, {l})")


@dataclass(frozen=True)
class Example:
    """A worked example: the system and the numbers that go with it."""

    system: TrackingSystem
    parameter_values: dict
    x0: np.ndarray            # (l, n) initial jet
    gains: tuple               # Hurwitz, distinct values
    description: str
    shift: np.ndarray | None = None          # Δ of Theorem 3.2
    workspace_bound: float | None = None     # a with ‖g(x+Δ) − g(x)‖ ≥ a for all x
    y0_offset: np.ndarray = field(default_factory=lambda: np.array([0.5]))

    @property
    def numeric(self):
        return numeric_system(self.system, self.parameter_values)

    @property
    def y0(self):
        """A target start off the output: g(x0) − offset, for Theorem 3.1."""
        return self.numeric.output(self.x0[0]) - self.y0_offset


def pendulum() -> Example:
    """Scalar, l = 2: a damped pendulum with state-dependent actuation and a nonlinear output.

    ẍ = −(g/L) sin x − c ẋ + (2 + cos x) u,   y = x + ½ sin x   (J = 1 + ½ cos x ≥ ½).

    Returns
    -------
    Example
        g/L = 9.81, c = 0.4, x0 = (0.3, 0), gains (3, 2).
    """
    grav, c = sp.symbols("g_L c", positive=True)
    (x,), (dx,) = jet_symbols(["x"], 1)
    sys = TrackingSystem(["x"], [-grav * sp.sin(x) - c * dx], [[2 + sp.cos(x)]],
                         [x + sp.sin(x) / 2], order=2, parameters=(grav, c), name="pendulum")
    return Example(sys, {grav: 9.81, c: 0.4}, np.array([[0.3], [0.0]]), (3, 2),
                   "scalar l = 2 pendulum with nonlinear P and g",
                   y0_offset=np.array([0.5]))


def _planar_two_link():
    q1, q2 = sp.symbols("q1 q2")
    (dq1, dq2) = jet_symbols(["q1", "q2"], 1)[1]
    m1, m2, l1, l2, grav = sp.symbols("m1 m2 l1 l2 g", positive=True)
    # point masses at the link tips; M(q) q̈ + C(q, q̇) q̇ + G(q) = τ
    c2, s2 = sp.cos(q2), sp.sin(q2)
    M = sp.Matrix([[(m1 + m2) * l1**2 + m2 * l2**2 + 2 * m2 * l1 * l2 * c2,
                    m2 * l2**2 + m2 * l1 * l2 * c2],
                   [m2 * l2**2 + m2 * l1 * l2 * c2, m2 * l2**2]])
    h = m2 * l1 * l2 * s2
    Cqd = sp.Matrix([-h * (2 * dq1 * dq2 + dq2**2), h * dq1**2])
    G = sp.Matrix([(m1 + m2) * grav * l1 * sp.cos(q1) + m2 * grav * l2 * sp.cos(q1 + q2),
                   m2 * grav * l2 * sp.cos(q1 + q2)])
    return (q1, q2), (m1, m2, l1, l2, grav), M, Cqd, G


def two_link_arm() -> Example:
    """Planar two-link arm (point masses at the tips, gravity), output the tip position.

    With Δ = (0, π), ‖g(q + Δ) − g(q)‖ = 2 l2 for every q, so Theorem 3.2 applies
    with a = 2 l2.

    Returns
    -------
    Example
        m = (1.0, 0.7) kg, l = (1.0, 0.6) m, g = 9.81, gains (4, 3), the shift and a.
    """
    (q1, q2), (m1, m2, l1, l2, grav), M, Cqd, G = _planar_two_link()
    # M⁻¹ = adj M / det M with det M = l1² l2² m2 (m1 + m2 sin² q2) brought to that form by
    # one trigsimp of a scalar: exact, and 25 times faster than simplifying every entry
    Minv = M.adjugate() / sp.factor(sp.trigsimp(M.det()))
    drift = -Minv * (Cqd + G)
    out = [l1 * sp.cos(q1) + l2 * sp.cos(q1 + q2), l1 * sp.sin(q1) + l2 * sp.sin(q1 + q2)]
    sys = TrackingSystem(["q1", "q2"], drift, Minv, out, order=2,
                         parameters=(m1, m2, l1, l2, grav), name="two-link arm")
    values = {m1: 1.0, m2: 0.7, l1: 1.0, l2: 0.6, grav: 9.81}
    return Example(sys, values, np.array([[0.4, 1.1], [0.0, 0.0]]), (4, 3),
                   "planar two-link arm, tip position", shift=np.array([0.0, np.pi]),
                   workspace_bound=2 * values[l2], y0_offset=np.array([0.3, -0.2]))


def three_link_arm() -> Example:
    """Redundant planar arm (n = 3, m = 2): J⁺ = Jᵀ(JJᵀ)⁻¹ is exercised.

    Simplified dynamics: unit inertias with viscous damping and a state-dependent
    actuator gain, q̈ = −c q̇ + diag(1 + ½ cos² q) u; output the tip position.
    With Δ = (0, 0, π) the tip moves by exactly 2 l3.

    Returns
    -------
    Example
        l = (1.0, 0.8, 0.5) m, c = 0.5, gains (5, 4), the shift and a = 2 l3.
    """
    names = ["q1", "q2", "q3"]
    q, dq = jet_symbols(names, 1)
    l1, l2, l3, c = sp.symbols("l1 l2 l3 c", positive=True)
    a1, a12, a123 = q[0], q[0] + q[1], q[0] + q[1] + q[2]
    out = [l1 * sp.cos(a1) + l2 * sp.cos(a12) + l3 * sp.cos(a123),
           l1 * sp.sin(a1) + l2 * sp.sin(a12) + l3 * sp.sin(a123)]
    P = sp.diag(*[1 + sp.cos(qi) ** 2 / 2 for qi in q])
    sys = TrackingSystem(names, [-c * d for d in dq], P, out, order=2,
                         parameters=(l1, l2, l3, c), name="three-link arm")
    values = {l1: 1.0, l2: 0.8, l3: 0.5, c: 0.5}
    return Example(sys, values, np.array([[0.3, 0.9, 0.6], [0.0, 0.0, 0.0]]), (5, 4),
                   "redundant planar three-link arm (m < n)", shift=np.array([0, 0, np.pi]),
                   workspace_bound=2 * values[l3], y0_offset=np.array([0.25, 0.1]))


def point_mass_dynamics(q, dq, positions, masses, gravity):
    """A(q) and B(q, q̇) of (4.1) for point masses m_k at positions r_k(q), by d'Alembert.

    Parameters
    ----------
    q, dq : sequences of Symbols
        The joint angles and their rates (the jet symbols x and ẋ).
    positions : sequence of 3- (or 2-) vectors of expressions
        r_k(q), one per mass.
    masses : sequence of expressions
        m_k.
    gravity : vector of expressions
        The gravity acceleration, of the same length as each r_k.

    Returns
    -------
    (Matrix, Matrix)
        A = Σ m_k J_kᵀ J_k and B = Σ m_k J_kᵀ (J̇_k q̇ − g), J_k = ∂r_k/∂q: with r̈_k =
        J_k q̈ + J̇_k q̇, the joint torques that move the masses are A q̈ + B. These are the
        arm's true dynamics, in sin and cos of the angles, not opaque functions.
    """
    q, dq = sp.Matrix(q), sp.Matrix(dq)
    g = sp.Matrix(gravity)
    A = sp.zeros(len(q), len(q))
    B = sp.zeros(len(q), 1)
    for r, m in zip(positions, masses):
        Jk = sp.Matrix(r).jacobian(q)
        Jdq = (Jk * dq).jacobian(q) * dq          # J̇_k q̇
        A += m * Jk.T * Jk
        B += m * Jk.T * (Jdq - g)
    return A.applyfunc(sp.expand), B.applyfunc(sp.expand)


def planar_arm(n: int = 3) -> Example:
    """Planar n-link arm with its real dynamics (point masses m_i at the link tips, gravity
    g along −y), output the tip position (m = 2, redundant for n = 3), in the arm's form
    (4.1) A(q) q̈ + B(q, q̇) = u (:meth:`TrackingSystem.from_dynamics`).

    With Δ = (0, …, 0, π) the tip moves by exactly 2 l_n: Theorem 3.2 with a = 2 l_n.

    Parameters
    ----------
    n : int
        The number of links, ≥ 2 (the symbolic check reaches n = 5 in seconds).

    Returns
    -------
    Example
        Masses 1.2 … 0.6 kg and lengths 1.0 … 0.5 m, g = 9.81, the shift Δ and its bound.
    """
    if not isinstance(n, int) or n < 2:
        raise ValueError(f"n must be an integer >= 2, got {n!r}")
    names = [f"q{i + 1}" for i in range(n)]
    q, dq = jet_symbols(names, 1)
    m = sp.symbols(f"m1:{n + 1}", positive=True)
    ln = sp.symbols(f"l1:{n + 1}", positive=True)
    grav = sp.Symbol("g", positive=True)
    tips, x, y, angle = [], 0, 0, 0
    for i in range(n):
        angle += q[i]
        x, y = x + ln[i] * sp.cos(angle), y + ln[i] * sp.sin(angle)
        tips.append((x, y))
    A, B = point_mass_dynamics(q, dq, tips, m, (0, -grav))
    sys = TrackingSystem.from_dynamics(names, A, B, list(tips[-1]), order=2,
                                       parameters=(*m, *ln, grav), name=f"planar {n}-link arm")
    values = {**dict(zip(m, np.linspace(1.2, 0.6, n))), **dict(zip(ln, np.linspace(1.0, 0.5, n))),
              grav: 9.81}
    x0 = np.zeros((2, n))
    x0[0] = np.linspace(0.3, 0.9, n)
    return Example(sys, values, x0, (5, 4), f"planar {n}-link arm, real dynamics (4.1)",
                   shift=np.r_[np.zeros(n - 1), np.pi], workspace_bound=2 * values[ln[-1]],
                   y0_offset=np.array([0.25, 0.1]))


def spatial_arm() -> Example:
    """Spatial three-joint arm (the first three joints of an elbow manipulator such as
    the paper's): a vertical base joint q1, shoulder and elbow q2, q3 about horizontal
    axes; point masses m2, m3 at the elbow and the tip, a base inertia I1 about the
    vertical, gravity g along −z; output the tip position (m = n = 3). Real dynamics in
    the form (4.1).

    With Δ = (0, 0, π) the forearm turns over and the tip moves by exactly 2 l3.

    Returns
    -------
    Example
        l = (0.5, 1.0, 0.8) m, m2 = 2 kg, m3 = 1 kg, I1 = 0.3 kg m², g = 9.81, the shift Δ
        and its bound a = 2 l3.
    """
    names = ["q1", "q2", "q3"]
    q, dq = jet_symbols(names, 1)
    l1, l2, l3, m2, m3, I1, grav = sp.symbols("l1 l2 l3 m2 m3 I1 g", positive=True)
    radial = sp.Matrix([sp.cos(q[0]), sp.sin(q[0]), 0])
    up = sp.Matrix([0, 0, 1])
    elbow = l1 * up + l2 * (sp.cos(q[1]) * radial + sp.sin(q[1]) * up)
    tip = elbow + l3 * (sp.cos(q[1] + q[2]) * radial + sp.sin(q[1] + q[2]) * up)
    A, B = point_mass_dynamics(q, dq, [elbow, tip], [m2, m3], (0, 0, -grav))
    A[0, 0] += I1
    sys = TrackingSystem.from_dynamics(names, A, B, list(tip), order=2,
                                       parameters=(l1, l2, l3, m2, m3, I1, grav),
                                       name="spatial 3-joint arm")
    values = {l1: 0.5, l2: 1.0, l3: 0.8, m2: 2.0, m3: 1.0, I1: 0.3, grav: 9.81}
    return Example(sys, values, np.array([[0.2, 0.5, 0.9], [0.0, 0.0, 0.0]]), (5, 4),
                   "spatial 3-joint arm, real dynamics (4.1)", shift=np.array([0, 0, np.pi]),
                   workspace_bound=2 * values[l3], y0_offset=np.array([0.2, -0.1, 0.15]))


def first_order() -> Example:
    """l = 1, n = 2, m = 1: ẋ1 = −x1³ + x2 + (2 + sin x2) u1, ẋ2 = −x2 + u2.

    Output y = x1 + x2²/2, so J = (1, x2) has full rank everywhere.

    Returns
    -------
    Example
        No parameters, x0 = (0.2, −0.4), gain 2.
    """
    x1, x2 = sp.symbols("x1 x2")
    sys = TrackingSystem(["x1", "x2"], [-x1**3 + x2, -x2], [[2 + sp.sin(x2), 0], [0, 1]],
                         [x1 + x2**2 / 2], order=1, name="first-order")
    return Example(sys, {}, np.array([[0.2, -0.4]]), (2,), "l = 1, two states, one output",
                   y0_offset=np.array([0.7]))


def third_order() -> Example:
    """l = 3, scalar: x''' = −2ẍ − ẋ − sin x + (1.5 + cos x) u, y = x + 0.3 x³.

    Returns
    -------
    Example
        No parameters, x0 = (0.1, 0, 0), gains (6, 11, 6).
    """
    x = sp.Symbol("x")
    (_, dx, ddx) = [j[0] for j in jet_symbols(["x"], 2)]
    sys = TrackingSystem(["x"], [-2 * ddx - dx - sp.sin(x)], [[sp.Rational(3, 2) + sp.cos(x)]],
                         [x + sp.Rational(3, 10) * x**3], order=3, name="third-order")
    return Example(sys, {}, np.array([[0.1], [0.0], [0.0]]), (6, 11, 6),
                   "l = 3 scalar system", y0_offset=np.array([0.4]))


ALL_EXAMPLES = {"pendulum": pendulum, "two_link_arm": two_link_arm,
                "three_link_arm": three_link_arm, "first_order": first_order,
                "third_order": third_order, "planar_arm": planar_arm, "spatial_arm": spatial_arm}
