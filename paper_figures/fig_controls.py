"""What the paper computed but did not show: Q(t), φ̇(t), the joint speeds and the
null-space speed, for the paper's scenario with Q held."""
from __future__ import annotations

import numpy as np

from robot.paper import HOLDS

from .style import make_figure


def plot(data, axes=None):
    import matplotlib.pyplot as plt
    if axes is None:
        _, axes = plt.subplots(3, 1, figsize=(6.4, 8.0), sharex=True)
    r = data.runs["torque"]
    for i in range(r.Q.shape[1]):
        axes[0].step(r.t, r.Q[:, i] / 1e3, where="post", label=f"Q{i + 1}")
    axes[0].set(ylabel="Q [kN·m]", title="Torques and gripper rates (held over each period)")
    axes[0].legend(fontsize=7, ncol=3)
    for j in range(r.dphi.shape[1]):
        axes[1].step(r.t, r.dphi[:, j], where="post", label=f"φ̇{j + 1}")
    axes[1].plot(r.t, np.where(r.active, np.nan, 0.0), "k|", ms=8, label="dead zone (φ̇ = 0)")
    axes[1].set(ylabel="φ̇ [rad/s]")
    axes[1].legend(fontsize=7, ncol=4)
    for hold, style in (("torque", "-"), ("acceleration", "--")):
        rr = data.runs[hold]
        tag = HOLDS[hold]
        axes[2].plot(rr.t, np.linalg.norm(rr.dtheta, axis=1), style, color="C0",
                     label=f"‖θ̇‖, {tag}")
        axes[2].plot(rr.t, rr.null_speed, style, color="C1", label=f"‖(I − J⁺J)θ̇‖, {tag}")
    axes[2].set(xlabel="t [s]", ylabel="joint speed [rad/s]")
    axes[2].legend(fontsize=7, ncol=2)
    return axes[0].figure


def make(data, out_dir):
    return make_figure(plot, data, out_dir, "controls_and_joint_speeds")
