"""robot.from_urdf against Pinocchio's own URDF parser of the same text: p, J, A, B to 1e-9.

Two real arms the package did not write (UR5 and Franka Panda, robot/arms/), a URDF
written here with every feature the importer handles (a continuous joint, fixed joints on
and off the chain, inertial frames with rotations, a prismatic branch), the package's
own export with non-zero gripper offsets, and the refusals.
"""

import numpy as np
import pytest

from robot import kinematics
from robot.backends import NumpyDynamics
from robot.model import paper_robot, rotation_rpy
from robot.urdf import URDFError, from_urdf, to_urdf
from robot.arms import ARMS_DIR

pin = pytest.importorskip("pinocchio")

UR5 = ARMS_DIR / "ur5_robot.urdf"
PANDA = ARMS_DIR / "panda.urdf"

HANDMADE = """<?xml version="1.0"?>
<robot name="handmade">
  <link name="world"/>
  <link name="pedestal"><inertial><mass value="9"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
  </inertial></link>
  <joint name="bolt" type="fixed"><parent link="world"/><child link="pedestal"/>
    <origin xyz="0.1 -0.2 0.5" rpy="0.1 0.2 0.3"/></joint>
  <link name="a"><inertial><origin xyz="0.1 0.02 0.3" rpy="0.4 -0.3 0.2"/><mass value="2.5"/>
    <inertia ixx="0.05" ixy="0.004" ixz="-0.003" iyy="0.06" iyz="0.002" izz="0.03"/>
  </inertial></link>
  <joint name="spin" type="continuous"><parent link="pedestal"/><child link="a"/>
    <origin xyz="0 0 0.2" rpy="0 0 0.7"/><axis xyz="0 0 1"/></joint>
  <link name="motor"><inertial><origin xyz="0.05 0 0"/><mass value="1.2"/>
    <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.004"/>
  </inertial></link>
  <joint name="motor_mount" type="fixed"><parent link="a"/><child link="motor"/>
    <origin xyz="0 0.15 0.1" rpy="0.5 0 0"/></joint>
  <link name="b"><inertial><origin xyz="0.4 0 0.01" rpy="0 0.2 0"/><mass value="3"/>
    <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.2" iyz="0" izz="0.2"/>
  </inertial></link>
  <joint name="lift" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="0 0 0.4" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-2" upper="2.5" effort="1" velocity="1"/></joint>
  <link name="spacer"><inertial><mass value="0.4"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
  </inertial></link>
  <joint name="spacer_joint" type="fixed"><parent link="b"/><child link="spacer"/>
    <origin xyz="0.8 0 0" rpy="0 0 0.3"/></joint>
  <link name="c"><inertial><origin xyz="0.2 0.01 0"/><mass value="1.1"/>
    <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
  </inertial></link>
  <joint name="elbow" type="revolute"><parent link="spacer"/><child link="c"/>
    <origin xyz="0.05 0 0" rpy="0 0.3 0"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="slider"><inertial><mass value="0.7"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
  </inertial></link>
  <joint name="slide" type="prismatic"><parent link="c"/><child link="slider"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.1" effort="1" velocity="1"/></joint>
  <link name="flange"/>
  <joint name="flange_joint" type="fixed"><parent link="c"/><child link="flange"/>
    <origin xyz="0.5 0 0" rpy="0 -0.4 0.2"/></joint>
</robot>
"""

CASES = {
    "ur5": dict(source=UR5, tip="tool0", offset=(0.1, 0.0, 0.0), locked=()),
    "panda": dict(source=PANDA, tip="panda_hand", offset=(0.1, 0.0, 0.0),
                  locked=("panda_finger_joint1", "panda_finger_joint2")),
    "handmade": dict(source=HANDMADE, tip="flange", offset=(0.03, -0.02, 0.05),
                     locked=("slide",)),
}


def pinocchio_model(source, locked):
    """Pinocchio's model of the file, the moving branches ``locked`` and their bodies
    emptied (the importer leaves them out, mass included)."""
    text = source.read_text() if hasattr(source, "read_text") else source
    full = pin.buildModelFromXML(text)
    ids = [full.getJointId(n) for n in locked]
    for jid in ids:
        full.inertias[jid] = pin.Inertia.Zero()
    model = pin.buildReducedModel(full, ids, pin.neutral(full)) if ids else full
    return model


def pin_q(model, theta):
    """Pinocchio's configuration of joint angles (a continuous joint has (cos, sin))."""
    q = []
    for jid in range(1, model.njoints):
        th = theta[jid - 1]
        q += [np.cos(th), np.sin(th)] if model.joints[jid].nq == 2 else [th]
    return np.array(q)


