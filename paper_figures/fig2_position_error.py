"""Fig. 2: ‖p* − p‖ against t, with the continuous-time prediction of (4.5) and the idealised
sampled loop's steady error."""
from __future__ import annotations

from .style import make_figure


def plot(data, ax=None):
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots()
    runs = data.runs
    for hold, style in (("torque", "-"), ("acceleration", "--")):
        r = runs[hold]
        ax.semilogy(r.t, r.err, style, label=f"sampled, hold {'Q' if hold == 'torque' else 'θ̈'}")
    t = runs["torque"].t
    ax.semilogy(t, data.prediction, ":", color="k", label="continuous time, (4.5)")
    ax.axhline(data.steady.at_samples, color="C3", lw=1,
               label=f"idealised sampled loop, steady {data.steady.at_samples:.3f}")
    ax.set(xlabel="t [s]", ylabel="‖p* − p‖ [m]", title="Fig. 2: position error")
    ax.legend(fontsize=8)
    return ax.figure


def make(data, out_dir):
    return make_figure(plot, data, out_dir, "fig2_position_error")
