"""The two laws of robot/law.py, against what they must make true, computed here: (4.4) gives
the wanted p̈ with the least-norm θ̈; (4.9) gives Ḋ = −λ2 D (or the Ḋ asked) through (4.6)."""
import numpy as np
import pytest

from robot.law import GripperSingularity, direction_drift, gripper_law, position_law

RNG = np.random.default_rng(7)


def _unit(v):
    return v / np.linalg.norm(v)


@pytest.mark.parametrize("seed", range(5))
def test_4_4_gives_the_wanted_acceleration_with_the_least_norm(seed):
    rng = np.random.default_rng(seed)
    J, h1, p, dth = rng.normal(size=(3, 6)), rng.normal(size=3), rng.normal(size=3), \
        rng.normal(size=6)
    ps, dps, ddps = rng.normal(size=(3, 3))
    lam1, mu1 = 3.0, 2.0
    dd = position_law(J, h1, p, dth, ps, dps, ddps, lam1, mu1)
    # p̈ = Jθ̈ + h1 is what (4.5) needs: p̈* − p̈ + λ1(ṗ* − ṗ) + μ1(p* − p) = 0
    ddp = J @ dd + h1
    assert np.allclose(ddps - ddp + lam1 * (dps - J @ dth) + mu1 * (ps - p), 0, atol=1e-12)
    # the least norm: θ̈ lies in the row space of J (nothing along its null space)
    null = np.linalg.svd(J)[2][3:]
    assert np.allclose(null @ dd, 0, atol=1e-12)
    # and changing the target's acceleration changes the answer (the term is used)
    assert not np.allclose(position_law(J, h1, p, dth, ps, dps, 0 * ddps, lam1, mu1), dd)


def _gripper_state(rng):
    n = _unit(rng.normal(size=3))
    n_star = _unit(n + 0.5 * rng.normal(size=3))
    dn_star = rng.normal(size=3)
    dn_star -= (dn_star @ n_star) * n_star            # ṅ* ⟂ n*, as for a unit vector
    dn_dtheta, dn_dphi = rng.normal(size=(3, 6)), rng.normal(size=(3, 3))
    dn_dtheta -= np.outer(n, n @ dn_dtheta)            # ∂n/∂· ⟂ n, as for a unit vector
    dn_dphi -= np.outer(n, n @ dn_dphi)
    return n, n_star, dn_star, dn_dtheta, dn_dphi, rng.normal(size=6)


def _rate_of_D(n, n_star, dn_star, dn_dtheta, dn_dphi, dtheta, dphi):
    """Ḋ = (n − n*)·(ṅ − ṅ*) with ṅ = (∂n/∂θ)θ̇ + (∂n/∂φ)φ̇, D = ½‖n* − n‖² (by hand)."""
    dn = dn_dtheta @ dtheta + dn_dphi @ dphi
    return float((n - n_star) @ (dn - dn_star))


@pytest.mark.parametrize("seed", range(5))
def test_4_9_makes_D_decay_at_lambda2_and_obeys_its_rules(seed):
    rng = np.random.default_rng(seed)
    n, ns, dns, dth_n, dphi_n, dth = _gripper_state(rng)
    D, lam2 = 0.5 * float((ns - n) @ (ns - n)), 2.0
    args = (n, ns, dns, dth_n, dphi_n, dth, D)
    dphi, active = gripper_law(*args, lam2, D_s=0.0)
    assert active
    assert np.isclose(_rate_of_D(n, ns, dns, dth_n, dphi_n, dth, dphi), -lam2 * D, atol=1e-12)
    # φ̇ along b = (∂n/∂φ)ᵀn*: the least norm of the one equation (4.8)
    b = dphi_n.T @ ns
    assert np.allclose(np.cross(dphi, b), 0, atol=1e-12)
    # the drift is Ḋ with φ̇ = 0
    assert np.isclose(direction_drift(n, ns, dns, dth_n, dth),
                      _rate_of_D(n, ns, dns, dth_n, dphi_n, dth, np.zeros(3)), atol=1e-12)
    # another wanted Ḋ, and the dead zone: φ̇ = 0, or the Ḋ asked inside it
    dphi, _ = gripper_law(*args, lam2, D_s=0.0, wanted=0.3)
    assert np.isclose(_rate_of_D(n, ns, dns, dth_n, dphi_n, dth, dphi), 0.3, atol=1e-12)
    dphi, active = gripper_law(*args, lam2, D_s=D * 1.0001)
    assert not active and not dphi.any()
    dphi, active = gripper_law(*args, lam2, D_s=D * 1.0001, inside=0.0)
    assert not active and np.isclose(_rate_of_D(n, ns, dns, dth_n, dphi_n, dth, dphi), 0.0,
                                     atol=1e-12)


def test_4_9_refuses_to_divide_by_a_vanishing_gain():
    n = np.array([0.0, 0.0, 1.0])
    dn_dphi = np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 0]])
    with pytest.raises(GripperSingularity) as info:                 # n* = −n: b = 0
        gripper_law(n, -n, np.zeros(3), np.zeros((3, 6)), dn_dphi, np.zeros(6), 2.0, 2.0,
                    D_s=0.0018)
    assert info.value.D == 2.0 and info.value.gain == 0.0


def test_4_9_edges_the_dead_zone_at_D_s_and_the_gain_at_MIN_GAIN():
    """D = D_s is outside the dead zone (φ̇ = 0 only while D < D_s); ‖b‖ = MIN_GAIN exactly
    is singular, and the test is on ‖b‖² against MIN_GAIN²: 0.9 and 1.5 times MIN_GAIN fall
    either side."""
    from robot.law import MIN_GAIN
    n, n_star = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])
    D = 1.0                                            # ½‖n* − n‖², n ⟂ n*

    def law(gain, D_s=0.0):
        # b = (∂n/∂φ)ᵀ n* is the first row of ∂n/∂φ: (gain, 0, 0), exactly
        dn_dphi = np.zeros((3, 3))
        dn_dphi[0, 0] = gain
        return gripper_law(n, n_star, np.zeros(3), np.zeros((3, 6)), dn_dphi, np.zeros(6), D,
                           2.0, D_s)

    dphi, active = law(1.0, D_s=D)
    assert active and dphi[0] > 0
    assert not law(1.0, D_s=np.nextafter(D, 2.0))[1]
    for factor in (0.9, 1.0):
        with pytest.raises(GripperSingularity):
            law(factor * MIN_GAIN)
    assert law(1.5 * MIN_GAIN)[1]
