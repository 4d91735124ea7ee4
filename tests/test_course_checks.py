"""The exercise checks of notebooks/checks.py: right answers pass, plausible wrong answers get a
hint (never an exception), placeholders get NO ANSWER; the expected values agree with closed
forms computed here and with the library by another route."""
import math

import numpy as np
import pytest
import sympy as sp

from notebooks import checks
from notebooks.checks import check, claim, number

from robot import dynamics, paper_robot
from robot.controller import VelocityAccelerationController
from robot.simulate import simulate
from robot.studies.metrics import time_to_grasp
from theory import ErrorDynamics
from theory.examples import pendulum

MODEL = paper_robot()
CTRL = VelocityAccelerationController(MODEL)
TH = np.random.default_rng(0).normal(size=6)
EX = pendulum()
SYS = EX.system

#: the context each exercise's check needs (as the notebooks pass it)
CONTEXT = {
    "01.1": dict(c=1.5, mu1=4.0),
    "01.2": dict(system=SYS, x0=EX.x0, y0=EX.y0, parameter_values=EX.parameter_values),
    "01.3": dict(l2=0.6),
    "02.1": {}, "02.2": {}, "02.3": {},
    "03.1": dict(last_link=0.8),
    "03.2": dict(model=MODEL, theta=TH),
    "03.3": dict(model=MODEL, theta=TH, dtheta=np.linspace(-1, 1, 6)),
    "04.1": {},
    "04.2": dict(model=MODEL, controller=CTRL),
    "04.3": dict(controller=CTRL, t_final=10.0),
    "05.1": dict(controller=CTRL, t_final=10.0),
    "05.2": dict(controller=CTRL, t_final=10.0),
    "05.3": dict(controller=CTRL),
    "06.1": dict(poles=(-2.0, -3.0), x0=0.5, y0=0.0),
    "06.2": dict(lam1=4.0, mu1=4.0, radius=4.0, omega=math.pi / 2),
    "06.3": dict(controller=CTRL, fractions=(0.99, 0.98, 0.97, 0.95)),
}
NUMERIC = [e for e in CONTEXT if e not in ("01.2", "05.1", "05.2", "05.3", "06.3")]


def test_every_exercise_has_a_context_here():
    assert sorted(CONTEXT) == sorted(checks.EXERCISES)


@pytest.mark.parametrize("ex", sorted(CONTEXT))
def test_placeholder_says_no_answer(ex):
    r = check(ex, None, **CONTEXT[ex])
    assert r.verdict == "NO ANSWER" and "answer" in r.message
    assert repr(r).startswith(f"NO ANSWER · Exercise {ex}:")


# closed forms computed here, independently of checks.py
CLOSED = {
    "01.1": -1.5 / 4.0,                                   # e = −c/μ1
    "01.3": 0.6 * math.sqrt(2),                           # chord subtending π/2
    "02.2": [min(2 / 4, 2 * 4 / 3), min(2 / 2, 2 * 2 / 5)],
    "02.3": 1.0,
    "03.1": 1.6,
    "04.1": 2 * math.degrees(math.asin(0.05)),
    "06.1": (-2.0) * (-3.0) * (0.0 - 0.5),               # K₁ = p1 p2 for s² + K₂ s + K₁
    "06.2": 4.0 * (math.pi / 2) ** 2 / abs(complex(4.0 - (math.pi / 2) ** 2, 4.0 * math.pi / 2)),
}


@pytest.mark.parametrize("ex", sorted(CLOSED))
def test_expected_values_match_closed_forms(ex):
    e = checks.EXERCISES[ex]
    np.testing.assert_allclose(e.expected(**CONTEXT[ex]), CLOSED[ex], rtol=1e-12)


