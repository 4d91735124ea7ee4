"""Fig. 3: d_a = ‖n* − n‖ against t, with d_a(0) e^(−λ2 t/2), the 0.1 line and √(2 D_s)."""
from __future__ import annotations

import numpy as np

from .style import make_figure


def plot(data, ax=None):
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots()
    runs, ctrl = data.runs, data.controller
    for hold, style in (("torque", "-"), ("acceleration", "--")):
        r = runs[hold]
        ax.plot(r.t, r.d_a, style, label=f"sampled, hold {'Q' if hold == 'torque' else 'θ̈'}")
    if "continuous" in runs:
        c = runs["continuous"]
        ax.plot(c.t, c.d_a, "-.", label=r"continuous time (sliding at $D = D_s$)")
    r = runs["torque"]
    ax.plot(r.t, r.d_a[0] * np.exp(-ctrl.lam2 * r.t / 2), ":", color="k",
            label=r"$d_a(0)\,e^{-\lambda_2 t/2}$ (law active, continuous)")
    ax.axhline(0.1, color="C3", lw=1, label="0.1 (paper: below for t > 2.5 s)")
    ax.axhline(np.sqrt(2 * ctrl.D_s), color="C2", lw=1, ls="--",
               label=rf"dead zone $\sqrt{{2 D_s}}$ = {np.sqrt(2 * ctrl.D_s):.3f}")
    ax.set(xlabel="t [s]", ylabel=r"$d_a = \|n^* - n\|$", title="Fig. 3: direction error",
           ylim=(0, max(0.5, 1.05 * float(np.max(r.d_a)))))
    ax.legend(fontsize=8)
    return ax.figure


def make(data, out_dir):
    return make_figure(plot, data, out_dir, "fig3_direction_error")
