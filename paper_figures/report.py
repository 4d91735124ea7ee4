"""The reproduction report, rendered from the claims registry (no number or verdict in it
is written by hand: each cell is a :class:`paper_figures.claims.registry.Measurement`)."""
from __future__ import annotations

from robot.paper import HOLDS

__all__ = ["write_report", "render_report", "claims_table", "SECTIONS",
           "reproducibility_section", "KIND_MEANING"]


def _reading(m) -> str:
    return "; ".join(f"{k}: {v}" for k, v in m.reading.items()) or "—"


def _margin(m) -> str:
    if m.margin is None:
        return ""
    return f" (margin {m.margin_text})"


def claims_table(measurements, ids, columns=("claim", "measured", "reading", "verdict")) -> list:
    """Markdown rows for the claims ``ids`` (those present in ``measurements``).

    Parameters
    ----------
    measurements : dict
        ``{claim id: Measurement}``, as read from ``claims.json``.
    ids : sequence of str
        The claims to list, in this order; ids absent from ``measurements`` are
        skipped.
    columns : tuple of str
        Which of ``claim``, ``measured``, ``reading``, ``value``, ``verdict`` to
        show, in order.

    Returns
    -------
    list of str
        The table's Markdown lines: header, rule, one row per claim.
    """
    head = {"claim": "claim (source)", "measured": "measured", "reading": "reading",
            "verdict": "verdict (margin)", "value": "value"}
    lines = ["| " + " | ".join(head[c] for c in columns) + " |",
             "|" + "---|" * len(columns)]
    for i in ids:
        m = measurements.get(i)
        if m is None:
            continue
        cells = {"claim": f"{m.paper} ({m.source})",
                 "measured": f"{m.quantity}: **{m.text}**" + (f"; {m.detail}" if m.detail else ""),
                 "reading": _reading(m), "verdict": m.verdict + _margin(m), "value": m.text}
        lines.append("| " + " | ".join(cells[c].replace("|", "\\|") for c in columns) + " |")
    return lines


def _fig3_summary(ms) -> list:
    parts = []
    for i, name in (("fig3_continuous", "in continuous time (sliding at D = D_s)"),
                    ("fig3_torque", "sampled at T = 0.05 s with Q held"),
                    ("fig3_acceleration", "sampled at T = 0.05 s with θ̈ held"),
                    ("fig3_grasp", "Q held with n* frozen inside the grasp radius")):
        if i in ms:
            parts.append(f"{name}: {ms[i].verdict} (max d_a {ms[i].text})")
    for run, name in HOLDS.items():
        sweep = [m for k, m in ms.items() if k.startswith(f"fig3_{run}_T")
                 and m.verdict != "not measured"]
        if sweep:
            ok = [m.reading["period"] for m in sweep if m.verdict == "holds"]
            parts.append(f"{name}, periods {min(m.reading['period'] for m in sweep):g}–"
                         f"{max(m.reading['period'] for m in sweep):g} s: holds at "
                         + (", ".join(f"{T:g} s" for T in ok) if ok else "none"))
    if not parts:
        return []
    text = "; ".join(parts) + "."
    return ["## The Fig. 3 claim (d_a < 0.1 for t > 2.5 s) under each reading", "",
            text[0].upper() + text[1:], ""]


def _ids(ms, prefix):
    return [k for k in ms if k.startswith(prefix)]


#: (title, a function of the measurements giving the claim ids, columns)
SECTIONS = (
    ("Section 3: the theorems", lambda ms: [
        "theorem33_corrected", "erratum2_reading_a", "erratum2_reading_b", "theorem31_constant",
        "theorem31_feedforward", "theorem32_two_link", "critical_period", "steady_lag"], None),
    ("Figures 2 and 3 at the paper's period", lambda ms: [
        "fig2_end_torque", "fig2_end_acceleration", "fig2_continuous_prediction", "fig3_torque",
        "fig3_dense_torque", "fig3_acceleration", "fig3_dense_acceleration", "fig3_continuous",
        "fig3_grasp", "switch_time", "angle_torque", "angle_acceleration", "angle_continuous",
        "erratum5_alpha", "theorem32_robot"], None),
    ("The Fig. 3 mechanism: ΔD split over the periods in which d_a rises to 0.1",
     lambda ms: [i for run in HOLDS for i in (
         [f"budget_dead_zone_{run}"] + [f"budget_{t}_{run}" for t in
                                        ("target", "task", "null", "law", "hold")]
         + [f"budget_closure_{run}"])], ("claim", "measured", "reading", "value")),
    ("The Fig. 3 claim against the sampling period", lambda ms: _ids(ms, "fig3_torque_T")
     + _ids(ms, "fig3_acceleration_T"), ("measured", "reading", "verdict")),
    ("Joint speeds and the long horizon", lambda ms: _ids(ms, "speed_") + _ids(ms, "long_"),
     ("measured", "reading", "value")),
    ("What would make the Fig. 3 claim hold at T = 0.05 s (`--all`)",
     lambda ms: _ids(ms, "remedy_"), ("measured", "reading", "verdict")),
    ("Convergence in T (`--all`)", lambda ms: _ids(ms, "order_"), ("measured", "reading", "value")),
    ("Other reconstructions (`--all`)", lambda ms: _ids(ms, "recon_"),
     ("claim", "measured", "reading", "verdict")),
    ("What depends on the reconstructed robot", lambda ms: [
        "density_invariance", "no_gravity_end"], None),
)


