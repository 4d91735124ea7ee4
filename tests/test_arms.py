"""The paper's controller and the Theorem 3.2 demo on two real arms (UR5, Franka Panda),
checked against Pinocchio's own model of the same URDF files."""

from types import SimpleNamespace

import numpy as np
import pytest

from robot import THETA0, kinematics, paper_robot
from robot.arms import (ARMS, ARMS_DIR, CIRCLE_RATIO, START_POSTURES, TOOL_OFFSET,
                        joint_limit_violations, scaled_circle)
from robot.controller import VelocityAccelerationController
from robot.simulate import simulate
from robot.targets import PAPER_CIRCLE
from robot.tracking_system import theorem32_demo

pin = pytest.importorskip("pinocchio")

FILES = {"ur5": ("ur5_robot.urdf", "tool0", ()),
         "panda": ("panda.urdf", "panda_hand", ("panda_finger_joint1", "panda_finger_joint2"))}


def pinocchio_arm(name):
    file, tip, locked = FILES[name]
    full = pin.buildModelFromXML((ARMS_DIR / file).read_text())
    ids = [full.getJointId(n) for n in locked]
    for jid in ids:
        full.inertias[jid] = pin.Inertia.Zero()
    model = pin.buildReducedModel(full, ids, pin.neutral(full)) if ids else full
    return model, model.createData(), model.getFrameId(tip)


def test_the_circle_rule_gives_the_papers_circle_on_the_papers_arm():
    c = scaled_circle(paper_robot(), THETA0)
    assert c.radius == pytest.approx(PAPER_CIRCLE.radius, rel=1e-9)
    assert c.height == pytest.approx(4.0, abs=0.06)      # p(θ0) is at z = 4.054
    assert abs(c.phase) < 0.01                           # p(θ0) is 0.5° off the x axis
    np.testing.assert_allclose(c.jet(0.7)[0], PAPER_CIRCLE.jet(0.7)[0], atol=0.1)
    # the start is a quarter turn ahead of p(θ0), moving towards it
    p0 = kinematics.gripper_root(paper_robot(), THETA0)
    start, v = c.jet(0.0)[0], c.jet(0.0)[1]
    assert np.dot(start[:2], p0[:2]) == pytest.approx(0.0, abs=1e-9)
    assert np.dot(v[:2], p0[:2]) > 0
    # the ratio is the paper's: radius 4 over p(θ0)'s horizontal distance from the axis
    assert CIRCLE_RATIO == pytest.approx(4.0 / np.hypot(*p0[:2]), rel=1e-12)


@pytest.mark.parametrize("name", sorted(ARMS))
def test_paper_controller_on_a_real_arm_against_pinocchio(name):
    """Q logged by the run equals A(θ)θ̈_cmd + B(θ, θ̇) of Pinocchio's model of the file, and
    every held-Q period of the run is Pinocchio's forward dynamics integrated."""
    from scipy.integrate import solve_ivp
    model = ARMS[name]()
    th0 = START_POSTURES[name]
    ctrl = VelocityAccelerationController(model, target=scaled_circle(model, th0))
    run = simulate(ctrl, 1.0, theta0=th0, phi0=np.zeros(3))
    assert run.ok and run.theta.shape == (21, model.dof)
    pm, pd, tip = pinocchio_arm(name)
    for k in (0, 7, 19):
        th, dth = run.theta[k], run.dtheta[k]
        A = pin.crba(pm, pd, th)
        A = np.triu(A) + np.triu(A, 1).T
        B = pin.nonLinearEffects(pm, pd, th, dth)
        np.testing.assert_allclose(run.Q[k], A @ run.ddtheta[k] + B, rtol=1e-9,
                                   atol=1e-9 * np.abs(run.Q[k]).max())
        pin.forwardKinematics(pm, pd, th)
        pin.updateFramePlacements(pm, pd)
        np.testing.assert_allclose(run.p[k], pd.oMf[tip].act(np.array(TOOL_OFFSET)),
                                   atol=1e-12)
        rhs = lambda t, s, Q=run.Q[k]: np.concatenate(
            [s[model.dof:], pin.aba(pm, pd, s[:model.dof], s[model.dof:], Q)])
        ref = solve_ivp(rhs, (0, 0.05), np.concatenate([th, dth]), method="DOP853",
                        rtol=1e-12, atol=1e-12).y[:, -1]
        np.testing.assert_allclose(run.theta[k + 1], ref[:model.dof], atol=1e-8)
    # the law's position error obeys (4.5) in the commanded θ̈: J θ̈ + h1 = p̈*…
    J = kinematics.jacobian(model, run.theta[5])
    h1 = kinematics.h1(model, run.theta[5], run.dtheta[5])
    ps, dps, ddps = ctrl.target.jet(run.t[5])
    e, de = ps - run.p[5], dps - J @ run.dtheta[5]
    np.testing.assert_allclose(J @ run.ddtheta[5] + h1, ddps + 3.0 * de + 2.0 * e, atol=1e-9)


@pytest.mark.parametrize("name", sorted(ARMS))
def test_theorem32_on_a_real_arm(name):
    """p* = p(θ̃ + Δ), Δ = (0, …, 0, π): the law without p̈* keeps ‖e‖ ≥ a = 2 × 0.1 m, the
    full law tracks the same target (Theorem 3.3)."""
    model = ARMS[name]()
    demo = theorem32_demo(model, 2.0, theta0=START_POSTURES[name])
    assert demo.bound == pytest.approx(2 * np.linalg.norm(TOOL_OFFSET))
    assert demo.counterexample.ok and demo.counterexample.bound_holds
    assert demo.confirmation.max_deviation < 1e-8


def test_joint_limit_violations_are_found():
    model = ARMS["panda"]()
    theta = np.tile(START_POSTURES["panda"], (4, 1))
    theta[2, 3] = 0.1            # joint 4's upper limit is −0.0698 rad
    theta[3, 0] = -3.0           # joint 1's lower limit is −2.8973 rad
    res = SimpleNamespace(t=np.array([0.0, 0.05, 0.1, 0.15]), theta=theta)
    found = {v.joint: v for v in joint_limit_violations(model, res)}
    assert set(found) == {"panda_joint1", "panda_joint4"}
    assert found["panda_joint4"].first_time == 0.1
    assert found["panda_joint4"].worst == pytest.approx(0.1 + 0.0698)
    assert found["panda_joint1"].worst == pytest.approx(3.0 - 2.8973)
    assert joint_limit_violations(paper_robot(), SimpleNamespace(t=res.t,
                                                                 theta=theta[:, :6])) == []


def test_circle_rule_needs_a_vertical_first_axis():
    model = paper_robot()
    tilted = type(model.joints[0])("theta1", (0, 0, 0), (0.3, 0, 0), (0, 0, 1))
    bad = type(model)((tilted,) + model.joints[1:], model.links, model.tool_xyz,
                      model.gripper_joints)
    with pytest.raises(ValueError, match="must turn about the vertical"):
        scaled_circle(bad, THETA0)
