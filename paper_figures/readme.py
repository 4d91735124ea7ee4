"""The marked blocks of the README and of the pages of ``docs/``, rendered from claims.json.

A block is the text between ``<!-- claims:NAME -->`` and ``<!-- /claims:NAME -->``;
``python -m paper_figures --update-readme`` rewrites every block of every document from
``paper_figures/gallery/claims.json``, and a test checks that each document equals that.
Each block name appears in exactly one document.
"""
from __future__ import annotations

import re
from pathlib import Path

from robot.studies.remedies import REMEDIES
from .claims.registry import from_json

from .report import claims_table


ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
DOCS = ROOT / "docs"
GALLERY_JSON = ROOT / "paper_figures" / "gallery" / "claims.json"

_BLOCK = re.compile(r"(<!-- claims:([a-z0-9_]+) -->\n)(.*?)(<!-- /claims:\2 -->)", re.S)


def _prefix(ms, p):
    return [k for k in ms if k.startswith(p)]


#: the single changes of the remedy study (and the paper's law itself)
_SINGLE_CHANGES = {"the paper's law"} | {r.name for r in REMEDIES}


def _pairs_that_hold(ms):
    """The pairs of changes that make the Fig. 3 claim hold in at least one hold (their rows
    in both holds are shown)."""
    return {m.reading["change"] for k, m in ms.items() if k.startswith("remedy_")
            and m.reading.get("change") not in _SINGLE_CHANGES and "change" in m.reading
            and m.verdict == "holds"}


BLOCKS = {
    "headline": (lambda ms: ["theorem33_corrected", "erratum2_reading_a", "theorem31_constant",
                             "theorem31_feedforward", "theorem32_two_link", "fig2_end_torque",
                             "fig3_continuous", "fig3_torque", "fig3_acceleration",
                             "theorem32_robot"],
                 ("claim", "measured", "reading", "verdict")),
    "beyond": (lambda ms: ["compare_paper_fig3", "compare_joint_space_fig2",
                           "compare_joint_space_fig3", "robust_paper_absolute",
                           "robust_joint_space_absolute", "robust_paper_stopped",
                           "robust_paper_damped_stopped"],
               ("reading", "measured", "verdict")),
    "mr6": (lambda ms: ["mr6_theorem31", "mr6_feedforward"], ("claim", "reading", "measured",
                                                              "verdict")),
    "theorems": (lambda ms: ["theorem33_corrected", "erratum2_reading_a", "erratum2_reading_b",
                             "theorem31_constant", "theorem31_feedforward",
                             "theorem32_two_link", "critical_period", "steady_lag"],
                 ("claim", "measured", "verdict")),
    "figures": (lambda ms: ["fig2_end_torque", "fig2_end_acceleration",
                            "fig2_continuous_prediction", "fig3_continuous", "fig3_torque",
                            "fig3_dense_torque", "fig3_acceleration", "fig3_dense_acceleration",
                            "fig3_grasp", "switch_time", "angle_continuous", "angle_torque",
                            "erratum5_alpha", "theorem32_robot"],
                ("claim", "measured", "reading", "verdict")),
    "mechanism": (lambda ms: [i for run in ("acceleration", "torque") for i in
                              [f"excursions_{run}", f"budget_dead_zone_{run}"]
                              + [f"budget_{t}_{run}" for t in
                                 ("task", "target", "null", "law", "hold")]],
                  ("measured", "reading", "value")),
    "sweep": (lambda ms: _prefix(ms, "fig3_acceleration_T") + _prefix(ms, "fig3_torque_T"),
              ("reading", "value", "verdict")),
    "remedies": (lambda ms: [k for k in _prefix(ms, "remedy_")
                             if ms[k].reading.get("change") in _SINGLE_CHANGES],
                 ("reading", "measured", "verdict")),
    "remedy_pairs_that_hold": (lambda ms: ["remedy_pairs_count"] + [
        k for k in _prefix(ms, "remedy_") if k != "remedy_pairs_count"
        and ms[k].reading.get("change") in _pairs_that_hold(ms)],
                               ("reading", "measured", "verdict")),
    "convergence": (lambda ms: _prefix(ms, "order_"), ("measured", "reading", "value")),
    "reconstructions": (lambda ms: _prefix(ms, "recon_"), ("claim", "reading", "value",
                                                           "verdict")),
    "real_arms": (lambda ms: _prefix(ms, "arm_"), ("claim", "reading", "measured", "value",
                                                    "verdict")),
    "degradation": (lambda ms: _prefix(ms, "degr_"), ("reading", "measured", "value",
                                                      "verdict")),
    "robustness": (lambda ms: _prefix(ms, "robust_"), ("reading", "measured", "value")),
    "comparison": (lambda ms: [k for k in _prefix(ms, "compare_")
                               if not k.startswith("compare_ur5_")],
                   ("claim", "reading", "measured", "verdict")),
    "comparison_ur5": (lambda ms: _prefix(ms, "compare_ur5_"), ("claim", "reading", "measured",
                                                                 "verdict")),
    "robot_extras": (lambda ms: _prefix(ms, "speed_") + _prefix(ms, "long_")
                     + ["density_invariance", "no_gravity_end"], ("measured", "reading", "value")),
}


def render_block(name, measurements) -> str:
    pick, cols = BLOCKS[name]
    return "\n".join(claims_table(measurements, pick(measurements), cols)) + "\n"


def blocks_in(text) -> dict:
    """``{name: body}`` of the marked blocks of a text."""
    return {m.group(2): m.group(3) for m in _BLOCK.finditer(text)}


def documents() -> list[Path]:
    """The README and the pages of ``docs/``: every document with marked blocks."""
    return [README] + sorted(DOCS.glob("*.md"))


def update_readme(json_path=GALLERY_JSON, readme=README, write=True) -> str:
    """Rewrite every marked block of one document from ``json_path``.

    Parameters
    ----------
    json_path : path-like
        The claims registry's values (``claims.json``).
    readme : path-like
        The Markdown document to rewrite (default ``README.md``).
    write : bool
        Write the new text back (only when it changed).

    Returns
    -------
    str
        The document's new text. An unknown block name is an error.
    """
    ms = from_json(json_path)
    text = Path(readme).read_text(encoding="utf-8")

    def repl(m):
        name = m.group(2)
        if name not in BLOCKS:
            raise ValueError(f"{readme}: unknown claims block {name!r}; known: {sorted(BLOCKS)}")
        return m.group(1) + render_block(name, ms) + m.group(4)

    new = _BLOCK.sub(repl, text)
    if write and new != text:
        Path(readme).write_text(new, encoding="utf-8")
    return new


def update_documents(json_path=GALLERY_JSON, write=True) -> dict:
    """Rewrite the marked blocks of the README and of every page of ``docs/``.

    Parameters
    ----------
    json_path : path-like
        The claims registry's values (``claims.json``).
    write : bool
        Write each changed document back.

    Returns
    -------
    dict
        ``{path: new text}`` for every document of :func:`documents`.
    """
    return {path: update_readme(json_path, path, write) for path in documents()}
