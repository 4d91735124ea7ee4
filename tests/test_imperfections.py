"""Imperfect measurements, a sampled target, torque limits and a payload (robot.studies.sensing,
the wrappers of robot.studies.imperfect, robot.studies.degradation): each does what it says, and the
log keeps the truth."""
import dataclasses

import numpy as np
import pytest

from robot import kinematics, make_dynamics, paper_robot
from robot.controller import VelocityAccelerationController
from robot.simulate import simulate
from robot.studies.degradation import (IMPERFECTIONS, imperfection_cases, imperfection_run,
                                       payload_plant)
from robot.studies.imperfect import Measured, TorqueLimited
from robot.studies.sensing import JointSensor, SampledTarget
from robot.targets import PAPER_CIRCLE

pytestmark = pytest.mark.xdist_group("imperfections")

MODEL = paper_robot()
CTRL = VelocityAccelerationController(MODEL)
T = 0.05


@dataclasses.dataclass(frozen=True)
class Parabola:
    """p*(t) = c + v t + a t²/2."""

    def jet(self, t):
        c, v, a = np.array([1.0, 2.0, 3.0]), np.array([0.5, -1.0, 0.2]), np.array([0.3, 0.1,
                                                                                   -0.4])
        return np.vstack([c + v * t + a * t * t / 2, v + a * t, a])


def test_an_exact_noise_free_sensor_changes_nothing():
    """The law sees the true state: the same run, bit for bit; the log's p and D, which
    the wrapper recomputes from the true state with the backend's kinematics (not the
    compiled law's own), the same to rounding."""
    a = simulate(CTRL, 1.0)
    b = simulate(Measured(CTRL, JointSensor(rate="exact")), 1.0)
    for key in ("theta", "dtheta", "Q"):
        assert np.array_equal(getattr(a, key), getattr(b, key)), key
    for key in ("err", "d_a"):
        assert np.allclose(getattr(a, key), getattr(b, key), rtol=1e-12, atol=0), key


def test_the_joint_sensor_differences_filters_and_draws_reproducible_noise():
    rng = np.random.default_rng(3)
    thetas = rng.standard_normal((6, 6))
    raw = JointSensor().stream(T, thetas[0], np.full(6, 0.5))
    filt = JointSensor(filter_tau=0.1).stream(T, thetas[0], np.full(6, 0.5))
    a = np.exp(-T / 0.1)
    rate_f = np.full(6, 0.5)
    for k, th in enumerate(thetas):
        th_m, rate = raw(k, th, None)
        assert np.array_equal(th_m, th)
        want = np.full(6, 0.5) if k == 0 else (th - thetas[k - 1]) / T
        assert np.allclose(rate, want)
        if k:
            rate_f = a * rate_f + (1 - a) * (th - thetas[k - 1]) / T
        assert np.allclose(filt(k, th, None)[1], rate_f)
    with pytest.raises(ValueError, match="reads samples in order"):
        raw(9, thetas[0], None)
    noisy = JointSensor(noise=1e-3, seed=5).stream(T, np.zeros(6), np.zeros(6))
    draws = np.array([noisy(k, np.zeros(6), None)[0] for k in range(400)])
    assert not np.array_equal(draws[7], draws[0])
    again = JointSensor(noise=1e-3, seed=5).stream(T, np.zeros(6), np.zeros(6))
    assert np.array_equal(again(0, np.zeros(6), None)[0], draws[0])     # reproducible
    assert draws.std() == pytest.approx(1e-3, rel=0.05) and abs(draws.mean()) < 1e-4
    for bad, match in (({"noise": -1.0}, "noise must be"), ({"rate": "kalman"}, "rate must"),
                       ({"rate": "exact", "filter_tau": 0.1}, "filter_tau filters"),
                       ({"filter_tau": 0.0}, "filter_tau must"), ({"seed": -2}, "seed must")):
        with pytest.raises(ValueError, match=match):
            JointSensor(**bad)


