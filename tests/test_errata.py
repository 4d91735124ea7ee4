"""The errata of the print (docs/errata.md) that a computation can decide: for each, the
equation as printed fails where the corrected one holds, on the same input.

Erratum 2 (the law (3.8)) is decided symbolically in tests/test_proofs.py; these are the
robot's: (4.4), (4.5) and the angle bound at the end of Section 4."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from robot import kinematics as k
from robot.controller import VelocityAccelerationController
from robot.model import paper_robot
from robot.paper import PHI0, THETA0

MODEL = paper_robot()
# distinct gains (the paper's μ1 = λ2 = 2 could hide a swap)
CTRL = VelocityAccelerationController(MODEL, lam1=3.5, mu1=2.5)


def _state(seed):
    rng = np.random.default_rng(seed)
    return THETA0 + rng.normal(scale=0.2, size=6), rng.normal(scale=0.5, size=6)


def _printed_4_4(t, theta, dtheta):
    """(4.4) as printed: Q = A[J⁺(ṗ* + λ1(p̈* − Jθ̇) + μ1(p* − p) − h1) + B]."""
    dyn = CTRL.dynamics
    f = dyn.frames(theta, dtheta)
    J = dyn.jacobian(theta, f)
    ps, dps, ddps = CTRL.target.jet(t)
    r = dps + CTRL.lam1 * (ddps - J @ dtheta) + CTRL.mu1 * (ps - f.p) - dyn.h1(theta, dtheta, f)
    A, B = dyn.mass_and_bias(theta, dtheta)
    return A @ (J.T @ np.linalg.solve(J @ J.T, r) + B)


def _residual_4_5(t, theta, dtheta, Q):
    """(p̈* − p̈) + λ1(ṗ* − ṗ) + μ1(p* − p) when the arm (4.1) is driven by Q."""
    dyn = CTRL.dynamics
    f = dyn.frames(theta, dtheta)
    J = dyn.jacobian(theta, f)
    ddtheta = dyn.forward_dynamics(theta, dtheta, Q)
    p, dp = f.p, J @ dtheta
    ddp = J @ ddtheta + dyn.h1(theta, dtheta, f)
    ps, dps, ddps = CTRL.target.jet(t)
    return (ddps - ddp) + CTRL.lam1 * (dps - dp) + CTRL.mu1 * (ps - p)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_erratum_3_the_printed_4_4_does_not_give_4_5(seed):
    theta, dtheta = _state(seed)
    t = 0.37 * (seed + 1)
    corrected = CTRL.torques(t, theta, dtheta)[0]
    assert np.abs(_residual_4_5(t, theta, dtheta, corrected)).max() < 1e-9
    assert np.abs(_residual_4_5(t, theta, dtheta, _printed_4_4(t, theta, dtheta))).max() > 0.1


def test_erratum_4_the_error_obeys_the_second_order_4_5_not_the_printed_first_order():
    """Driven by the corrected law in continuous time, e = p* − p satisfies
    ë + λ1 ė + μ1 e = 0 (the corrected (4.5)) and not the printed (1 + λ1) ė + μ1 e = 0."""
    N = MODEL.dof

    def rhs(t, s):
        dd = CTRL.commanded_acceleration(t, s[:N], s[N:2 * N])[0]
        return np.concatenate([s[N:], dd])

    run = solve_ivp(rhs, (0.0, 1.0), np.concatenate([THETA0, np.zeros(N)]), method="DOP853",
                    rtol=1e-11, atol=1e-11, dense_output=True)
    h = 1e-3
    for t in (0.2, 0.5, 0.8):
        e = [CTRL.target.jet(s)[0] - k.gripper_root(MODEL, run.sol(s)[:N])
             for s in (t - h, t, t + h)]
        de, dde = (e[2] - e[0]) / (2 * h), (e[2] - 2 * e[1] + e[0]) / h**2
        scale = np.abs(e[1]).max() + np.abs(de).max()
        corrected = dde + CTRL.lam1 * de + CTRL.mu1 * e[1]
        printed = (1 + CTRL.lam1) * de + CTRL.mu1 * e[1]
        assert np.abs(corrected).max() < 1e-4 * scale
        assert np.abs(printed).max() > 0.1 * scale


def test_erratum_5_the_dead_zone_allows_twice_the_printed_angle():
    """For unit vectors at angle ψ, D = ½‖n* − n‖² = 2 sin²(ψ/2): the dead zone D < D_s
    leaves n as far as ψ = 2 sin⁻¹√(D_s/2) from n*, twice the printed α = sin⁻¹√(D_s/2)."""
    D_s = CTRL.D_s
    alpha_printed = np.arcsin(np.sqrt(D_s / 2))
    rng = np.random.default_rng(5)
    for psi in (0.5 * alpha_printed, 1.5 * alpha_printed, 1.99 * alpha_printed,
                2.01 * alpha_printed):
        n_star = rng.normal(size=3)
        n_star /= np.linalg.norm(n_star)
        axis = np.cross(n_star, rng.normal(size=3))
        axis /= np.linalg.norm(axis)
        n = np.cos(psi) * n_star + np.sin(psi) * axis
        D = 0.5 * float((n_star - n) @ (n_star - n))
        assert D == pytest.approx(2 * np.sin(psi / 2) ** 2, rel=1e-12)
        in_dead_zone = D < D_s
        assert in_dead_zone == (psi < 2 * alpha_printed)
    # the law leaves alone a direction 1.5 α from n*: the printed bound does not hold
    assert 2 * np.sin(1.5 * alpha_printed / 2) ** 2 < D_s


def test_erratum_5_on_the_arm_the_dead_zone_leaves_an_angle_above_the_printed_bound():
    """A posture of the paper's arm with the gripper 1.5 α_printed off n*: the law (4.9)
    holds φ̇ = 0 there."""
    theta = THETA0
    p = k.gripper_root(MODEL, theta)
    n, _, _ = k.pointing(MODEL, theta, PHI0)
    alpha = np.arcsin(np.sqrt(CTRL.D_s / 2))
    side = np.cross(n, [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    n_star = np.cos(1.5 * alpha) * n + np.sin(1.5 * alpha) * side

    class Fixed:
        def jet(self, t):
            return np.array([p + 2.0 * n_star, np.zeros(3), np.zeros(3)])

    law = VelocityAccelerationController(MODEL, target=Fixed())
    dphi, D, active = law.gripper_rates(0.0, theta, np.zeros(6), PHI0)
    assert not active and np.all(dphi == 0) and D < law.D_s
    angle = np.arccos(np.clip(n @ n_star, -1, 1))
    assert angle > alpha * 1.49


def test_erratum_1_the_printed_4_1_is_not_the_arms_dynamics():
    """(4.1) as printed, A(θ)θ̇ + B = Q, against the corrected A(θ)θ̈ + B = Q, both checked
    against Pinocchio's recursive Newton–Euler torques τ(θ, θ̇, θ̈) for the same arm (its
    URDF from ``python -m robot urdf``): the corrected equation gives τ, the printed one
    misses it wherever θ̈ ≠ θ̇."""
    import subprocess
    import sys
    pin = pytest.importorskip("pinocchio")
    from robot import dynamics as d
    text = subprocess.run([sys.executable, "-m", "robot", "urdf"], capture_output=True,
                          text=True, check=True).stdout
    full = pin.buildModelFromXML(text)
    locked = [full.getJointId(n) for n in ("phi1", "phi2", "phi3")]
    arm = pin.buildReducedModel(full, locked, pin.neutral(full))
    data = arm.createData()
    for seed in range(3):
        theta, dtheta = _state(seed)
        ddtheta = np.random.default_rng(10 + seed).normal(size=6)
        tau = pin.rnea(arm, data, theta, dtheta, ddtheta)
        A, B = d.mass_matrix(MODEL, theta), d.bias_forces(MODEL, theta, dtheta)
        scale = np.abs(tau).max()
        assert np.abs(A @ ddtheta + B - tau).max() < 1e-9 * scale           # corrected
        assert np.abs(A @ dtheta + B - tau).max() > 1e-2 * scale            # as printed


def test_erratum_6_the_bound_of_theorem_32_is_the_hypothesis_a_not_the_printed_alpha():
    """The proof of Theorem 3.2 writes its bound α; the only α the paper defines is the
    dead-zone angle of Section 4, sin⁻¹√(D_s/2), which no length of the arm changes. On the
    two-link arm with two lengths l2 the measured inf ‖y − y*‖ follows the hypothesis' a =
    ‖g(x + Δ) − g(x)‖ = 2 l2, not that α."""
    from theory.counterexamples import workspace_untrackable_target
    from theory.examples import two_link_arm
    from theory.laws import damped_law
    from robot.paper import D_S
    alpha = float(np.arcsin(np.sqrt(D_S / 2)))
    infima = []
    for l2 in (0.6, 0.9):
        ex = two_link_arm()
        values = {k: (l2 if str(k) == "l2" else v) for k, v in ex.parameter_values.items()}
        law = damped_law(ex.system, ex.gains, (2.5, 1.2))
        cx = workspace_untrackable_target(ex.system, law, ex.shift, ex.x0, 10.0, values,
                                          known_bound=2 * l2)
        assert cx.ok
        infima.append(cx.infimum)
        assert cx.infimum == pytest.approx(2 * l2, rel=1e-8)
        assert abs(cx.infimum - alpha) > 1.0
    assert infima[1] / infima[0] == pytest.approx(1.5, rel=1e-8)


def test_erratum_1_with_the_printed_extra_dot_theorem_33_s_law_falls_under_theorem_31():
    """(3.1) as printed, ẋ^(l) = f̃ + P(x)u, is a system of order l + 1. Theorem 3.3's law
    for order l uses y* up to y*^(l), which for that system is the order minus one: the law
    is of the form (3.2), and Theorem 3.1's construction builds a target it never tracks
    (the error stays at g(x0) − y0). Read as corrected (order l), the same law carries
    y*^(l) and the construction refuses it."""
    from theory.closed_loop import confirm_untrackable
    from theory.counterexamples import untrackable_target
    from theory.errors import LawOrderError
    from theory.examples import pendulum
    from theory.laws import tracking_law
    from theory.system import TrackingSystem
    ex = pendulum()
    corrected = ex.system
    printed = TrackingSystem([corrected.x[0][0]], list(corrected.drift),
                             corrected.P, list(corrected.output), order=corrected.order + 1,
                             parameters=corrected.parameters, name="pendulum as printed")
    law = tracking_law(corrected, ex.gains)
    x0 = np.vstack([ex.x0, np.zeros((1, 1))])
    y0 = ex.x0[0] + ex.y0_offset
    with pytest.raises(LawOrderError):
        untrackable_target(corrected, law, ex.x0, y0, 2.0, parameter_values=ex.parameter_values)
    cx = untrackable_target(printed, law, x0, y0, 2.0, parameter_values=ex.parameter_values)
    assert cx.status == "ok"
    # in an independent solve: the error stays at e0 under the law, and the printed
    # system's own Theorem 3.3 law (three gains, y* to y*^(3)) tracks the same target
    cf = confirm_untrackable(printed, cx, law, tracking_law(printed, (6, 11, 6)),
                             parameter_values=ex.parameter_values)
    e0 = float(np.linalg.norm(cf.expected_error))
    stays = np.linalg.norm(cf.without_feedforward.error - cf.expected_error, axis=-1).max()
    assert stays < 1e-6 * e0, stays
    assert cf.with_feedforward.error_norm[-1] < 0.05 * e0
