"""Claims that can fail: for each family of claims (one measure function), a change of the
*input* (the law, the gains, the initial state, the print), not of the measured value, that
flips its verdict through the real measure; for a family whose rule is "new result", the
value moves as the change says it must. A perturbed run that stops is no flip: every
perturbation here runs to its end.

``FLIPPED`` lists the families shown here; the registry check at the end requires it to be
every family of the registry, so a new family needs its flip test before it lands."""
from types import SimpleNamespace

import numpy as np
import pytest

from paper_figures.claims import CLAIMS
from robot.continuous import simulate_continuous
from robot.controller import VelocityAccelerationController
from robot.model import paper_robot
from robot.paper import PHI0
from robot.simulate import simulate

MODEL = paper_robot()
CTRL = VelocityAccelerationController(MODEL)
BY_ID = {c.id: c for c in CLAIMS}
#: (λ1, μ1) = (1, 0.25): a double pole at −0.5 instead of the paper's −1 and −2
SLOW_GAINS = {"lam1": 1.0, "mu1": 0.25}


def _family(claim):
    m = claim.measure
    return getattr(m, "func", m).__name__


def _verdict(cid, results):
    return BY_ID[cid].evaluate(results).verdict


# --- Theorems 3.1 and 3.2: the independent solve fed the full law (3.8) ---------------------

@pytest.fixture(scope="module")
def theory():
    from paper_figures.theory_figures import compute_counterexamples
    return compute_counterexamples(10.0)


def _confirmed(theory, key, system, target, law_without, law_with, values):
    """``theory`` with the independent solves of ``key`` redone: the constructed ``target``
    fed to ``law_without`` (and ``law_with``) in a new Radau solve
    (:func:`theory.closed_loop.confirm_untrackable`)."""
    from theory.closed_loop import confirm_untrackable
    cf = confirm_untrackable(system, target, law_without, law_with, parameter_values=values)
    return dict(theory, **{key: cf})


def test_theorem31_flips_when_the_solve_runs_another_law(theory):
    """The constructed target fed, in the independent solve, to the full law (3.8) (it has
    ÿ*) or to a damped law of other gains (not the one the target was built for): the error
    no longer stays at g(x0) − y0."""
    from theory.laws import damped_law
    assert _verdict("theorem31_constant", SimpleNamespace(theory=theory)) == "holds"
    pend = theory["pendulum"]
    s, cx, values = pend.system, theory["theorem31"], pend.parameter_values
    for law in (s.tracking_law(pend.gains), damped_law(s, pend.gains, (4.0, 3.0))):
        fed = _confirmed(theory, "confirmation", s, cx, law, None, values)
        m = BY_ID["theorem31_constant"].evaluate(SimpleNamespace(theory=fed))
        assert m.verdict == "does not hold" and m.value > 0.1, m.value


def test_theorem32_flips_when_the_solve_runs_the_full_law(theory):
    """The two-link target fed to the full law (3.8) in the independent solve: the tip
    catches it, and inf ‖y − y*‖ / a falls far below 1."""
    arm = theory["arm"]
    assert _verdict("theorem32_two_link", SimpleNamespace(theory=theory)) == "holds"
    full = arm.system.tracking_law(arm.gains)
    fed = _confirmed(theory, "confirmation32", arm.system, theory["theorem32"], full, full,
                     arm.parameter_values)
    m = BY_ID["theorem32_two_link"].evaluate(SimpleNamespace(theory=fed))
    assert m.verdict == "does not hold" and m.value < 0.01, m.value


def test_theorem32_on_the_robot_flips_with_the_full_law():
    """The robot's constructed target fed, in a new independent solve, to (4.4) with p̈*:
    the gripper catches it."""
    from robot.tracking_system import arm_system, theorem32_demo
    from theory.closed_loop import confirm_untrackable
    from theory.integrate import SolverSettings
    from theory.laws import numeric_tracking_law
    demo = theorem32_demo(MODEL, 2.0)
    robot = SimpleNamespace(theorem32=demo)
    assert _verdict("theorem32_robot", SimpleNamespace(robot=robot)) == "holds"
    ns = arm_system(MODEL)
    full = numeric_tracking_law(ns, (3.0, 2.0))
    cf = confirm_untrackable(ns, demo.counterexample, full, full,
                             settings=SolverSettings(rtol=1e-10, atol=1e-10))
    fed = SimpleNamespace(counterexample=demo.counterexample, bound=demo.bound,
                          confirmation=cf)
    m = BY_ID["theorem32_robot"].evaluate(SimpleNamespace(robot=SimpleNamespace(theorem32=fed)))
    assert m.verdict == "does not hold" and m.value < 0.5, m.value


# --- the errata: the corrected print in place of the printed one ---------------------------

def test_erratum2_flips_when_the_print_is_corrected():
    from paper_figures.theory_figures import symbolic_checks
    printed = symbolic_checks(["pendulum"])
    fixed = symbolic_checks(["pendulum"], printed=lambda s, gains, reading: s.tracking_law(gains))
    assert _verdict("erratum2_reading_a", SimpleNamespace(theory={"symbolic": printed})) \
        == "print corrected"
    assert _verdict("erratum2_reading_a", SimpleNamespace(theory={"symbolic": fixed})) \
        == "holds as printed"


