"""Every reading flips: each verdict of a family measured in several readings (the hold,
the period, the law or remedy, the arm, the reconstruction, the imperfection's level) is
reversed by a change of that reading's *input*, through the study's own function and the
registry's own measure.

How a flip is found, the same way for every reading of a family: start from the verdict
on record (``paper_figures/gallery/claims.json``, which
``tests/test_claims.py::test_committed_claims_are_current`` keeps current on every
machine, verdicts exactly), then try a fixed list of inputs, written before the runs, in
order, until one gives the other verdict:

* a claim that fails (d_a or ‖p* − p‖ too large): the target at a quarter of its angular
  speed, at the reading's period, then at shorter periods; on the real arms also with the
  gripper gain λ2 = 10 (their late d_a is the tail of a slow first turn);
* a claim that holds: the dead zone widened to D_s = 0.01 (d_a may then sit at
  √(2 D_s) = 0.14) for Fig. 3, the slower error equation of ``SLOW_GAINS`` or a faster
  target for Fig. 2.

``NO_FLIP`` names the readings no input of the list reverses, each with why; the test
asserts that they still do not flip, so that a change which makes them flip is noticed.
``test_every_reading_is_flipped_somewhere`` requires every claim with a verdict to be
flipped here, in ``tests/test_claim_flips.py``, or named in ``NO_FLIP``.
"""
import dataclasses
import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from paper_figures.claims import CLAIMS
from robot.controller import VelocityAccelerationController
from robot.model import paper_robot
from paper_figures.claims.registry import from_json

ROOT = Path(__file__).resolve().parents[1]
RECORD = from_json(ROOT / "paper_figures" / "gallery" / "claims.json")
BY_ID = {c.id: c for c in CLAIMS}
MODEL = paper_robot()
CTRL = VelocityAccelerationController(MODEL)
QUARTER = 0.25
WIDE = {"D_s": 0.01}
SLOW_GAINS = {"lam1": 1.0, "mu1": 0.25}

#: reading → why no input of the list reverses it (asserted: it still does not)
NO_FLIP = {
    "remedy_hysteresis_d_on_4_d_s_torque":
        "the law switches back on only at D = D_on = 4·0.0018, d_a = √(2 D_on) = 0.12 > 0.1: "
        "every target that turns n* makes d_a pass 0.12 before the gripper moves",
    "remedy_hysteresis_d_on_4_d_s_acceleration": "as with Q held: d_a reaches 0.12 first",
}


def _flip(cid, tries):
    """The label of the first of ``tries`` ((label, thunk giving results)) whose verdict is
    not the recorded one, or None. Each thunk runs the reading's study with one input
    changed."""
    was = RECORD[cid].verdict
    assert was in ("holds", "does not hold"), (cid, was)
    seen = []
    for label, results in tries:
        try:
            m = BY_ID[cid].evaluate(results())
        except ValueError as e:        # a study that refuses the input (a singular IK path)
            seen.append((label, "refused", str(e)[:80]))
            continue
        seen.append((label, m.verdict, m.value))
        if m.verdict != was and m.verdict != "not measured":
            return label, seen
    return None, seen


def _check(cid, tries):
    label, seen = _flip(cid, tries)
    if cid in NO_FLIP:
        assert label is None, (f"{cid} now flips with {label}: take it out of NO_FLIP", seen)
    else:
        assert label is not None, (f"no input of the list reverses {cid} "
                                   f"(recorded {RECORD[cid].verdict})", seen)


def _slower(ctrl, speed):
    return dataclasses.replace(ctrl, target=dataclasses.replace(ctrl.target,
                                                                omega=ctrl.target.omega * speed))


def _ids(prefix, family):
    return [c.id for c in CLAIMS if c.id.startswith(prefix) and c.rule != "new"
            and getattr(c.measure, "func", c.measure).__name__ == family]


# --- the remedies: 35 laws × 2 holds -------------------------------------------------------