def render_report(measurements) -> str:
    """The reproduction report (``report.md``) as Markdown, from the registry's measurements.

    Parameters
    ----------
    measurements : dict
        ``{claim id: Measurement}`` (:func:`paper_figures.claims.registry.evaluate` or
        ``claims.json``).

    Returns
    -------
    str
        The report; its verdicts and summary lines follow from the values.
    """
    ms = measurements
    lines = ["# Reproduction report", "",
             "Generated by `python -m paper_figures` from the claims registry "
             "(`paper_figures/claims/`; values in `claims.json`). Each row: what the paper "
             "says and where, what this package measures, the conditions (reading) it "
             "applies to, and the verdict, which follows from the value, the threshold and "
             "the claim's rule (`paper_figures/claims/registry.py`). Rows of `--all` studies "
             "carry their last "
             "computed values. Each value is printed with the digits its measured "
             "reproducibility supports (`paper_figures/gallery/reproducibility.json`): a "
             "rounding-level value as the bound it is below, a chaotic one after ≈ (last "
             "section).", ""]
    lines += _fig3_summary(ms)
    for title, pick, cols in SECTIONS:
        rows = claims_table(ms, pick(ms), cols or ("claim", "measured", "reading", "verdict"))
        if len(rows) > 2:
            lines += [f"## {title}", ""] + rows + [""]
    lines += reproducibility_section(ms)
    return "\n".join(lines)


#: what each kind of value means to a reader on another machine
KIND_MEANING = {
    "smooth": "reproduces to its tolerance on any machine",
    "rounding-level": "rounding and solver error: only its side of the threshold reproduces",
    "amplified": "the run amplifies rounding more than a smooth value would, not without bound; "
                 "its printed digits and its verdict reproduce",
    "chaotic": "a run that lost tracking: only the verdict reproduces, and the first digit "
               "or two",
}


def reproducibility_section(measurements) -> list:
    """The report's last section: how many values are of each kind (measured by
    :mod:`paper_figures.claims.reproducibility`) and which ones are not smooth.

    Parameters
    ----------
    measurements : dict
        ``{claim id: Measurement}``.

    Returns
    -------
    list of str
        Markdown lines (none if no value carries a kind).
    """
    kinds = {}
    for cid, m in measurements.items():
        if m.kind is not None:
            kinds.setdefault(m.kind, []).append(cid)
    if not kinds:
        return []
    lines = ["## How far each value reproduces", "",
             "Measured by recomputing every claim under rounding-level changes (two other "
             "CPUs' BLAS kernels, the pure-Python backend, θ0 moved by 1e-12 rad): "
             "`python -m paper_figures.claims.reproducibility`.", "",
             "| kind | claims | what it means | the claims |", "|---|---|---|---|"]
    for kind in ("smooth", "rounding-level", "amplified", "chaotic"):
        ids = kinds.get(kind, [])
        listed = "all others" if kind == "smooth" else ", ".join(f"`{i}`" for i in ids) or "—"
        lines.append(f"| {kind} | {len(ids)} | {KIND_MEANING[kind]} | {listed} |")
    return lines + [""]


def write_report(path, measurements):
    """Write :func:`render_report` of ``measurements`` to ``path``.

    Parameters
    ----------
    path : str or pathlib.Path
        The file to write (UTF-8).
    measurements : dict
        ``{claim id: Measurement}``.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    path.write_text(render_report(measurements), encoding="utf-8")
    return path


def write_claims(out, theory=None, robot=None, studies=None, fast=False) -> tuple:
    """Evaluate the registry on what was computed (a group left None is not measured),
    keep the committed gallery's values for the others (not after a ``fast`` run, whose
    horizons differ), annotate each with its measured reproducibility and write
    ``claims.json`` and ``report.md`` in ``out``.

    Parameters
    ----------
    out : pathlib.Path
        The folder.
    theory, robot, studies : optional
        The theory data, the :class:`paper_figures.robot_runs.RobotResults` and the
        studies' data.
    fast : bool
        The run used the short horizons.

    Returns
    -------
    (int, int)
        Claims measured now, and kept from the gallery.
    """
    from .claims import CLAIMS, Results, claim_ids
    from .claims.registry import evaluate, from_json, to_json
    from .claims.reproducibility import annotate, environment, load_record
    from .readme import GALLERY_JSON
    groups = {g for g, d in (("theory", theory), ("robot", robot), ("all", studies))
              if d is not None}
    measured = evaluate(CLAIMS, Results(theory, robot, studies), groups)
    previous = {} if fast or not GALLERY_JSON.exists() else from_json(GALLERY_JSON)
    merged = {i: measured.get(i, previous.get(i)) for i in claim_ids()
              if i in measured or i in previous}
    # each value's kind and tolerance, measured (python -m paper_figures.claims.reproducibility)
    merged = annotate(merged, {} if fast else load_record())
    to_json(merged, out / "claims.json", environment=environment())
    write_report(out / "report.md", merged)
    return len(measured), len(merged) - len(measured)
