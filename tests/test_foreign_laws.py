"""Theorem 3.1 against Modern Robotics' ComputedTorque, called through its own function on
the package's arms in screw-axis form (robot.studies.screw_form, robot.studies.foreign_laws)."""
import numpy as np
import pytest

mr = pytest.importorskip("modern_robotics")

from robot import dynamics  # noqa: E402
from robot.studies.foreign_laws import joint_space_system, mr_computed_torque, mr_theorem31  # noqa: E402
from robot.kinematics import gripper_root  # noqa: E402
from robot.model import paper_robot, random_arm  # noqa: E402
from robot.studies.screw_form import screw_form  # noqa: E402


@pytest.mark.parametrize("model", [paper_robot(), random_arm(3, seed=1), random_arm(2, seed=4)],
                         ids=["paper", "random3", "random2"])
def test_screw_form_reproduces_the_dynamics_in_modern_robotics(model):
    sf = screw_form(model)
    home = np.linalg.multi_dot(sf.Mlist) if len(sf.Mlist) > 1 else sf.Mlist[0]
    for seed in range(3):
        th, dth, ddth = np.random.default_rng(seed).normal(size=(3, model.dof))
        A = dynamics.mass_matrix(model, th)
        np.testing.assert_allclose(mr.MassMatrix(th, sf.Mlist, sf.Glist, sf.Slist), A,
                                   atol=1e-9 * np.abs(A).max())
        tau = A @ ddth + dynamics.bias_forces(model, th, dth)
        np.testing.assert_allclose(
            mr.InverseDynamics(th, dth, ddth, sf.g, np.zeros(6), sf.Mlist, sf.Glist, sf.Slist),
            tau, atol=1e-9 * max(1.0, np.abs(tau).max()))
        np.testing.assert_allclose(mr.FKinSpace(home, sf.Slist, th)[:3, 3],
                                   gripper_root(model, th), atol=1e-12)
    with pytest.raises(TypeError, match="model must be a robot.model.ArmModel"):
        screw_form("ur5")


def test_the_wrapped_law_is_modern_robotics_own():
    model = random_arm(2, seed=4)
    sf = screw_form(model)
    th, dth, yd, dyd, ddyd = np.random.default_rng(5).normal(size=(5, 2))
    for ff, acc in ((False, np.zeros(2)), (True, ddyd)):
        law = mr_computed_torque(model, 2.0, 3.0, feedforward=ff)
        assert law.target_order == (2 if ff else 1)
        ref = mr.ComputedTorque(th, dth, np.zeros(2), sf.g, sf.Mlist, sf.Glist, sf.Slist, yd, dyd,
                                acc, 2.0, 0.0, 3.0)
        np.testing.assert_array_equal(law(0.0, np.vstack([th, dth]), np.vstack([yd, dyd, ddyd])),
                                      ref)
    js = joint_space_system(model)
    np.testing.assert_array_equal(js.output(th), th)
    np.testing.assert_array_equal(js.jacobian(th), np.eye(2))


def test_computed_torque_without_feedforward_never_catches_its_target():
    """The target of Theorem 3.1 for this law is, in closed form, a joint-space parabola:
    with e = θ − y* ≡ −offset the law commands θ̈ = K_p·offset, so ÿ* ≡ K_p·offset (the PD
    law on a parabola of notebook 01). With θ̈_d the same function tracks it, as
    e(t) = e0 (2e^−t − e^−2t) for (K_p, K_d) = (2, 3)."""
    model, offset, Kp = random_arm(2, seed=4), np.array([0.2, -0.1]), 2.0
    r = mr_theorem31(model, [0.3, -0.5], offset, 20.0, Kp=Kp, Kd=3.0)
    cx = r.counterexample
    assert cx.status == "ok"
    np.testing.assert_allclose(cx.expected_error, -offset, atol=1e-15)
    assert cx.relative_deviation < 1e-8                 # the error never moves over 20 s
    np.testing.assert_allclose(cx.target[:, 2], np.tile(Kp * offset, (len(cx.t), 1)), atol=1e-6)
    y0 = np.array([0.3, -0.5]) + offset
    np.testing.assert_allclose(cx.target[:, 0], y0 + 0.5 * Kp * np.outer(cx.t ** 2, offset),
                               rtol=1e-8, atol=1e-7)
    conf = r.confirmation
    assert conf.max_deviation / np.linalg.norm(offset) < 1e-8      # LSODA agrees
    t = conf.with_feedforward.t
    e0 = np.linalg.norm(offset)
    np.testing.assert_allclose(conf.with_feedforward.error_norm,
                               e0 * (2 * np.exp(-t) - np.exp(-2 * t)), atol=1e-6)


