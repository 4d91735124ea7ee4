"""Theorem 3.3 on arms with their real dynamics: the form (4.1), the fraction-free check, and
the probabilistic identity test of the law the package writes.

Independent references: an Euler–Lagrange derivation written here (T, V, d/dt ∂L/∂q̇ − ∂L/∂q
by sympy), the substitution check, and the generic constructor with P = A⁻¹ formed by sympy.
"""
import random
import re

import numpy as np
import pytest
import sympy as sp

from theory import SymbolicSystemError, TrackingSystem, drop_feedforward, jet_symbols
from theory.examples import planar_arm, spatial_arm
from theory.identity_test import degree_bound, identity_test


def _lagrange(q, dq, T, V):
    """A = ∂²T/∂q̇² and B = the Euler–Lagrange torque at q̈ = 0, by sympy."""
    ddq = sp.symbols(f"ddq0:{len(q)}")
    L = T - V
    tau = []
    for i, (qi, dqi) in enumerate(zip(q, dq)):
        p = sp.diff(L, dqi)
        dpdt = sum(sp.diff(p, qj) * dqj + sp.diff(p, dqj) * ddqj
                   for qj, dqj, ddqj in zip(q, dq, ddq))
        tau.append(dpdt - sp.diff(L, qi))
    tau = sp.Matrix(tau)
    A = sp.Matrix(len(q), len(q), lambda i, j: sp.diff(T, dq[i], dq[j]))
    return A, tau.subs({s: 0 for s in ddq})


def _at_random_points(exprs_a, exprs_b, symbols, values, count=4, seed=1):
    rng = np.random.default_rng(seed)
    fa = sp.lambdify(symbols, sp.Matrix(exprs_a).subs(values))
    fb = sp.lambdify(symbols, sp.Matrix(exprs_b).subs(values))
    worst = 0.0
    for _ in range(count):
        pt = rng.uniform(-1.5, 1.5, len(symbols))
        a, b = np.asarray(fa(*pt), float), np.asarray(fb(*pt), float)
        worst = max(worst, np.max(np.abs(a - b)) / max(1.0, np.max(np.abs(b))))
    return worst


def test_planar_arm_dynamics_equal_the_euler_lagrange_equations():
    ex = planar_arm(3)
    sys_ = ex.system
    q, dq = sys_.x[0], sys_.x[1]
    m = sp.symbols("m1:4", positive=True)
    ln = sp.symbols("l1:4", positive=True)
    grav = sp.Symbol("g", positive=True)
    T, V, x, y, a = 0, 0, 0, 0, 0
    for i in range(3):           # the tips by complex numbers: x + i y = Σ l_k e^{i(q1+…+qk)}
        a += q[i]
        x, y = x + ln[i] * sp.cos(a), y + ln[i] * sp.sin(a)
        vx = sum(sp.diff(x, qj) * dqj for qj, dqj in zip(q, dq))
        vy = sum(sp.diff(y, qj) * dqj for qj, dqj in zip(q, dq))
        T += m[i] * (vx**2 + vy**2) / 2
        V += m[i] * grav * y
    A, B = _lagrange(q, dq, T, V)
    symbols = [*q, *dq]
    assert _at_random_points(sys_.input_inverse, A, symbols, ex.parameter_values) < 1e-12
    assert _at_random_points(sys_.bias, B, symbols, ex.parameter_values) < 1e-12
    assert _at_random_points(sys_.output, [x, y], symbols, ex.parameter_values) < 1e-14


def test_spatial_arm_dynamics_equal_the_euler_lagrange_equations():
    ex = spatial_arm()
    sys_ = ex.system
    q, dq = sys_.x[0], sys_.x[1]
    l1, l2, l3, m2, m3, I1, grav = sp.symbols("l1 l2 l3 m2 m3 I1 g", positive=True)
    # cylindrical coordinates of the elbow and the tip: radius ρ, height z, azimuth q1
    rho_e, z_e = l2 * sp.cos(q[1]), l1 + l2 * sp.sin(q[1])
    rho_t = rho_e + l3 * sp.cos(q[1] + q[2])
    z_t = z_e + l3 * sp.sin(q[1] + q[2])

    def rate(f):
        return sum(sp.diff(f, qj) * dqj for qj, dqj in zip(q, dq))

    T = I1 * dq[0]**2 / 2
    for mass, rho, z in ((m2, rho_e, z_e), (m3, rho_t, z_t)):
        T += mass * (rate(rho)**2 + (rho * dq[0])**2 + rate(z)**2) / 2
    V = grav * (m2 * z_e + m3 * z_t)
    A, B = _lagrange(q, dq, T, V)
    symbols = [*q, *dq]
    tip = [rho_t * sp.cos(q[0]), rho_t * sp.sin(q[0]), z_t]
    assert _at_random_points(sys_.input_inverse, A, symbols, ex.parameter_values) < 1e-12
    assert _at_random_points(sys_.bias, B, symbols, ex.parameter_values) < 1e-12
    assert _at_random_points(sys_.output, tip, symbols, ex.parameter_values) < 1e-14


