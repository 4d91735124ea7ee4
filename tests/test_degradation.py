"""How the paper's law degrades: model mismatch and a computation delay
(robot.studies.degradation)."""
import numpy as np
import pytest

from robot import dynamics
from robot.controller import VelocityAccelerationController
from robot.studies.degradation import (LOSS_FACTOR, mismatch_sweep, scaled_plant,  # noqa: F401
                               tracking_lost)
from robot.paper import THETA0 as CTRL_THETA0
from robot.studies.imperfect import Delayed
from robot.studies.metrics import SweepPoint
from robot.model import paper_robot
from robot.simulate import simulate

MODEL = paper_robot()
CTRL = VelocityAccelerationController(MODEL)


def test_scaled_plant_scales_the_dynamics_and_not_the_kinematics():
    th, dth = np.random.default_rng(2).normal(size=(2, 6))
    heavy = scaled_plant(MODEL, 1.3)
    A = dynamics.mass_matrix(MODEL, th)
    np.testing.assert_allclose(dynamics.mass_matrix(heavy, th), 1.3 * A, rtol=1e-12,
                               atol=1e-12 * np.abs(A).max())
    B = dynamics.bias_forces(MODEL, th, dth)
    np.testing.assert_allclose(dynamics.bias_forces(heavy, th, dth), 1.3 * B, rtol=1e-12,
                               atol=1e-12 * np.abs(B).max())
    assert heavy.joints == MODEL.joints and heavy.tool_xyz == MODEL.tool_xyz
    for bad in (0.0, -1.0, np.nan, "2"):
        with pytest.raises(ValueError, match="factor must be a positive number"):
            scaled_plant(MODEL, bad)


def test_the_loss_rule():
    nominal = SweepPoint(1.0, 6.0, 0.02, 0.1, "ok", t_end=10.0)
    assert not tracking_lost(nominal, nominal)
    assert tracking_lost(SweepPoint(1.1, None, 0.21, 0.1, "ok", t_end=10.0), nominal)
    assert not tracking_lost(SweepPoint(1.1, None, 0.19, 0.1, "ok", t_end=10.0), nominal)
    assert tracking_lost(SweepPoint(0.9, None, 0.001, 0.1, "diverged", t_end=3.0), nominal)


def test_mismatch_sweep_on_this_reconstruction():
    """The nominal plant is the law's own model (the same run as without a plant); on this
    reconstruction a 10 % lighter plant loses tracking with Q held."""
    pts = mismatch_sweep(CTRL, [0.9], t_final=7.0)
    assert [p.factor for p in pts] == [1.0, 0.9]
    ref = simulate(CTRL, 7.0, hold="torque")
    assert pts[0].point.end_error == ref.err[-1] and not pts[0].lost
    assert pts[1].lost
    with pytest.raises(ValueError, match="hold must be 'torque'"):
        mismatch_sweep(CTRL, [0.9], hold="acceleration")


def test_a_one_period_delay():
    """θ̈ held with the controls one period late, against a loop written here: the same
    states, and a log that measures each sample's own state. The delay raises the late
    error by more than an order of magnitude; the default is no delay."""
    from robot import kinematics
    now = simulate(CTRL, 20.0, hold="acceleration")
    late = simulate(Delayed(CTRL), 20.0, hold="acceleration")
    assert late.status == "ok"
    T, th, dth, pending = 0.05, CTRL_THETA0.copy(), np.zeros(6), None
    for k in range(len(late.t)):
        np.testing.assert_allclose(late.theta[k], th, rtol=0, atol=1e-9)
        p = kinematics.gripper_root(CTRL.model, th)
        assert late.err[k] == pytest.approx(np.linalg.norm(CTRL.target.jet(k * T)[0] - p),
                                            rel=1e-9, abs=1e-12)
        dd = CTRL.commanded_acceleration(k * T, th, dth)[0]
        act, pending = (dd if pending is None else pending), dd
        th, dth = th + dth * T + 0.5 * act * T * T, dth + act * T
    e_now, e_late = now.err[now.t > 18].max(), late.err[late.t > 18].max()
    assert e_late > 10 * e_now
    np.testing.assert_array_equal(simulate(CTRL, 1.0, hold="acceleration").theta,
                                  now.theta[:21])
    # the first period acts at once, the second with the controls of t = 0 again
    np.testing.assert_array_equal(late.ddtheta[0], late.ddtheta[1])
