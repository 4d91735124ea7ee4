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


# --- Hairer's DOP853 in Fortran: the same checks as the Python-stepped loop ----------------

FORTRAN = SolverSettings(method="DOP853-Fortran", rtol=1e-11, atol=1e-11)


def test_the_fortran_dop853_meets_the_closed_form_and_the_python_one():
    from theory.integrate import stepper
    exact = np.array([np.cos(6.0), -2 * np.sin(6.0)])
    f = integrate(_oscillator, (0, 3), [1.0, 0.0], FORTRAN, dense=False)
    p = integrate(_oscillator, (0, 3), [1.0, 0.0], SolverSettings(rtol=1e-11, atol=1e-11),
                  dense=False)
    assert f.ok and f.status == "ok" and f.t[-1] == 3.0
    np.testing.assert_allclose(f.y[-1], exact, atol=1e-9)
    np.testing.assert_allclose(f.y[-1], p.y[-1], atol=1e-9)
    assert np.all(np.diff(f.t) > 0) and len(f.t) == len(f.y) > 2
    assert f.nfev > 12 * (len(f.t) - 1)           # twelve stages a step, and the rejected
    # one solver for many calls gives each call the answer of a fresh one
    step = stepper(FORTRAN)
    for t0 in (0.0, 1.0, 2.5):
        again = step(_oscillator, (t0, t0 + 0.5), [1.0, 0.0])
        fresh = integrate(_oscillator, (t0, t0 + 0.5), [1.0, 0.0], FORTRAN, dense=False)
        assert np.array_equal(again.y, fresh.y) and again.nfev == fresh.nfev


def test_the_fortran_dop853_refuses_dense_output():
    with pytest.raises(ValueError, match="dense=False"):
        integrate(_oscillator, (0, 1), [1.0, 0.0], FORTRAN)
    run = integrate(_oscillator, (0, 1), [1.0, 0.0], FORTRAN, dense=False)
    with pytest.raises(ValueError, match="no interpolant"):
        run(0.5)


def test_the_fortran_dop853_stops_as_the_python_loop_does():
    from theory.integrate import StopIntegration

    def singular(t, y):
        if t > 0.5:
            raise StopIntegration("singular", "J loses rank")
        return -y
    r = integrate(singular, (0, 1), [1.0], FORTRAN, dense=False)
    assert r.status == "singular" and "J loses rank" in r.message and r.t_stop <= 0.5
    assert r.y[-1, 0] == pytest.approx(np.exp(-r.t_stop), rel=1e-9)   # the last good step
    # y' = y², y(0) = 1 escapes at t = 1: the norm bound stops it first
    r = integrate(lambda t, y: y**2, (0, 2), [1.0], FORTRAN, dense=False)
    assert r.status == "diverged" and r.t_stop < 1.0 and "max_norm" in r.message
    r = integrate(lambda t, y: y**2, (0, 2), [1.0],
                  SolverSettings(method="DOP853-Fortran", max_steps=5), dense=False)
    assert r.status == "step_budget" and r.t_stop < 1.0
    r = integrate(lambda t, y: np.full(1, np.nan) if t > 0.2 else -y, (0, 1), [1.0],
                  FORTRAN, dense=False)
    assert r.status != "ok" and r.t_stop <= 0.2 and np.all(np.isfinite(r.y))