@pytest.mark.parametrize("make", [lambda: planar_arm(3), spatial_arm], ids=["planar3", "spatial3"])
def test_theorem33_on_real_arm_dynamics(make):
    """The fraction-free proof stays in the polynomial ring (sin and cos as symbols), and the
    law the package writes (u = A J₁(r − φ) + B) passes the identity test; the printed law,
    which lacks −f̃ = A⁻¹B's correction, fails it at its first point."""
    ex = make()
    sys_ = ex.system
    proof = sys_.verify_tracking_law(ex.gains)
    assert proof.holds and proof.method == "fraction-free (ring)"
    law = sys_.tracking_law(ex.gains)
    test = identity_test(sys_, ex.gains, law)
    assert test.holds and test.points == 3 and test.failure_probability < 1e-15
    assert "not a proof" in test.method
    printed = identity_test(sys_, ex.gains, sys_.printed_tracking_law(ex.gains))
    assert not printed.holds and printed.points == 1
    assert any(r != 0 for r in printed.counterexample["residual"])
    # dropping y*^(l) leaves −y*^(l) in the residual: not an identity either
    assert not identity_test(sys_, ex.gains, drop_feedforward(sys_, law)).holds


@pytest.mark.slow
def test_the_form_41_gives_the_same_law_as_p_equal_a_inverse():
    """from_dynamics writes u = A J₁(r − φ) + B with no inverse; the generic constructor with
    P = A⁻¹ and f̃ = −A⁻¹B (sympy's own inverse) must give the same law, numerically."""
    ex = planar_arm(2)
    mech = ex.system
    A, B = mech.input_inverse, mech.bias
    Ainv = A.inv()
    plain = TrackingSystem(["q1", "q2"], -Ainv * B, Ainv, mech.output, order=2,
                           parameters=mech.parameters)
    u_mech = mech.tracking_law(ex.gains).subs(ex.parameter_values)
    u_plain = plain.tracking_law(ex.gains).subs(ex.parameter_values)
    symbols = sorted(u_mech.free_symbols | u_plain.free_symbols, key=str)
    fa, fb = sp.lambdify(symbols, u_mech), sp.lambdify(symbols, u_plain)
    rng = np.random.default_rng(3)
    for _ in range(5):
        pt = rng.uniform(-1, 1, len(symbols))
        np.testing.assert_allclose(np.asarray(fa(*pt), float), np.asarray(fb(*pt), float),
                                   rtol=1e-10, atol=1e-10)
    # and the substitution check (the old route, seconds at n = 2) agrees with the proof
    assert mech.verify_tracking_law(ex.gains, method="substitution").holds


def test_from_dynamics_refuses_bad_input_naming_the_field():
    q, dq = jet_symbols(["a", "b"], 1)
    good_A = [[2, sp.cos(q[1])], [sp.cos(q[1]), 1]]
    bias = [dq[0] ** 2, sp.sin(q[0])]
    out = [sp.cos(q[0]), sp.sin(q[1])]
    TrackingSystem.from_dynamics(["a", "b"], good_A, bias, out)          # accepted
    cases = [
        (dict(mass_matrix=[[1, 0, 0], [0, 1, 0]]), "mass_matrix must be square"),
        (dict(mass_matrix=[[1, dq[0]], [dq[0], 1]]), "mass_matrix uses symbols"),
        (dict(mass_matrix=[[1, sp.cos(q[0])], [sp.cos(q[0]), sp.cos(q[0]) ** 2]]),
         "mass_matrix A(x) is singular for every x"),
        (dict(bias=[dq[0]]), "bias has 1 entries"),
        (dict(bias=[sp.Symbol("a^(2)"), 0]), "bias uses symbols"),
        (dict(order=0), "order must be an integer"),
    ]
    for change, message in cases:
        kwargs = dict(states=["a", "b"], mass_matrix=good_A, bias=bias, output=out)
        kwargs.update(change)
        with pytest.raises(SymbolicSystemError, match=re.escape(message)):
            TrackingSystem.from_dynamics(**kwargs)


