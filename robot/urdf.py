"""URDF export (``python -m robot urdf``) and import (:func:`from_urdf`) of an
:class:`~robot.model.ArmModel`.

Export
------

Joint names in chain order ``theta1`` … ``theta6``, then ``phi1`` … ``phi3``; a link
``gripper_root`` whose origin is p; massless gripper links, the last named ``gripper``,
whose +x axis is the pointing direction n. Inertial data are exactly those of the
dynamics model. Gripper joints are ``revolute`` with wide limits (URDF parsers require
``<limit>``; ``continuous`` would give Pinocchio two coordinates per joint).

MuJoCo rejects massless moving bodies by default: load the URDF with
``<compiler boundmass="1e-6" boundinertia="1e-9"/>`` in an MJCF wrapper, or give the
gripper links a tiny mass there; the arm's dynamics are unaffected to that order.

Import
------
:func:`from_urdf` reads any serial chain of a URDF (the standard library's
``xml.etree``; visuals, collisions, transmissions and meshes are not read). The rules:

* the chain is the path from ``base`` (default: the tree's root) to ``tip`` (default: the
  one leaf, when there is one); ``revolute`` and ``continuous`` joints become arm joints
  (a continuous joint is a revolute joint without limits; a missing ``lower`` or
  ``upper`` means no limit on that side), ``fixed`` joints are folded
  into the next joint's origin; ``prismatic``, ``floating`` and ``planar`` joints on the
  chain are refused;
* every link rigidly attached to an arm link (by fixed joints, on or off the chain) is
  lumped into it: masses add, the centre of mass is the weighted mean, inertias move by
  the parallel-axis theorem; links before the first arm joint are fixed to the world
  and carry no dynamics;
* moving branches off the chain (a hand's prismatic fingers) are left out, mass
  included, and listed in ``model.notes``;
* p is the tip frame's origin moved by ``tool_offset`` (in the tip frame), and the
  paper's massless three-joint gripper (:data:`robot.model.GRIPPERS`) is attached at p
  with its axes in the tip frame (a URDF has no gripper of the paper's kind).
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from .model import GRIPPERS, ArmModel, Joint, Link, rotation_rpy, rpy_from_rotation

__all__ = ["to_urdf", "from_urdf", "URDFError"]


class URDFError(ValueError):
    """A URDF that cannot become an :class:`~robot.model.ArmModel`, and why."""


def _v(x):
    return " ".join(repr(float(c)) for c in x)


def _joint(name, parent, child, xyz, rpy, axis):
    return (f'  <joint name="{name}" type="revolute">\n'
            f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
            f'    <origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/>\n    <axis xyz="{_v(axis)}"/>\n'
            f'    <limit lower="-100.0" upper="100.0" effort="1e6" velocity="1e3"/>\n'
            f'  </joint>\n')


def to_urdf(model: ArmModel, gripper: bool = True) -> str:
    """The URDF text of the arm and (``gripper=True``) its massless gripper.

    Parameters
    ----------
    model : ArmModel
        The arm.
    gripper : bool
        Append the massless gripper (joints ``phi1`` … ``phi3``, link ``gripper``).

    Returns
    -------
    str
        The URDF text.
    """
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


# -- import -------------------------------------------------------------------------------

def _floats(text, default, what, n=3):
    if text is None:
        return np.array(default, dtype=float)
    try:
        vals = np.array([float(v) for v in text.split()], dtype=float)
    except ValueError as exc:
        raise URDFError(f"{what}: expected {n} numbers, got {text!r}") from exc
    if vals.shape != (n,) or not np.all(np.isfinite(vals)):
        raise URDFError(f"{what}: expected {n} finite numbers, got {text!r}")
    return vals


def _origin(elem, what):
    """(R, p) of an element's <origin> (identity when absent)."""
    o = elem.find("origin") if elem is not None else None
    if o is None:
        return np.eye(3), np.zeros(3)
    return (rotation_rpy(_floats(o.get("rpy"), (0, 0, 0), f"{what} origin rpy")),
            _floats(o.get("xyz"), (0, 0, 0), f"{what} origin xyz"))


def _inertial(link_elem):
    """(mass, com, inertia about the com) of a <link> in the link's frame."""
    name = link_elem.get("name")
    inertial = link_elem.find("inertial")
    if inertial is None:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    mass_elem = inertial.find("mass")
    try:
        mass = float(mass_elem.get("value")) if mass_elem is not None else 0.0
    except (TypeError, ValueError) as exc:
        raise URDFError(f"link {name!r}: <mass value> is not a number") from exc
    if not (np.isfinite(mass) and mass >= 0):
        raise URDFError(f"link {name!r}: mass must be finite and >= 0, got {mass}")
    R, com = _origin(inertial, f"link {name!r} inertial")
    ie = inertial.find("inertia")
    keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    if ie is None:
        raise URDFError(f"link {name!r}: <inertial> has no <inertia>")
    missing = [k for k in keys if ie.get(k) is None]
    if missing:      # the URDF format requires all six (urdfdom refuses such a file too)
        raise URDFError(f"link {name!r}: <inertia> lacks {', '.join(missing)}")
    try:
        v = {k: float(ie.get(k)) for k in keys}
    except ValueError as exc:
        raise URDFError(f"link {name!r}: <inertia> has a value that is not a number") from exc
    I = np.array([[v["ixx"], v["ixy"], v["ixz"]], [v["ixy"], v["iyy"], v["iyz"]],
                  [v["ixz"], v["iyz"], v["izz"]]])
    return mass, com, R @ I @ R.T


