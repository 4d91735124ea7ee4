"""Each claim's measured reproducibility (paper_figures/claims/reproducibility.py): the kinds
on values whose kind is known by hand, the comparisons the snapshot test and the lessons
make, the digits a value is printed with, and the committed record."""
import json
import math
from dataclasses import replace

import numpy as np
import pytest

from paper_figures.claims.reproducibility import (FLOOR, KINDS, RECORD, ROUNDING_ROOM, annotate,
                                                  classify, compare, disagreement,
                                                  first_differing_digit, load_record,
                                                  number_digits, round_numbers, skeleton)
from paper_figures.readme import GALLERY_JSON
from paper_figures.claims.registry import (Claim, environment_of, from_json, shorten,
                           significant_digits, supported_digits, to_json)


def _m(value, kind=None, spread=None, tolerance=None, integer=None, rule="below",
       threshold=0.1, fmt=".3g", detail=""):
    c = Claim("c", "p", "s", "q", lambda r: (value, detail), rule=rule, threshold=threshold,
              fmt=fmt)
    return replace(c.evaluate(None), kind=kind, spread=spread, tolerance=tolerance,
                   integer=integer)


# --- kinds, on values whose kind is known by hand ------------------------------------------

def test_a_value_that_moves_by_rounding_alone_is_smooth_with_the_floor_tolerance():
    r = classify(0.0278, [0.0278 * (1 + 3e-13), 0.0278 * (1 - 1e-12), 0.0278])
    assert r["kind"] == "smooth" and r["tolerance"] == FLOOR
    assert r["spread"] == pytest.approx(1e-12, rel=1e-3)


def test_a_smooth_value_above_the_floor_gets_ten_times_its_spread():
    r = classify(0.2, [0.2 * (1 + 5e-9)])
    assert r["kind"] == "smooth" and r["tolerance"] == pytest.approx(5e-8, rel=1e-6)


def test_a_spread_past_the_smooth_limit_is_switching_amplified_and_past_one_percent_chaotic():
    assert classify(0.2230194, [0.2230193])["kind"] == "amplified"
    assert classify(379.4, [381.2])["kind"] == "amplified"       # 4.7e-3
    r = classify(332.7, [404.5, 423.0])
    assert r["kind"] == "chaotic" and r["spread"] == pytest.approx(90.3 / 332.7, rel=1e-9)


def test_the_boundaries_between_kinds_flip_with_the_spread():
    """The perturbation that flips each kind: the same reference, one run moved further."""
    ref = 0.5
    assert classify(ref, [ref * (1 + 0.9e-8)])["kind"] == "smooth"
    assert classify(ref, [ref * (1 + 1.1e-8)])["kind"] == "amplified"
    assert classify(ref, [ref * (1 + 0.99e-2)])["kind"] == "amplified"
    assert classify(ref, [ref * (1 + 1.01e-2)])["kind"] == "chaotic"


def test_a_residual_at_rounding_level_is_printed_below_the_next_power_of_ten():
    r = classify(2.2537860e-11, [2.2537527e-11, 2.4e-11])
    assert r["kind"] == "rounding-level" and r["integer"] == 0.0
    assert r["tolerance"] == pytest.approx(1e-10)
    assert classify(1e-11, [1e-11 * (1 - 1e-3)])["tolerance"] == pytest.approx(1e-10)
    # an exact zero beside rounding noise is still noise
    assert classify(0.0, [1.3e-13])["kind"] == "rounding-level"


def test_a_ratio_at_one_up_to_the_solve_is_rounding_level_at_one():
    r = classify(0.9999999999918379, [0.9999999999918, 0.999999999995])
    assert r["kind"] == "rounding-level" and r["integer"] == 1.0
    assert r["tolerance"] == pytest.approx(1e-11)


def test_a_value_that_leaves_the_integer_in_one_run_is_not_rounding_level():
    assert classify(1e-12, [0.3])["kind"] == "chaotic"
    assert classify(1.0, [1.0, 1.0])["kind"] == "smooth"       # an exact 1 is no rounding
    assert classify(23.0, [23.0])["kind"] == "smooth"          # counts that agree