def test_expected_values_match_the_library_by_another_route():
    # T_c by bisection on the spectral radius (ErrorDynamics), not the Jury closed form
    np.testing.assert_allclose(checks.EXERCISES["02.2"].expected(),
                               [ErrorDynamics(g).critical_sampling_period() for g in
                                ((4, 3), (2, 5))], rtol=1e-6)
    # the unstable root: numpy's companion matrix, not sympy's nroots
    assert checks.EXERCISES["02.1"].expected() == pytest.approx(np.roots([1, 1, 1, 2]).real.max())
    # B(θ, 0) = ∂V/∂θ by central differences of the potential energy
    h = 1e-6
    grad = [(dynamics.potential_energy(MODEL, TH + h * e)
             - dynamics.potential_energy(MODEL, TH - h * e)) / (2 * h) for e in np.eye(6)]
    np.testing.assert_allclose(checks.EXERCISES["03.2"].expected(MODEL, TH), grad, rtol=1e-6,
                               atol=1e-5)
    # the first switch: the continuous-time run's logged event
    import dataclasses

    from robot.continuous import simulate_continuous
    run = simulate_continuous(dataclasses.replace(CTRL, lam2=4.0), 2.0)
    assert checks.EXERCISES["04.2"].expected(MODEL, CTRL) == pytest.approx(run.events[0][0],
                                                                           rel=1e-4)


@pytest.mark.parametrize("ex", NUMERIC)
def test_right_answer_passes(ex):
    value = checks.EXERCISES[ex].expected(**CONTEXT[ex])
    assert check(ex, value, **CONTEXT[ex]).passed


@pytest.mark.parametrize("ex", [e for e in NUMERIC if e not in ("02.3",)])
@pytest.mark.parametrize("slip, words", [(-1.0, "sign"), (2.0, "factor of 2"),
                                         (1e3, "unit")])
def test_a_slip_gets_its_hint(ex, slip, words):
    value = np.asarray(checks.EXERCISES[ex].expected(**CONTEXT[ex]), dtype=float)
    if np.allclose(slip * value, value):
        pytest.skip("the slip leaves this answer unchanged (it is 0)")
    r = check(ex, slip * value, **CONTEXT[ex])
    assert r.verdict == "TRY AGAIN" and words in r.message, r


@pytest.mark.parametrize("ex, wrong, words", [
    ("01.1", 1.5, "divide by the stiffness"),
    ("01.3", 1.2, "Δ = (0, π)"),
    ("02.2", [0.8, 0.5], "swapped"),
    ("02.2", [0.25, 0.5], "1/λ1"),
    ("02.3", 2.0, "first-order"),
    ("04.1", math.degrees(math.asin(0.1)), "chord"),
    ("04.1", 0.1, "that is d_a"),
    ("04.1", math.radians(2 * math.degrees(math.asin(0.05))), "radians"),
    ("03.1", 1.0, "l6 = 0.8"),
    ("06.1", -2.5, "velocity gain"),
    ("06.2", 0.38150, "per metre"),
    ("06.2", 4.0 * (math.pi / 2) ** 2 / abs(complex(4.0 + (math.pi / 2) ** 2, 2 * math.pi)),
     "(jω)² = −ω²"),
])
def test_exercise_specific_wrong_answers_get_their_hint(ex, wrong, words):
    r = check(ex, wrong, **CONTEXT[ex])
    assert r.verdict == "TRY AGAIN" and words in r.message, r


@pytest.mark.parametrize("ex", ["01.1", "02.2", "03.2"])
@pytest.mark.parametrize("bad, words", [("0.3", "expected a number"), ([1, 2, 3, 4], "shape"),
                                        (float("nan"), "NaN")])
def test_malformed_answers_get_a_message_not_an_exception(ex, bad, words):
    if isinstance(bad, float):                      # a NaN of the right shape
        bad = np.full(np.shape(checks.EXERCISES[ex].expected(**CONTEXT[ex])), bad)
    r = check(ex, bad, **CONTEXT[ex])
    assert r.verdict == "TRY AGAIN" and words in r.message, r


def test_unknown_exercise_and_missing_context_are_clear():
    with pytest.raises(KeyError, match="exercise_id must be one of"):
        check("09.9", 1.0)
    with pytest.raises(TypeError, match=r"needs the keyword argument\(s\) \['l2'\]"):
        check("01.3", 1.0)


