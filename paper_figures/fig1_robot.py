"""Fig. 1: the reconstructed robot at θ0 with the target circle, p and n marked.

The paper's Figure 1 (a drawing of its robot) is lost; this is the reconstruction of
:func:`robot.model.paper_robot`, not a copy.
"""
from __future__ import annotations

import numpy as np

from robot import kinematics as k
from robot.model import paper_robot
from robot.paper import PHI0, THETA0

from .style import paper_style, save


def compute(theta=THETA0, phi=PHI0, model=None):
    model = model or paper_robot()
    f = k.forward(model, theta)
    n, _, _ = k.pointing(model, theta, phi, f)
    t = np.linspace(0, 4, 200)
    circle = np.column_stack([4 * np.sin(np.pi * t / 2), 4 * np.cos(np.pi * t / 2),
                              np.full_like(t, 4.0)])
    chain = np.vstack([np.zeros(3), f.o, f.p])
    drawn = np.vstack([chain, f.p + n, circle])
    # the axes' box: everything drawn, with a margin (the arm at θ0 reaches x = 5.5 m,
    # beyond the circle, so fixed limits of the circle's size would cut it off)
    lo, hi = drawn.min(axis=0) - 0.4, drawn.max(axis=0) + 0.4
    lo[2] = min(lo[2], 0.0)
    return {"chain": chain, "p": f.p, "n": n, "circle": circle, "axes": f.z, "origins": f.o,
            "limits": np.column_stack([lo, hi])}


def plot(data, ax=None):
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MultipleLocator
    if ax is None:
        fig = plt.figure(figsize=(6, 5.5))
        ax = fig.add_subplot(projection="3d")
    c = data["chain"]
    ax.plot(c[:, 0], c[:, 1], c[:, 2], "o-", color="0.3", lw=3, ms=4, label="arm at θ0")
    o, z = data["origins"], data["axes"]
    ax.quiver(o[:, 0], o[:, 1], o[:, 2], z[:, 0], z[:, 1], z[:, 2], length=0.6,
              color="C1", lw=1, label="joint axes")
    p, n = data["p"], data["n"]
    ax.quiver(*p, *n, length=1.0, color="C3", lw=2, label="n (gripper direction)")
    ax.scatter(*p, color="C3", s=30)
    ax.text(*(p + [0.1, 0.1, 0.2]), "p")
    circ = data["circle"]
    ax.plot(circ[:, 0], circ[:, 1], circ[:, 2], "C0--", label="target circle (radius 4, z = 4)")
    ax.scatter(*circ[0], color="C0", s=30)
    ax.text(*(circ[0] + [0.1, 0.1, 0.2]), "p*(0)")
    lim = data["limits"]
    ax.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]", xlim=lim[0], ylim=lim[1],
           zlim=lim[2], title="Fig. 1 (reconstruction): the robot at θ0")
    ax.set_box_aspect(lim[:, 1] - lim[:, 0])        # metres look the same on every axis
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MultipleLocator(2.0))  # a tick every 2 m: no crowded labels
    ax.view_init(elev=12, azim=-65)
    ax.legend(fontsize=7, loc="upper left")
    return ax.figure


def make(out_dir):
    import matplotlib.pyplot as plt
    with paper_style():
        fig = plot(compute())
        save(fig, out_dir, "fig1_robot")
        plt.close(fig)