def _remedy_tries(cid):
    from robot.studies.remedies import remedy_list, remedy_run
    from paper_figures.beyond import slug
    key = cid[len("remedy_"):]
    hold = "torque" if key.endswith("_torque") else "acceleration"
    by_key = {f"{slug(r.name)}_{hold}": r for r in remedy_list()}
    from robot.studies.remedies import Remedy
    by_key.setdefault(f"the_paper_s_law_{hold}", Remedy("the paper's law"))
    remedy = by_key[key]

    def lazy(ctrl, period=0.05):
        return lambda: SimpleNamespace(studies={"remedies": {
            key: remedy_run(ctrl, remedy, hold, period=period)}})
    if RECORD[cid].verdict == "holds":
        return [("D_s = 0.01", lazy(dataclasses.replace(CTRL, **WIDE)))]
    quarter = _slower(CTRL, QUARTER)
    return [(f"ω/4 at T = {T:g} s", lazy(quarter, T)) for T in (0.05, 0.025, 0.01)]


@pytest.mark.slow
@pytest.mark.parametrize("cid", _ids("remedy_", "_remedy"))
def test_every_remedy_reading_flips(cid):
    _check(cid, _remedy_tries(cid))


# --- the period sweep: 7 periods × 2 holds -------------------------------------------------

def _sweep_tries(cid):
    from robot.studies.metrics import sweep
    hold, T = re.fullmatch(r"fig3_(torque|acceleration)_T([0-9.]+)", cid).groups()
    T = float(T)

    def lazy(ctrl):
        def results():
            pts = sweep(ctrl, "period", [T], t_final=10.0, hold=hold)
            return SimpleNamespace(robot=SimpleNamespace(sweep={hold: pts}))
        return results
    if RECORD[cid].verdict == "holds":
        return [("D_s = 0.01", lazy(dataclasses.replace(CTRL, **WIDE)))]
    tries = [("ω/4", lazy(_slower(CTRL, QUARTER)))]
    if hold == "torque":     # with Q held the arm's own motion turns n: the remedy pair
        from robot.studies.variants import DriftDeadZone, NullSpaceDamping, variant_of
        pair = variant_of(CTRL, NullSpaceDamping, DriftDeadZone, null_damping=2.0)
        tries.append(("the remedy pair", lazy(pair)))
    return tries


@pytest.mark.slow
@pytest.mark.parametrize("cid", _ids("fig3_", "_sweep_late"))
def test_every_period_of_the_sweep_flips(cid):
    _check(cid, _sweep_tries(cid))


# --- the comparison: 5 laws × 2 arms × Figs. 2 and 3 ---------------------------------------

def _comparison_tries(cid):
    from paper_figures.comparison import as_data
    from robot.arms import ARMS, START_POSTURES, scaled_circle
    from robot.studies.alternatives import ALTERNATIVES
    from robot.studies.comparison import comparison_run
    m = re.fullmatch(r"compare_(ur5_)?(\w+)_(fig2|fig3)", cid)
    arm, name, fig = ("ur5" if m.group(1) else None), m.group(2), m.group(3)
    assert name in ALTERNATIVES
    if arm is None:
        base, kw, study = CTRL, {}, "comparison"
    else:
        model, th0 = ARMS[arm](), START_POSTURES[arm]
        base = VelocityAccelerationController(model, target=scaled_circle(model, th0))
        kw, study = {"theta0": th0}, f"comparison_{arm}"

    def lazy(ctrl, period=0.05):
        def results():
            row = as_data([comparison_run(name, ctrl, period=period, **kw)])[name]
            if arm is not None:
                row["radius"] = float(ctrl.target.radius)
            return SimpleNamespace(studies={study: {name: row}})
        return results
    if RECORD[cid].verdict == "holds":
        if fig == "fig3":
            return [("D_s = 0.01", lazy(dataclasses.replace(base, **WIDE)))]
        return [("SLOW_GAINS", lazy(dataclasses.replace(base, **SLOW_GAINS))),
                ("the target twice as fast", lazy(_slower(base, 2.0)))]
    tries = []
    for speed in (QUARTER, QUARTER / 2):
        tries += [(f"ω × {speed:g} at T = {T:g} s", lazy(_slower(base, speed), T))
                  for T in (0.05, 0.01)]
    fast_gripper = dataclasses.replace(base, lam2=10.0)
    tries += [(f"λ2 = 10, ω/4 at T = {T:g} s", lazy(_slower(fast_gripper, QUARTER), T))
              for T in (0.05, 0.025, 0.01)]
    return tries