def test_reading_b_of_erratum2_flips_when_the_print_read_b_is_the_print_read_a():
    """Read with f = J f̃ + φ the printed law is exact; a print that, so read, is the law of
    reading A (the −f̃ still missing) is corrected."""
    from paper_figures.theory_figures import symbolic_checks
    as_read = symbolic_checks(["pendulum", "first_order"])
    wrong_b = symbolic_checks(["pendulum", "first_order"],
                              printed=lambda s, gains, reading: s.printed_tracking_law(gains, "A"))
    claim = "erratum2_reading_b"
    assert _verdict(claim, SimpleNamespace(theory={"symbolic": as_read})) == "holds as printed"
    m = BY_ID[claim].evaluate(SimpleNamespace(theory={"symbolic": wrong_b}))
    assert m.verdict == "print corrected" and m.value == 2


def test_theorem33_flips_for_a_law_with_a_gain_off():
    """The corrected (3.8) with λ1 one more than the error equation's: the symbolic residual
    is no longer zero, in every example."""
    from paper_figures.theory_figures import symbolic_checks
    names = ["pendulum", "first_order", "third_order"]
    off = symbolic_checks(names, corrected=lambda s, gains: s.tracking_law(
        (gains[0] + 1,) + tuple(gains[1:])))
    assert _verdict("theorem33_corrected", SimpleNamespace(
        theory={"symbolic": symbolic_checks(names)})) == "holds"
    m = BY_ID["theorem33_corrected"].evaluate(SimpleNamespace(theory={"symbolic": off}))
    assert m.verdict == "does not hold" and m.value == 3


def test_erratum5_holds_as_printed_only_for_a_dead_zone_too_narrow_to_tell():
    """The gap between the law's dead-zone angle and the printed α is the printed α itself
    (the law allows 2α): with the paper's D_s it is 1.72°, with D_s = 1e-24 it is below the
    claim's 1e-9° and the print holds (to that tolerance)."""
    import dataclasses
    results = SimpleNamespace(robot=SimpleNamespace(controller=CTRL))
    m = BY_ID["erratum5_alpha"].evaluate(results)
    assert m.verdict == "print corrected" and m.value == pytest.approx(1.72, abs=5e-3)
    narrow = dataclasses.replace(CTRL, D_s=1e-24)
    m = BY_ID["erratum5_alpha"].evaluate(SimpleNamespace(robot=SimpleNamespace(
        controller=narrow)))
    assert m.verdict == "holds as printed" and abs(m.value) < 1e-9, m.value


# --- Fig. 2: a plant far from the model ----------------------------------------------------

def test_fig2_flips_on_a_plant_far_from_the_model():
    """With Q held the gains cut tenfold diverge (no flip, a stop); a plant 5 % heavier than
    the law's model runs to the end and misses the bound."""
    from robot.studies.degradation import scaled_plant

    def results(run):
        return SimpleNamespace(robot=SimpleNamespace(runs={"torque": run}))
    assert _verdict("fig2_end_torque", results(simulate(CTRL, 10.0))) == "holds"
    heavy = simulate(CTRL, 10.0, plant=scaled_plant(MODEL, 1.05))
    assert heavy.ok
    m = BY_ID["fig2_end_torque"].evaluate(results(heavy))
    assert m.verdict == "does not hold" and m.value > 0.1 and "worst over the last 2 s" in m.detail


# --- Fig. 3 in continuous time: an initial d_a above 0.1 e^(λ2 · 2.5 / 2) -------------------

def _pointing_away(angle):
    """φ0 that turns n by ``angle`` away from n*(0) (about the gripper's second axis)."""
    return PHI0 + np.array([0.0, angle, 0.0])


def test_fig3_continuous_flips_with_an_initial_direction_error_above_its_limit():
    def results(phi0):
        run = simulate_continuous(CTRL, 3.0, phi0=phi0)
        return run, SimpleNamespace(robot=SimpleNamespace(runs={"continuous": run},
                                                          controller=CTRL))
    run0, nominal = results(PHI0)
    assert _verdict("fig3_continuous", nominal) == "holds"
    limit = 0.1 * np.exp(CTRL.lam2 * 2.5 / 2)
    assert run0.d_a[0] < limit
    for angle in np.linspace(0.3, 2.5, 12):
        run, far = results(_pointing_away(angle))
        if run.ok and run.d_a[0] > limit * 1.05:
            break
    else:
        pytest.fail("no φ0 gave d_a(0) above the limit")
    m = BY_ID["fig3_continuous"].evaluate(far)
    assert m.verdict == "does not hold", (run.d_a[0], m.value)
    assert "d_a(0)" in m.detail


