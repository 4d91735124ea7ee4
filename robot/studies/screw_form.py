"""An arm in the screw-axis (product-of-exponentials) form of Modern Robotics.

Lynch & Park's library (pip ``modern_robotics``) describes an open chain by

* ``Slist``: the joints' screw axes S_i = (ω_i, −ω_i × q_i) in the space frame at θ = 0;
* ``Mlist``: the home configurations M_{i-1,i} of each link's centre-of-mass frame
  relative to the previous one (M_{0,1} from the base, and a last one to the end
  effector, here the gripper root p);
* ``Glist``: each link's spatial inertia G_i = diag(I_i, m_i 1) in its centre-of-mass
  frame, whose axes are the link frame's.

:func:`screw_form` builds the three from an :class:`~robot.model.ArmModel`; the tests check
Modern Robotics' mass matrix and inverse dynamics on it against :mod:`robot.dynamics` to
1e-9. This is what lets other libraries' laws be called through their own functions on the
package's arms (the study of Theorem 3.1 against Modern Robotics' ``ComputedTorque``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kinematics import forward
from ..model import ArmModel

__all__ = ["ScrewForm", "screw_form"]


@dataclass(frozen=True)
class ScrewForm:
    """``Mlist`` (N + 1 transforms 4×4), ``Glist`` (N spatial inertias 6×6), ``Slist``
    (6×N) and the gravity vector ``g``, as Modern Robotics' functions take them."""

    Mlist: list
    Glist: list
    Slist: np.ndarray
    g: np.ndarray


def _transform(R, p):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def screw_form(model: ArmModel) -> ScrewForm:
    """The arm's (Mlist, Glist, Slist, g) at the home configuration θ = 0.

    Parameters
    ----------
    model : robot.model.ArmModel
        Any serial arm of the package (the gripper, massless, is left out).

    Returns
    -------
    ScrewForm

    Examples
    --------
    Modern Robotics' product of exponentials on the screw form puts the tool where the
    package's own forward kinematics does, at any θ:

    >>> import numpy as np
    >>> import modern_robotics as mr
    >>> from robot import paper_robot
    >>> from robot.kinematics import forward
    >>> model = paper_robot()
    >>> sf = screw_form(model)
    >>> theta = np.array([0.3, -0.2, 0.5, 0.1, -0.4, 0.2])
    >>> T = mr.FKinSpace(np.linalg.multi_dot(sf.Mlist), sf.Slist, theta)
    >>> bool(np.allclose(T[:3, 3], forward(model, theta).p, atol=1e-12))
    True
    """
    if not isinstance(model, ArmModel):
        raise TypeError(f"model must be a robot.model.ArmModel, got {type(model).__name__}")
    home = forward(model, np.zeros(model.dof))
    com_frames, S = [], np.zeros((6, model.dof))
    for i, link in enumerate(model.links):
        R, o = home.R[i], home.o[i]
        com_frames.append(_transform(R, o + R @ np.asarray(link.com, dtype=float)))
        w = home.z[i]
        S[:, i] = np.concatenate([w, -np.cross(w, o)])
    tool = _transform(home.R[-1], home.p)
    frames = [np.eye(4)] + com_frames + [tool]
    Mlist = [np.linalg.solve(a, b) for a, b in zip(frames[:-1], frames[1:])]
    Glist = []
    for link in model.links:
        G = np.zeros((6, 6))
        G[:3, :3] = np.asarray(link.inertia, dtype=float)
        G[3:, 3:] = link.mass * np.eye(3)
        Glist.append(G)
    return ScrewForm(Mlist, Glist, S, np.asarray(model.gravity, dtype=float))