@pytest.mark.parametrize("case", sorted(CASES))
def test_parsed_model_matches_pinocchio(case):
    c = CASES[case]
    arm = from_urdf(c["source"], tip=c["tip"], tool_offset=c["offset"])
    pm = pinocchio_model(c["source"], c["locked"])
    assert pm.nv == arm.dof
    assert [pm.names[i] for i in range(1, pm.njoints)] == [j.name for j in arm.joints]
    pd = pm.createData()
    tip = pm.getFrameId(c["tip"])
    ours = NumpyDynamics(arm)
    rng = np.random.default_rng(11)
    for _ in range(4):
        th, dth = rng.uniform(-2.5, 2.5, arm.dof), rng.normal(0, 1, arm.dof)
        q = pin_q(pm, th)
        pin.forwardKinematics(pm, pd, q)
        pin.updateFramePlacements(pm, pd)
        oMtip = pd.oMf[tip]
        p_pin = oMtip.act(np.array(c["offset"]))
        f = kinematics.forward(arm, th)
        np.testing.assert_allclose(f.p, p_pin, rtol=1e-9, atol=1e-12)
        # the tip frame is the gripper's frame at φ = 0
        R_grip = f.R[-1] @ rotation_rpy(arm.gripper_joints[0].rpy)
        np.testing.assert_allclose(R_grip, oMtip.rotation, atol=1e-12)
        # J = ∂p/∂θ: Pinocchio's frame Jacobian at the point p
        J6 = pin.computeFrameJacobian(pm, pd, q, tip, pin.LOCAL_WORLD_ALIGNED)
        J_pin = J6[:3] + np.cross(J6[3:].T, p_pin - oMtip.translation).T
        np.testing.assert_allclose(kinematics.jacobian(arm, th), J_pin, rtol=1e-9, atol=1e-12)
        A_pin = pin.crba(pm, pd, q)
        A_pin = np.triu(A_pin) + np.triu(A_pin, 1).T
        A, B = ours.mass_and_bias(th, dth)
        np.testing.assert_allclose(A, A_pin, rtol=1e-9, atol=1e-9 * np.abs(A_pin).max())
        B_pin = pin.rnea(pm, pd, q, dth, np.zeros(arm.dof))
        np.testing.assert_allclose(B, B_pin, rtol=1e-9, atol=1e-9 * np.abs(B_pin).max())


def test_importer_reads_what_the_files_say():
    ur5 = from_urdf(UR5, tip="tool0")
    assert ur5.dof == 6 and ur5.notes == ()
    assert ur5.joints[1].lower == pytest.approx(-2 * np.pi)     # the file's <limit>
    panda = from_urdf(PANDA, tip="panda_hand", tool_offset=(0.1, 0, 0))
    assert panda.dof == 7 and len(panda.notes) == 2
    assert all("prismatic" in n and "panda_hand" in n for n in panda.notes)
    assert panda.last_link_length == pytest.approx(0.1)
    assert panda.joints[3].upper == pytest.approx(-0.0698)
    hand = from_urdf(HANDMADE, tip="flange")
    assert hand.joints[0].lower == -np.inf and hand.joints[1].upper == 2.5   # continuous
    # pedestal (fixed to the world) carries no dynamics; motor and spacer are lumped
    assert hand.links[0].mass == pytest.approx(2.5 + 1.2)
    assert hand.links[1].mass == pytest.approx(3.0 + 0.4)
    assert "slide" in hand.notes[0] and "0.7 kg" in hand.notes[0]


def test_export_round_trip_with_gripper_offsets():
    """The package's own export, with the gripper offsets set: import gives the same arm,
    and Pinocchio's frames of the gripper links are the package's gripper frames."""
    model = paper_robot()
    shifted = tuple(type(j)(j.name, xyz, j.rpy, j.axis) for j, xyz in zip(
        model.gripper_joints, ((0.05, 0, 0), (0, 0.03, 0.01), (0.02, 0, 0))))
    model = type(model)(model.joints, model.links, model.tool_xyz, shifted,
                        model.pointing_axis, model.gravity, model.name)
    text = to_urdf(model)
    back = from_urdf(text, tip="gripper_root", tool_offset=(0, 0, 0))
    rng = np.random.default_rng(5)
    pm = pin.buildModelFromXML(text)
    pd = pm.createData()
    for _ in range(3):
        th = rng.uniform(-2, 2, 6)
        phi = rng.uniform(-1, 1, 3)
        np.testing.assert_allclose(kinematics.gripper_root(back, th),
                                   kinematics.gripper_root(model, th), atol=1e-12)
        np.testing.assert_allclose(NumpyDynamics(back).mass_matrix(th),
                                   NumpyDynamics(model).mass_matrix(th), rtol=1e-12, atol=1e-12)
        pin.forwardKinematics(pm, pd, np.concatenate([th, phi]))
        pin.updateFramePlacements(pm, pd)
        frames = kinematics.gripper_frames(model, th, phi)
        for k, name in enumerate(("gripper_link1", "gripper_link2", "gripper")):
            M = pd.oMf[pm.getFrameId(name)]
            np.testing.assert_allclose(frames.R[k], M.rotation, atol=1e-12)
            np.testing.assert_allclose(frames.o[k], M.translation, atol=1e-12)
        n = kinematics.pointing(model, th, phi)[0]
        np.testing.assert_allclose(n, pd.oMf[pm.getFrameId("gripper")].rotation[:, 0],
                                   atol=1e-12)