def test_with_a_noisy_sensor_the_log_holds_the_true_state():
    r = simulate(Measured(CTRL, JointSensor(noise=1e-3, seed=1)), 2.0)
    for k in (0, 13, len(r.t) - 1):
        p = kinematics.gripper_root(MODEL, r.theta[k])
        assert np.allclose(r.p[k], p, atol=1e-12)
        ps = PAPER_CIRCLE.jet(r.t[k])[0]
        assert r.err[k] == pytest.approx(np.linalg.norm(ps - p), abs=1e-12)
        n = kinematics.pointing(MODEL, r.theta[k], r.phi[k])[0]
        assert r.d_a[k] == pytest.approx(np.linalg.norm((ps - p) / np.linalg.norm(ps - p) - n),
                                         abs=1e-9)
    assert not np.array_equal(r.Q, simulate(CTRL, 2.0).Q)      # the law did see the noise


def test_a_sampled_target_differences_its_samples_and_holds_between_them():
    st = SampledTarget(Parabola(), T)
    truth = Parabola()
    for k in (2, 5, 11):
        t = k * T
        p, v, acc = st.jet(t)
        assert np.allclose(p, truth.jet(t)[0])
        assert np.allclose(acc, truth.jet(t)[2], atol=1e-9)        # exact on a parabola
        assert np.allclose(v, truth.jet(t)[1] - truth.jet(t)[2] * T / 2, atol=1e-9)
        assert np.array_equal(st.jet(t + 0.6 * T), st.jet(t))
    assert np.array_equal(st.jet(0.0)[1:], np.zeros((2, 3)))
    assert np.array_equal(st.jet(T)[2], np.zeros(3))
    filt = SampledTarget(Parabola(), T, filter_tau=0.1)
    assert np.allclose(filt.jet(200 * T)[2], truth.jet(0)[2], atol=1e-9)   # a constant passes
    assert not np.allclose(filt.jet(3 * T)[2], truth.jet(0)[2], atol=1e-3)
    assert st.truth is st.target
    # the estimates are kept per sample: asked out of order, the same numbers
    late_first = SampledTarget(Parabola(), T, noise=1e-3, filter_tau=0.1, seed=4)
    in_order = SampledTarget(Parabola(), T, noise=1e-3, filter_tau=0.1, seed=4)
    ahead = late_first.jet(11 * T)
    for k in range(12):
        row = in_order.jet(k * T)
    assert np.array_equal(ahead, row) and np.array_equal(late_first.jet(3 * T),
                                                          in_order.jet(3 * T))
    with pytest.raises(ValueError, match="starts at t = 0"):
        st.jet(-1.0)
    with pytest.raises(ValueError, match="period must be"):
        SampledTarget(Parabola(), 0.0)


def test_a_run_on_a_sampled_target_is_logged_against_the_true_target():
    ctrl = dataclasses.replace(CTRL, target=SampledTarget(PAPER_CIRCLE, T, noise=1e-3, seed=2))
    r = simulate(Measured(ctrl), 1.0)
    true = np.array([PAPER_CIRCLE.jet(t)[0] for t in r.t])
    assert np.allclose(r.p_star, true, atol=1e-12)
    assert not np.allclose(np.array([ctrl.target.jet(t)[0] for t in r.t]), true, atol=1e-4)


def test_torque_limits_saturate_what_is_applied():
    free = simulate(CTRL, 1.0)
    limit = 0.7 * np.abs(free.Q).max(axis=0)
    r = simulate(TorqueLimited(CTRL, limit), 1.0)
    assert np.all(np.abs(r.Q) <= limit + 1e-12)
    assert np.any(np.isclose(np.abs(r.Q), limit))
    assert np.array_equal(r.Q[0], np.clip(free.Q[0], -limit, limit))     # same first state
    with pytest.raises(ValueError, match="TorqueLimited runs with hold in"):
        simulate(TorqueLimited(CTRL, 100.0), 1.0, hold="acceleration")
    with pytest.raises(ValueError, match="limit must be a positive number or 6"):
        TorqueLimited(CTRL, [1.0, 2.0])
    with pytest.raises(ValueError, match="sensor must be a robot.studies.sensing.JointSensor"):
        Measured(CTRL, "noisy")


