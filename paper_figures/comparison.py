"""The comparison of ``python -m paper_figures --all``: the paper's law against its
alternatives on the paper's scenario (Q held, T = 0.05 s, 10 s; :mod:`robot.studies.comparison`),
as plain data, the registry's claims on it, a Markdown table and a figure."""
from __future__ import annotations

from functools import partial

import numpy as np

from robot.studies.comparison import compare
from robot.paper import CLAIM_LEVEL

from .style import make_figure

__all__ = ["comparison_study", "as_data", "table", "plot", "make", "write_table"]

#: the measures of the table: key → (column heading, format)
COLUMNS = {
    "steady_error": ("steady ‖p* − p‖, last 2 s [m]", ".4g"),
    "late_d_a": ("max d_a, t > 2.5 s", ".3g"),
    "peak_torque": ("peak ‖Q‖∞ [N·m]", ".4g"),
    "rms_torque": ("RMS torque [N·m]", ".4g"),
    "peak_speed": ("peak ‖θ̇‖∞ [rad/s]", ".3g"),
    "peak_self_motion": ("peak self-motion [rad/s]", ".3g"),
    "grasp_time": ("time-to-grasp [s]", ".3g"),
}


#: the imported arm the comparison also runs on (robot.arms's stated choices)
IMPORTED_ARM = "ur5"


def comparison_study(t_final=10.0, mapper=map, arm=None) -> dict:
    """Run the five laws (:func:`robot.studies.comparison.compare`) and keep plain data.

    Parameters
    ----------
    t_final : float
        The horizon (s).
    mapper : callable
        Runs the calls (as :func:`robot.studies.comparison.compare`'s; default here, in
        order).
    arm : str, optional
        None: the paper's arm and scenario. A key of :data:`robot.arms.ARMS`: that arm from
        its start posture on the paper's circle moved to it (:func:`robot.arms.scaled_circle`).

    Returns
    -------
    dict
        ``{law: {measure: value, "t", "err", "d_a": lists}}`` in the order of
        :data:`robot.studies.alternatives.ALTERNATIVES`; with ``arm``, each row also has the
        circle's ``radius``.
    """
    if arm is None:
        return as_data(compare(t_final=t_final, mapper=mapper))
    from robot.arms import ARMS, START_POSTURES, scaled_circle
    from robot.controller import VelocityAccelerationController
    if arm not in ARMS:
        raise ValueError(f"arm must be None or one of {sorted(ARMS)}, got {arm!r}")
    model, theta0 = ARMS[arm](), START_POSTURES[arm]
    target = scaled_circle(model, theta0)
    ctrl = VelocityAccelerationController(model, target=target)
    data = as_data(compare(ctrl, t_final=t_final, mapper=mapper, theta0=theta0))
    for row in data.values():
        row["radius"] = float(target.radius)
    return data


def as_data(runs) -> dict:
    """Runs of :func:`robot.studies.comparison.compare` as the plain data of the table and figure.

    Parameters
    ----------
    runs : list of robot.studies.comparison.ComparisonRun

    Returns
    -------
    dict
        ``{law: {measure: value, "t", "err", "d_a": lists}}``, in the order of ``runs``.
    """
    out = {}
    for run in runs:
        row = {k: v for k, v in vars(run).items() if k not in ("t", "err", "d_a")}
        row.update(t=run.t.tolist(), err=run.err.tolist(), d_a=run.d_a.tolist())
        out[run.name] = row
    return out


def _cell(row, key):
    if row["status"] != "ok":      # a stopped run has an outcome, not measures
        return "–"
    value = row[key]
    if value is None:
        return "never" if key == "grasp_time" else "–"
    return format(value, COLUMNS[key][1])