@pytest.mark.slow
def test_pid_law_extended_construction_and_its_cubic_target():
    """Ki ≠ 0: the law's integral appended to (3.5). The error still never moves, the integral
    grows as offset·t, and the target is the cubic y0 + ½(K_p + K_i)·offset t² +
    ⅙ K_i·offset t³ (Modern Robotics' K_i·(eint + e)); a separate Radau solve of the PID law
    on that closed-form cubic keeps the same constant error, from a perturbed start too
    (the loop's jerk error constant), and on the PD law's parabola the integral removes the
    error."""
    from robot.studies.foreign_laws import mr_pid_run, mr_pid_theorem31
    model, th0, off = random_arm(2, seed=4), np.array([0.3, -0.5]), np.array([0.2, -0.1])
    Kp, Ki, Kd = 2.0, 1.0, 3.0
    r = mr_pid_theorem31(model, th0, off, 2.0, Kp, Ki, Kd)
    assert r.status == "ok"
    np.testing.assert_allclose(r.error, np.tile(-off, (len(r.t), 1)), atol=1e-12)
    np.testing.assert_allclose(r.integral, np.outer(r.t, off), atol=1e-12)
    y0 = th0 + off

    def cubic(t):
        return (y0 + 0.5 * (Kp + Ki) * t * t * off + Ki * t ** 3 * off / 6,
                (Kp + Ki) * t * off + 0.5 * Ki * t * t * off)

    np.testing.assert_allclose(r.target, np.array([cubic(t)[0] for t in r.t]), atol=1e-9)
    t, e = mr_pid_run(model, cubic, th0, 2.0, Kp, Ki, Kd)
    np.testing.assert_allclose(e, np.tile(-off, (len(t), 1)), atol=1e-8)
    t, e = mr_pid_run(model, cubic, th0 + 0.05, 12.0, Kp, Ki, Kd)
    assert np.linalg.norm(e[-1] + off) < 1e-3 * np.linalg.norm(e[0] + off)   # back to it

    def parabola(t):                  # the PD law's untrackable target
        return y0 + 0.5 * Kp * t * t * off, Kp * t * off

    t, e = mr_pid_run(model, parabola, th0, 10.0, Kp, Ki, Kd)
    assert np.linalg.norm(e[-1]) < 1e-3 * np.linalg.norm(e[0])


def test_the_six_joint_study_without_modern_robotics_says_how_to_install(monkeypatch):
    """--all's six-joint run needs the studies extra; without it the claims are not measured
    and say what to install (the main command then keeps the gallery's values)."""
    import importlib.util
    from types import SimpleNamespace

    from paper_figures import beyond
    from paper_figures.claims import CLAIMS
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "modern_robotics" else real(name, *a))
    rec = beyond.mr_six_joint_study()
    assert rec == {"status": "missing"}
    claim = next(c for c in CLAIMS if c.id == "mr6_theorem31")
    m = claim.evaluate(SimpleNamespace(studies={"mr_six_joint": rec}))
    assert m.verdict == "not measured" and 'pip install modern_robotics' in m.detail