def test_infinite_and_missing_values_reproduce_only_if_every_run_agrees():
    assert classify(math.inf, [math.inf])["kind"] == "smooth"
    assert classify(math.inf, [12.0])["kind"] == "chaotic"
    assert classify(None, [None])["kind"] == "smooth"


# --- comparing with the registry -----------------------------------------------------------

def test_a_smooth_value_is_compared_within_its_tolerance():
    m = _m(0.266929017, kind="smooth", spread=7e-9, tolerance=7e-8)
    assert disagreement(m, 0.266929017 * (1 + 6e-8)) is None
    why = disagreement(m, 0.266929017 * (1 + 2e-7))
    assert why and "significant digit 8" in why and "7e-08" in why   # 26692901|7 vs 26692907|0


def test_a_value_without_a_measured_reproducibility_is_compared_within_the_floor():
    m = _m(0.2669, kind=None)
    assert disagreement(m, 0.2669 * (1 + 0.5e-9)) is None
    assert "not measured yet" in disagreement(m, 0.2669 * (1 + 2e-9))


def test_a_chaotic_value_is_compared_by_its_verdict_alone():
    m = _m(333.0, kind="chaotic", spread=0.27, tolerance=2.7, threshold=1.0, rule="at_least")
    assert disagreement(m, 423.0) is None
    assert "verdict" in disagreement(m, 0.5)


def test_a_rounding_level_value_stays_near_its_integer():
    m = _m(2.25e-11, kind="rounding-level", spread=2.3e-11, tolerance=1e-10, integer=0.0,
           rule="at_most", threshold=1e-6)
    assert disagreement(m, 3e-11) is None
    assert disagreement(m, 0.9 * ROUNDING_ROOM * 1e-10) is None
    assert "no longer within" in disagreement(m, 2 * ROUNDING_ROOM * 1e-10)


def test_a_changed_verdict_always_disagrees():
    m = _m(0.0278, kind="smooth", spread=1e-12, tolerance=1e-9)
    assert "verdict" in disagreement(m, 0.0278, verdict="does not hold")


def test_compare_ignores_the_numbers_of_a_detail_but_not_its_words():
    old = {"c": _m(0.05, kind="smooth", spread=0.0, tolerance=1e-9,
                   detail="late error 10.56 m against 0.02784 m")}
    moved = {"c": replace(old["c"], detail="late error 11.26 m against 0.02784 m")}
    reworded = {"c": replace(old["c"], detail="late error 10.56 m against 0.02784 s")}
    assert compare(old, moved) == []
    assert compare(old, reworded) and "detail" in compare(old, reworded)[0]
    assert compare(old, {}) and "missing ['c']" in compare(old, {})[0]


def test_first_differing_digit():
    assert first_differing_digit(0.2230194, 0.2230193) == 7
    assert first_differing_digit(1.0, 2.0) == 1
    assert first_differing_digit(0.5, 0.5) == 17


# --- digits --------------------------------------------------------------------------------

def test_the_digits_a_spread_supports():
    assert [supported_digits(s) for s in (0.27, 0.068, 4.7e-3, 3.2e-7, 0.0)] == [1, 2, 3, 7, 17]
    assert [significant_digits(t) for t in ("0.0278", "1.0e-08", "868", "11.33", "380", "0.10")] \
        == [3, 2, 3, 4, 2, 2]
    assert shorten("0.02784309", 4) == "0.02784" and shorten("4.33e+03", 2) == "4.3e+03"


def test_values_print_with_the_digits_their_kind_allows():
    assert _m(2.25e-11, kind="rounding-level", tolerance=1e-10, integer=0.0, rule="at_most",
              threshold=1e-8).text == "< 1e-10"
    one = _m(0.99999999999, kind="rounding-level", tolerance=1e-10, integer=1.0,
             rule="at_least", threshold=0.99999999, fmt=".12f")
    assert one.text == "1 (to 1e-10)" and one.margin_text == "1e-08"
    chaotic = _m(332.676407, kind="chaotic", spread=0.27, tolerance=2.7, rule="new",
                 threshold=None, fmt=".4g")
    assert chaotic.text == "≈300"
    assert _m(11.33, kind="chaotic", spread=0.068, rule="new", threshold=None,
              fmt=".4g").text == "≈11"
    assert _m(0.184474, kind="smooth", spread=1e-12, fmt=".3g").text == "0.184"


