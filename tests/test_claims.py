"""The claims registry: verdicts follow from values, for every rule and every claim; the
report and the README's blocks come from it."""
import math
import re
from dataclasses import replace

import pytest

from paper_figures.claims import CLAIMS, Results, claim_ids
from paper_figures.readme import (BLOCKS, GALLERY_JSON, blocks_in, documents, render_block,
                                  update_readme)
from paper_figures.report import render_report
from paper_figures.claims.registry import (RULES, Claim, Measurement, evaluate, from_json,
                                           to_json, verdict)


@pytest.mark.parametrize("rule, below, above", [
    ("below", "holds", "does not hold"),
    ("at_most", "holds", "does not hold"),
    ("at_least", "does not hold", "holds"),
    ("erratum", "holds as printed", "print corrected"),
])
def test_verdict_flips_across_the_threshold(rule, below, above):
    assert verdict(rule, 0.99, 1.0) == below
    assert verdict(rule, 1.01, 1.0) == above


def test_boundary_values_follow_the_rule_names():
    assert verdict("below", 1.0, 1.0) == "does not hold"
    assert verdict("at_most", 1.0, 1.0) == "holds"
    assert verdict("at_least", 1.0, 1.0) == "holds"
    assert verdict("erratum", 1.0, 1.0) == "holds as printed"


def test_missing_values_are_not_measured_and_new_results_stay_new():
    for rule in RULES:
        assert verdict(rule, None, 1.0) == "not measured"
        assert verdict(rule, math.nan, 1.0) == "not measured"
    assert verdict("new", 123.0) == "new result"
    with pytest.raises(ValueError, match="rule must be one of"):
        verdict("roughly", 1.0, 1.0)
    with pytest.raises(ValueError, match="needs a threshold"):
        Claim("x", "p", "s", "q", lambda r: 1.0, rule="below")


def _fixed(value, detail="monkeypatched"):
    return lambda results: (value, detail)


@pytest.mark.parametrize("claim", [c for c in CLAIMS if c.rule != "new"], ids=lambda c: c.id)
def test_every_claim_flips_when_its_value_crosses_the_threshold(claim):
    """Replace the measure by a value on either side of the threshold: the verdict flips."""
    thr = claim.threshold
    eps = max(abs(thr) * 1e-3, 1e-12)
    lo = replace(claim, measure=_fixed(thr - eps)).evaluate(None)
    hi = replace(claim, measure=_fixed(thr + eps)).evaluate(None)
    assert lo.verdict != hi.verdict
    assert {lo.verdict, hi.verdict} <= {"holds", "does not hold", "holds as printed",
                                        "print corrected"}
    assert lo.margin == pytest.approx(-eps) and hi.margin == pytest.approx(eps)


def test_registry_ids_are_unique_and_measures_are_module_level():
    ids = claim_ids()
    assert len(ids) == len(set(ids))
    import pickle
    for c in CLAIMS:
        pickle.dumps(c.measure)          # a pool can take it


def test_report_verdicts_come_from_the_values(monkeypatch):
    """Flip one measured value: the report's verdict and summary change with it."""
    ms = from_json(GALLERY_JSON)
    m = ms["fig3_continuous"]
    assert m.verdict == "holds"
    text = render_report(ms)
    assert "In continuous time (sliding at D = D_s): holds" in text
    ms["fig3_continuous"] = Measurement.of(
        next(c for c in CLAIMS if c.id == "fig3_continuous"), 0.25, "patched")
    flipped = render_report(ms)
    patched = ms["fig3_continuous"].text
    assert f"In continuous time (sliding at D = D_s): does not hold (max d_a {patched})" in flipped
    row = next(ln for ln in flipped.splitlines() if "patched" in ln)
    assert row.rstrip().endswith("does not hold (margin 0.15) |")


def test_json_round_trip(tmp_path):
    claims = [Claim("a", "p", "s", "q", _fixed(0.1234567890123456789), rule="below",
                    threshold=0.2, fmt=".3f"),
              Claim("b", "p", "s", "q", _fixed(None), rule="at_least", threshold=1.0),
              Claim("c", "p", "s", "q", _fixed(float("inf")), rule="below", threshold=0.1)]
    ms = evaluate(claims, None)
    text = to_json(ms, tmp_path / "c.json")
    assert "Infinity" not in text and '"inf"' in text          # strict JSON
    back = from_json(text)
    assert back == ms
    assert back["a"].value == 0.1234567890123456789 and back["b"].verdict == "not measured"
    assert back["c"].value == float("inf") and back["c"].verdict == "does not hold"


def test_readme_blocks_equal_the_committed_claims():
    """The marked blocks of the README and of docs/ are what --update-readme renders from
    claims.json, and each block kind appears in exactly one document, once."""
    ms = from_json(GALLERY_JSON)
    seen = []
    for path in documents():
        text = path.read_text(encoding="utf-8")
        blocks = blocks_in(text)
        opened = re.findall(r"^<!-- claims:(\w+) -->$", text, flags=re.M)
        assert sorted(opened) == sorted(blocks), f"{path.name}: an unclosed or repeated block"
        seen += list(blocks)
        for name, body in blocks.items():
            assert body == render_block(name, ms), \
                f"{path.name}: block {name} is stale: run --update-readme"
        assert update_readme(readme=path, write=False) == text
    assert sorted(seen) == sorted(BLOCKS), "every block kind appears once in all documents"