def test_own_law_check():
    x, dx = SYS.x[0][0], SYS.x[1][0]
    ys, dys, dds = SYS.y_star[0][0], SYS.y_star[1][0], SYS.y_star[2][0]
    y, dy = SYS.output[0], SYS.g[1][0]
    good = sp.Matrix([(-8 * (y - ys) - 4 * (dy - dys)) / (2 + sp.cos(x))])
    ctx = CONTEXT["01.2"]
    r = check("01.2", good, **ctx)
    assert r.passed and "never catches" in r.message
    with_ff = sp.Matrix([(dds - 8 * (y - ys) - 4 * (dy - dys)) / (2 + sp.cos(x))])
    assert "uses ÿ*" in check("01.2", with_ff, **ctx).message
    assert "should be a sympy Matrix" in check("01.2", "u = -x", **ctx).message
    assert "row(s)" in check("01.2", sp.Matrix([good[0], good[0]]), **ctx).message
    # a law that lets x run away: the augmented run stops, and the check says so
    runaway = sp.Matrix([40 * dx + 40 * x])
    r = check("01.2", runaway, **ctx)
    assert r.verdict == "TRY AGAIN" and "stopped" in r.message, r


@pytest.mark.parametrize("answer", [0.8485, 0.84853, 0.6 * math.sqrt(2),
                                    np.float32(0.6 * math.sqrt(2)), 1.2 * math.sin(math.pi / 4)])
def test_the_chord_check_takes_every_right_form(answer):
    """01.3 by hand: four significant digits pass, as its prompt says."""
    assert check("01.3", answer, **CONTEXT["01.3"]).passed


@pytest.mark.parametrize("answer, words", [
    (2 * 0.6 * np.sin(45), "sin takes radians"),          # degrees for radians
    (0.85, "give four significant digits"),               # too few digits
    (0.6, "chord"), (1.2, "Δ = (0, π)")])
def test_the_chord_check_names_the_usual_slips(answer, words):
    r = check("01.3", answer, **CONTEXT["01.3"])
    assert r.verdict == "TRY AGAIN" and words in r.message, r


def test_own_law_check_takes_the_students_own_symbols():
    """A law built from sp.Symbol('c'), sp.Symbol('g_L'): the system's own symbols carry
    assumptions (positive=True), the student's do not; they count by name."""
    x, dx, ys = SYS.x[0][0], SYS.x[1][0], SYS.y_star[0][0]
    y, dy, dys = SYS.output[0], SYS.g[1][0], SYS.y_star[1][0]
    c, g_L = sp.Symbol("c"), sp.Symbol("g_L")           # the student's, no assumptions
    # a law that cancels the pendulum's drift −c ẋ − g_L sin x, then a PD term
    good = sp.Matrix([(c * dx + g_L * sp.sin(x) - 8 * (y - ys) - 4 * (dy - dys))
                      / (2 + sp.cos(x))])
    assert {c, g_L} <= good.free_symbols and not {c, g_L} & set(SYS.parameters)
    r = check("01.2", good, **CONTEXT["01.2"])
    assert r.passed, r


def test_strict_criterion_check():
    ctx = CONTEXT["05.1"]
    right = checks.EXERCISES["05.1"].expected(**ctx)
    assert check("05.1", right, **ctx).passed
    from robot.studies.metrics import time_to_grasp
    from robot.simulate import simulate
    default = time_to_grasp(simulate(CTRL, 10.0, period=0.01, hold="acceleration"))
    r = check("05.1", default, **ctx)
    assert r.verdict == "TRY AGAIN" and "default criterion" in r.message
    # the prompt allows math.inf where there is no grasp: here there is one, and the hint
    # says which criterion to apply; time_to_grasp's own None is told how to answer
    r = check("05.1", math.inf, **ctx)
    assert r.verdict == "TRY AGAIN" and "does grasp" in r.message
    r = check("05.1", None, **ctx)
    assert r.verdict == "NO ANSWER" and "math.inf" in r.message