@pytest.mark.slow
@pytest.mark.parametrize("cid", _ids("compare_", "_measure"))
def test_every_law_and_arm_of_the_comparison_flips(cid):
    _check(cid, _comparison_tries(cid))


# --- the real arms and the reconstructions: each arm, figure and hold -----------------------

def _arm_tries(cid):
    from paper_figures.beyond import real_arm_study, reconstruction_study
    m = re.fullmatch(r"(arm|recon)_(ur5|panda|paper|zyz_gripper|other_lengths)_"
                     r"(fig2|fig3)_(torque|acceleration)", cid)
    kind, name, fig, hold = m.groups()
    study = "real_arms" if kind == "arm" else "reconstructions"

    def lazy(law=None, period=0.05, speed=1.0, plant_scale=1.0):
        def results():
            kw = dict(law=law, period=period, speed=speed, plant_scale=plant_scale)
            if kind == "arm":
                rec = real_arm_study(name, 10.0, theorem32=False, **kw)
            else:
                rec = reconstruction_study(name, 10.0, **kw)
            return SimpleNamespace(studies={study: {name: rec}})
        return results
    if RECORD[cid].verdict == "holds":
        if fig == "fig3":
            return [("D_s = 0.01", lazy(WIDE))]
        return [("SLOW_GAINS", lazy(SLOW_GAINS))] + [
            (f"a plant {s - 1:.0%} heavier", lazy(plant_scale=s)) for s in (1.05, 1.2)]
    tries = [(f"ω/4 at T = {T:g} s", lazy(period=T, speed=QUARTER)) for T in (0.05, 0.01)]
    tries += [(f"λ2 = 10, ω/4 at T = {T:g} s", lazy({"lam2": 10.0}, T, QUARTER))
              for T in (0.05, 0.025, 0.01)]
    return tries


ARM_READINGS = [c for c in _ids("arm_", "_arm") + _ids("recon_", "_recon")
                if re.search(r"_fig[23]_", c)]


@pytest.mark.slow
@pytest.mark.parametrize("cid", ARM_READINGS)
def test_every_arm_figure_and_hold_flips(cid):
    _check(cid, _arm_tries(cid))


@pytest.mark.slow
@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_each_real_arm_s_theorem32_flips_with_the_full_law(name):
    """The real arm's constructed target fed, in a new independent solve, to (4.4) with
    p̈* in place of the law without it: the infimum falls below a = 2l."""
    from paper_figures.beyond import ARM_THEOREM32_T, theorem32_record
    from robot.arms import ARMS, START_POSTURES
    from robot.tracking_system import Theorem32Demo, arm_system, theorem32_demo
    from theory.closed_loop import confirm_untrackable
    from theory.integrate import SolverSettings
    from theory.laws import numeric_tracking_law
    cid = f"arm_{name}_theorem32"
    model = ARMS[name]()
    demo = theorem32_demo(model, ARM_THEOREM32_T, theta0=START_POSTURES[name])
    full = numeric_tracking_law(arm_system(model), (3.0, 2.0))
    cf = confirm_untrackable(arm_system(model), demo.counterexample, full, full,
                             settings=SolverSettings(rtol=1e-10, atol=1e-10))

    def results(d):
        return SimpleNamespace(studies={"real_arms": {name: {"theorem32": theorem32_record(d)}}})
    assert BY_ID[cid].evaluate(results(demo)).verdict == RECORD[cid].verdict == "holds"
    fed = Theorem32Demo(demo.counterexample, cf, demo.bound)
    m = BY_ID[cid].evaluate(results(fed))
    assert m.verdict == "does not hold" and m.value < 0.5, m.value