def test_the_excursion_count_vanishes_without_sampling():
    """The Fig. 3 excursions are events of the sampled run: the continuous-time run of the
    same law and state has none."""
    def count(run, name):
        robot = SimpleNamespace(runs={name: run}, controller=CTRL)
        return BY_ID[f"excursions_{name}"].evaluate(SimpleNamespace(robot=robot)).value
    assert count(simulate(CTRL, 10.0), "torque") > 0
    cont = simulate_continuous(CTRL, 10.0)
    robot = SimpleNamespace(runs={"torque": cont}, controller=CTRL)
    assert BY_ID["excursions_torque"].evaluate(SimpleNamespace(robot=robot)).value == 0


def test_fig3_at_a_short_period_and_the_angle_flip_with_a_wider_dead_zone():
    """θ̈ held at T = 0.01 s the Fig. 3 claim holds, and the continuous angle stays below 6°;
    a dead zone of D_s = 0.01 lets d_a sit at √(2 D_s) = 0.14, and both flip."""
    from robot.studies.metrics import sweep
    wide = VelocityAccelerationController(MODEL, D_s=0.01)

    def swept(ctrl):
        pts = sweep(ctrl, "period", [0.01], t_final=10.0, hold="acceleration")
        return SimpleNamespace(robot=SimpleNamespace(sweep={"acceleration": pts}))
    assert _verdict("fig3_acceleration_T0.01", swept(CTRL)) == "holds"
    assert _verdict("fig3_acceleration_T0.01", swept(wide)) == "does not hold"

    def cont(ctrl):
        return SimpleNamespace(robot=SimpleNamespace(
            runs={"continuous": simulate_continuous(ctrl, 3.0)}, controller=ctrl))
    assert _verdict("angle_continuous", cont(CTRL)) == "holds"
    assert _verdict("angle_continuous", cont(wide)) == "does not hold"


def test_the_dense_fig3_claim_flips_with_the_pair_that_gives_it():
    """Between the samples too, the paper's law misses Fig. 3 with Q held, and null-space
    damping with the drift-cancelling dead zone meets it (the remedy pair that holds)."""
    from robot.studies.mechanism import direction_budget
    from robot.studies.variants import DriftDeadZone, NullSpaceDamping, variant_of

    def results(ctrl):
        run = simulate(ctrl, 10.0)
        return SimpleNamespace(robot=SimpleNamespace(
            runs={"torque": run}, budgets={"torque": direction_budget(ctrl, run)}))
    assert _verdict("fig3_dense_torque", results(CTRL)) == "does not hold"
    pair = variant_of(CTRL, NullSpaceDamping, DriftDeadZone, null_damping=2.0)
    assert _verdict("fig3_dense_torque", results(pair)) == "holds"


def test_the_long_run_reaches_its_horizon_only_with_damping():
    """The time the 40-s Q-held run reaches: short of 40 s for the paper's law, 40 s with
    null-space damping (the value moves as the change says)."""
    from robot.studies.variants import NullSpaceDamping, variant_of
    undamped = simulate(CTRL, 40.0)
    damped = simulate(variant_of(CTRL, NullSpaceDamping, null_damping=2.0), 40.0)
    for name, run, reaches in (("long_Q_held", undamped, False),
                               ("long_Q_held", damped, True)):
        robot = SimpleNamespace(long={"Q held": run})
        value = BY_ID[name].evaluate(SimpleNamespace(robot=robot)).value
        assert (value == 40.0) == reaches, value


# --- the degradation across laws: the perturbation removed ----------------------------------

def _robustness(monkeypatch, cases, laws=("paper",)):
    """``robustness_study`` itself, on the cases given instead of its 23 (its runs, its
    loss rules, its payload scale)."""
    from robot.studies import robustness
    monkeypatch.setattr(robustness, "robustness_cases", lambda: list(cases))
    return robustness.robustness_study(CTRL, 10.0, laws=laws)


def test_robustness_counts_move_with_the_perturbation(monkeypatch):
    """Through the study's own runs and loss rules: a plant 5 % lighter stops the paper's
    law (lost under both rules, counted as stopped); a plant of the model's own masses
    (factor 1) keeps it under both."""
    heavy = SimpleNamespace(studies={"robustness": _robustness(
        monkeypatch, [("mass", "", 0.95)])})
    same = SimpleNamespace(studies={"robustness": _robustness(monkeypatch, [("mass", "", 1.0)])})
    for rule in ("stopped", "absolute", "relative"):
        assert BY_ID[f"robust_paper_{rule}"].evaluate(heavy).value == 1, rule
        assert BY_ID[f"robust_paper_{rule}"].evaluate(same).value == 0, rule


def test_the_payload_scale_moves_with_the_payload(monkeypatch):
    """Through the study: the smallest payload over the smallest operational-space mass
    doubles with the payload (the operational mass is the nominal run's, the same)."""
    def value(fraction):
        rec = _robustness(monkeypatch, [("payload", "", fraction)])
        return BY_ID["robust_payload_scale"].evaluate(SimpleNamespace(
            studies={"robustness": rec})).value
    base = value(1e-4)
    assert value(2e-4) == pytest.approx(2 * base, rel=1e-12)