def test_orientation_rate_check():
    ctx = CONTEXT["05.2"]
    right = checks.EXERCISES["05.2"].expected(**ctx)
    # the same choice by another path: a sweep of λ2 through robot.studies.metrics
    from robot.studies.metrics import sweep
    pts = sweep(CTRL, "lam2", [1.0, 2.0, 4.0, 8.0], t_final=10.0)
    assert right == min(pts, key=lambda p: p.time_to_grasp or math.inf).value
    assert check("05.2", right, **ctx).passed
    r = check("05.2", 8.0, **ctx)
    assert r.verdict == "TRY AGAIN" and "saw-tooth" in r.message
    assert "paper's λ2" in check("05.2", 2.0, **ctx).message


@pytest.mark.parametrize("design, words", [
    (dict(lam1=3, mu1=2, lam2=2, T=0.05), "never grasps"),            # the paper's: too slow
    (dict(lam1=3, mu1=2, lam2=2, T=0.9), "T_c"),                      # unstable sampled loop
    (dict(lam1=-1, mu1=2, lam2=2, T=0.01), "not Hurwitz"),
    (dict(lam1=4, mu1=4, lam2=0, T=0.01), "λ2 must be > 0"),
    (dict(lam1=4, mu1=4, T=0.01), "keys"),
    ((4, 4, 2, 0.01), "keys"),
    (dict(lam1="fast", mu1=4, lam2=2, T=0.01), "number"),
])
def test_design_check_rejects_with_a_reason(design, words):
    r = check("05.3", design, **CONTEXT["05.3"])
    assert r.verdict == "TRY AGAIN" and words in r.message, r


def test_design_check_passes_a_design_that_meets_the_deadline():
    r = check("05.3", dict(lam1=2 * math.sqrt(8), mu1=8, lam2=2, T=0.02), **CONTEXT["05.3"])
    assert r.passed and "≤ 4 s" in r.message


def test_claim_asserts_and_names_the_statement(capsys):
    claim("two is about two", 2.001, 2.0, rtol=1e-2)
    claim("true things hold", 1 < 2)
    assert "✓ two is about two" in capsys.readouterr().out
    with pytest.raises(AssertionError, match="prose says 'the lag is 0.08 m'"):
        claim("the lag is 0.08 m", 0.0814, 0.08, atol=1e-3)    # an atol alone: rtol 0
    with pytest.raises(AssertionError, match="does not hold any more"):
        claim("false things hold", 2 < 1)


def test_a_number_tries_the_exercise_s_hints_before_the_slips():
    """4 against 2 is also the generic slip "twice the answer"; the exercise's own hint
    for 4 is the one told."""
    r = number("xx", 2.0, hints=[(4.0, "the specific reason")]).grade(4.0)
    assert not r.passed and "the specific reason" in r.message
    assert "factor of 2" in number("xx", 2.0).grade(4.0).message      # without it: the slip


def test_torque_limit_check():
    """06.3 against simulate's own runs: the largest fraction lost passes, a fraction where
    tracking is kept gets its hint, the smallest one lost gets another."""
    ctx = CONTEXT["06.3"]
    right = checks.EXERCISES["06.3"].expected(**ctx)
    from robot.simulate import simulate
    from robot.studies.imperfect import TorqueLimited
    nominal = simulate(CTRL, 10.0)
    peak = np.abs(nominal.Q).max(axis=0)
    late = simulate(TorqueLimited(CTRL, right * peak), 10.0)
    assert late.err[late.t >= 8.0].max() > 10 * nominal.err[nominal.t >= 8.0].max()
    assert check("06.3", right, **ctx).passed
    r = check("06.3", 0.99, **ctx)
    assert r.verdict == "TRY AGAIN" and "kept" in r.message, r
    r = check("06.3", 0.95, **ctx)
    assert r.verdict == "TRY AGAIN" and "smallest" in r.message, r


