"""theory.error_dynamics against closed forms and a brute-force sampled simulation."""
from math import factorial

import numpy as np
import pytest
from hypothesis import given, strategies as st

from theory.error_dynamics import ErrorDynamics


def test_closed_form_free_response():
    # the closed form of (4.5): e(t) = e0 (2e^-t - e^-2t) + ė0 (e^-t - e^-2t) for λ1 = 3, μ1 = 2
    ed = ErrorDynamics((3, 2), dim=3)
    e0 = np.array([0.3, -1.0, 0.5])
    de0 = np.array([2 * np.pi, 0.0, 0.0])
    resp = ed.free_response(np.vstack([e0, de0]), t_final=6.0)
    t = resp.time
    expect = np.outer(2 * np.exp(-t) - np.exp(-2 * t), e0) + \
        np.outer(np.exp(-t) - np.exp(-2 * t), de0)
    np.testing.assert_allclose(resp.outputs.T, expect, atol=1e-9)
    np.testing.assert_allclose(ed.free_error(np.vstack([e0, de0]), t[::50]), expect[::50],
                               atol=1e-12)


def test_poles_and_damping():
    ed = ErrorDynamics((3, 2))
    np.testing.assert_allclose(ed.poles(), [-2, -1])
    wn, zeta, _ = ed.damping()
    np.testing.assert_allclose(sorted(wn), [1, 2])
    np.testing.assert_allclose(zeta, [1, 1])
    wn, zeta, _ = ErrorDynamics((2, 4)).damping()       # z^2 + 2z + 4: ωn = 2, ζ = 0.5
    np.testing.assert_allclose(wn, [2, 2])
    np.testing.assert_allclose(zeta, [0.5, 0.5])


@given(st.floats(0.1, 10.0))
def test_critical_period_first_order(lam):
    assert ErrorDynamics((lam,)).critical_sampling_period() == pytest.approx(2 / lam, rel=1e-9)


@given(st.floats(0.2, 8.0), st.floats(0.2, 8.0))
def test_critical_period_second_order(lam, mu):
    # Jury test of z^2 - (2 - λT - μT²/2) z + (1 - λT + μT²/2): T_c = min(2/λ, 2λ/μ)
    tc = ErrorDynamics((lam, mu)).critical_sampling_period()
    assert tc == pytest.approx(min(2 / lam, 2 * lam / mu), rel=1e-8)


def test_sampled_model_is_discrete_and_matches_poles():
    ed = ErrorDynamics((3, 2), dim=3)
    sys = ed.sampled_closed_loop(0.05)
    assert sys.dt == 0.05 and sys.nstates == 6
    np.testing.assert_allclose(np.sort_complex(sys.poles())[::3],
                               np.sort_complex(ed.sampled_poles(0.05)), atol=1e-12)
    assert ed.is_stable(0.05) and not ed.is_stable(0.7)


def _brute_force_circle(gains, T, R, w, periods=900, sub=50, delay=0):
    """Integrator chain with the held law, stepped exactly; returns ‖e‖ in the last period.
    With ``delay`` = 1 the command computed at t_k is applied on [t_{k+1}, t_{k+2})."""
    l = len(gains)
    y = np.zeros((l, 2))      # start at rest at the origin
    mags, pending = [], None
    for k in range(periods):
        tk = k * T
        s = 1j * w
        star = [R * (s ** j) * np.exp(s * tk) for j in range(l + 1)]
        star = np.array([[z.real, z.imag] for z in star])
        v = star[l] + sum(gains[i - 1] * (star[l - i] - y[l - i]) for i in range(1, l + 1))
        if delay:
            v, pending = (v if pending is None else pending), v
        if k == periods - 1:
            for tau in np.linspace(0, T, sub):
                pos = sum(y[j] * tau ** j / factorial(j) for j in range(l)) + \
                    v * tau ** l / factorial(l)
                tgt = R * np.exp(s * (tk + tau))
                mags.append(np.hypot(*(pos - [tgt.real, tgt.imag])))
        y = np.array([sum(y[j] * T ** (j - i) / factorial(j - i) for j in range(i, l))
                      + v * T ** (l - i) / factorial(l - i) for i in range(l)])
    return np.array(mags)