def test_the_delay_claim_moves_with_the_delay():
    """Through the study's own runs (paper_figures.beyond.delay_study): the late error with
    a one-period delay is over ten times the one without; with the delay removed (delays
    0 and 0) it is the one without."""
    from paper_figures.beyond import delay_study
    from paper_figures.claims.beyond import _delay
    ctrl = VelocityAccelerationController(MODEL)
    with_it = delay_study(ctrl)
    without = delay_study(ctrl, delays=(0, 0))
    for hold in ("acceleration",):
        value, _ = _delay(SimpleNamespace(studies={"degradation": with_it}), hold)
        now = with_it["delay"][f"{hold}_0"]["late"]
        assert value > 10 * now
        value, _ = _delay(SimpleNamespace(studies={"degradation": without}), hold)
        assert value == now


# --- Theorem 3.3 and the error dynamics: the input changed -----------------------------------

def test_theorem33_decay_flips_without_the_lth_derivative(theory):
    """The decay rate of the error under the full law (3.8) matches the slowest pole; given,
    in the independent solve, the damped law without ÿ* in its place, the same measure
    finds no decay."""
    from theory.laws import damped_law
    assert _verdict("theorem31_feedforward", SimpleNamespace(theory=theory)) == "holds"
    pend = theory["pendulum"]
    s = pend.system
    law = damped_law(s, pend.gains, (2.5, 1.2))
    fed = _confirmed(theory, "confirmation", s, theory["theorem31"], law, law,
                     pend.parameter_values)
    m = BY_ID["theorem31_feedforward"].evaluate(SimpleNamespace(theory=fed))
    assert m.verdict == "does not hold" and abs(m.value) < 0.1, m.value


def test_the_critical_period_moves_with_the_gains():
    from paper_figures.claims.paper import _critical_period
    assert _critical_period(None)[0] == pytest.approx(2 / 3, rel=1e-9)
    # λ1 = 4, μ1 = 3: the first Jury condition, 2/λ1, binds instead of 2λ1/μ1
    assert _critical_period(None, gains=(4.0, 3.0))[0] == pytest.approx(0.5, rel=1e-6)


def test_the_steady_lag_moves_at_first_order_in_the_period():
    from theory import ErrorDynamics
    ed = ErrorDynamics((CTRL.lam1, CTRL.mu1))

    def lag(T):
        robot = SimpleNamespace(steady=ed.steady_state_circle(T))
        return BY_ID["steady_lag"].evaluate(SimpleNamespace(robot=robot)).value
    assert lag(0.025) / lag(0.05) == pytest.approx(0.5, abs=0.05)


# --- Sections 4-5: runs with another input -------------------------------------------------

@pytest.fixture(scope="module")
def robot_results():
    from paper_figures.robot_runs import compute
    return compute(10.0, sweep_periods=False, theorem32=False, report_runs=False,
                   mechanism=False)


def test_the_continuous_run_leaves_the_prediction_with_other_gains(robot_results):
    """(4.5) predicts the continuous run to 1e-13 with the gains it was run with; a run with
    λ1 = μ1 = 4 against the same prediction is off by far more than 1e-6."""
    import dataclasses
    robot = robot_results
    assert _verdict("fig2_continuous_prediction", SimpleNamespace(robot=robot)) == "holds"
    other = simulate_continuous(dataclasses.replace(CTRL, lam1=4.0, mu1=4.0), 10.0)
    moved = dataclasses.replace(robot, runs=dict(robot.runs, continuous=other))
    m = BY_ID["fig2_continuous_prediction"].evaluate(SimpleNamespace(robot=moved))
    assert m.verdict == "does not hold" and m.value > 1e-3, m.value


def test_the_switch_time_flips_when_the_run_had_another_orientation_gain(robot_results):
    """The first switch is at ln(D(0)/D_s)/λ2 for the λ2 the run used; a run with λ2 = 4
    read against the paper's λ2 = 2 switches at half the time."""
    import dataclasses
    robot = robot_results
    assert _verdict("switch_time", SimpleNamespace(robot=robot)) == "holds"
    fast = simulate_continuous(dataclasses.replace(CTRL, lam2=4.0), 3.0)
    moved = dataclasses.replace(robot, runs=dict(robot.runs, continuous=fast))
    m = BY_ID["switch_time"].evaluate(SimpleNamespace(robot=moved))
    assert m.verdict == "does not hold"
    assert m.value == pytest.approx(0.5 * np.log(fast.d_a[0] ** 2 / 2 / CTRL.D_s) / 2.0,
                                    rel=1e-4)