# --- the battery: every exercise takes at least three right forms and names three slips ------

def _forms(e):
    """Right answers in the forms students give them: a float, a numpy float32, a sympy
    number, and a list (a tuple and an array for several numbers)."""
    e = np.asarray(e, dtype=float)
    if e.ndim == 0:
        return [float(e), np.float32(e), sp.Float(float(e)), [float(e)]]
    return [list(e), tuple(e), e.astype(np.float32), [sp.Float(x) for x in e]]


def _round(x, digits=4):
    """``x`` to ``digits`` significant digits, as a hand computation gives it."""
    return float(f"{x:.{digits - 1}e}")


X, DX = SYS.x[0][0], SYS.x[1][0]
YS, DYS, DDYS = SYS.y_star[0][0], SYS.y_star[1][0], SYS.y_star[2][0]
Y, DY = SYS.output[0], SYS.g[1][0]
PD = (-8 * (Y - YS) - 4 * (DY - DYS)) / (2 + sp.cos(X))

#: exercise → (extra right answers, as functions of the expected value; wrong answers as
#: functions of it, each with the words of its hint)
BATTERY = {
    "01.1": ([lambda e: sp.Rational(-3, 8), lambda e: -1.5 / 4.0],
             [(lambda e: 1.5, "divide by the stiffness"), (lambda e: -e, "sign"),
              (lambda e: -1.5 / 8.0, "μ1 e = −c"), (lambda e: 1e3 * e, "unit")]),
    "02.1": ([lambda e: float(np.roots([1, 1, 1, 2]).real.max())],
             [(lambda e: -e, "sign"), (lambda e: -1.35321, "real root"),
              (lambda e: 1.20282, "imaginary part")]),
    "02.2": ([lambda e: (0.5, 0.8), lambda e: [sp.Rational(1, 2), sp.Rational(4, 5)]],
             [(lambda e: [0.8, 0.5], "swapped"), (lambda e: [0.25, 0.5], "1/λ1"),
              (lambda e: [2 / 3, 2 / 5], "2/μ1"), (lambda e: [1.0, 1.6], "factor of 2")]),
    "02.3": ([lambda e: 0.98, lambda e: 1.03],
             [(lambda e: 2.0, "first-order"), (lambda e: 0.5, "log(lag)"),
              (lambda e: -1.0, "sign")]),
    "03.1": ([lambda e: 2 * 0.8],
             [(lambda e: 1.0, "l6 = 0.8"), (lambda e: 0.8, "2l"),
              (lambda e: 3.2, "factor of 2"), (lambda e: 1600.0, "unit")]),
    "03.2": ([lambda e: [(dynamics.potential_energy(MODEL, TH + 1e-6 * v)
                          - dynamics.potential_energy(MODEL, TH - 1e-6 * v)) / 2e-6
                         for v in np.eye(6)]],
             [(lambda e: np.zeros(6), "weightless"), (lambda e: e[::-1], "reverse order"),
              (lambda e: -e, "sign"), (lambda e: 2 * e, "factor of 2")]),
    "03.3": ([lambda e: _round(e, 6)],
             [(lambda e: -e, "sign"), (lambda e: 0.5 * e, "factor of 2"),
              (lambda e: dynamics.kinetic_energy(MODEL, *np.split(
                  np.r_[TH, np.linspace(-1, 1, 6)], 2)), "that is T itself")]),
    "04.1": ([lambda e: _round(e), lambda e: 5.7320],
             [(lambda e: math.degrees(math.asin(0.1)), "chord"), (lambda e: 0.1, "that is d_a"),
              (lambda e: math.radians(e), "radians"), (lambda e: 5.7, "significant digits")]),
    "04.2": ([lambda e: _round(e, 6)],
             [(lambda e: 2 * e, "λ2 = 2"), (lambda e: 4 * e, "divide by λ2"),
              (lambda e: -e, "sign")]),
    "04.3": ([lambda e: _round(e, 7)],
             [(lambda e: float(simulate(CTRL, 10.0, hold="torque").err[-1]), "without damping"),
              (lambda e: -e, "sign"), (lambda e: 1e3 * e, "unit")]),
    "05.1": ([lambda e: 6.71],
             [(lambda e: math.inf, "does grasp"), (lambda e: e + 0.01, "one period late"),
              (lambda e: time_to_grasp(simulate(CTRL, 10.0, period=0.01, hold="acceleration")),
               "default criterion")]),
    "05.2": ([lambda e: int(e)],
             [(lambda e: 8.0, "saw-tooth"), (lambda e: 2.0, "paper's λ2"),
              (lambda e: _earliest_grasp(), "the λ2 that gives it")]),
    "06.1": ([lambda e: sp.Integer(-3), lambda e: -3],
             [(lambda e: -2.5, "velocity gain"), (lambda e: 6.0, "K₁ alone"),
              (lambda e: 3.0, "sign")]),
    "06.2": ([lambda e: _round(e)],
             [(lambda e: e / 4.0, "per metre"), (lambda e: e * math.pi / 2 / (math.pi / 2) ** 2,
                                                 "amplitude Rω²"),
              (lambda e: 4.0 * (math.pi / 2) ** 2 / abs(complex(4.0 + (math.pi / 2) ** 2,
                                                              2 * math.pi)), "(jω)² = −ω²"),
              (lambda e: round(e, 1), "significant digits")]),
    "06.3": ([lambda e: 0.97],
             [(lambda e: 0.99, "kept"), (lambda e: 0.95, "smallest"),
              (lambda e: 1 - e, "fraction f that is kept")]),
}


