"""URDF export of an :class:`~robot.model.ArmModel` (``python -m robot urdf``).

Joint names in chain order ``theta1`` … ``theta6``, then ``phi1`` … ``phi3``; a link
``gripper_root`` whose origin is p; massless gripper links, the last named ``gripper``,
whose +x axis is the pointing direction n. Inertial data are exactly those of the
dynamics model. Gripper joints are ``revolute`` with wide limits (URDF parsers require
``<limit>``; ``continuous`` would give Pinocchio two coordinates per joint).

MuJoCo rejects massless moving bodies by default: load the URDF with
``<compiler boundmass="1e-6" boundinertia="1e-9"/>`` in an MJCF wrapper, or give the
gripper links a tiny mass there; the arm's dynamics are unaffected to that order.
"""
from __future__ import annotations

import numpy as np

from .model import ArmModel

__all__ = ["to_urdf"]


def _v(x):
    return " ".join(repr(float(c)) for c in x)


def _joint(name, parent, child, xyz, rpy, axis):
    return (f'  <joint name="{name}" type="revolute">\n'
            f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
            f'    <origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/>\n    <axis xyz="{_v(axis)}"/>\n'
            f'    <limit lower="-100.0" upper="100.0" effort="1e6" velocity="1e3"/>\n'
            f'  </joint>\n')


def to_urdf(model: ArmModel, gripper: bool = True) -> str:
    """The URDF text of the arm and (``gripper=True``) its massless gripper."""
    out = [f'<?xml version="1.0"?>\n<robot name="{model.name.replace(" ", "_")}">\n',
           '  <link name="base_link"/>\n']
    parent = "base_link"
    for jt, link in zip(model.joints, model.links):
        I = np.asarray(link.inertia)
        out.append(
            f'  <link name="{link.name}">\n    <inertial>\n'
            f'      <origin xyz="{_v(link.com)}" rpy="0 0 0"/>\n'
            f'      <mass value="{float(link.mass)!r}"/>\n'
            f'      <inertia ixx="{float(I[0, 0])!r}" ixy="{float(I[0, 1])!r}" '
            f'ixz="{float(I[0, 2])!r}" iyy="{float(I[1, 1])!r}" iyz="{float(I[1, 2])!r}" '
            f'izz="{float(I[2, 2])!r}"/>\n'
            f'    </inertial>\n  </link>\n')
        out.append(_joint(jt.name, parent, link.name, jt.xyz, jt.rpy, jt.axis))
        parent = link.name
    out.append('  <link name="gripper_root"/>\n'
               f'  <joint name="tool" type="fixed">\n    <parent link="{parent}"/>\n'
               f'    <child link="gripper_root"/>\n'
               f'    <origin xyz="{_v(model.tool_xyz)}" rpy="0 0 0"/>\n  </joint>\n')
    parent = "gripper_root"
    for k, jt in enumerate(model.gripper_joints if gripper else ()):
        child = "gripper" if k == model.gripper_dof - 1 else f"gripper_link{k + 1}"
        out.append(f'  <link name="{child}"/>\n')
        out.append(_joint(jt.name, parent, child, jt.xyz, jt.rpy, jt.axis))
        parent = child
    out.append("</robot>\n")
    return "".join(out)