def test_the_density_invariance_flips_for_a_change_that_is_not_a_scaling(robot_results):
    """A uniform density scales A and B alike, and the run does not change (to 1e-13);
    removing gravity is not such a scaling, and the same measure sees it."""
    import dataclasses
    robot = robot_results
    base = simulate(CTRL, 10.0)
    denser = simulate(VelocityAccelerationController(paper_robot(density=1000.0)), 10.0)
    weightless = simulate(VelocityAccelerationController(paper_robot(gravity=0.0)), 10.0)
    name = "density 1000 kg/m³"
    for run, verdict in ((denser, "holds"), (weightless, "does not hold")):
        choices = {"paper reconstruction": base, name: run}
        moved = dataclasses.replace(robot, choices=choices)
        assert BY_ID["density_invariance"].evaluate(
            SimpleNamespace(robot=moved)).verdict == verdict
    # and the no-gravity claim's value is the weightless run's, not the paper's
    moved = dataclasses.replace(robot, choices={"paper reconstruction": base,
                                                "no gravity": weightless})
    assert BY_ID["no_gravity_end"].evaluate(SimpleNamespace(robot=moved)).value == \
        pytest.approx(weightless.err[-1], rel=1e-12)
    assert abs(weightless.err[-1] - base.err[-1]) > 1e-3


def test_the_joint_speed_falls_with_null_space_damping(robot_results):
    """The peak joint speed of the Q-held run, a new result: the self-motion is part of it,
    and damping it lowers the peak."""
    import dataclasses

    from robot.studies.variants import NullSpaceDamping, variant_of
    robot = robot_results
    paper = BY_ID["speed_torque"].evaluate(SimpleNamespace(robot=robot)).value
    damped = simulate(variant_of(CTRL, NullSpaceDamping, null_damping=2.0), 10.0)
    moved = dataclasses.replace(robot, runs=dict(robot.runs, torque=damped))
    assert BY_ID["speed_torque"].evaluate(SimpleNamespace(robot=moved)).value < paper


def test_the_mass_mismatch_claim_holds_once_the_mismatch_is_removed():
    """A plant 5 % lighter than the model: the paper's law diverges (the claim fails); the
    same measure on the plant equal to the model finds the nominal late error (it holds)."""
    from robot.studies.degradation import mismatch_sweep
    points = mismatch_sweep(CTRL, [0.95], 10.0)
    nominal = next(m for m in points if m.factor == 1.0)

    def row(factor, m):
        return {"factor": factor, "status": m.point.status, "t_end": m.point.t_end,
                "late": m.point.final_error}

    def verdict(m):
        rec = [row(1.0, nominal), row(0.95, m)]
        return BY_ID["degr_mass_0_95"].evaluate(SimpleNamespace(
            studies={"degradation": {"mismatch": rec}})).verdict
    heavy = next(m for m in points if m.factor == 0.95)
    assert heavy.point.status != "ok"
    assert verdict(heavy) == "does not hold" and verdict(nominal) == "holds"


def test_an_imperfection_claim_holds_once_the_imperfection_is_removed():
    """θ̇ from filtered differences (τ = 0.1 s): the late error grows about twelvefold (the
    claim fails); the exact θ̇, the imperfection removed, gives ratio 1 (it holds)."""
    from robot.studies.comparison import measure
    from robot.studies.degradation import imperfection_run
    case = ("joint", "filtered", 0.0, 0)
    nominal = measure("paper", simulate(CTRL, 10.0))
    filtered = imperfection_run(case, CTRL, 10.0)

    def scalars(r):
        return {k: v for k, v in vars(r).items() if k not in ("t", "err", "d_a")}

    def claim_on(run):
        rec = {"nominal": scalars(nominal), "cases": [(case, scalars(run), None)]}
        return BY_ID["degr_joint_filtered_0"].evaluate(SimpleNamespace(
            studies={"degradation": {"imperfections": rec}}))
    m = claim_on(filtered)
    assert m.verdict == "does not hold" and m.value > 10, m.value
    m = claim_on(nominal)
    assert m.verdict == "holds" and m.value == pytest.approx(1.0, rel=1e-12)


def test_the_delay_shortens_the_critical_period_and_only_the_delay():
    """T_c with a one-period delay over T_c without: below 1 with the delay, exactly 1 when
    the delayed loop is given no delay."""
    from theory import ErrorDynamics
    gains = (CTRL.lam1, CTRL.mu1)

    def value(delay):
        tc = (ErrorDynamics(gains).critical_sampling_period(),
              ErrorDynamics(gains, delay=delay).critical_sampling_period())
        return BY_ID["degr_delay_Tc"].evaluate(SimpleNamespace(
            studies={"degradation": {"theory": {"Tc": tc}}})).value
    assert value(1) < 0.9 and value(0) == pytest.approx(1.0, rel=1e-12)