@pytest.mark.parametrize("name", ["zyz_gripper", "other_lengths"])
def test_each_reconstruction_s_reach_margin_flips_with_shorter_upper_links(name):
    """As for the paper's arm (tests/test_claim_flips.py): the same path rule on the
    reconstruction with its upper links 0.3 m and 0.2 m shorter leaves less than 10 %."""
    from paper_figures.beyond import RECONSTRUCTIONS
    from robot.studies.convergence import path_reach
    kw = dict(RECONSTRUCTIONS[name])
    lengths = list(kw.pop("lengths", (1.0, 3.5, 3.0, 0.8, 0.5)))
    lengths[1] -= 0.3
    lengths[2] -= 0.2
    cid = f"recon_{name}_reach"

    def verdict(model):
        rc = path_reach(model, VelocityAccelerationController(model), 10.0)
        rec = {"reach_margin": rc.margin, "needed": rc.needed, "reach": rc.reach}
        return BY_ID[cid].evaluate(SimpleNamespace(
            studies={"reconstructions": {name: rec}})).verdict
    assert verdict(paper_robot(**RECONSTRUCTIONS[name])) == RECORD[cid].verdict == "holds"
    assert verdict(paper_robot(lengths=tuple(lengths), **kw)) == "does not hold"


# --- the robustness study: each law under each loss rule ------------------------------------

#: the imperfections tried in order, each as one case of the study (robustness_cases' form)
ROBUST_TRIES = [("mass", "", 0.95), ("delay", "", 1), ("mass", "", 0.3), ("payload", "", 1.0),
                ("torque", "", 0.9)]
#: (law, rule) → why no imperfection of the list changes its count
ROBUST_NO_FLIP = {
    ("resolved_rate", "stopped"): "none of ROBUST_TRIES stops resolved-rate control",
    ("resolved_rate", "relative"): "none of ROBUST_TRIES takes its late error past 10 × its "
                                   "own nominal one",
}


@pytest.mark.slow
@pytest.mark.parametrize("law", ["paper", "paper_damped", "resolved_rate", "joint_space",
                                 "mid_feedforward"])
def test_every_law_s_robustness_counts_move_through_the_study(law, monkeypatch):
    """Through ``robustness_study`` itself on one case at a time: every count is 0 with no
    imperfection (the plant equal to the model; for the absolute rule with the target at a
    quarter speed, since two laws miss the bound even then), and the first imperfection of
    :data:`ROBUST_TRIES` that loses the run makes it 1, under each rule."""
    from robot.studies import robustness

    def counts(case, ctrl=CTRL):
        monkeypatch.setattr(robustness, "robustness_cases", lambda: [case])
        rec = robustness.robustness_study(ctrl, 10.0, laws=(law,))
        res = SimpleNamespace(studies={"robustness": rec})
        return {r: BY_ID[f"robust_{law}_{r}"].evaluate(res).value
                for r in ("stopped", "absolute", "relative")}
    none = counts(("mass", "", 1.0))
    none["absolute"] = counts(("mass", "", 1.0), _slower(CTRL, QUARTER))["absolute"]
    assert none == {"stopped": 0, "absolute": 0, "relative": 0}, none
    found = {}
    for case in ROBUST_TRIES:
        for rule, n in counts(case).items():
            if n == 1:
                found.setdefault(rule, case)
        if len(found) == 3:
            break
    for rule in ("stopped", "absolute", "relative"):
        if (law, rule) in ROBUST_NO_FLIP:
            assert rule not in found, (f"{law} {rule} now flips with {found[rule]}: take it "
                                       f"out of ROBUST_NO_FLIP")
        else:
            assert rule in found, (law, rule, found)


# --- the paper arm's remaining readings: the θ̈-held budget and dense d_a, the grasp run ----

def test_the_theta_held_budget_closes_only_with_enough_quadrature_nodes():
    """As with Q held: ten Gauss–Legendre nodes close (4.6) per period; two do not."""
    from robot.simulate import simulate
    from robot.studies.mechanism import direction_budget
    run = simulate(CTRL, 10.0, hold="acceleration")

    def verdict(nodes):
        b = direction_budget(CTRL, run, nodes=nodes)
        return BY_ID["budget_closure_acceleration"].evaluate(SimpleNamespace(
            robot=SimpleNamespace(budgets={"acceleration": b}))).verdict
    assert verdict(10) == RECORD["budget_closure_acceleration"].verdict == "holds"
    assert verdict(2) == "does not hold"