def test_steady_circle_against_brute_force():
    ed = ErrorDynamics((3, 2))
    ss = ed.steady_state_circle(0.05, radius=4.0, omega=np.pi / 2, n_points=50)
    brute = _brute_force_circle((3, 2), 0.05, 4.0, np.pi / 2)
    np.testing.assert_allclose(ss.magnitude, brute, rtol=1e-8)
    # the first-order estimate: a hold lags by T/2, so the error is about
    # |1/((jω)²+λ1 jω+μ1)| R ω³ T/2 ≈ 0.08 at T = 0.05
    w = np.pi / 2
    estimate = 4 * w**3 * 0.05 / 2 / abs((1j * w) ** 2 + 3j * w + 2)
    assert ss.at_samples == pytest.approx(estimate, rel=0.02)
    assert ss.min <= ss.at_samples <= ss.max


def test_bad_inputs():
    with pytest.raises(ValueError, match="Hurwitz"):
        ErrorDynamics((1, -1))
    with pytest.raises(ValueError, match="dim"):
        ErrorDynamics((3, 2), dim=0)
    with pytest.raises(ValueError, match="sampling period"):
        ErrorDynamics((3, 2)).sampled_closed_loop(-0.1)
    with pytest.raises(ValueError, match="initial_error"):
        ErrorDynamics((3, 2), dim=3).free_response([1, 2])
    with pytest.raises(ValueError, match="unstable"):
        ErrorDynamics((3, 2)).steady_state_circle(1.0)


@given(st.integers(1, 3), st.floats(0.01, 0.6))
def test_sampled_loop_equals_python_controls_zoh_route(l, T):
    """notebook 02's lesson: ErrorDynamics' sampled loop is the integrator chain discretised
    by control.sample_system (zero-order hold) and closed with the gain row."""
    import control
    gains = [(3.0,), (3.0, 2.0), (6.0, 11.0, 6.0)][l - 1]
    chain = control.ss(np.eye(l, k=1), np.eye(l)[:, [-1]], np.eye(l), 0)
    zoh = control.sample_system(chain, T, method="zoh")
    K = np.array([gains[::-1]])                       # (λ_l, …, λ1) on (e, …, e^(l-1))
    np.testing.assert_allclose(zoh.A - zoh.B @ K, ErrorDynamics(gains).sampled_closed_loop(T).A,
                               rtol=1e-12, atol=1e-12)


def test_one_period_delay_against_closed_form_and_brute_force():
    """ErrorDynamics(..., delay=1): for l = 1 the loop z² − z + λT = 0 is stable for
    T < 1/λ (half the undelayed 2/λ); for the paper's gains the steady lag on the circle
    matches a brute-force loop that applies each command one period late."""
    for lam in (0.5, 2.0, 7.0):
        assert ErrorDynamics((lam,), delay=1).critical_sampling_period() == pytest.approx(
            1 / lam, rel=1e-8)
        np.testing.assert_allclose(np.sort(np.abs(ErrorDynamics((lam,), delay=1)
                                                  .sampled_poles(0.1))),
                                   np.sort(np.abs(np.roots([1, -1, lam * 0.1]))), rtol=1e-12)
    ed = ErrorDynamics((3, 2), delay=1)
    assert ed.critical_sampling_period() < ErrorDynamics((3, 2)).critical_sampling_period()
    ss = ed.steady_state_circle(0.05, n_points=50)
    np.testing.assert_allclose(ss.magnitude, _brute_force_circle((3, 2), 0.05, 4.0, np.pi / 2,
                                                                 delay=1), rtol=1e-8)
    assert ss.at_samples > ErrorDynamics((3, 2)).steady_state_circle(0.05).at_samples
    sys = ed.sampled_closed_loop(0.05)
    assert sys.nstates == 3 and "delay=1" in repr(ed)
    with pytest.raises(ValueError, match="delay must be 0 or 1"):
        ErrorDynamics((3, 2), delay=2)