def test_the_comparison_claims_flip_with_the_plant_and_the_period():
    """The comparison's Fig. 2 measure of the paper's law fails on a plant 5 % heavier than
    its model; its Fig. 3 measure, failing at T = 0.05 s with Q held, holds with θ̈ held at
    T = 0.01 s (both runs reach their end)."""
    from robot.studies.comparison import measure
    from robot.studies.degradation import scaled_plant

    def claim_on(cid, run):
        row = {k: v for k, v in vars(measure("paper", run)).items()
               if k not in ("t", "err", "d_a")}
        return BY_ID[cid].evaluate(SimpleNamespace(studies={"comparison": {"paper": row}}))
    paper = simulate(CTRL, 10.0)
    heavy = simulate(CTRL, 10.0, plant=scaled_plant(MODEL, 1.05))
    fine = simulate(CTRL, 10.0, period=0.01, hold="acceleration")
    assert heavy.ok and fine.ok
    assert claim_on("compare_paper_fig2", paper).verdict == "holds"
    assert claim_on("compare_paper_fig2", heavy).verdict == "does not hold"
    assert claim_on("compare_paper_fig3", paper).verdict == "does not hold"
    assert claim_on("compare_paper_fig3", fine).verdict == "holds"


def test_the_reach_margin_flips_with_shorter_upper_links():
    """The circle's path needs 7.01 m of the paper arm's 7.8 m (margin 0.112 ≥ 0.1); upper
    links 0.3 m and 0.2 m shorter leave a margin below 0.1 on the same path rule."""
    from robot.studies.convergence import path_reach

    def claim_on(model):
        rc = path_reach(model, VelocityAccelerationController(model), 10.0)
        rec = {"reach_margin": rc.margin, "needed": rc.needed, "reach": rc.reach}
        return BY_ID["recon_paper_reach"].evaluate(SimpleNamespace(
            studies={"reconstructions": {"paper": rec}}))
    assert claim_on(MODEL).verdict == "holds"
    short = claim_on(paper_robot(lengths=(1.0, 3.2, 2.8, 0.8, 0.5)))
    assert short.verdict == "does not hold" and 0 < short.value < 0.1, short.value


def test_the_real_arm_fig2_claim_flips_on_a_heavier_plant():
    """UR5 on its scaled circle: within the bound with the plant equal to the model; a plant
    20 % heavier runs to the end (1.05 diverges, no flip) and misses it by far."""
    from robot.arms import ARMS, START_POSTURES, scaled_circle
    from robot.paper import APPROACH_RATIO
    from robot.studies.degradation import scaled_plant
    from robot.studies.metrics import approach
    model, th0 = ARMS["ur5"](), START_POSTURES["ur5"]
    target = scaled_circle(model, th0)
    ctrl = VelocityAccelerationController(model, target=target)

    def claim_on(plant):
        r = simulate(ctrl, 10.0, hold="torque", theta0=th0, phi0=np.zeros(model.gripper_dof),
                     plant=plant)
        assert r.ok, r.message
        rec = {"radius": target.radius, "torque": {
            "status": r.status, "t_end": float(r.t[-1]),
            "approach": approach(r, APPROACH_RATIO * target.radius)._asdict()}}
        return BY_ID["arm_ur5_fig2_torque"].evaluate(SimpleNamespace(
            studies={"real_arms": {"ur5": rec}}))
    assert claim_on(None).verdict == "holds"
    assert claim_on(scaled_plant(model, 1.2)).verdict == "does not hold"


def test_the_convergence_order_vanishes_when_the_law_drops_its_feedforward():
    """θ̈ held: the sampled runs approach the continuous (4.5) at about first order in T;
    without p̈* they approach another loop, and the distance to (4.5)'s error does not
    shrink at all (order ≈ 0)."""
    from robot.studies.convergence import period_convergence
    from robot.studies.variants import NoFeedforward, variant_of
    periods = (0.02, 0.01, 0.005)

    def orders(ctrl):
        c = period_convergence(ctrl, periods, hold="acceleration")
        res = SimpleNamespace(studies={"convergence": {"acceleration": c}})
        return [BY_ID[f"order_acceleration_{w}"].evaluate(res).value for w in ("slope", "last")]
    assert all(0.8 < o < 1.5 for o in orders(CTRL))
    assert all(abs(o) < 0.05 for o in orders(variant_of(CTRL, NoFeedforward)))


# --- the Fig. 3 budget of (4.6): its quadrature and its dead zone ------------------------------

@pytest.fixture(scope="module")
def q_held():
    return simulate(CTRL, 10.0)


def test_the_budget_closes_only_with_enough_quadrature_nodes(q_held):
    """Σ terms = ΔD per period to 1e-13 with ten Gauss–Legendre nodes; with two the
    quadrature error alone (about 1e-6) breaks the 1e-8 closure."""
    from robot.studies.mechanism import direction_budget

    def claim_on(nodes):
        b = direction_budget(CTRL, q_held, nodes=nodes)
        return BY_ID["budget_closure_torque"].evaluate(SimpleNamespace(
            robot=SimpleNamespace(budgets={"torque": b})))
    assert claim_on(10).verdict == "holds"
    m = claim_on(2)
    assert m.verdict == "does not hold" and m.value > 1e-7, m.value


