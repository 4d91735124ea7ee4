"""Theorems 3.1 and 3.2: untrackable targets, built and independently confirmed."""
import numpy as np
import pytest
import sympy as sp

from theory import LawOrderError, NumericSystem
from theory.closed_loop import confirm_untrackable, simulate_closed_loop
from theory.counterexamples import untrackable_target, workspace_untrackable_target
from theory.numeric import numeric_law
from theory.examples import ALL_EXAMPLES, two_link_arm
from theory.integrate import SolverSettings
from theory.laws import damped_law, drop_feedforward, numeric_tracking_law

DAMPING = {1: (1.5,), 2: (2.5, 1.2), 3: (6, 11, 6)}


def _law(ex):
    return damped_law(ex.system, ex.gains, DAMPING[ex.system.order])


@pytest.mark.parametrize("name", sorted(ALL_EXAMPLES))
def test_error_stays_constant_over_20_time_units(name):
    ex = ALL_EXAMPLES[name]()
    cx = untrackable_target(ex.system, _law(ex), ex.x0, ex.y0, 20.0, ex.parameter_values)
    assert cx.ok, cx.integration.message
    assert cx.t[-1] == pytest.approx(20.0)
    np.testing.assert_allclose(cx.expected_error, ex.y0_offset, rtol=1e-12)
    assert cx.relative_deviation <= 1e-8
    # initial data in Γ: derivatives of the target equal those of the output at t = 0
    g_jet = ex.numeric.output_derivatives(cx.x[0])
    np.testing.assert_allclose(cx.target[0, 1:ex.system.order], g_jet[1:], atol=1e-12)
    # the dense target agrees with the sampled one, derivatives included
    np.testing.assert_allclose(cx.target_signal(cx.t[57]), cx.target[57], rtol=1e-9, atol=1e-9)