def _lump(parts):
    """One rigid body from (mass, com, inertia) parts in a common frame."""
    m = sum(p[0] for p in parts)
    if m == 0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    c = sum(p[0] * p[1] for p in parts) / m
    I = np.zeros((3, 3))
    for mi, ci, Ii in parts:
        d = ci - c
        I += Ii + mi * (d @ d * np.eye(3) - np.outer(d, d))
    return m, c, I


class _Tree:
    """The link/joint tree of a URDF (the <robot>'s direct children only)."""

    def __init__(self, root):
        if root.tag != "robot":
            raise URDFError(f"expected a <robot> element at the top, got <{root.tag}>")
        self.name = root.get("name", "urdf arm")
        self.links = {}
        for le in root.findall("link"):
            if le.get("name") in self.links:
                raise URDFError(f"link {le.get('name')!r} is defined twice")
            self.links[le.get("name")] = le
        self.parent_joint, self.children = {}, {n: [] for n in self.links}
        for je in root.findall("joint"):
            name = je.get("name")
            parent, child = je.find("parent"), je.find("child")
            if parent is None or child is None:
                raise URDFError(f"joint {name!r} needs <parent link> and <child link>")
            p, c = parent.get("link"), child.get("link")
            for role, link in (("parent", p), ("child", c)):
                if link not in self.links:
                    raise URDFError(f"joint {name!r}: its {role} link {link!r} is not defined")
            if c in self.parent_joint:
                raise URDFError(f"link {c!r} has two parent joints: not a tree")
            self.parent_joint[c] = je
            self.children[p].append(je)
        roots = [n for n in self.links if n not in self.parent_joint]
        if len(roots) != 1:
            raise URDFError(f"a URDF tree has one root link; found {roots}")
        self.root = roots[0]

    def chain(self, base, tip):
        """The joints from ``base`` down to ``tip``."""
        for role, link in (("base", base), ("tip", tip)):
            if link not in self.links:
                raise URDFError(f"{role} link {link!r} is not in the URDF; links: "
                                f"{sorted(self.links)}")
        joints, link = [], tip
        while link != base:
            if link not in self.parent_joint:
                raise URDFError(f"tip {tip!r} does not descend from base {base!r}")
            je = self.parent_joint[link]
            joints.append(je)
            link = je.find("parent").get("link")
        return joints[::-1]

    def leaves(self, base):
        out, stack = [], [base]
        while stack:
            link = stack.pop()
            kids = [je.find("child").get("link") for je in self.children[link]]
            out += [] if kids else [link]
            stack += kids
        return out

    def rigid_parts(self, link, chain_joints):
        """(mass, com, inertia) of ``link`` and every link fixed to it, in ``link``'s frame,
        and the moving branches met (joints not on the chain)."""
        parts, skipped = [], []
        stack = [(link, np.eye(3), np.zeros(3))]
        while stack:
            name, R, p = stack.pop()
            m, c, I = _inertial(self.links[name])
            if m > 0:
                parts.append((m, R @ c + p, R @ I @ R.T))
            for je in self.children[name]:
                if je.get("type") == "fixed":
                    Rj, pj = _origin(je, f"joint {je.get('name')!r}")
                    stack.append((je.find("child").get("link"), R @ Rj, R @ pj + p))
                elif je not in chain_joints:
                    skipped.append((je, name))
        return parts, skipped


def _subtree_mass(tree, link):
    total, stack = 0.0, [link]
    while stack:
        name = stack.pop()
        total += _inertial(tree.links[name])[0]
        stack += [je.find("child").get("link") for je in tree.children[name]]
    return total