def test_no_onset_starts_in_the_dead_zone_once_the_dead_zone_is_gone():
    """The share of the rises of d_a through 0.1 that start in the dead zone: 0.75 with
    the paper's D_s; with D_s = 1e-9 the law never rests and the share is 0 (the rises
    remain, from the hold)."""
    import dataclasses

    from robot.studies.mechanism import direction_budget
    tiny = dataclasses.replace(CTRL, D_s=1e-9)
    b = direction_budget(tiny, simulate(tiny, 10.0))
    m = BY_ID["budget_dead_zone_torque"].evaluate(SimpleNamespace(
        robot=SimpleNamespace(budgets={"torque": b})))
    assert b.exceeding().sum() >= 1 and m.value == 0.0, m


def test_the_gripper_terms_cancel_once_every_onset_starts_at_rest(q_held):
    """The shares of (4.6)'s terms over the periods in which d_a rises through 0.1 (rule:
    new result). With the paper's D_s the law and hold terms leave a net share of about
    −0.06. With D_s = 0.0055, just above the claim level's D = 0.1²/2 = 0.005, every such
    period starts with d_a < 0.1, so in the dead zone: φ̇ is held at 0 for the whole period,
    the hold term is minus the law term, and the arm's three terms carry all of ΔD."""
    import dataclasses

    from robot.studies.mechanism import TERMS, direction_budget

    def shares(ctrl, run=None):
        run = simulate(ctrl, 10.0) if run is None else run
        res = SimpleNamespace(robot=SimpleNamespace(
            budgets={"torque": direction_budget(ctrl, run)}))
        return {term: BY_ID[f"budget_{term}_torque"].evaluate(res).value for term in TERMS}
    paper = shares(CTRL, q_held)
    rest = shares(dataclasses.replace(CTRL, D_s=0.0055))
    assert abs(paper["law"] + paper["hold"]) > 0.02, paper
    assert abs(rest["law"] + rest["hold"]) < 1e-6, rest
    assert abs(rest["hold"]) > 0.5                     # the terms are there; they cancel
    assert abs(rest["target"] + rest["task"] + rest["null"] - 1.0) < 1e-6, rest


# --- Theorem 3.1 on Modern Robotics' law: the separate solves with other gains --------

def test_the_modern_robotics_claims_flip_when_the_solves_run_other_gains():
    """The six-joint study's measure on a two-joint arm over 0.5 s (the same code, seconds
    instead of minutes). The built target fed, in new LSODA solves, to Modern Robotics' law
    with gains other than the ones it was built for (K_p = 8, K_d = 6): without θ̈_d the
    error no longer stays at e0, and with θ̈_d it no longer follows ‖e0‖(2e^−t − e^−2t)
    (that curve is K_p = 2, K_d = 3's)."""
    pytest.importorskip("modern_robotics")
    from paper_figures.beyond import mr_six_joint_record
    from robot.model import random_arm
    from robot.studies.foreign_laws import (MRTheorem31, joint_space_system,
                                            mr_computed_torque, mr_theorem31)
    from theory.closed_loop import confirm_untrackable
    from theory.integrate import SolverSettings
    model = random_arm(2, seed=4)
    offset = np.full(2, 0.05)
    r = mr_theorem31(model, np.zeros(2), offset, 0.5)
    e0 = float(np.linalg.norm(offset))

    def verdicts(run):
        rec = dict(mr_six_joint_record(run, e0))
        res = SimpleNamespace(studies={"mr_six_joint": rec})
        return [_verdict(k, res) for k in ("mr6_theorem31", "mr6_feedforward")]
    assert verdicts(r) == ["holds", "holds"]
    other = confirm_untrackable(joint_space_system(model), r.counterexample,
                                mr_computed_torque(model, 8.0, 6.0, False),
                                mr_computed_torque(model, 8.0, 6.0, True),
                                settings=SolverSettings(method="LSODA", rtol=1e-10, atol=1e-10))
    assert verdicts(MRTheorem31(r.counterexample, other)) == ["does not hold", "does not hold"]


# --- the remedy study: a shorter period in place of the study's 0.05 s ---------------------

@pytest.fixture(scope="module")
def remedy_rows():
    """Rows of the remedy study (robot.studies.remedies.remedy_run), θ̈ held for speed
    where the claim allows: null-space damping k = 2 at T = 0.05 and 0.01 s, and the pair
    of the study that gives the claim (k = 2 + the drift-cancelling dead zone, Q held) with
    its θ̈-held run at T = 0.05 and 0.01 s."""
    from robot.studies.remedies import remedy_list, remedy_run
    ctrl = VelocityAccelerationController(MODEL)
    by = {r.name: r for r in remedy_list()}
    k2 = by["null-space damping k = 2"]
    pair = by["null-space damping k = 2 + dead zone cancels the drift"]
    return {"k2": remedy_run(ctrl, k2, "acceleration"),
            "k2_short": remedy_run(ctrl, k2, "acceleration", period=0.01),
            "pair_q": remedy_run(ctrl, pair, "torque"),
            "pair_a": remedy_run(ctrl, pair, "acceleration"),
            "pair_a_short": remedy_run(ctrl, pair, "acceleration", period=0.01)}