def test_a_payload_adds_m_JtJ_to_A_and_its_weight_to_B():
    m = 3.0
    heavy, light = make_dynamics(payload_plant(MODEL, m), "numpy"), make_dynamics(MODEL, "numpy")
    rng = np.random.default_rng(11)
    g = np.asarray(MODEL.gravity, dtype=float)
    for _ in range(3):
        th = rng.uniform(-np.pi, np.pi, 6)
        J = kinematics.jacobian(MODEL, th)
        assert np.allclose(heavy.mass_matrix(th) - light.mass_matrix(th), m * J.T @ J,
                           atol=1e-9)
        zero = np.zeros(6)
        assert np.allclose(heavy.bias_forces(th, zero) - light.bias_forces(th, zero),
                           -m * J.T @ g, atol=1e-9)
    with pytest.raises(ValueError, match="mass must be a positive number"):
        payload_plant(MODEL, 0.0)


def test_the_imperfection_cases_and_their_arguments():
    cases = imperfection_cases()
    g = IMPERFECTIONS
    per = 1 + (len(g["noise"]) - 1) * len(g["seeds"])
    assert len(cases) == 4 * per + len(g["torque"]) + len(g["payload"])
    assert ("joint", "raw", 0.0, 0) in cases and ("joint", "raw", 0.0, 1) not in cases
    with pytest.raises(ValueError, match="peak: the torque limits need"):
        imperfection_run(("torque", "", 0.9, 0), CTRL, 1.0)
    with pytest.raises(ValueError, match="unknown family"):
        imperfection_run(("wind", "", 1.0, 0), CTRL, 1.0)
    run = imperfection_run(("joint", "raw", 0.0, 0), CTRL, 1.0)
    direct = simulate(Measured(CTRL, JointSensor()), 1.0)
    assert run.end_error == direct.err[-1] and run.status == direct.status


def test_the_imperfection_table_lists_every_run_with_its_outcome():
    from paper_figures.beyond import imperfection_table
    row = {"label": "", "status": "ok", "t_end": 10.0, "steady_error": 0.1, "late_d_a": 0.2,
           "peak_torque": 3.0, "rms_torque": 1.0, "peak_speed": 2.0, "peak_self_motion": 1.0,
           "grasp_time": None}
    rec = {"nominal": dict(row),
           "cases": [(("joint", "raw", 0.001, 2), dict(row, status="diverged", t_end=9.65,
                                                       steady_error=float("inf")), True),
                     (("torque", "", 0.9, 0), dict(row), False)]}
    lines = imperfection_table(rec)
    assert len(lines) == 5 and lines[2].startswith("| nominal") and lines[0].startswith("| case")
    assert "seed 2" in lines[3] and lines[3].count("diverged at 9.65 s") == 1
    assert "0.2" not in lines[3].split("diverged")[1]   # no late d_a of a stopped run
    assert "saturated at 0.9 × its nominal peak" in lines[4]


def test_raw_differences_lose_the_self_motion_with_q_held_not_with_theta_ddot_held():
    """What the docs say of the differenced θ̇ (noise-free): with Q held the self-motion
    grows to many times the nominal run's; with θ̈ held p stays within the package's 0.1 m
    bound for Fig. 2."""
    nominal = simulate(CTRL, 9.0)
    raw = simulate(Measured(CTRL, JointSensor()), 9.0)
    assert raw.null_speed[-1] > 10 * nominal.null_speed[-1]
    held = simulate(Measured(CTRL, JointSensor()), 10.0, hold="acceleration")
    assert held.status == "ok" and held.err[-1] < 0.1