def from_urdf(source, base: str | None = None, tip: str | None = None, gripper: str = "zyx",
              tool_offset=(0.0, 0.0, 0.0), gravity=(0.0, 0.0, -9.81),
              name: str | None = None) -> ArmModel:
    """An :class:`~robot.model.ArmModel` from a URDF (text, or a path to a file).

    Parameters
    ----------
    source : str or path
        The URDF text (starting with ``<``) or the path of a ``.urdf`` file.
    base, tip : str, optional
        The chain's first and last link (defaults: the root; the only leaf).
    gripper : str
        The axes of the paper's massless gripper attached at p (:data:`GRIPPERS`).
    tool_offset : 3 numbers
        p in the tip frame (the paper's l when perpendicular to the last joint's axis).
    gravity : 3 numbers
        The gravity vector in the base frame (m/s²).
    name : str, optional
        The model's name (default the URDF's ``<robot name>``).

    Returns
    -------
    ArmModel
        The chain from ``base`` to ``tip``; what was left out is listed in
        ``notes``.

    Raises
    ------
    URDFError
        Malformed XML, a missing link, a chain joint that is not revolute, continuous
        or fixed, a tip that does not descend from the base, no arm joint at all.

    Examples
    --------
    The package's arm written as URDF and read back: the same joints, the same p and A:

    >>> import numpy as np
    >>> from robot import kinematics, paper_robot
    >>> from robot.dynamics import mass_matrix
    >>> from robot.paper import THETA0
    >>> arm = paper_robot()
    >>> back = from_urdf(to_urdf(arm, gripper=False))
    >>> back.dof, back.gripper_dof
    (6, 3)
    >>> p = [kinematics.gripper_root(a, THETA0) for a in (back, arm)]
    >>> bool(np.allclose(*p))
    True
    >>> bool(np.allclose(mass_matrix(back, THETA0), mass_matrix(arm, THETA0), rtol=1e-12))
    True
    """
    if gripper not in GRIPPERS:
        raise ValueError(f"gripper must be one of {sorted(GRIPPERS)}, got {gripper!r}")
    text = str(source)
    if not text.lstrip().startswith("<"):
        path = Path(source)
        if not path.is_file():
            raise URDFError(f"source: {str(source)!r} is neither URDF text nor a file")
        text = path.read_text(encoding="utf-8")
    try:
        tree = _Tree(ET.fromstring(text))
    except ET.ParseError as exc:
        raise URDFError(f"source is not well-formed XML: {exc}") from exc
    base = base or tree.root
    if tip is None:
        leaves = tree.leaves(base)
        if len(leaves) != 1:
            raise URDFError(f"the tree below {base!r} has {len(leaves)} leaves "
                            f"({sorted(leaves)}); name the chain's end with tip=...")
        tip = leaves[0]
    chain = tree.chain(base, tip)
    for je in chain:
        kind = je.get("type")
        if kind not in ("revolute", "continuous", "fixed"):
            raise URDFError(f"joint {je.get('name')!r} on the chain from {base!r} to {tip!r} "
                            f"is {kind!r}; only revolute, continuous and fixed joints are "
                            f"supported (the paper's arm is a chain of revolute joints)")
    joints, links, notes = [], [], []
    R_acc, p_acc = np.eye(3), np.zeros(3)       # fixed transforms since the last arm link
    for je in chain:
        what = f"joint {je.get('name')!r}"
        Rj, pj = _origin(je, what)
        R_acc, p_acc = R_acc @ Rj, R_acc @ pj + p_acc
        if je.get("type") == "fixed":
            continue
        axis = _floats(je.find("axis").get("xyz") if je.find("axis") is not None else None,
                       (1, 0, 0), f"{what} axis")
        if not np.linalg.norm(axis) > 0:
            raise URDFError(f"{what}: axis must be non-zero")
        lower, upper = -np.inf, np.inf
        limit = je.find("limit")
        if je.get("type") == "revolute" and limit is not None:
            try:
                lower = float(limit.get("lower", -np.inf))
                upper = float(limit.get("upper", np.inf))
            except ValueError as exc:
                raise URDFError(f"{what}: <limit lower/upper> must be numbers") from exc
            if not lower < upper:
                raise URDFError(f"{what}: <limit> lower {lower} must be below upper {upper}")
        joints.append(Joint(je.get("name"), tuple(map(float, p_acc)), rpy_from_rotation(R_acc),
                            tuple(map(float, axis / np.linalg.norm(axis))), lower, upper))
        child = je.find("child").get("link")
        parts, skipped = tree.rigid_parts(child, chain)
        m, c, I = _lump(parts)
        links.append(Link(child, float(m), tuple(map(float, c)), I))
        for sk, at in skipped:
            sub = sk.find("child").get("link")
            notes.append(f"left out the {sk.get('type')} branch {sk.get('name')!r} → {sub!r} "
                         f"({_subtree_mass(tree, sub):.4g} kg) on {at!r}")
        R_acc, p_acc = np.eye(3), np.zeros(3)
    if not joints:
        raise URDFError(f"the chain from {base!r} to {tip!r} has no revolute or continuous "
                        f"joint")
    offset = _floats(" ".join(map(str, tool_offset)), None, "tool_offset")
    tool = R_acc @ offset + p_acc
    grip = tuple(Joint(f"phi{i + 1}", (0.0, 0.0, 0.0),
                       rpy_from_rotation(R_acc) if i == 0 else (0.0, 0.0, 0.0), axis)
                 for i, axis in enumerate(GRIPPERS[gripper]))
    g = _floats(" ".join(map(str, gravity)), None, "gravity")
    return ArmModel(tuple(joints), tuple(links), tuple(map(float, tool)), grip, (1.0, 0.0, 0.0),
                    tuple(map(float, g)),
                    name=name or tree.name, notes=tuple(notes))