def test_gallery_json_holds_every_claim():
    ms = from_json(GALLERY_JSON)
    assert list(ms) == claim_ids()
    assert all(m.verdict != "not measured" for m in ms.values()), \
        [k for k, m in ms.items() if m.verdict == "not measured"]


# --- every other number in the README ------------------------------------------------------

#: inputs, not results: the paper's parameters and the reconstruction's stated choices
INPUTS = {
    "0.05", "0.0018", "3", "2", "4", "10", "2.5", "0.1", "6", "0.5", "1", "3.5", "3.0", "0.8",
    "5.9", "9.81", "300", "0.25", "1000", "100", "20", "40", "1e-8", "1e-10", "1e-12", "1e-13",
    "1e-9", "1e-6", "1e10", "1e3", "0.3", "2l", "2π", "π", "1.0", "0.7", "1.3", "0.001",
    "0.01", "0.02", "0.005", "0.0025", "0.015", "0.025", "0.03", "0.04", "0.6", "1.2",
    "3.2", "3.6", "0.9", "0.0036", "0.0072", "5", "12", "150", "90", "15", "180",
    "24", "32",      # the chain lengths of benchmarks/bench_scaling.py
    "448", "400",    # the GIF's size in pixels (5.6 × 5 in at 80 dpi; asserted by its test)
    "1e-8", "1e-2",  # the spreads that bound the kinds (paper_figures/claims/reproducibility.py)
}
#: section, equation, theorem, figure, erratum and issue numbers, versions, times of a run
STRUCTURAL = re.compile(
    r"(\((\d\.\d+[a-z]?)\)|(Theorems?|Figs?\.|Figures?|Sections?|erratum|errata|issue|"
    r"notebook|Python|≥)\s*[\d.,–and ]+|\d+(\.\d+)?\s*(s wall|minutes?|µs|KB|MB|GiB|cores?|"
    r"-core|lines)|(?<![\d.])\d{4}(?![\d.])|0\d_)")
NUMBER = re.compile(r"(?<![\w.])\d+(?:\.\d+)?(?:e-?\d+)?")


def _prose(text):
    text = re.sub(r"```.*?```", "", text, flags=re.S)
    text = re.sub(r"<!-- claims:(\w+) -->.*?<!-- /claims:\1 -->", "", text, flags=re.S)
    text = re.sub(r"`[^`]*`", "", text)
    text = re.sub(r"!\[[^\]]*\]\([^)]*\)", "", text)
    spans = re.findall(r"<!-- one-off:([^>]*)-->", text)
    assert all(cmd.strip() for cmd in spans), "a one-off span names its command"
    text = re.sub(r"<!-- one-off:[^>]*-->.*?<!-- /one-off -->", "", text, flags=re.S)
    lines = [ln for ln in text.splitlines() if "one-off" not in ln]
    return "\n".join(lines)


def _paragraphs(text):
    text = re.sub(r"```.*?```", "", text, flags=re.S)
    text = re.sub(r"<!-- claims:(\w+) -->.*?<!-- /claims:\1 -->", "", text, flags=re.S)
    text = re.sub(r"<!-- one-off:[^>]*-->.*?<!-- /one-off -->", "", text, flags=re.S)
    # a table's row numbers ("| 7 | smaller slips |") are its own
    text = re.sub(r"^\|\s*\d+\s*\|", "|", text, flags=re.M)
    return re.split(r"\n\s*\n", text)


def _unbacked(paragraph, ms):
    """The result numbers of a paragraph that no claim it cites (a claim id in backticks)
    prints, in its value, its detail or its reading; every result number needs its claim
    cited in its own paragraph."""
    cited = [t for t in re.findall(r"`([^`]+)`", paragraph) if t in ms]
    known = set(INPUTS) | {"0"}
    for i in cited:
        known.update(NUMBER.findall(ms[i].text))
        known.update(NUMBER.findall(ms[i].detail))
        known.update(NUMBER.findall(" ".join(str(v) for v in ms[i].reading.values())))
    prose = STRUCTURAL.sub(" ", _prose(paragraph))
    return sorted({n for n in NUMBER.findall(prose) if n not in known})


@pytest.mark.parametrize("path", documents(), ids=lambda p: p.name)
def test_every_result_number_comes_from_a_claim_its_paragraph_cites(path):
    """Not any claim's number: the claim the paragraph names (`claim_id` in backticks)."""
    ms = from_json(GALLERY_JSON)
    bad = {}
    for para in _paragraphs(path.read_text(encoding="utf-8")):
        unknown = _unbacked(para, ms)
        if unknown:
            bad[para.strip()[:80]] = unknown
    assert not bad, f"{path.name}: numbers whose claim the paragraph does not cite: {bad}"