def test_shortening_never_moves_a_value_onto_or_across_its_threshold():
    # 0.1004 with a spread that leaves one digit would read "0.1", on the bound
    m = _m(0.1004, kind="amplified", spread=0.3e-1, fmt=".4f", threshold=0.1)
    assert float(m.text) > 0.1


def test_detail_numbers_are_cut_to_their_own_spread():
    ref = "late error 11.33 m against 0.02784 m nominal; 23 of 23"
    runs = ["late error 9.26 m against 0.02784 m nominal; 23 of 23",
            "late error 12.09 m against 0.02784 m nominal; 23 of 23"]
    digits = number_digits(ref, runs)
    assert digits == [1, None, None, None]
    assert round_numbers(ref, digits) == "late error 10 m against 0.02784 m nominal; 23 of 23"
    assert number_digits(ref, ["late error 9.26 m, lost"]) is None        # other words
    assert round_numbers(ref, None) == ref
    assert skeleton("from −1.000 to 6.819 m at 0 s") == "from # to # m at # s"


def test_annotate_never_prints_a_bound_the_value_exceeds():
    record = {"c": {"kind": "rounding-level", "spread": 2e-13, "tolerance": 1e-12,
                    "integer": 0.0, "detail_digits": None}}
    fresh = {"c": _m(4.1e-12, rule="at_most", threshold=1e-8)}
    assert annotate(fresh, record)["c"].text == "< 1e-11"
    assert annotate({"c": _m(4e-13, rule="at_most", threshold=1e-8)}, record)["c"].text \
        == "< 1e-12"


def test_the_environment_travels_with_claims_json(tmp_path):
    ms = {"c": _m(0.05)}
    to_json(ms, tmp_path / "c.json", environment={"numpy": "2.4.6"})
    assert environment_of(tmp_path / "c.json") == {"numpy": "2.4.6"}
    assert from_json(tmp_path / "c.json") == ms


# --- the committed record ------------------------------------------------------------------

def test_every_committed_claim_carries_its_measured_kind():
    ms = from_json(GALLERY_JSON)
    record = load_record()
    assert set(record) == set(ms)
    for cid, m in ms.items():
        assert m.kind in KINDS, cid
        assert m.kind == record[cid]["kind"], cid
        assert m.tolerance is not None and m.tolerance > 0 or m.kind == "rounding-level", cid


def test_the_recorded_kinds_follow_from_the_recorded_values():
    """The kind is measured: classifying the record's values again gives the same kind."""
    doc = json.loads(RECORD.read_text(encoding="utf-8"))
    assert len(doc["variants"]) >= 4
    for cid, r in doc["claims"].items():
        values = [float(v) if v in ("inf", "-inf") else v for v in r["values"].values()]
        again = classify(values[0], values[1:])
        kind = "chaotic" if not r["verdicts_agree"] else again["kind"]
        assert kind == r["kind"], cid
        assert r["verdicts_agree"], f"{cid}: a verdict differs between the runs"


def test_the_environment_that_made_the_gallery_is_on_record():
    env = environment_of(GALLERY_JSON)
    for key in ("python", "numpy", "scipy", "sympy", "symengine", "blas", "cpu", "backend",
                "integrator", "law"):
        assert env.get(key), key


def test_no_committed_value_prints_more_digits_than_its_spread_supports():
    for cid, m in from_json(GALLERY_JSON).items():
        if m.kind == "rounding-level" or m.fmt.endswith("d") or m.value is None \
                or not math.isfinite(m.value) or not m.spread:
            continue
        shown = m.value_text.lstrip("≈")
        allowed = supported_digits(m.spread)
        if significant_digits(shown) > allowed:
            # only where fewer digits would put the printed value on or across the bound
            fewer = shorten(shown, allowed)
            assert m.threshold is not None and \
                (float(fewer) == m.threshold
                 or (float(fewer) > m.threshold) != (m.value > m.threshold)), (cid, shown)