@pytest.mark.parametrize("edit, message", [
    (lambda t: t.replace('type="continuous"', 'type="prismatic"'),
     "joint 'spin' .* is 'prismatic'; only revolute, continuous and fixed"),
    (lambda t: t.replace('"lift" type="revolute"', '"lift" type="floating"'),
     "joint 'lift' .* is 'floating'"),
    (lambda t: t.replace('<child link="b"/>', '<child link="nowhere"/>'),
     "joint 'lift': its child link 'nowhere' is not defined"),
    (lambda t: t.replace("</robot>", '<link name="stray"/></robot>'),
     "one root link; found"),
    (lambda t: t.replace("</robot>", ""), "not well-formed XML"),
    (lambda t: t.replace('lower="-2" upper="2.5"', 'lower="x" upper="2.5"'),
     "joint 'lift': <limit lower/upper> must be numbers"),
    (lambda t: t.replace('lower="-2" upper="2.5"', 'lower="3" upper="2.5"'),
     "joint 'lift': <limit> lower 3.0 must be below upper 2.5"),
    (lambda t: t.replace('ixx="0.05" ixy="0.004"', 'ixx="0.05"'),
     "link 'a': <inertia> lacks ixy"),
    (lambda t: t.replace('<axis xyz="0 0.6 0.8"/>', '<axis xyz="0 0"/>'),
     "joint 'lift' axis: expected 3 finite numbers, got '0 0'"),
])
def test_refusals_name_the_problem(edit, message):
    with pytest.raises(URDFError, match=message):
        from_urdf(edit(HANDMADE), tip="flange")


def test_chain_choice_errors():
    with pytest.raises(URDFError, match="has 3 leaves"):
        from_urdf(HANDMADE)
    with pytest.raises(URDFError, match="tip link 'hand' is not in the URDF"):
        from_urdf(HANDMADE, tip="hand")
    with pytest.raises(URDFError, match="does not descend from base 'b'"):
        from_urdf(HANDMADE, base="b", tip="motor")
    with pytest.raises(URDFError, match="no revolute or continuous joint"):
        from_urdf(HANDMADE, base="c", tip="flange")
    with pytest.raises(URDFError, match="neither URDF text nor a file"):
        from_urdf("no/such/file.urdf")


def test_point_mass_link_and_missing_limits():
    text = """<robot name="point"><link name="w"/>
      <link name="a"><inertial><origin xyz="0.5 0 0"/><mass value="2"/>
        <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
      <joint name="j1" type="revolute"><parent link="w"/><child link="a"/>
        <axis xyz="0 1 0"/><limit upper="1.5" effort="1" velocity="1"/></joint>
      <link name="b"><inertial><origin xyz="0.3 0 0"/><mass value="1"/>
        <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
      <joint name="j2" type="revolute"><parent link="a"/><child link="b"/>
        <origin xyz="1 0 0"/><axis xyz="0 1 0"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"""
    arm = from_urdf(text, tip="b")
    assert arm.joints[0].lower == -np.inf and arm.joints[0].upper == 1.5
    # two point masses on a planar two-link arm: A in closed form
    th = np.array([0.3, 0.7])
    A = NumpyDynamics(arm).mass_matrix(th)
    c2 = np.cos(th[1])
    m1, m2, r1, l1, r2 = 2.0, 1.0, 0.5, 1.0, 0.3
    a11 = m1 * r1**2 + m2 * (l1**2 + r2**2 + 2 * l1 * r2 * c2)
    a12 = m2 * (r2**2 + l1 * r2 * c2)
    np.testing.assert_allclose(A, [[a11, a12], [a12, m2 * r2**2]], rtol=1e-12)
