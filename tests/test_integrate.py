"""theory.integrate: the guarded step loop against closed forms."""
import numpy as np
import pytest

from theory.integrate import SolverSettings, integrate


def _oscillator(t, y):
    return np.array([y[1], -4.0 * y[0]])


def test_against_closed_form_with_and_without_dense_output():
    exact = lambda t: np.array([np.cos(2 * t), -2 * np.sin(2 * t)])
    st = SolverSettings(rtol=1e-11, atol=1e-11)
    dense = integrate(_oscillator, (0, 3), [1.0, 0.0], st)
    sparse = integrate(_oscillator, (0, 3), [1.0, 0.0], st, dense=False)
    assert dense.ok and sparse.ok
    np.testing.assert_allclose(sparse.y[-1], exact(3.0), atol=1e-9)
    np.testing.assert_allclose(dense(1.234), exact(1.234), atol=1e-9)
    # DOP853's interpolant costs three evaluations per step
    assert dense.nfev - sparse.nfev == 3 * (len(dense.t) - 1)
    with pytest.raises(ValueError, match="dense=False"):
        sparse(1.0)


def test_first_step_saves_the_step_estimate():
    st = SolverSettings(rtol=1e-10, atol=1e-10)
    guessed = integrate(_oscillator, (0, 0.05), [1.0, 0.0], st, dense=False)
    given = integrate(_oscillator, (0, 0.05), [1.0, 0.0],
                      SolverSettings(rtol=1e-10, atol=1e-10, first_step=0.05), dense=False)
    assert len(given.t) == 2 and given.nfev == 13          # one step: 1 + 12 evaluations
    assert given.nfev < guessed.nfev
    np.testing.assert_allclose(given.y[-1], [np.cos(0.1), -2 * np.sin(0.1)], atol=1e-11)
    with pytest.raises(ValueError, match="first_step"):
        SolverSettings(first_step=-1.0)
