"""python-control systems of the package's loops, and results as TimeResponseData."""

import control
import numpy as np
import pytest
import sympy as sp

from robot import paper_robot
from robot.continuous import simulate_continuous
from robot.controller import VelocityAccelerationController
from robot.iosys import OUTPUTS, continuous_iosys, sampled_iosys
from robot.preflight import StopOutOfReach
from robot.simulate import simulate
from theory import ErrorDynamics, TrackingSystem, simulate_closed_loop
from theory.examples import three_link_arm, two_link_arm
from theory.iosys import closed_loop_iosys, sampled_error_iosys
from theory.counterexamples import untrackable_target
from theory.laws import numeric_tracking_law
from theory.numeric import numeric_law, numeric_system
from theory.integrate import SolverSettings

MODEL = paper_robot()
CTRL = VelocityAccelerationController(MODEL)
TIGHT = dict(solve_ivp_method="DOP853", solve_ivp_kwargs=dict(rtol=1e-11, atol=1e-11))


def states_of(run):
    return np.column_stack([run.theta, run.dtheta, run.phi])


@pytest.mark.parametrize("hold", ["torque", "acceleration"])
def test_sampled_adapter_reproduces_simulate(hold):
    run = simulate(CTRL, 1.5, hold=hold)
    sys = sampled_iosys(CTRL, 0.05, hold=hold)
    assert sys.isdtime(strict=True) and sys.dt == 0.05 and sys.noutputs == len(OUTPUTS)
    resp = control.input_output_response(sys, run.t, 0, states_of(run)[0])
    X = states_of(run)
    assert np.max(np.abs(resp.states.T - X)) <= 1e-8 * np.max(np.abs(X))
    np.testing.assert_allclose(resp.outputs[:3].T, run.p, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(resp.outputs[3:6].T, run.p_star - run.p, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(resp.outputs[6], run.d_a, rtol=1e-8, atol=1e-12)
    assert resp.state_labels[:2] == ["theta1", "theta2"] and resp.output_labels[-1] == "d_a"


def test_sampled_adapter_on_a_period_other_than_the_default():
    run = simulate(CTRL, 1.0, period=0.1)
    resp = control.input_output_response(sampled_iosys(CTRL, 0.1), run.t, 0, states_of(run)[0])
    np.testing.assert_allclose(resp.states.T, states_of(run), rtol=0, atol=1e-9)


def test_continuous_adapter_agrees_up_to_the_first_dead_zone_switch():
    ref = simulate_continuous(CTRL, 3.0)
    t_switch = ref.events[0][0]
    assert 1.0 < t_switch < 3.0          # the paper's scenario switches once in these 3 s
    before = ref.t < t_switch
    resp = control.input_output_response(continuous_iosys(CTRL), ref.t[before], 0,
                                         states_of(ref)[0], **TIGHT)
    assert resp.success
    X = states_of(ref)[before]
    assert np.max(np.abs(resp.states.T - X)) <= 1e-8 * np.max(np.abs(X))
    np.testing.assert_allclose(resp.outputs[6], ref.d_a[before], rtol=1e-7, atol=1e-9)


def test_sample_system_of_the_chain_equals_the_sampled_closed_loop():
    for gains, T in (((3.0, 2.0), 0.05), ((6.0, 11.0, 6.0), 0.2), ((1.0,), 0.7)):
        ed = ErrorDynamics(gains, dim=2)
        l = ed.order
        A = np.eye(l, k=1)
        B = np.zeros((l, 1))
        B[-1] = 1
        chain = control.ss(A, B, np.eye(l), 0)
        d = control.sample_system(chain, T, method="zoh")
        K = np.array([gains[::-1]])
        loop = ed.sampled_closed_loop(T)
        np.testing.assert_allclose(np.kron(np.eye(2), d.A - d.B @ K), loop.A, atol=1e-12)
        np.testing.assert_allclose(np.kron(np.eye(2), d.B), loop.B, atol=1e-12)


def test_sampled_error_adapter_is_the_flow_of_the_matrix():
    ed = ErrorDynamics((3.0, 2.0), dim=3)
    T = 0.05
    t = np.arange(41) * T
    r = np.vstack([np.sin(t), np.cos(2 * t), 0.5 + 0 * t])
    x0 = np.array([1.0, 0.0, -0.5, 0.2, 0.3, -1.0])
    flow = control.input_output_response(sampled_error_iosys(ed, T), t, r, x0)
    matrix = control.forced_response(ed.sampled_closed_loop(T), t, r, x0)
    np.testing.assert_allclose(flow.outputs, matrix.outputs, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(flow.states, matrix.states, rtol=1e-8, atol=1e-10)


@pytest.mark.filterwarnings("ignore:Unused output")
def test_theory_closed_loop_as_iosys_matches_simulate_closed_loop():
    ex = two_link_arm()
    sys_ = ex.system
    law = sys_.tracking_law((3, 2))
    target = lambda t: np.array([[1.0 + 0.3 * np.sin(t), 0.5 * np.cos(t)],
                                 [0.3 * np.cos(t), -0.5 * np.sin(t)],
                                 [-0.3 * np.sin(t), -0.5 * np.cos(t)]])
    x0 = np.array([[0.4, 1.1], [0.0, 0.0]])
    ref = simulate_closed_loop(sys_, law, target, x0, 3.0, ex.parameter_values,
                               SolverSettings(rtol=1e-12, atol=1e-12), n_points=61)
    io = closed_loop_iosys(sys_, law, target, ex.parameter_values)
    assert io.ninputs == 0 and io.state_labels == ["q1", "q2", "q1_d1", "q2_d1"]
    resp = control.input_output_response(io, ref.t, 0, x0.reshape(-1), **TIGHT)
    np.testing.assert_allclose(resp.states.T, ref.x.reshape(len(ref.t), -1), atol=1e-8)
    np.testing.assert_allclose(resp.outputs[-2:].T, ref.error, atol=1e-8)

    # the same loop with the target's jet as inputs, fed by a signal-generator system
    open_loop = closed_loop_iosys(sys_, law, None, ex.parameter_values, name="loop")
    assert open_loop.ninputs == 6 and open_loop.input_labels[:3] == [
        "ystar1", "ystar2", "ystar1_d1"]
    source = control.nlsys(None, lambda t, x, u, p: target(t).reshape(-1), inputs=0,
                           outputs=open_loop.input_labels, name="source")
    both = control.interconnect([source, open_loop], inplist=[],
                                outlist=[f"loop.e{i}" for i in (1, 2)])
    resp2 = control.input_output_response(both, ref.t, 0, x0.reshape(-1), **TIGHT)
    np.testing.assert_allclose(resp2.outputs.T, ref.error, atol=1e-8)


@pytest.mark.parametrize("example", [two_link_arm, three_link_arm])
def test_linearised_closed_loop_agrees_with_error_dynamics(example):
    """At a tracked rest point (constant target, e = 0) the linearisation of (3.3) under the
    law (3.8) has the error dynamics' poles, m times; with m < n the other n − m pairs
    belong to the null-space motion the law leaves undamped."""
    gains = (3.0, 2.0)
    ex = example()
    ns = numeric_system(ex.system, ex.parameter_values)
    n, m = ns.n, ns.m
    law = numeric_tracking_law(ns, gains)
    x_rest = np.linspace(0.3, 0.9, n)
    y_star = ns.output(x_rest)
    target = lambda t: np.vstack([y_star, np.zeros(m), np.zeros(m)])
    io = closed_loop_iosys(ns, law, target)
    x_eq = np.concatenate([x_rest, np.zeros(n)])
    assert np.max(np.abs(io.dynamics(0.0, x_eq, []))) < 1e-12      # a rest point
    lin = control.linearize(io, x_eq, [])
    assert lin.A.shape == (2 * n, 2 * n)
    # det(sI − A) = (s² + λ1 s + λ2)^m q(s), q of degree 2(n − m) (compared as polynomials:
    # repeated roots are ill-conditioned, coefficients are not)
    per_axis = ErrorDynamics(gains).characteristic_polynomial()
    want = np.array([1.0])
    for _ in range(m):
        want = np.polymul(want, per_axis)
    q, rem = np.polydiv(np.poly(lin.A), want)
    assert len(q) == 2 * (n - m) + 1
    assert np.max(np.abs(rem)) < 1e-6 * np.max(np.abs(want))


def test_results_convert_to_time_response_data():
    pytest.importorskip("pandas")
    run = simulate(CTRL, 0.5)
    tr = run.to_time_response()
    assert isinstance(tr, control.TimeResponseData) and tr.success
    df = tr.to_pandas()
    assert {"time", "theta1", "phi3", "px", "ex", "d_a", "Q6", "dphi1", "pstar_z"} <= set(df)
    np.testing.assert_array_equal(df["d_a"], run.d_a)
    np.testing.assert_array_equal(df["ex"], run.p_star[:, 0] - run.p[:, 0])
    stopped = simulate(StopOutOfReach(VelocityAccelerationController(MODEL, target=_Jump())), 1.0)
    tr2 = stopped.to_time_response()
    assert not tr2.success and tr2.message.startswith("unreachable: the target left")

    ex = two_link_arm()
    law = ex.system.tracking_law((3, 2))
    resp = simulate_closed_loop(ex.system, law, lambda t: np.array([[1.2, 0.4], [0, 0], [0, 0]]),
                                np.array([[0.4, 1.1], [0.0, 0.0]]), 1.0, ex.parameter_values)
    tr3 = resp.to_time_response()
    assert tr3.success and tr3.state_labels == ["x1", "x2", "x1_d1", "x2_d1"]
    assert {"y1", "e2", "ystar1_d2"} <= set(tr3.to_pandas())


def test_counterexample_converts_with_its_status():
    x = sp.Symbol("x")
    sys_ = TrackingSystem([x], [0], [[1]], [x], order=1)
    law = numeric_law(sys_, -(sp.Matrix(sys_.x[0]) - sp.Matrix(sys_.y_star[0])))
    cx = untrackable_target(sys_, law, [[0.0]], [1.0], 2.0)
    tr = cx.to_time_response()
    assert tr.success and tr.input_labels == ["ystar1", "ystar1_d1"]
    np.testing.assert_allclose(tr.outputs[1], -1.0, atol=1e-9)   # e stays g(x0) − y0


class _Jump:
    def jet(self, t):
        from robot.targets import CircleTarget
        return CircleTarget().jet(t) * (1.0 if t < 0.3 else 5.0)