def _earliest_grasp():
    """The earliest time-to-grasp of the λ2 sweep of 05.2, by another path (the sweep)."""
    from robot.studies.metrics import sweep
    pts = sweep(CTRL, "lam2", [1.0, 2.0, 4.0, 8.0], t_final=10.0)
    return min(p.time_to_grasp for p in pts if p.time_to_grasp is not None)


def test_the_battery_covers_every_exercise():
    # 01.2 (laws), 01.3 (the chord) and 05.3 (designs) have their own batteries here
    assert set(BATTERY) | {"01.2", "01.3", "05.3"} == set(checks.EXERCISES)
    for ex, (rights, wrongs) in BATTERY.items():
        assert len(_forms(0.0)) + len(rights) >= 3 and len(wrongs) >= 3, ex


SLOW_CHECKS = {"04.3", "05.1", "05.2", "06.3"}     # each runs simulations


@pytest.mark.parametrize("ex", [pytest.param(e, marks=pytest.mark.slow)
                                if e in SLOW_CHECKS else e for e in sorted(BATTERY)])
def test_every_right_form_passes_and_every_slip_is_named(ex):
    ctx = CONTEXT[ex]
    e = checks.EXERCISES[ex].expected(**ctx)
    rights, wrongs = BATTERY[ex]
    for answer in _forms(e) + [f(e) for f in rights]:
        r = check(ex, answer, **ctx)
        assert r.passed, (answer, r)
    for f, words in wrongs:
        r = check(ex, f(e), **ctx)
        assert r.verdict == "TRY AGAIN" and words in r.message, (f(e), words, r)


OWN_LAWS = {     # 01.2: laws of the form (3.2), each with an untrackable target
    "a PD law over the actuator gain": sp.Matrix([PD]),
    "the same as a list": [PD],
    "a law of the student's own symbols": sp.Matrix([
        (sp.Symbol("c") * DX + sp.Symbol("g_L") * sp.sin(X) - 8 * (Y - YS) - 4 * (DY - DYS))
        / (2 + sp.cos(X))]),
    "a P law on x alone": sp.Matrix([-3 * (X - YS)]),
}


@pytest.mark.parametrize("name", sorted(OWN_LAWS))
def test_own_law_battery_right(name):
    assert check("01.2", OWN_LAWS[name], **CONTEXT["01.2"]).passed


