"""A parameter sweep drawn honestly: finished runs on the curves, the rest marked.

Used by notebook 05 (and any study of :func:`robot.studies.metrics.sweep`). A run that stopped
(diverged, singular, unreachable, …) has no accuracy: its 'last 2 s' are the seconds before
it stopped, so it is drawn as a red × along the top edge of both panels, its status and
time named in the legend. A finished run that never grasped has no time-to-grasp: an open
circle along the top edge of the time-to-grasp panel, named "never grasped". The curves
break at such points rather than join across them; a second sweep drawn on the same axes
stacks its marks below the first one's, and the y-limits leave the band of marks free of
data points.
"""
import weakref

import numpy as np
from matplotlib.ticker import LogLocator, NullFormatter

__all__ = ["plot_sweep"]

#: per axes, how many edge marks each x already carries (a second sweep drawn on the same
#: axes stacks its marks below the first one's instead of on top of them)
_EDGE_COUNT = weakref.WeakKeyDictionary()


def _edge_marks(ax, xs, texts, style):
    """Markers along the top edge of ``ax`` at data x, each named in the legend (labels
    beside the marks would overlap when two marked values are close)."""
    trans = ax.get_xaxis_transform()          # x in data units, y in axes fraction
    counts = _EDGE_COUNT.setdefault(ax, {})
    for x, text in zip(xs, texts):
        k = counts.get(x, 0)
        counts[x] = k + 1
        ax.plot([x], [0.96 - 0.07 * k], transform=trans, clip_on=False, ls="none",
                label=text, **style)


def _headroom(ax):
    """Set the y-limits of ``ax`` so that every data point lies below the band of edge
    marks (a mark at the top edge must never sit on a real run's point)."""
    counts = _EDGE_COUNT.get(ax, {})
    if not counts:
        return
    ys = np.concatenate([np.asarray(ln.get_ydata(), dtype=float) for ln in ax.lines
                         if ln.get_transform() == ax.transData] or [np.array([])])
    ys = ys[np.isfinite(ys)]
    if ax.get_yscale() == "log":
        ys = np.log10(ys[ys > 0])
    if ys.size == 0:
        return
    lowest_mark = 0.96 - 0.07 * (max(counts.values()) - 1)
    top_fraction = lowest_mark - 0.08                # the highest point sits below this
    lo, hi = ys.min(), ys.max()
    span = (hi - lo) or (abs(hi) or 1.0)
    lo -= 0.05 * span
    top = lo + (hi - lo) / top_fraction
    if ax.get_yscale() == "log":
        lo, top = 10.0 ** lo, 10.0 ** top
    ax.set_ylim(lo, top)


def _values(points, attr):
    """x sorted, y with NaN where a point has no value (so that a line breaks there)."""
    pts = sorted(points, key=lambda p: p.value)
    ys = [getattr(p, attr) if p.finished and getattr(p, attr) is not None else np.nan
          for p in pts]
    return [p.value for p in pts], ys


def plot_sweep(points, xlabel, axes, label=None, log=False, logx=False):
    """Time-to-grasp (``axes[0]``) and max ‖p* − p‖ over the last 2 s (``axes[1]``).

    Parameters
    ----------
    points : list of robot.studies.metrics.SweepPoint
    xlabel : str
        The swept parameter with its unit (matplotlib mathtext allowed).
    axes : pair of matplotlib Axes
    label : str, optional
        Legend label of the curves.
    log, logx : bool
        Log scale on the accuracy axis / on both x axes.

    Returns
    -------
    dict
        ``{"finished": [...], "stopped": [...], "never_grasped": [...]}``, the parameter
        values in each group (what was drawn where).
    """
    fin = [p for p in points if p.finished]
    stopped = [p for p in points if not p.finished]
    never = [p for p in fin if p.time_to_grasp is None]
    ax_t, ax_e = axes
    # a point without a value breaks the line: no curve is drawn across a missing run
    line, = ax_t.plot(*_values(points, "time_to_grasp"), "o-", label=label)
    ax_e.plot(*_values(points, "final_error"), "o-", color=line.get_color(), label=label)
    ax_t.set(xlabel=xlabel, ylabel="time-to-grasp [s]")
    ax_e.set(xlabel=xlabel, ylabel=r"max $\|p^* - p\|$, last 2 s [m]")
    if log:
        ax_e.set_yscale("log")
    if logx:
        for ax in axes:
            ax.set_xscale("log")
    for axis in ([ax_e.yaxis] if log else []) + ([a.xaxis for a in axes] if logx else []):
        axis.set_major_locator(LogLocator(base=10, numticks=6))
        axis.set_minor_formatter(NullFormatter())    # no crowded minor labels
    for ax in axes:
        # keep every point's x in view, the marked ones included
        xs = [p.value for p in points]
        if xs and not logx:
            pad = 0.05 * (max(xs) - min(xs) or 1.0)
            ax.set_xlim(min(xs) - pad, max(xs) + pad)
    prefix = f"{label}, " if label else ""
    _edge_marks(ax_t, [p.value for p in never],
                [f"{prefix}{p.value:g}: never grasped" for p in never],
                dict(marker="o", mfc="none", color=line.get_color()))
    for ax in axes:
        _edge_marks(ax, [p.value for p in stopped],
                    [f"{prefix}{p.value:g}: {p.outcome}" for p in stopped],
                    dict(marker="x", color="C3", ms=8, mew=2))
        _headroom(ax)
        if ax.get_legend_handles_labels()[0]:          # a legend only for what is drawn
            ax.legend(fontsize=7)
    return {"finished": [p.value for p in fin], "stopped": [p.value for p in stopped],
            "never_grasped": [p.value for p in never]}
