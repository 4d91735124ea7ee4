"""Property tests: random Hurwitz gains, random bounded starts and offsets."""
import numpy as np
import sympy as sp
from hypothesis import given, strategies as st

from theory.counterexamples import untrackable_target
from theory.examples import generic_system, pendulum
from theory.laws import damped_law

GENERIC = generic_system(1, 1, 2)
PEND = pendulum()
LAW = damped_law(PEND.system, PEND.gains, (2.5, 1.2))


@given(st.integers(1, 9), st.integers(1, 9))
def test_random_hurwitz_gains_verify(r1, r2):
    # roots -r1/2, -r2/3 give rational Hurwitz gains
    a, b = sp.Rational(r1, 2), sp.Rational(r2, 3)
    gains = (a + b, a * b)
    assert GENERIC.verify_tracking_law(gains).holds


@given(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0), st.floats(0.05, 2.0), st.booleans())
def test_random_starts_keep_the_error_constant(x, dx, offset, sign):
    off = offset if sign else -offset
    x0 = np.array([[x], [dx]])
    y0 = PEND.numeric.output(x0[0]) - off
    cx = untrackable_target(PEND.system, LAW, x0, y0, 5.0, PEND.parameter_values,
                            n_points=101)
    if cx.ok:     # a stop (finite escape, singular P) would be a reported status
        assert cx.relative_deviation <= 1e-8
        np.testing.assert_allclose(cx.expected_error, [off], rtol=1e-12)
    else:
        assert cx.status in ("diverged", "step_size", "singular", "step_budget")
