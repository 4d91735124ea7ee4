"""Long horizon: the null-space speed and the position error of the sampled runs over
40 s — with Q held the self-motion grows until the run diverges; θ̈ held, or Q held with
null-space damping, stays bounded."""
from __future__ import annotations

from .style import make_figure


def plot(data, axes=None):
    import matplotlib.pyplot as plt
    if axes is None:
        _, axes = plt.subplots(2, 1, figsize=(6.4, 6.4), sharex=True)
    for (name, r), style in zip(data.long.items(), ("-", "--", "-.")):
        end = "" if r.ok else f" (stops at {r.t[-1] + r.period:.2f} s: {r.status})"
        axes[0].semilogy(r.t, r.null_speed, style, label=name + end)
        axes[1].semilogy(r.t, r.err, style, label=name)
    axes[0].set(ylabel="‖(I − J⁺J)θ̇‖ [rad/s]",
                title="Long horizon: self-motion of the redundant arm")
    axes[0].legend(fontsize=7)
    axes[1].set(xlabel="t [s]", ylabel="‖p* − p‖ [m]")
    axes[1].legend(fontsize=7)
    return axes[0].figure


def make(data, out_dir):
    if not data.long:
        return []
    return make_figure(plot, data, out_dir, "long_horizon")
