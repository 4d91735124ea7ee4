"""Theorem 3.1 against python-control's state-feedback controller (theory.library_laws)."""
import control
import numpy as np
import pytest

from theory import TrackingSystem, jet_symbols, untrackable_target
from theory.library_laws import statefbk_law

(X,), _ = jet_symbols(["x"], 1)
DOUBLE = TrackingSystem(["x"], drift=[0], input_matrix=[[1]], output=[X], order=2)
PLANT = control.ss([[0, 1], [0, 0]], [[0], [1]], np.eye(2), 0, inputs="u", states=["x", "v"],
                   outputs=["x", "v"])
K = control.place(PLANT.A, PLANT.B, [-1, -2])                  # (2, 3): the paper's poles
CTRL, CLOSED = control.create_statefbk_iosystem(PLANT, K)


def test_without_feedforward_the_target_is_never_caught():
    """The constructed target: e ≡ g(x0) − y0, and in closed form a parabola with
    ÿ* = K[0]·(y0 − x0) (the PD law on a parabola: lag −c/μ1)."""
    x0, y0 = np.array([[0.0], [0.0]]), np.array([0.3])
    cx = untrackable_target(DOUBLE, statefbk_law(CTRL, 2, 1), x0, y0, 20.0, n_points=2001)
    assert cx.status == "ok" and cx.relative_deviation < 1e-8       # over 20 time units
    np.testing.assert_allclose(cx.expected_error, [-0.3])
    c = K[0, 0] * 0.3
    np.testing.assert_allclose(cx.target[:, 2, 0], c, atol=1e-8)
    np.testing.assert_allclose(cx.target[:, 0, 0], 0.3 + 0.5 * c * cx.t ** 2, atol=1e-8)
    # python-control's own closed loop on that target (x_d = (y*, ẏ*), u_d = 0) keeps the
    # error, and with u_d = ÿ* it tracks as e(t) = e0 (2e^−t − e^−2t): an independent route
    # through control's simulator (which interpolates the inputs linearly between the
    # samples, hence the 1e-4)
    t = cx.t
    xd = np.vstack([cx.target[:, 0, 0], cx.target[:, 1, 0]])
    for ud, expect in ((np.zeros_like(t), np.full_like(t, -0.3)),
                       (cx.target[:, 2, 0], -0.3 * (2 * np.exp(-t) - np.exp(-2 * t)))):
        resp = control.input_output_response(CLOSED, t, np.vstack([xd, ud]), X0=[0.0, 0.0],
                                             solve_ivp_kwargs=dict(rtol=1e-10, atol=1e-12))
        np.testing.assert_allclose(resp.outputs[0] - cx.target[:, 0, 0], expect, atol=1e-4)


def test_the_law_is_controls_own_output():
    law = statefbk_law(CTRL, 2, 1, feedforward=True)
    assert law.target_order == 2
    x_jet, y_jet = np.array([[0.1], [-0.2]]), np.array([[1.0], [0.5], [0.25]])
    np.testing.assert_allclose(law(0.0, x_jet, y_jet),
                               CTRL.output(0, [], [1.0, 0.5, 0.25, 0.1, -0.2]))
    assert statefbk_law(CTRL, 2, 1).target_order == 1


def test_bad_controllers_are_refused():
    with pytest.raises(ValueError, match=r"must take .* = 7 inputs .*got 5"):
        statefbk_law(CTRL, 3, 1)
    integral, _ = control.create_statefbk_iosystem(
        PLANT, np.array([[2.0, 3.0, 1.0]]), integral_action=np.array([[1.0, 0.0]]))
    with pytest.raises(ValueError, match="must be static"):
        statefbk_law(integral, 2, 1)
