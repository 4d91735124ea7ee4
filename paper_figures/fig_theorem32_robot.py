"""Theorem 3.2 on the robot: the law (4.4) without p̈* never catches p*(t) = p(θ̃(t) + Δ);
the full law catches the same target."""
from __future__ import annotations

from .style import make_figure


def plot(data, ax=None):
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots()
    demo = data.theorem32
    cx, cf = demo.counterexample, demo.confirmation
    ax.plot(cx.t, cx.separation, label="law without p̈*: ‖p* − p‖ (augmented ODE)")
    ax.plot(cf.without_feedforward_perturbed.t, cf.without_feedforward_perturbed.error_norm,
            "--", label="law without p̈*, initial state perturbed by 1e-3 (Radau)")
    ax.plot(cf.with_feedforward.t, cf.with_feedforward.error_norm, "-.",
            label="law with p̈* (Theorem 3.3), same target (Radau)")
    ax.axhline(demo.bound, color="k", lw=0.8, ls=":", label=f"2l = {demo.bound:g} m")
    ax.set(xlabel="t [s]", ylabel="‖p* − p‖ [m]", ylim=(0, 1.25 * demo.bound),
           title="Theorem 3.2 on the robot, Δ = (0, …, 0, π)")
    ax.legend(fontsize=7)
    return ax.figure


def make(data, out_dir):
    return make_figure(plot, data, out_dir, "theorem32_robot")