def test_a_number_from_another_claim_is_not_backed_by_the_cited_one():
    ms = from_json(GALLERY_JSON)
    fig2 = ms["fig2_end_torque"].text.split()[0]
    assert _unbacked(f"Fig. 2 ends within {fig2} m (`fig2_end_torque`).", ms) == []
    assert _unbacked(f"Fig. 2 ends within {fig2} m (`fig3_torque`).", ms) == [fig2]
    assert _unbacked(f"Fig. 2 ends within {fig2} m.", ms) == [fig2]


def test_the_number_check_catches_an_unbacked_number(tmp_path):
    """The check above is not vacuous: a made-up result in prose is found, the same number
    inside a one-off span is not."""
    ms = from_json(GALLERY_JSON)
    known = set(INPUTS) | {n for m in ms.values() for n in NUMBER.findall(m.text + m.detail)}
    made_up = "The arm tracks to 0.0123457 m."
    assert "0.0123457" not in known
    assert "0.0123457" in NUMBER.findall(STRUCTURAL.sub(" ", _prose(made_up)))
    spanned = "<!-- one-off: python x.py -->" + made_up + "<!-- /one-off -->"
    assert "0.0123457" not in NUMBER.findall(STRUCTURAL.sub(" ", _prose(spanned)))


@pytest.mark.slow
def test_committed_claims_are_current(tmp_path):
    """Recompute every group of the registry, the studies of ``--all`` included, and compare
    with the committed claims.json within each claim's own measured reproducibility
    (:func:`paper_figures.claims.reproducibility.compare`): the same claims, each with the
    same verdict, reading and detail (but for its numbers), its value within its tolerance
    (smooth and amplified), near its integer (rounding-level) or only its verdict
    (chaotic). This passes on the pure-Python backend and under other CPUs' BLAS kernels
    too, which the recorded spread covers."""
    from paper_figures.__main__ import main
    from paper_figures.claims.reproducibility import MEANING, compare
    assert main(["--all", "--no-cache", "--no-figures", "--out", str(tmp_path)]) == 0
    new = from_json(tmp_path / "claims.json")
    old = from_json(GALLERY_JSON)
    assert {m.group for m in new.values()} >= {"theory", "robot", "all"}
    problems = compare(old, new)
    assert not problems, "\n".join(problems + [MEANING])


def test_a_value_is_printed_with_the_digits_its_side_of_the_threshold_needs():
    """0.100213 against 0.1 with ".3g" reads "0.1": it must read 0.1002; and in claims.json
    every printed value sits on the same side of its threshold as the value itself."""
    from paper_figures.claims.registry import format_against
    assert format_against(0.100213, ".3g", 0.1) == "0.1002"
    assert format_against(0.0999996, ".4f", 0.1) == "0.0999996"
    assert format_against(0.25, ".3g", 0.1) == "0.25"          # already clear: unchanged
    import math
    for k, m in from_json(GALLERY_JSON).items():
        if m.threshold is None or m.value is None or not math.isfinite(m.value) \
                or m.fmt.endswith("d") or m.value == m.threshold:
            continue
        if m.kind == "rounding-level":
            # printed as a bound: "< b" or "N (to b)", on the value's side of the threshold
            low, high = ((0.0, m.tolerance) if not m.integer else
                         (m.integer - m.tolerance, m.integer + m.tolerance))
            assert (low > m.threshold or high < m.threshold) and \
                (low > m.threshold) == (m.value > m.threshold), (k, m.text, m.threshold)
            continue
        shown = float(m.value_text.lstrip("≈"))
        assert shown != m.threshold and (shown > m.threshold) == (m.value > m.threshold), \
            (k, m.text, m.threshold)


def test_a_stopped_run_is_not_measured_as_a_result():
    """A diverged run's d_a must not count as the claim holding."""
    from types import SimpleNamespace

    import numpy as np
    run = SimpleNamespace(status="diverged", message="joint speed exceeded",
                          t=np.linspace(0, 3, 61), d_a=np.zeros(61), err=np.zeros(61),
                          grasp_time=None)
    results = Results(robot=SimpleNamespace(runs={"torque": run}))
    for cid in ("fig3_torque", "fig2_end_torque"):
        m = next(c for c in CLAIMS if c.id == cid).evaluate(results)
        assert m.verdict == "not measured" and "diverged" in m.detail


def test_the_remedies_table_has_a_row_for_every_single_change_in_both_holds():
    """The README's remedies block: the paper's law and each single change of
    robot.studies.remedies.REMEDIES, once per hold (a change with " + " in its name, such
    as the mid-period feedforward, included), and no pair."""
    from robot.paper import HOLDS
    from robot.studies.remedies import REMEDIES
    ms = from_json(GALLERY_JSON)
    rows = [(ms[i].reading["change"], ms[i].reading["hold"]) for i in BLOCKS["remedies"][0](ms)]
    singles = ["the paper's law"] + [r.name for r in REMEDIES]
    assert sorted(rows) == sorted((c, h) for c in singles for h in HOLDS.values())
    assert any(" + " in c for c, _ in rows)