def table(data, first="law") -> list:
    """The comparison as Markdown lines, one row per law.

    Parameters
    ----------
    data : dict
        What :func:`comparison_study` returns (rows with a ``label``).
    first : str
        The heading of the first column.

    Returns
    -------
    list of str
    """
    head = [first, "outcome"] + [COLUMNS[k][0] for k in COLUMNS]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for name, row in data.items():
        outcome = "ok" if row["status"] == "ok" else f"{row['status']} at {row['t_end']:g} s"
        lines.append("| " + " | ".join([row["label"], outcome]
                                       + [_cell(row, k) for k in COLUMNS]) + " |")
    return lines


def write_table(data, path, imported=None):
    """Write :func:`table` to ``path`` with a line on the scenario.

    Parameters
    ----------
    data : dict
        What :func:`comparison_study` returns for the paper's arm.
    path : pathlib.Path
        The Markdown file.
    imported : dict, optional
        What it returns for :data:`IMPORTED_ARM`: a second table.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    text = ["# The paper's law against its alternatives", "",
            "The paper's scenario: the reconstructed arm from θ0 at rest, the circle, "
            "T = 0.05 s with Q held, 10 s; every law tuned to the poles of (4.5) and (4.9) "
            "for the gripper (robot/alternatives.py).", ""] + table(data)
    if imported:
        text += ["", f"## On {IMPORTED_ARM.upper()} (robot.arms.{IMPORTED_ARM}())", "",
                 "The same laws from the arm's start posture on the paper's circle moved to "
                 "it (robot.arms.scaled_circle).", ""] + table(imported)
    path.write_text("\n".join(text) + "\n", encoding="utf-8")
    return path


def plot(data, axes=None, title="The paper's law and its alternatives (Q held, T = 0.05 s)",
         bound=0.1):
    """‖p* − p‖ (log scale) and d_a against t, one curve per law; a run that stopped ends
    with a cross and says so in the legend.

    Parameters
    ----------
    data : dict
        What :func:`comparison_study` returns.
    axes : pair of matplotlib Axes, optional
        Where to draw (default a new figure).
    title : str
        The upper panel's title.
    bound : float
        The package's Fig. 2 bound on ‖p* − p‖ (m), drawn as a line.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    if axes is None:
        _, axes = plt.subplots(2, 1, figsize=(6.4, 6.4), sharex=True)
    for name, style in zip(data, ("-", "--", "-.", ":", (0, (5, 1, 1, 1)))):
        row = data[name]
        t, err, d_a = (np.asarray(row[k]) for k in ("t", "err", "d_a"))
        end = "" if row["status"] == "ok" else f" ({row['status']} at {row['t_end']:g} s)"
        line, = axes[0].semilogy(t, err, linestyle=style, label=row["label"] + end)
        axes[1].plot(t, d_a, linestyle=style, color=line.get_color())
        if row["status"] != "ok":
            axes[0].plot(t[-1], err[-1], "x", color=line.get_color(), markersize=8)
    axes[1].axhline(CLAIM_LEVEL, color="k", linewidth=0.8)
    axes[1].axvline(2.5, color="k", linewidth=0.8, linestyle=":")
    axes[0].axhline(bound, color="k", linewidth=0.8)
    axes[0].set(ylabel="‖p* − p‖ [m]", title=title)
    axes[0].legend(fontsize=7)
    axes[1].set(xlabel="t [s]", ylabel="d_a = ‖n* − n‖", ylim=(0, 1.0))
    return axes[0].figure


def make(data, out_dir, name="comparison"):
    """Draw :func:`plot` into ``out_dir`` as ``name``.png and .pdf.

    Parameters
    ----------
    data : dict
        What :func:`comparison_study` returns (with ``radius`` in its rows: an imported
        arm, whose bound of Fig. 2 is 2.5 % of its circle's radius).
    out_dir : pathlib.Path
        The output folder.
    name : str
        The file name without extension.

    Returns
    -------
    list of pathlib.Path
    """
    radius = next(iter(data.values())).get("radius")
    if radius is None:
        return make_figure(plot, data, out_dir, name)
    title = f"The same laws on {IMPORTED_ARM.upper()} (Q held, T = 0.05 s)"
    return make_figure(partial(plot, title=title, bound=0.025 * radius), data, out_dir, name)