@pytest.mark.slow
@pytest.mark.parametrize("variant", ["coretype_prescott", "generated"])
def test_the_paper_s_claims_reproduce_under_another_rounding(variant, tmp_path):
    """The theory and robot groups (every claim of the paper; what the lessons compare
    with) recomputed in a fresh process under another CPU's BLAS kernel and under the
    pure-Python backend reproduce the committed claims.json within each claim's recorded
    reproducibility (the ``--all`` studies are compared on this machine's default by
    tests/test_claims.py::test_committed_claims_are_current)."""
    import os
    import subprocess
    import sys

    from paper_figures.claims.reproducibility import MEANING, VARIANTS
    env_extra, _ = VARIANTS[variant]
    env = {**os.environ, **env_extra, "MPLBACKEND": "Agg"}
    done = subprocess.run([sys.executable, "-m", "paper_figures", "--only", "robot", "--only",
                           "theory", "--no-cache", "--no-figures", "--out", str(tmp_path)], env=env,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    fresh = from_json(tmp_path / "claims.json")
    old = from_json(GALLERY_JSON)
    measured_now = {k: m for k, m in fresh.items() if m.group in ("theory", "robot")}
    assert set(measured_now) == {k for k, m in old.items() if m.group in ("theory", "robot")}
    problems = compare({k: old[k] for k in measured_now}, measured_now)
    assert not problems, "\n".join(problems + [MEANING])
    if variant.startswith("coretype"):
        assert environment_of(tmp_path / "claims.json")["OPENBLAS_CORETYPE"] == \
            env_extra["OPENBLAS_CORETYPE"]


@pytest.mark.slow
def test_the_amplified_sweep_values_are_not_dead_zone_switches():
    """What the docs say of the amplified kind, measured: in the Fig. 3 sweep's run at
    T = 0.04 s with θ̈ held (an amplified claim) the LLVM and pure-Python backends take the
    same dead-zone decision at every sample, while their d_a differ by more than a smooth
    value's 1e-8 and the difference jumps at a sample at which d_a rises within one period."""
    from robot.backends import llvm_available
    if not llvm_available():
        pytest.skip("needs the LLVM backend beside the pure-Python one")
    from robot.controller import VelocityAccelerationController
    from robot.model import paper_robot
    from robot.simulate import simulate
    runs = [simulate(VelocityAccelerationController(paper_robot(), backend=b), 10.0,
                     period=0.04, hold="acceleration") for b in ("llvm", "generated")]
    assert all(r.ok for r in runs)
    assert np.array_equal(runs[0].active, runs[1].active)
    rel = np.abs(runs[0].d_a - runs[1].d_a) / runs[0].d_a
    assert rel.max() > 1e-8
    # the largest growth of the difference in one period (from above rounding's 1e-12)
    growth = rel[1:] / np.maximum(rel[:-1], 1e-300) * (rel[:-1] > 1e-12)
    k = int(np.argmax(growth)) + 1
    assert rel[k] > 100 * rel[k - 1]
    assert runs[0].d_a[k] > 1.3 * runs[0].d_a[k - 1] and runs[0].active[k - 1]


# --- the edges, worked out by hand ---------------------------------------------------------

def test_rounding_level_near_a_large_integer_and_just_outside_it_near_one():
    r = classify(1000.0005, [1000.0004])        # 5e-7 of 1000: within 1e-6 relative
    assert r["kind"] == "rounding-level" and r["integer"] == 1000.0
    assert r["tolerance"] == pytest.approx(1e-3)
    assert classify(1 - 1.2e-6, [1 - 1.3e-6])["kind"] != "rounding-level"   # 1.2e-6 > 1e-6
    assert classify(1 - 0.9e-6, [1 - 0.8e-6])["kind"] == "rounding-level"


def test_a_zero_reference_and_noise_that_is_an_exact_power_of_ten():
    r = classify(0.0, [1e-12])                   # the noise is the bound: one decade up
    assert r["kind"] == "rounding-level" and r["tolerance"] == pytest.approx(1e-11)
    assert r["integer"] == 0.0 and str(r["integer"]) == "0.0"
    r = classify(0.0, [0.5])                     # a zero reference: the spread is absolute
    assert r["kind"] == "chaotic" and r["spread"] == 0.5
    r = classify(-2.0, [-2.0 * (1 + 3e-9)])      # negative values: |reference| scales
    assert r["kind"] == "smooth" and r["spread"] == pytest.approx(3e-9, rel=1e-6)


def test_missing_values_that_disagree_are_chaotic():
    assert classify(None, [0.3])["kind"] == "chaotic"
    assert classify(0.3, [None])["kind"] == "chaotic"
    assert classify(math.inf, [math.inf, math.inf])["tolerance"] == FLOOR


def test_number_digits_by_hand():
    assert number_digits("a 0 b 2.5", ["a 0.001 b 2.5"]) == [1, None]      # from 0: one digit
    assert number_digits("x 100", ["x 101", "x 99.5"]) == [2]              # 1e-2 relative
    assert number_digits("x 100", ["x 100.001"]) == [5]                    # 1e-5 relative
    assert number_digits("x 1 y", ["x 1 y", "x 1 z"]) is None              # one text differs
    assert number_digits("x 1 y", []) == [None]


def test_first_differing_digit_to_the_last():
    assert first_differing_digit(1.0, 1.0 + 2.3e-16) == 17
    assert first_differing_digit(1.0, 1.0 + 2e-15) == 16
    assert first_differing_digit(1.23, 1.24) == 3


def test_disagreement_with_missing_and_infinite_values():
    stopped = _m(math.inf, kind="smooth", spread=0.0, tolerance=1e-9, threshold=0.1)
    assert disagreement(stopped, math.inf) is None
    assert "verdict" in disagreement(stopped, 0.05)
    unmeasured = _m(None, kind="smooth", spread=0.0, tolerance=1e-9)
    assert disagreement(unmeasured, None) is None
    new = _m(12.0, kind="smooth", spread=0.0, tolerance=1e-9, rule="new", threshold=None)
    assert "12.0" in disagreement(new, math.inf)
    zero = _m(0.0, kind="smooth", spread=0.0, tolerance=1e-9, rule="new", threshold=None)
    assert disagreement(zero, 0.0) is None and disagreement(zero, 1e-3) is not None
    ratio = _m(0.99999999999, kind="rounding-level", spread=1e-11, tolerance=1e-10,
               integer=1.0, rule="at_least", threshold=0.9)
    assert disagreement(ratio, 1 - 5e-9) is None                  # within 100 × 1e-10 of 1
    assert "no longer within 1e-08 of 1" in disagreement(ratio, 1 - 2e-8)
    negative = _m(-1.1472, kind="smooth", spread=1e-10, tolerance=1e-9, rule="new",
                  threshold=None)
    assert disagreement(negative, -1.1472 * (1 + 5e-10)) is None
    assert "differ from significant digit 10" in disagreement(negative, -1.1472 * (1 + 5e-9))


def test_annotate_leaves_what_the_record_does_not_hold_and_keeps_a_bound_above_the_value():
    record = {"c": {"kind": "rounding-level", "spread": 2e-13, "tolerance": 1e-12,
                    "integer": 1.0, "detail_digits": None}}
    near_one = _m(1 - 3e-11, rule="at_least", threshold=0.9)
    assert annotate({"c": near_one}, record)["c"].tolerance == pytest.approx(1e-10)
    zero = dict(record["c"], integer=0.0)
    at_bound = _m(1e-12, rule="at_most", threshold=1e-8)           # the bound itself: up
    assert annotate({"c": at_bound}, {"c": zero})["c"].tolerance == pytest.approx(1e-11)
    assert annotate({"c": _m(0.2), "d": None}, {})["c"].kind is None
    assert annotate({"d": None}, record) == {"d": None}
    stopped = annotate({"c": _m(math.inf, rule="at_least", threshold=0.9)}, record)["c"]
    assert stopped.tolerance == 1e-12


def test_tables_are_cut_line_by_line():
    from paper_figures.claims.reproducibility import document_digits, round_document
    ref = "| a | 11.33 |\n| b | 0.5 |\n"
    digits = document_digits(ref, ["| a | 9.26 |\n| b | 0.5 |\n"])
    assert digits == [[1], [None]]
    assert round_document(ref, digits) == "| a | 10 |\n| b | 0.5 |\n"
    assert round_document(ref.rstrip("\n"), digits) == "| a | 10 |\n| b | 0.5 |"
    assert document_digits(ref, ["| a | 9.26 |\n"]) == [None, None]
    assert document_digits(ref, ["| a | 9 |\n| b | lost |\n"]) == [[1], None]
    assert round_document(ref, None) == ref and round_document(ref, [[1]]) == ref


def test_shortening_by_hand():
    assert shorten("−0.0187", 2) == "−0.019" and shorten("-1234.5", 2) == "-1200"
    assert shorten("0.0", 1) == "0.0" and shorten("0.000", 1) == "0.000"
    assert shorten("1.25e-07", 1) == "1e-07" and shorten("99.96", 3) == "100"
    assert supported_digits(0.5) == 1 and supported_digits(0.099) == 2
    assert supported_digits(1e-30) == 17 and supported_digits(1e-30, cap=5) == 5
    assert supported_digits(math.inf) == 1 and supported_digits(-1.0) == 17
    from paper_figures.claims.registry import format_against, shorten_against
    assert shorten_against("0.1004", 1, 0.1) == "0.1004"     # "0.1" would sit on the bound
    assert shorten_against("0.1004", 1, None) == "0.1"
    assert shorten_against("0.0996", 2, 0.1) == "0.0996"     # "0.10" would be on it
    assert shorten_against("0.25", 1, 0.1) == "0.2"
    assert shorten_against("0.12", 1, 0.1) == "0.12"         # "0.1" would be on it
    assert format_against(0.1 + 1e-16, ".3g", 0.1) == format(0.1 + 1e-16, ".17g")


def test_the_messages_and_the_floor_by_hand():
    m = _m(0.25, kind="smooth", spread=1e-8, tolerance=1e-7)
    why = disagreement(m, 0.25 * (1 + 2e-7))
    # 0.25 and 0.25000005 first differ in the 8th significant digit (2500000|0 vs 2500000|5)
    assert why.startswith("the value is now 0.25000005, the registry's 0.25: they "
                          "differ from significant digit 8 on, by 2.0e-07 relative")
    assert first_differing_digit(0.25000005, 0.25) == 8
    assert first_differing_digit(0.0999, 0.1001) == 1 and first_differing_digit(-1.0, 1.0) == 1
    unmeasured = replace(m, kind=None)          # a tolerance without a kind is not used
    assert disagreement(unmeasured, 0.25 * (1 + 5e-8)) is not None
    assert classify(None, [None])["spread"] == 0.0
    from paper_figures.claims.reproducibility import document_digits
    assert document_digits("a 1\nb 2\n", ["a 1\nb 3\n", "a 1\n"]) == [None, None]


def test_the_study_s_runs_write_unrounded_numbers(monkeypatch, tmp_path):
    """A variant run rounded by the record it is to replace would show no spread where the
    rounding hid it: the runs go with ZH_NO_RECORD=1, under which no record is read."""
    import subprocess
    from types import SimpleNamespace

    from paper_figures.claims import reproducibility as rp
    assert rp.load_record()                          # the committed record is there
    monkeypatch.setenv("ZH_NO_RECORD", "1")
    assert rp.load_record() == {} and rp.load_record(part="documents") == {}
    monkeypatch.delenv("ZH_NO_RECORD")
    seen = {}

    def fake_run(cmd, env=None, **kw):
        seen.update(env)
        return SimpleNamespace(returncode=0, stderr="")
    monkeypatch.setattr(subprocess, "run", fake_run)
    rp._run("coretype_prescott", tmp_path, {"OPENBLAS_CORETYPE": "Prescott"}, 0.0)
    assert seen["ZH_NO_RECORD"] == "1" and seen["OPENBLAS_CORETYPE"] == "Prescott"