def test_a_remedy_claim_flips_with_a_shorter_period(remedy_rows):
    key = "null_space_damping_k_2_acceleration"

    def verdict(row):
        return _verdict(f"remedy_{key}", SimpleNamespace(studies={"remedies": {key: row}}))
    assert verdict(remedy_rows["k2"]) == "does not hold"           # 0.13 at T = 0.05 s
    assert verdict(remedy_rows["k2_short"]) == "holds"             # below 0.1 at 0.01 s


def test_the_pair_count_moves_by_the_runs_made_to_hold(remedy_rows):
    """The count reads only the pair rows: 1 with the study's pair in both holds (Q held
    gives the claim, θ̈ held does not), 2 once the θ̈-held run has T = 0.01 s, 0 with only
    the θ̈-held run at 0.05 s; the single remedy's row never counts."""
    claim = BY_ID["remedy_pairs_count"]

    def count(*names):
        rows = {f"{n}_{remedy_rows[n]['hold']}_{i}": remedy_rows[n] for i, n in enumerate(names)}
        return claim.evaluate(SimpleNamespace(studies={"remedies": rows})).value
    assert count("pair_q", "pair_a", "k2_short") == 1
    assert count("pair_q", "pair_a_short", "k2_short") == 2
    assert count("pair_a") == 0


# --- the registry: every family is here or named below -------------------------------------

FLIPPED = {"_theorem31_deviation", "_theorem32_infimum", "_robot_theorem32",
           "_printed_reading_a", "_symbolic_failures", "_alpha_gap", "_approach",
           "_late_max", "_robust", "_delay", "_excursions", "_sweep_late", "_angle",
           "_dense_max", "_long_end", "_feedforward_decay", "_critical_period", "_steady_lag",
           "_prediction_gap", "_switch_time_gap", "_choice_gap", "_choice_end", "_joint_speed",
           "_mass", "_imperfection", "_delay_tc", "_payload_scale", "_measure", "_recon",
           "_arm", "_order", "_budget_closure", "_budget_start_in_dead_zone", "_mr6",
           "_remedy", "_pair_count", "_budget_share"}


def test_every_claim_family_is_flipped_here():
    """A new measure function is a new family: it fails here until a flip test is added."""
    families = {_family(c) for c in CLAIMS}
    assert families == FLIPPED, ("without a flip test", families - FLIPPED,
                                 "listed but not in the registry", FLIPPED - families)


# --- every reading of the sampled Fig. 2 and Fig. 3 families: one input change per hold ----

def _sampled(ctrl, hold):
    run = simulate(ctrl, 10.0, hold=hold)
    assert run.ok
    return SimpleNamespace(robot=SimpleNamespace(runs={hold: run}, controller=ctrl))


def test_fig2_with_theta_held_flips_with_a_slower_error_equation():
    """θ̈ held imposes the law's acceleration, so a wrong plant does not reach it; gains
    (λ1, μ1) = (1, 0.25), a double pole at −0.5 instead of −1 and −2, leave the error above
    the bound after 10 s."""
    assert _verdict("fig2_end_acceleration", _sampled(CTRL, "acceleration")) == "holds"
    slow = VelocityAccelerationController(MODEL, **SLOW_GAINS)
    m = BY_ID["fig2_end_acceleration"].evaluate(_sampled(slow, "acceleration"))
    assert m.verdict == "does not hold" and m.value > 0.1


def test_fig3_with_theta_held_holds_for_a_target_at_half_the_speed():
    """With θ̈ held the target's turning decides: at half the paper's angular speed the
    claim, its angle and the excursions all flip. With Q held they do not, not even for a
    target at rest: there the arm's own motion turns n (the budget rows)."""
    import dataclasses
    slower = dataclasses.replace(CTRL, target=dataclasses.replace(CTRL.target,
                                                                   omega=np.pi / 4))
    still = dataclasses.replace(CTRL, target=dataclasses.replace(CTRL.target, omega=0.0))
    paper, half = _sampled(CTRL, "acceleration"), _sampled(slower, "acceleration")
    for cid in ("fig3_acceleration", "angle_acceleration"):
        assert _verdict(cid, paper) == "does not hold", cid
        assert _verdict(cid, half) == "holds", cid
    assert BY_ID["excursions_acceleration"].evaluate(paper).value > 0
    assert BY_ID["excursions_acceleration"].evaluate(half).value == 0
    assert _verdict("fig3_torque", _sampled(still, "torque")) == "does not hold"


def test_fig3_with_q_held_holds_with_the_remedy_pair():
    """With Q held the pair null-space damping k = 2 + the drift-cancelling dead zone gives
    the claim at the samples, and its angle."""
    from robot.studies.variants import DriftDeadZone, NullSpaceDamping, variant_of
    pair = variant_of(CTRL, NullSpaceDamping, DriftDeadZone, null_damping=2.0)
    paper, fixed = _sampled(CTRL, "torque"), _sampled(pair, "torque")
    for cid in ("fig3_torque", "angle_torque"):
        assert _verdict(cid, paper) == "does not hold", cid
        assert _verdict(cid, fixed) == "holds", cid