def test_identity_test_on_generic_systems_and_its_arguments():
    from theory.examples import generic_system
    sys_ = generic_system(2, 2, 2)
    ok = identity_test(sys_, (3, 5), seed=7)
    again = identity_test(sys_, (3, 5), seed=7)
    assert ok.holds and ok == again
    assert ok.failure_probability == pytest.approx((ok.degree_bound / (2**31 - 1)) ** 3)
    bad = identity_test(sys_, (3, 5), drop_feedforward(sys_, sys_.tracking_law((3, 5))))
    assert not bad.holds
    for kwargs, message in ((dict(points=0), "points must be"), (dict(sample_size=1),
                                                                 "sample_size must be")):
        with pytest.raises(ValueError, match=message):
            identity_test(sys_, (3, 5), **kwargs)
    with pytest.raises(SymbolicSystemError, match="law has shape"):
        identity_test(sys_, (3, 5), sp.Matrix([1, 2, 3]))


def test_degree_bound_bounds_the_cancelled_numerator():
    """The bound is an upper bound of the true degree of N after cancelling, on random
    rational expressions, and exact on simple ones."""
    x, y, z = sp.symbols("x y z")
    assert degree_bound((x + 1) ** 3 / y) == (3, 1)
    assert degree_bound(x / y + y / x) == (2, 2)
    assert degree_bound(sp.Integer(7)) == (0, 0)
    with pytest.raises(SymbolicSystemError, match="not a number, a symbol"):
        degree_bound(sp.sin(x))
    rnd = random.Random(5)
    atoms = [x, y, z, sp.Integer(2), sp.Rational(1, 3)]
    for _ in range(40):
        e = rnd.choice(atoms)
        for _ in range(rnd.randint(2, 6)):
            f = rnd.choice(atoms)
            e = rnd.choice([e + f, e * f, e / (f + 1), (e - f) ** rnd.randint(1, 3)])
        num, den = sp.fraction(sp.cancel(sp.together(e)))
        true = sp.Poly(num, x, y, z).total_degree() if num.free_symbols else 0
        assert true <= degree_bound(e)[0]


def test_the_paper_arm_symbolically_first_three_joints():
    """symbolic_arm_system: A, B and p of the paper's arm cut after joint 3 (rigid links with
    full inertias) equal robot.dynamics' numpy algorithms at random states, and Theorem 3.3
    is proved on it in the polynomial ring."""
    from robot import dynamics, kinematics
    from robot.model import paper_robot
    from robot.tracking_system import sub_arm, symbolic_arm_system
    arm = sub_arm(paper_robot(), 3)
    sys_ = symbolic_arm_system(arm)
    symbols = [*sys_.x[0], *sys_.x[1]]
    fA = sp.lambdify(symbols, sys_.input_inverse)
    fB = sp.lambdify(symbols, sys_.bias)
    fp = sp.lambdify(symbols, sys_.output)
    rng = np.random.default_rng(11)
    for _ in range(3):
        th, dth = rng.uniform(-np.pi, np.pi, 3), rng.uniform(-2, 2, 3)
        pt = [*th, *dth]
        np.testing.assert_allclose(np.asarray(fA(*pt), float), dynamics.mass_matrix(arm, th),
                                   rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(np.asarray(fB(*pt), float).ravel(),
                                   dynamics.bias_forces(arm, th, dth), rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(np.asarray(fp(*pt), float).ravel(),
                                   kinematics.forward(arm, th).p, atol=1e-12)
    proof = sys_.verify_tracking_law((3, 2))
    assert proof.holds and proof.method == "fraction-free (ring)"
    with pytest.raises(ValueError, match="joints must be an integer in 1 … 6"):
        sub_arm(paper_robot(), 7)
