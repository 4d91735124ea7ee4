"""theory.laws: Hurwitz checks and the laws' structure."""
import numpy as np
import pytest
import sympy as sp
from hypothesis import given, strategies as st

from theory import NotHurwitzError, check_hurwitz
from theory.examples import pendulum
from theory.laws import drop_feedforward, numeric_tracking_law
from theory.numeric import numeric_law
from theory.symbolic import target_order_of


@pytest.mark.parametrize("gains", [(1,), (3, 2), (6, 11, 6), (0.5, 0.01), (4, 6, 4, 1)])
def test_hurwitz_accepted(gains):
    assert len(check_hurwitz(gains)) == len(gains)


@pytest.mark.parametrize("gains", [(0,), (-1,), (3, 0), (0, 2), (1, 1, 1), (1, 1, 1, 1)])
def test_not_hurwitz_rejected_with_roots(gains):
    with pytest.raises(NotHurwitzError) as info:
        check_hurwitz(gains)
    assert info.value.roots, "the offending roots must be listed"
    assert all(r.real >= -1e-9 for r in info.value.roots)
    assert "roots" in str(info.value)


def test_marginal_case_is_exact():
    # z^3 + z^2 + z + 1 = (z + 1)(z^2 + 1): roots ±j on the axis, floats may put them left
    with pytest.raises(NotHurwitzError):
        check_hurwitz((1, 1, 1))
    with pytest.raises(NotHurwitzError):
        check_hurwitz((1.0, 1.0, 1.0))


@given(st.lists(st.floats(0.1, 5.0), min_size=1, max_size=4))
def test_polynomials_from_stable_roots_pass(roots):
    coeffs = np.poly(-np.array(roots))[1:]
    check_hurwitz(tuple(coeffs))


@given(st.lists(st.floats(0.1, 5.0), min_size=0, max_size=3), st.floats(0.01, 3.0))
def test_one_unstable_root_fails(roots, bad):
    coeffs = np.poly(np.concatenate([-np.array(roots), [bad]]))[1:]
    with pytest.raises(NotHurwitzError):
        check_hurwitz(tuple(coeffs))


def test_symbolic_gains_pass_unchecked():
    a, b = sp.symbols("a b", positive=True)
    assert check_hurwitz((a, b)) == (a, b)


def test_drop_feedforward_lowers_target_order():
    sys = pendulum().system
    law = sys.tracking_law((3, 2))
    assert target_order_of(sys, law) == 2
    assert target_order_of(sys, drop_feedforward(sys, law)) == 1


def test_numeric_law_matches_symbolic_law():
    ex = pendulum()
    sys, ns = ex.system, ex.numeric
    sym = numeric_law(sys, sys.tracking_law((3, 2)), ex.parameter_values)
    num = numeric_tracking_law(ns, (3, 2))
    rng = np.random.default_rng(1)
    for _ in range(5):
        xj, yj = rng.normal(size=(2, 1)), rng.normal(size=(3, 1))
        np.testing.assert_allclose(sym(0.0, xj, yj), num(0.0, xj, yj), rtol=1e-12, atol=1e-12)
