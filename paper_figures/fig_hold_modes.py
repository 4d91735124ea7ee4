"""The hold-mode comparison: Q held, θ̈ held and continuous time (with sliding at D = D_s)
against theory.ErrorDynamics, and the sampling-period sweep of the Fig. 3 claim."""
from __future__ import annotations

import numpy as np

from robot.paper import HOLDS

from .style import make_figure

RUNS = (("torque", "-", "sampled, Q held"), ("acceleration", "--", "sampled, θ̈ held"),
        ("continuous", "-.", "continuous, sliding at D = D_s"),
        ("grasp", ":", "Q held, n* frozen inside the grasp radius"))


def plot(data, axes=None):
    import matplotlib.pyplot as plt
    from robot.paper import CLAIM_LEVEL, CLAIM_TIME
    if axes is None:
        _, axes = plt.subplots(3, 1, figsize=(6.4, 9.0))
    runs, ctrl = data.runs, data.controller
    for key, style, label in RUNS[:3]:
        r = runs[key]
        axes[0].semilogy(r.t, r.err, style, label=label)
    axes[0].semilogy(runs["torque"].t, data.prediction, color="k", lw=0.8,
                     label="ErrorDynamics, continuous (4.5)")
    axes[0].axhline(data.steady.at_samples, color="C3", lw=1,
                    label="ErrorDynamics, idealised sampled loop: steady lag")
    axes[0].set(xlabel="t [s]", ylabel="‖p* − p‖ [m]", title="Hold modes: position error")
    axes[0].legend(fontsize=7)
    for key, style, label in RUNS:
        r = runs[key]
        axes[1].plot(r.t, r.d_a, style, label=label)
    axes[1].axhline(CLAIM_LEVEL, color="C3", lw=1, label="0.1 (paper, t > 2.5 s)")
    axes[1].axhline(np.sqrt(2 * ctrl.D_s), color="C2", lw=1, ls="--", label=r"$\sqrt{2 D_s}$")
    axes[1].axvline(CLAIM_TIME, color="0.5", lw=0.8)
    axes[1].set(xlabel="t [s]", ylabel=r"$d_a = \|n^* - n\|$", title="Hold modes: direction error",
                ylim=(0, 0.4))
    axes[1].legend(fontsize=7)
    if data.sweep:
        # points, not a curve: one run per period, and the values are not monotone in T
        for hold, marker in (("torque", "o"), ("acceleration", "s")):
            label = HOLDS[hold]
            pts = [p for p in data.sweep[hold] if p.late_direction is not None]
            ok = [p for p in pts if p.status == "ok"]
            axes[2].plot([p.value for p in ok], [p.late_direction.max for p in ok], marker,
                         ls="none", mfc="none" if hold == "acceleration" else None,
                         label=label)
            for p in pts:
                if p.status != "ok":
                    axes[2].plot(p.value, p.late_direction.max, "x", color="C3")
                    axes[2].annotate(f"{p.status} at {p.t_end:g} s",
                                     (p.value, p.late_direction.max),
                                     fontsize=7)
        axes[2].axhline(CLAIM_LEVEL, color="C3", lw=1, label="0.1 (paper)")
        axes[2].axhline(np.sqrt(2 * ctrl.D_s), color="C2", lw=1, ls="--", label=r"$\sqrt{2 D_s}$")
        axes[2].legend(fontsize=7)
    axes[2].set(xlabel="sampling period T [s]", ylabel=r"max $d_a$ for $t > 2.5$ s",
                title="When does the Fig. 3 claim hold?")
    axes[0].figure.tight_layout()
    return axes[0].figure


def make(data, out_dir):
    return make_figure(plot, data, out_dir, "hold_modes")