def test_dense_target_derivatives_are_consistent():
    ex = ALL_EXAMPLES["pendulum"]()
    cx = untrackable_target(ex.system, _law(ex), ex.x0, ex.y0, 5.0, ex.parameter_values)
    h = 1e-4
    for t in (1.0, 2.5, 4.0):
        d = (cx.target_signal(t + h) - cx.target_signal(t - h)) / (2 * h)
        np.testing.assert_allclose(d[:-1], cx.target_signal(t)[1:], rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("name", ["pendulum", "two_link_arm", "third_order"])
def test_dropped_feedforward_theorem_law_is_defeated(name):
    ex = ALL_EXAMPLES[name]()
    law = drop_feedforward(ex.system, ex.system.tracking_law(ex.gains))
    cx = untrackable_target(ex.system, law, ex.x0, ex.y0, 1.0, ex.parameter_values)
    assert cx.ok
    assert cx.relative_deviation <= 1e-8


def test_law_with_feedforward_is_refused():
    ex = ALL_EXAMPLES["pendulum"]()
    with pytest.raises(LawOrderError, match="y\\*\\^\\(2\\)"):
        untrackable_target(ex.system, ex.system.tracking_law(ex.gains), ex.x0, ex.y0, 1.0,
                           ex.parameter_values)
    with pytest.raises(LawOrderError, match="target_order"):
        untrackable_target(ex.numeric, numeric_tracking_law(ex.numeric, ex.gains), ex.x0,
                           ex.y0, 1.0)


def test_bad_inputs():
    ex = ALL_EXAMPLES["pendulum"]()
    law = _law(ex)
    args = (ex.system, law)
    with pytest.raises(ValueError, match="x0"):
        untrackable_target(*args, [0.1], ex.y0, 1.0, ex.parameter_values)
    with pytest.raises(ValueError, match="y0"):
        untrackable_target(*args, ex.x0, [0.1, 0.2], 1.0, ex.parameter_values)
    with pytest.raises(ValueError, match="Γ"):
        untrackable_target(*args, ex.x0, ex.numeric.output(ex.x0[0]), 1.0, ex.parameter_values)
    with pytest.raises(ValueError, match="t_final"):
        untrackable_target(*args, ex.x0, ex.y0, -1.0, ex.parameter_values)
    with pytest.raises(ValueError, match="non-finite"):
        untrackable_target(*args, [[np.nan], [0]], ex.y0, 1.0, ex.parameter_values)
    with pytest.raises(ValueError, match="parameter_values"):
        untrackable_target(*args, ex.x0, ex.y0, 1.0)


def test_finite_escape_is_a_status_not_a_crash():
    # x' = x^2 + u with the law u = 0 (it uses no target at all): x escapes at t = 1/x0
    x = sp.Symbol("x")
    from theory import TrackingSystem
    sys = TrackingSystem(["x"], [x**2], [[1]], [x], order=1)
    cx = untrackable_target(sys, sp.Matrix([0]), [[1.0]], [0.0], 5.0,
                            settings=SolverSettings(max_norm=1e6))
    assert cx.status in ("diverged", "step_size")
    assert 0.9 < cx.integration.t_stop < 1.0
    assert np.all(np.isfinite(cx.error))


def test_singular_input_matrix_stops_with_reason():
    from theory import TrackingSystem
    x1, x2 = sp.symbols("x1 x2")
    # x1 → 1 as 1 − e^{-t}/2, where P = [[1, x1], [x1, 1]] is singular;
    # cond P = (1 + x1)/(1 − x1) ≈ 4 e^t passes 1e10 at t = ln(2.5e9) ≈ 21.64
    sys = TrackingSystem(["x1", "x2"], [1 - x1, -x2], [[1, x1], [x1, 1]], [x1 + x2], order=1)
    cx = untrackable_target(sys, sp.Matrix([0, 0]), [[0.5, 0.0]], [1.0], 30.0)
    assert cx.status == "singular"
    assert "P(x)" in cx.integration.message
    # the run ends at the last accepted step before the stage that met the bound
    assert np.log(2.5e9) - 1.5 < cx.integration.t_stop <= np.log(2.5e9)
    assert np.all(np.isfinite(cx.error)) and cx.t[-1] == cx.integration.t_stop


@pytest.mark.parametrize("name", ["two_link_arm", "three_link_arm"])
def test_workspace_target_keeps_distance_2l(name):
    ex = ALL_EXAMPLES[name]()
    cx = workspace_untrackable_target(ex.system, _law(ex), ex.shift, ex.x0, 20.0,
                                      ex.parameter_values, known_bound=ex.workspace_bound)
    assert cx.ok
    # analytic: for a planar arm, flipping the last joint by π moves the tip by 2·l_last
    last = {str(k): v for k, v in ex.parameter_values.items()}[
        "l3" if name == "three_link_arm" else "l2"]
    assert ex.workspace_bound == pytest.approx(2 * last)
    np.testing.assert_allclose(cx.separation, 2 * last, rtol=1e-10)
    np.testing.assert_allclose(np.linalg.norm(cx.error, axis=1), cx.separation, rtol=1e-8)
    assert cx.bound_holds
    assert cx.target_consistency < 1e-8


def test_numeric_system_path_matches_symbolic():
    ex = two_link_arm()
    ns = ex.numeric
    assert isinstance(ns, NumericSystem)
    law_sym = _law(ex)
    law_num = numeric_law(ex.system, law_sym, ex.parameter_values)
    a = untrackable_target(ex.system, law_sym, ex.x0, ex.y0, 3.0, ex.parameter_values)
    b = untrackable_target(ns, law_num, ex.x0, ex.y0, 3.0)
    np.testing.assert_allclose(a.target, b.target, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("name", ["pendulum", "three_link_arm", "first_order"])
def test_independent_confirmation(name):
    ex = ALL_EXAMPLES[name]()
    law0 = _law(ex)
    cx = untrackable_target(ex.system, law0, ex.x0, ex.y0, 10.0, ex.parameter_values)
    cf = confirm_untrackable(ex.system, cx, law0, ex.system.tracking_law(ex.gains),
                             parameter_values=ex.parameter_values)
    assert cf.without_feedforward.integration.settings.method == "Radau"
    assert cf.max_deviation < 1e-7
    e0 = np.linalg.norm(cx.expected_error)
    # the perturbed start stays near the constant error, never reaching zero
    pert = np.linalg.norm(cf.without_feedforward_perturbed.error, axis=1)
    assert np.all(pert > 0.5 * e0)
    # the Theorem 3.3 law catches the same target
    good = cf.with_feedforward
    assert good.integration.ok
    assert good.error_norm[-1] < 1e-3 * e0


def test_closed_loop_rejects_short_target_jet():
    ex = ALL_EXAMPLES["pendulum"]()
    with pytest.raises(ValueError, match="target"):
        simulate_closed_loop(ex.system, ex.system.tracking_law(ex.gains),
                             lambda t: np.zeros((2, 1)), ex.x0, 1.0, ex.parameter_values)


def test_the_closed_loops_condition_guard_decides_as_the_svd():
    """theory.closed_loop._cond with a limit: on 2×2 matrices of cond 1 to 1e14 (the P and
    J Jᵀ of the worked examples) the bound ‖A‖_F²/|det A| it returns below the limit is
    never below the SVD's condition number (both carry a rounding error of about ε·cond
    relative), so the guard `cond < limit` decides as the SVD would; at or above the limit
    the SVD's own value comes back."""
    from theory.closed_loop import _cond
    rng = np.random.default_rng(11)
    limit = 1e10
    for _ in range(3000):
        U, _, Vt = np.linalg.svd(rng.normal(size=(2, 2)))
        A = (U * [1.0, 10 ** -rng.uniform(0, 14)]) @ Vt * 10 ** rng.uniform(-3, 3)
        ref, got = np.linalg.cond(A), _cond(A, limit)
        assert (got < limit) == (ref < limit)
        assert got >= ref * (1 - 1e-14 * ref)
        if not got < limit:
            assert got == ref
    assert _cond(np.zeros((2, 2)), limit) == np.inf
    assert _cond(np.array([[np.nan, 0.0], [0.0, 1.0]]), limit) == np.inf