def test_the_theta_held_dense_claim_flips_for_a_target_at_half_the_speed():
    """Between the samples as at them: θ̈ held, the target at half its speed keeps d_a
    below 0.1."""
    from robot.simulate import simulate
    from robot.studies.mechanism import direction_budget
    half = _slower(CTRL, 0.5)
    run = simulate(half, 10.0, hold="acceleration")
    m = BY_ID["fig3_dense_acceleration"].evaluate(SimpleNamespace(robot=SimpleNamespace(
        runs={"acceleration": run}, budgets={"acceleration": direction_budget(half, run)})))
    assert RECORD["fig3_dense_acceleration"].verdict == "does not hold"
    assert m.verdict == "holds", m.value


def test_the_grasp_run_flips_with_the_remedy_pair():
    """n* frozen inside the grasp radius does not give Fig. 3 with Q held; with the
    remedy pair (null-space damping k = 2 and the drift-cancelling dead zone) it does."""
    from paper_figures.robot_runs import GRASP_RADIUS
    from robot.simulate import simulate
    from robot.studies.variants import (DriftDeadZone, GraspRadius, NullSpaceDamping,
                                        variant_of)
    ctrl = variant_of(CTRL, GraspRadius, NullSpaceDamping, DriftDeadZone,
                      grasp_radius=GRASP_RADIUS, null_damping=2.0)
    run = simulate(ctrl, 10.0)
    m = BY_ID["fig3_grasp"].evaluate(SimpleNamespace(robot=SimpleNamespace(
        runs={"grasp": run}, controller=ctrl)))
    assert RECORD["fig3_grasp"].verdict == "does not hold"
    assert m.verdict == "holds", m.value


# --- the ledger: every verdict is flipped here, in test_claim_flips.py, or named ---------------

#: families whose readings are levels of one input (a mass factor, a noise level, a torque
#: limit, a payload): the family's flip in tests/test_claim_flips.py removes the input
#: (the plant equal to the model; the exact θ̇), and the torque limit's levels flip each
#: other through the study (below)
LEVELS = {"_mass", "_imperfection"}


def _family(c):
    return getattr(c.measure, "func", c.measure).__name__


def test_every_reading_is_flipped_somewhere():
    """Each claim with a verdict: a reading parametrized here, a claim named in
    tests/test_claim_flips.py, a level of a family of :data:`LEVELS`, or in
    :data:`NO_FLIP`."""
    here = set(_ids("remedy_", "_remedy") + _ids("fig3_", "_sweep_late")
               + _ids("compare_", "_measure") + ARM_READINGS
               + [f"arm_{n}_theorem32" for n in ("ur5", "panda")]
               + [f"recon_{n}_reach" for n in ("zyz_gripper", "other_lengths")]
               + ["budget_closure_acceleration", "fig3_dense_acceleration", "fig3_grasp"])
    flips = (Path(__file__).parent / "test_claim_flips.py").read_text(encoding="utf-8")
    named = set(re.findall(r"[\"']([a-z0-9_.]+)[\"']", flips))
    levels = {c.id for c in CLAIMS if _family(c) in LEVELS}
    verdicts = {c.id for c in CLAIMS if c.rule != "new"}
    assert set(NO_FLIP) <= here
    missing = verdicts - here - named - levels
    assert not missing, f"claims with a verdict and no flip: {sorted(missing)}"


def test_the_torque_limit_s_levels_flip_each_other_through_the_study():
    """The level is the input: through imperfection_run, each Q_i saturated at 0.99 of
    its nominal peak keeps the claim, at 0.95 loses it (the runs computed here, the
    verdicts the registry's measure gives them)."""
    from robot.simulate import simulate
    from robot.studies.comparison import measure
    from robot.studies.degradation import imperfection_run
    nominal = simulate(CTRL, 10.0)
    peak = np.abs(nominal.Q).max(axis=0)

    def scalars(r):
        return {k: v for k, v in vars(r).items() if k not in ("t", "err", "d_a")}
    cases = [("torque", "", level, 0) for level in (0.99, 0.95)]
    rec = {"nominal": scalars(measure("paper", nominal)),
           "cases": [(c, scalars(imperfection_run(c, CTRL, 10.0, peak=peak)), None)
                     for c in cases]}
    res = SimpleNamespace(studies={"degradation": {"imperfections": rec}})
    assert BY_ID["degr_torque_0_99"].evaluate(res).verdict == "holds"
    assert BY_ID["degr_torque_0_95"].evaluate(res).verdict == "does not hold"
