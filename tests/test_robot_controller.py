"""Velocity–acceleration control: the numeric counterpart of verify_tracking_law for the robot."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from robot import kinematics as k
from robot.studies.variants import NullSpaceDamping, variant_of
from robot.controller import ControllerSingularity, VelocityAccelerationController
from robot.model import paper_robot
from robot.paper import PHI0, THETA0
from robot.results import CSV_COLUMNS
from robot.simulate import simulate
from theory.error_dynamics import ErrorDynamics

MODEL = paper_robot()
# distinct gains everywhere (the paper's μ1 = λ2 = 2 could hide a swap)
CTRL = VelocityAccelerationController(MODEL, lam1=3.5, mu1=2.5, lam2=1.7, D_s=0.0018)


def _continuous(ctrl, t_final):
    N = MODEL.dof

    def rhs(t, s):
        dd, *_ = ctrl.commanded_acceleration(t, s[:N], s[N:2 * N])
        dphi, _, _ = ctrl.gripper_rates(t, s[:N], s[N:2 * N], s[2 * N:])
        return np.concatenate([s[N:2 * N], dd, dphi])

    s0 = np.concatenate([THETA0, np.zeros(N), PHI0])
    return solve_ivp(rhs, (0, t_final), s0, method="DOP853", rtol=1e-11, atol=1e-11,
                     dense_output=True)


@pytest.fixture(scope="module")
def continuous_run():
    return _continuous(CTRL, 0.6)


def test_position_error_obeys_4_5(continuous_run):
    ed = ErrorDynamics((CTRL.lam1, CTRL.mu1), dim=3)
    jet0 = CTRL.target.jet(0.0)
    e0 = np.vstack([jet0[0] - k.gripper_root(MODEL, THETA0), jet0[1]])
    for t in (0.1, 0.3, 0.6):
        s = continuous_run.sol(t)
        e = CTRL.target.jet(t)[0] - k.gripper_root(MODEL, s[:6])
        np.testing.assert_allclose(e, ed.free_error(e0, [t])[0], atol=1e-8)


def test_direction_error_obeys_4_7(continuous_run):
    D0 = CTRL.orientation_terms(0.0, THETA0, np.zeros(6), PHI0)[-1]
    assert D0 > CTRL.D_s         # the law is active throughout this short run
    for t in (0.2, 0.6):
        s = continuous_run.sol(t)
        D = CTRL.orientation_terms(t, s[:6], s[6:12], s[12:])[-1]
        assert D == pytest.approx(D0 * np.exp(-CTRL.lam2 * t), rel=1e-7)


def test_dn_star_and_4_6_against_finite_differences(continuous_run):
    t, h = 0.3, 1e-5
    s = continuous_run.sol(t)
    ns, dns, n, dn_dth, dn_dphi, D = CTRL.orientation_terms(t, s[:6], s[6:12], s[12:])

    def nstar_and_D(tt):
        st = continuous_run.sol(tt)
        out = CTRL.orientation_terms(tt, st[:6], st[6:12], st[12:])
        return out[0], out[-1]

    (nsp, Dp), (nsm, Dm) = nstar_and_D(t + h), nstar_and_D(t - h)
    np.testing.assert_allclose(dns, (nsp - nsm) / (2 * h), atol=1e-7)
    dphi, _, _ = CTRL.gripper_rates(t, s[:6], s[6:12], s[12:])
    dD = -(ns @ dn_dphi) @ dphi - ns @ dn_dth @ s[6:12] - n @ dns        # (4.6)
    assert dD == pytest.approx((Dp - Dm) / (2 * h), rel=1e-6)


def test_4_9_solves_4_8():
    rng = np.random.default_rng(3)
    th, dth, phi = THETA0 + 0.2 * rng.normal(size=6), rng.normal(size=6), rng.normal(size=3)
    ns, dns, n, dn_dth, dn_dphi, D = CTRL.orientation_terms(0.7, th, dth, phi)
    dphi, D2, active = CTRL.gripper_rates(0.7, th, dth, phi)
    assert active and D2 == D
    lhs = (ns @ dn_dphi) @ dphi
    assert lhs == pytest.approx(CTRL.lam2 * D - ns @ dn_dth @ dth - n @ dns, rel=1e-12)


def test_dead_zone():
    p = k.gripper_root(MODEL, THETA0)
    n = k.pointing(MODEL, THETA0, PHI0)[0]

    class Ahead:                 # a target straight along n: D = 0
        def jet(self, t):
            return np.array([p + 2.0 * n, np.zeros(3), np.zeros(3)])

    ctrl = VelocityAccelerationController(MODEL, target=Ahead())
    dphi, D, active = ctrl.gripper_rates(0.0, THETA0, np.zeros(6), PHI0)
    assert not active and D < 1e-20 and np.all(dphi == 0)


def test_opposite_direction_stops_clearly():
    p = k.gripper_root(MODEL, THETA0)
    n = k.pointing(MODEL, THETA0, PHI0)[0]

    class Behind:
        def jet(self, t):
            return np.array([p - 2.0 * n, np.zeros(3), np.zeros(3)])

    ctrl = VelocityAccelerationController(MODEL, target=Behind())
    with pytest.raises(ControllerSingularity, match="n\\* = −n"):
        ctrl.gripper_rates(0.0, THETA0, np.zeros(6), PHI0)


def test_bad_parameters():
    with pytest.raises(ValueError, match="Hurwitz"):
        VelocityAccelerationController(MODEL, lam1=-1.0)
    with pytest.raises(ValueError, match="lam2"):
        VelocityAccelerationController(MODEL, lam2=0.0)
    with pytest.raises(ValueError, match="D_s"):
        VelocityAccelerationController(MODEL, D_s=-1.0)
    with pytest.raises(ValueError, match="hold"):
        simulate(CTRL, 1.0, hold="voltage")


def test_sampled_runs_log_and_agree_early():
    ctrl = VelocityAccelerationController(MODEL)
    a = simulate(ctrl, 0.5, hold="acceleration")
    q = simulate(ctrl, 0.5, hold="torque")
    assert a.ok and q.ok and len(a.t) == 11
    assert a.table().shape == (11, len(CSV_COLUMNS))
    # at t_0 both hold the same commanded state; they differ only through the hold
    np.testing.assert_allclose(a.Q[0], q.Q[0])
    assert np.max(np.abs(a.err - q.err)) < 0.05


def test_torque_hold_interval_accuracy_against_radau():
    """Held-Q intervals of a run with the default settings (DOP853 1e-10 on the generated
    dynamics, one first step of T) against Radau 1e-13 on the numpy dynamics:
    ‖Δx‖∞ ≤ 1e-8 (1 + ‖x‖∞) per interval, early and late in the run."""
    from robot import dynamics
    ctrl = VelocityAccelerationController(MODEL)
    run = simulate(ctrl, 3.0, hold="torque")
    assert run.ok and run.settings.first_step == 0.05
    for i in (0, 7, 23, 59):
        Q = run.Q[i]

        def rhs(t, s, Q=Q):
            return np.concatenate([s[6:], dynamics.forward_dynamics(MODEL, s[:6], s[6:], Q)])

        s0 = np.concatenate([run.theta[i], run.dtheta[i]])
        ref = solve_ivp(rhs, (0, 0.05), s0, method="Radau", rtol=1e-13, atol=1e-13).y[:, -1]
        got = np.concatenate([run.theta[i + 1], run.dtheta[i + 1]])
        assert np.max(np.abs(got - ref)) <= 1e-8 * (1 + np.max(np.abs(ref))), i


def test_generated_and_numpy_dynamics_give_the_same_run():
    ctrl = VelocityAccelerationController(MODEL)
    a = simulate(ctrl, 1.0, plant="generated")
    b = simulate(ctrl, 1.0, plant="numpy")
    np.testing.assert_allclose(a.theta, b.theta, rtol=0, atol=1e-10)
    # one DOP853 step a period: 14 evaluations in Hairer's Fortran code (the default), 13
    # (1 + 12 stages) in SciPy's Python-stepped one
    assert a.nfev == b.nfev == 20 * 14
    from robot.simulate import period_settings
    c = simulate(ctrl, 1.0, settings=period_settings(0.05, "DOP853"))
    assert c.nfev == 20 * 13
    np.testing.assert_allclose(c.theta, a.theta, rtol=0, atol=1e-10)
    with pytest.raises(ValueError, match="backend must be"):
        simulate(ctrl, 1.0, plant="fast")


def test_uniform_density_does_not_change_the_motion():
    """Scaling every mass and inertia by c scales A, B and the law's Q by c: θ(t) is the same
    (the reconstruction's density is irrelevant to every figure; gravity is not)."""
    light = VelocityAccelerationController(paper_robot(density=100.0))
    heavy = VelocityAccelerationController(paper_robot(density=900.0))
    a = simulate(light, 1.0, hold="torque")
    b = simulate(heavy, 1.0, hold="torque")
    np.testing.assert_allclose(a.theta, b.theta, rtol=0, atol=1e-9)
    np.testing.assert_allclose(b.Q, 9.0 * a.Q, rtol=1e-9)
    no_g = simulate(VelocityAccelerationController(paper_robot(gravity=0.0)), 1.0, hold="torque")
    assert np.max(np.abs(no_g.theta - a.theta)) > 1e-4


def test_self_motion_diverges_with_q_held_and_null_damping_cures_it():
    """The redundant arm's uncontrolled self-motion: over 35 s the Q-held run of the paper's
    scenario diverges (stops with time and cond J, log kept); θ̈ held stays bounded; and
    null-space damping keeps the Q-held run bounded with a smaller task error."""
    ctrl = VelocityAccelerationController(MODEL)
    q = simulate(ctrl, 35.0, hold="torque")
    assert q.status == "diverged" and "cond J" in q.message and 20 < q.t[-1] < 35
    assert len(q.t) == int(round(q.t[-1] / 0.05)) + 1
    a = simulate(ctrl, 35.0, hold="acceleration")
    assert a.ok and a.null_speed.max() < 2.0
    damped = simulate(variant_of(ctrl, NullSpaceDamping, null_damping=2.0), 35.0,
                      hold="torque")
    assert damped.ok and damped.null_speed[damped.t > 10].max() < 0.01
    assert damped.err[-1] < 0.1 * a.err[-1]


def test_held_joint_acceleration_turns_p_ddot_like_the_circle():
    """Why the arm's sampled lag (θ̈ held) is far below the idealised p̈-held lag: inside a
    period p̈ = Jθ̈ + J̇θ̇ changes almost exactly as p̈* does, so the held feedforward is
    nearly not delayed. The residual mismatch ≈ (lag ratio) ≈ 0.005 / 0.081."""
    ctrl = VelocityAccelerationController(MODEL)
    r = simulate(ctrl, 10.0, hold="acceleration")
    T = r.period
    mismatch = []
    for i in range(160, 199):
        th, dth = r.theta[i], r.dtheta[i]
        dd = (r.dtheta[i + 1] - dth) / T                       # the held θ̈
        th1, dth1 = th + dth * T + 0.5 * dd * T * T, dth + dd * T
        a0 = k.jacobian(MODEL, th) @ dd + k.h1(MODEL, th, dth)
        a1 = k.jacobian(MODEL, th1) @ dd + k.h1(MODEL, th1, dth1)
        ds = ctrl.target.jet(r.t[i] + T)[2] - ctrl.target.jet(r.t[i])[2]
        mismatch.append(np.linalg.norm((a1 - a0) - ds) / np.linalg.norm(ds))
    assert np.mean(mismatch) < 0.1
    ss = ErrorDynamics((ctrl.lam1, ctrl.mu1)).steady_state_circle(T)
    assert r.err[r.t > 8].max() < 0.1 * ss.at_samples


def test_llvm_dynamics_give_the_same_run():
    pytest.importorskip("symengine")
    a = simulate(VelocityAccelerationController(MODEL), 1.0)
    fast = VelocityAccelerationController(MODEL, backend="llvm")
    b = simulate(fast, 1.0)
    np.testing.assert_allclose(a.theta, b.theta, rtol=0, atol=1e-10)
    np.testing.assert_allclose(a.Q, b.Q, rtol=1e-10)
    with pytest.raises(ValueError, match="backend must be one of"):
        VelocityAccelerationController(MODEL, backend="fast")


def _step_in_parts(ctrl, t, th, dth, phi):
    """One sample of (4.4) and (4.9) written out from robot.kinematics and robot.dynamics
    alone: a separate forward pass for the arm and for the gripper, cond J by the SVD."""
    from robot import dynamics as dyn
    f = k.forward(ctrl.model, th)
    J = k.jacobian(ctrl.model, th, f)
    ps, dps, ddps = ctrl.target.jet(t)
    r = ddps + ctrl.lam1 * (dps - J @ dth) + ctrl.mu1 * (ps - f.p) - k.h1(ctrl.model, th, dth, f)
    dd = J.T @ np.linalg.solve(J @ J.T, r)
    Q = dyn.mass_matrix(ctrl.model, th, f) @ dd + dyn.bias_forces(ctrl.model, th, dth, f)
    n, dn_dth, dn_dphi = k.pointing(ctrl.model, th, phi)
    d = ps - f.p
    ns = d / np.linalg.norm(d)
    ddist = dps - J @ dth
    dns = ddist / np.linalg.norm(d) - (d @ ddist) / np.linalg.norm(d) ** 3 * d
    D = 0.5 * (ns - n) @ (ns - n)
    b = dn_dphi.T @ ns
    dphi = b * (ctrl.lam2 * D - ns @ dn_dth @ dth - n @ dns) / (b @ b) if D >= ctrl.D_s \
        else np.zeros(3)
    return Q, dd, dphi, D, np.linalg.cond(J)


@pytest.mark.parametrize("arm", ["paper", "ur5", "panda"])
def test_the_lean_law_step_gives_the_step_in_parts(arm):
    """The law's sample (one generated pass for p, J, h1 and n; cond J from JJᵀ's
    eigenvalues) against the step written out from the reference modules, within 1e-12
    relative to each output's largest entry, on every backend of the package, at random
    states with cond J < 20 (D_s = 0.3 puts about a third of them in the dead zone)."""
    from robot import BACKENDS, arms
    model = {"paper": MODEL, "ur5": arms.ur5(), "panda": arms.panda()}[arm]
    rng = np.random.default_rng(3)
    ctrls = [VelocityAccelerationController(model, D_s=0.3, backend=b) for b in BACKENDS
             if b != "pinocchio"]
    modes = set()
    for i in range(30):
        th = rng.uniform(-3, 3, model.dof)
        dth, phi = rng.normal(0, 1, model.dof), rng.uniform(-3, 3, 3)
        want = _step_in_parts(ctrls[0], 0.1 * i, th, dth, phi)
        if want[4] > 20:
            continue
        for ctrl in ctrls:
            out = ctrl(0.1 * i, th, dth, phi)
            for got, ref in zip((out.Q, out.ddtheta, out.dphi, out.D, out.cond_J), want):
                scale = max(np.max(np.abs(ref)), 1e-300)
                assert np.max(np.abs(np.subtract(got, ref))) <= 1e-12 * scale, \
                    (ctrl.dynamics.name, i, got, ref)
            modes.add(out.active)
    assert modes == {True, False}


def test_cond_j_from_the_eigenvalues_matches_the_svd():
    """robot.controller.conditioning against np.linalg.cond on random 3×6 Jacobians of
    cond 1 to 1e4: within 1e-12 relative where it uses the eigenvalues (cond < 20), exact
    where it falls back to the SVD, and above 1e15 for a rank-deficient J."""
    from robot.controller import COND_BY_EIGENVALUES, conditioning
    rng = np.random.default_rng(5)
    for _ in range(2000):
        U, _, Vt = np.linalg.svd(rng.normal(size=(3, 6)), full_matrices=False)
        c = 10 ** rng.uniform(0, 4)
        J = (U * np.array([1.0, 10 ** rng.uniform(-np.log10(c), 0), 1 / c])) @ Vt
        ref = np.linalg.cond(J)
        got = conditioning(J)
        if ref < 0.9 * COND_BY_EIGENVALUES:
            assert abs(got / ref - 1) < 1e-12, (ref, got)
        elif ref > 1.1 * COND_BY_EIGENVALUES:
            assert got == ref
    J = np.array([[1.0, 0, 0, 0, 0, 0], [0, 1.0, 0, 0, 0, 0], [1.0, 1.0, 0, 0, 0, 0]])
    assert conditioning(J) > 1e15