@pytest.mark.parametrize("law, words", [
    (sp.Matrix([(DDYS - 8 * (Y - YS) - 4 * (DY - DYS)) / (2 + sp.cos(X))]), "uses ÿ*"),
    ("u = -x", "should be a sympy Matrix"),
    (sp.Matrix([PD, PD]), "row(s)"),
    (sp.Matrix([40 * DX + 40 * X]), "stopped"),
])
def test_own_law_battery_wrong(law, words):
    r = check("01.2", law, **CONTEXT["01.2"])
    assert r.verdict == "TRY AGAIN" and words in r.message, r


DESIGNS_RIGHT = [dict(lam1=2 * math.sqrt(8), mu1=8, lam2=2, T=0.02),
                 dict(lam1=np.float64(2 * math.sqrt(8)), mu1=np.int64(8), lam2=2.0, T=0.02),
                 dict(lam1=6.0, mu1=9.0, lam2=2.0, T=0.02)]


@pytest.mark.slow
@pytest.mark.parametrize("design", DESIGNS_RIGHT)
def test_design_battery_right(design):
    r = check("05.3", design, **CONTEXT["05.3"])
    assert r.passed, r


# --- one reading, one decision: the notebook's check and the grader --------------------------

def _through_the_grader(ex, answer):
    """``answer`` as notebooks/grade.py grades it: read in the kernel by a reader bound
    before the student's code (checks.plain_reader), sent as JSON, rebuilt and graded with
    the exercise's reference inputs."""
    import json
    from notebooks import grade
    data = json.loads(json.dumps(checks.plain_reader()(answer)))
    return grade._grade_one("s", "lesson", ex, data, None, True, "ok", True).verdict


@pytest.mark.parametrize("ex", [pytest.param(e, marks=pytest.mark.slow)
                                if e in SLOW_CHECKS else e for e in sorted(BATTERY)])
def test_the_notebook_check_and_the_grader_decide_alike(ex):
    """Every right form and every slip of the battery, and the forms that once split them
    (a list of numbers, a tuple, sympy's constants and rationals), get the same verdict
    from the notebook's check and from the grader, on the exercise's reference inputs."""
    exercise = checks.EXERCISES[ex]
    ctx = exercise.reference_inputs()
    e = exercise.expected(**ctx)
    rights, wrongs = BATTERY[ex]
    answers = _forms(e) + [f(e) for f in rights] + [f(e) for f, _ in wrongs]
    answers += [list(np.atleast_1d(e)), tuple(np.atleast_1d(e)), sp.pi, sp.E * 0 + 1, sp.oo,
                "a string", lambda t: t]
    for answer in answers:
        here = check(ex, answer, **ctx).verdict
        there = _through_the_grader(ex, answer)
        assert here == there, (ex, answer, here, there)


@pytest.mark.parametrize("name", sorted(OWN_LAWS))
def test_the_notebook_check_and_the_grader_agree_on_the_laws(name):
    ctx = checks.EXERCISES["01.2"].reference_inputs()
    law = OWN_LAWS[name]
    assert check("01.2", law, **ctx).verdict == _through_the_grader("01.2", law) == "PASS"


def test_a_near_miss_is_told_it_is_close_and_a_far_one_is_not():
    """01.1's tolerance is 0.5 % (its prompt says so): −0.37 and −0.38, read off a plot,
    are 1.3 % off, within ten times it: "close"; −0.5 is not; −c/λ1 is named."""
    ctx = CONTEXT["01.1"]
    assert check("01.1", -0.375, **ctx).passed and check("01.1", -0.3765, **ctx).passed
    for near in (-0.37, -0.38):
        r = check("01.1", near, **ctx)
        assert r.verdict == "TRY AGAIN" and "close" in r.message and "0.005" in r.message, r
    far = check("01.1", -0.5, **ctx)
    assert "close" not in far.message and "not it" in far.message
    r = check("01.1", -1.5 / 5.0, **ctx)
    assert "−c/λ1" in r.message, r
