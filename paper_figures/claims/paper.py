"""The paper's own claims (Sections 3–5): what it says, how this package measures it, the
rule; and :class:`Results`, what every claim is measured on."""
from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import numpy as np

from robot.paper import (APPROACH_BOUND, APPROACH_WINDOW, CLAIM_LEVEL, CLAIM_TIME, HOLDS, LAM1,
                         MU1, PERIOD)
from robot.simulate import period_settings
from robot.studies.mechanism import TERMS, dense_direction_error, excursions
from robot.studies.metrics import approach, late_direction_error
from .registry import Claim

from ..robot_runs import GRASP_RADIUS, LONG_RUNS, SWEEP_PERIODS

__all__ = ["Results", "claims", "CONSTANT_TOL", "REACH_TOL", "BOUND_RTOL", "SOLVE_RTOL",
           "constant_error_deviation", "bound_ratio", "printed_alpha", "dead_zone_angle"]

#: the tolerance of "the error stays constant" (Theorem 3.1) and of the robot's (4.5) check
CONSTANT_TOL = 1e-8
#: "p approaches p*": the package's bound (robot.paper.APPROACH_BOUND; the paper gives none)
REACH_TOL = APPROACH_BOUND
#: a bound holds when the infimum is at least bound × (1 − BOUND_RTOL) (rounding)
BOUND_RTOL = 1e-9
#: the same for a bound measured by an independent solve (Radau, rtol = atol = 1e-10: its
#: error over a horizon of seconds reaches about 1e-9 of the state)
SOLVE_RTOL = 1e-8


@dataclass(frozen=True)
class Results:
    """What the claims are measured on: the theory figures' data (with the symbolic checks),
    the robot runs (:class:`paper_figures.robot_runs.RobotResults`), and the studies of
    ``--all`` (None when not run)."""

    theory: dict | None = None
    robot: object | None = None
    studies: object | None = None


# --- Section 3 -------------------------------------------------------------------------

def _symbolic_failures(results, key):
    checks = results.theory["symbolic"]
    bad = [n for n, c in checks.items() if not c[key]]
    return len(bad), f"{len(checks)} examples ({', '.join(checks)}); not zero: " \
        f"{', '.join(bad) or 'none'}"


def _printed_reading_a(results):
    checks = results.theory["symbolic"]
    nonzero = [n for n, c in checks.items() if not c["A"]]
    exact = all(c["A_is_J_drift"] for c in checks.values())
    return len(nonzero), (f"residual non-zero in {len(nonzero)} of {len(checks)} examples; "
                          f"equal to J f̃ exactly in {'all' if exact else 'not all'}")


def constant_error_deviation(run, e0):
    """Theorem 3.1's measure on a closed-loop run: max_t ‖e(t) − e0‖ / max(1, ‖e0‖), 0 when
    the law keeps the error where the constructed target put it.

    Parameters
    ----------
    run : theory.closed_loop.ClosedLoopResponse
        A solve of (3.3) driven by the target (``error`` = y − y*, one row per time).
    e0 : array (m,)
        The error the construction predicts, g(x0) − y0.

    Returns
    -------
    float
    """
    e0 = np.asarray(e0, dtype=float)
    dev = np.linalg.norm(np.asarray(run.error) - e0, axis=-1)
    return float(dev.max() / max(1.0, float(np.linalg.norm(e0))))


def bound_ratio(run, bound):
    """Theorem 3.2's measure on a closed-loop run: inf_t ‖e(t)‖ / a (≥ 1 when the law never
    comes closer to the target than the bound a).

    Parameters
    ----------
    run : theory.closed_loop.ClosedLoopResponse
        A solve of (3.3) driven by the target.
    bound : float
        a.

    Returns
    -------
    float
    """
    return float(np.linalg.norm(np.asarray(run.error), axis=-1).min() / bound)


def _theorem31_deviation(results):
    cx, cf = results.theory["theorem31"], results.theory["confirmation"]
    run = cf.without_feedforward
    return constant_error_deviation(run, cx.error[0]), (
        f"pendulum, damped law without ÿ*, over {run.t[-1]:g} s: a Radau solve of (3.3) "
        f"from x̃(0) fed the constructed target; the construction's own deviation "
        f"{cx.relative_deviation:.1e}")


def _feedforward_decay(results):
    """The decay rate of ‖e‖ over the second half of the run, over the slowest rate of the
    error equation of the example's gains (1: the error dies as Theorem 3.3 says)."""
    from theory.error_dynamics import ErrorDynamics
    cf = results.theory["confirmation"].with_feedforward
    t, e = cf.t, cf.error_norm
    half = t >= t[-1] / 2
    rate = -np.log(e[-1] / e[half][0]) / (t[-1] - t[half][0])
    slowest = -np.max(ErrorDynamics(results.theory["pendulum"].gains).poles().real)
    return rate / slowest, (f"‖e‖ = {e[-1]:.1e} at t = {t[-1]:g} s; decay rate {rate:.3f}/s, "
                            f"slowest pole −{slowest:.3f}")


def _theorem32_infimum(results):
    ws, cf = results.theory["theorem32"], results.theory["confirmation32"]
    run = cf.without_feedforward
    return bound_ratio(run, ws.known_bound), (
        f"two-link arm, a = {ws.known_bound:g} m, over {run.t[-1]:g} s: a Radau solve of (3.3) "
        f"from x̃(0) fed the constructed target; the construction's own infimum "
        f"{ws.infimum:.12f} m; the full law (3.8) on the same target: "
        f"{cf.with_feedforward.error_norm[-1]:.1e} m at the end")


def _critical_period(results, gains=(LAM1, MU1)):
    """T_c of the idealised sampled loop of (4.5) with the paper's gains (λ1, μ1)."""
    from theory.error_dynamics import ErrorDynamics
    return ErrorDynamics(gains).critical_sampling_period(), "closed form min(2/λ1, 2λ1/μ1)"


def _steady_lag(results):
    r = results.robot
    ss = r.steady
    return ss.at_samples, f"between samples {ss.min:.4f}–{ss.max:.4f}"


# --- Sections 4-5: the robot -------------------------------------------------------------

def _stopped(r):
    """Why a run that did not reach its horizon gives no value (None if it did)."""
    return None if r.status == "ok" else f"the run stopped ({r.status}): {r.message}"


def _approach(results, run):
    r = results.robot.runs[run]
    if _stopped(r):
        return None, _stopped(r)
    a = approach(r, REACH_TOL, APPROACH_WINDOW)
    return a.late_max, f"{a.describe()}; from {r.err[0]:.3f} m at 0 s, {r.err[-1]:.4f} m at " \
        f"{r.t[-1]:g} s"


def _prediction_gap(results):
    r = results.robot
    cont = r.runs["continuous"]
    return float(np.max(np.abs(cont.err - r.prediction))), f"over {cont.t[-1]:g} s"


def _late_max(results, run):
    r = results.robot.runs[run]
    if _stopped(r):
        return None, _stopped(r)
    late = late_direction_error(r)
    if late is None:
        return None, "run shorter than 2.5 s"
    detail = f"fraction of samples above 0.1: {late.fraction_above:.2f}"
    if run == "continuous":
        detail += "; " + _initial_direction(results)
    if run == "grasp":
        detail += (f"; n* frozen at t = {r.grasp_time:g} s" if r.grasp_time is not None
                   else "; never inside the radius")
    return late.max, detail


def _dense_max(results, run):
    budget = results.robot.budgets.get(run)
    if budget is None:
        return None, "not computed"
    r = results.robot.runs[run]
    if not (r.t > CLAIM_TIME).any():
        return None, "run shorter than 2.5 s"
    at_samples, dense = dense_direction_error(budget, r)
    return dense, f"at the samples {at_samples:.3f}; 10 Gauss nodes per period"


def _initial_direction(results):
    """What the continuous-time Fig. 3 claim rests on: while (4.9) is active d_a falls as
    d_a(0) e^(−λ2 t/2), and once D reaches D_s it slides there (d_a = √(2 D_s) < 0.1); so
    the claim holds exactly when d_a(0) < 0.1 e^(λ2 · 2.5 s / 2), a number this arm's
    geometry, θ0 and φ0 fix."""
    r = results.robot.runs["continuous"]
    lam2 = results.robot.controller.lam2
    limit = CLAIM_LEVEL * np.exp(lam2 * CLAIM_TIME / 2)
    return (f"it rests on d_a(0) = {r.d_a[0]:.3f} (this arm, θ0, φ0): with d_a(0) above "
            f"0.1 e^(λ2 · 2.5 s / 2) = {limit:.3f} it would fail")


def _angle(results, run):
    late = late_direction_error(results.robot.runs[run])
    if late is None:
        return None, "run shorter than 2.5 s"
    detail = "2 sin⁻¹(d_a/2) at max d_a"
    if run == "continuous":
        detail += "; " + _initial_direction(results)
    return float(np.degrees(2 * np.arcsin(late.max / 2))), detail


def _switch_time_gap(results):
    r = results.robot
    cont, ctrl = r.runs["continuous"], r.controller
    if not cont.events:
        return None, "no switch within the run"
    closed = np.log(cont.d_a[0] ** 2 / 2 / ctrl.D_s) / ctrl.lam2
    t = cont.events[0][0]
    return abs(t - closed), f"switch at {t:.4f} s, closed form ln(D(0)/D_s)/λ2 = {closed:.4f} s"


def printed_alpha(D_s):
    """The angle bound as printed at the end of Section 4, sin⁻¹√(D_s/2) (rad).

    Parameters
    ----------
    D_s : float
        The dead zone.

    Returns
    -------
    float
    """
    return float(np.arcsin(np.sqrt(D_s / 2)))


def dead_zone_angle(controller, tol=1e-12):
    """The largest angle between n and n* that the controller's dead zone leaves alone,
    found by bisection on the law itself (whether its (4.9) sets φ̇ at D = ½‖n* − n‖² of
    unit vectors at that angle, with its ``dead_zone_level``): what the bound should be.

    Parameters
    ----------
    controller : VelocityAccelerationController
    tol : float
        The bisection's tolerance (rad).

    Returns
    -------
    float
    """
    def inside(psi):
        n_star, n = np.array([1.0, 0.0, 0.0]), np.array([np.cos(psi), np.sin(psi), 0.0])
        return 0.5 * float((n_star - n) @ (n_star - n)) < controller.dead_zone_level(True)
    lo, hi = 0.0, np.pi
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if inside(mid) else (lo, mid)
    return lo


def _alpha_gap(results, printed=printed_alpha):
    ctrl = results.robot.controller
    bound, alpha = np.degrees(dead_zone_angle(ctrl)), np.degrees(printed(ctrl.D_s))
    return bound - alpha, (f"printed {alpha:.2f}°; the law's dead zone reaches "
                           f"{bound:.2f}° (= 2 sin⁻¹√(D_s/2))")


def _robot_theorem32(results):
    demo = results.robot.theorem32
    cx, cf = demo.counterexample, demo.confirmation
    run = cf.without_feedforward
    return bound_ratio(run, demo.bound), (
        f"a = 2l = {demo.bound:g} m, over {run.t[-1]:g} s: a Radau solve of (3.3) fed the "
        f"constructed target; the construction's own infimum {cx.infimum:.12f} m; the full "
        f"law: {cf.with_feedforward.error_norm[-1]:.1e} m at {cf.with_feedforward.t[-1]:g} s")


def _sweep_late(results, hold, period):
    pts = [p for p in results.robot.sweep.get(hold, ()) if np.isclose(p.value, period)]
    if not pts or pts[0].late_direction is None:
        return None, "not run"
    p = pts[0]
    if p.status != "ok":
        return None, f"the run stopped ({p.status}) at {p.t_end:g} s"
    return p.late_direction.max, f"status {p.status}; ‖p* − p‖ at the end {p.end_error:.4f} m"


def _joint_speed(results, run):
    r = results.robot.runs[run]
    return float(np.linalg.norm(r.dtheta, axis=1).max()), (
        f"null-space part up to {r.null_speed.max():.2f} rad/s; cond J up to {r.cond_J.max():.2f}")


def _long_end(results, name):
    r = results.robot.long.get(name)
    if r is None:
        return None, "not run (needs t_final ≥ 10 s)"
    return r.t[-1], f"{r.status}: {r.message}"


def _choice_gap(results, name):
    ch = results.robot.choices
    if name not in ch:
        return None, "not run"
    base = next(iter(ch.values()))
    return abs(ch[name].err[-1] - base.err[-1]), (
        f"‖p* − p‖ at the end {ch[name].err[-1]:.6f} m against {base.err[-1]:.6f} m")


def _choice_end(results, name):
    ch = results.robot.choices
    if name not in ch:
        return None, "not run"
    r = ch[name]
    late = late_direction_error(r)
    return r.err[-1], (f"max d_a for t > 2.5 s {late.max:.3f}" if late else "") + \
        f"; status {r.status}"


def _exceeding(results, run):
    """(budget, mask of the periods after 2.5 s in which d_a rises to 0.1) or (None, why)."""
    b = results.robot.budgets.get(run)
    if b is None:
        return None, "not computed"
    ex = b.exceeding(CLAIM_LEVEL, CLAIM_TIME)
    if not ex.any():
        return None, "no period after 2.5 s in which d_a rises to 0.1"
    return b, ex


def _budget_share(results, run, term):
    """A term's share of ΔD, summed over the periods after 2.5 s in which d_a rises to 0.1."""
    b, ex = _exceeding(results, run)
    if b is None:
        return None, ex
    total = b.dD[ex].sum()
    share = b.term(term)[ex].sum() / total
    return share, f"{int(ex.sum())} periods, Σ ΔD = {total:.4f}"


def _budget_start_in_dead_zone(results, run):
    b, ex = _exceeding(results, run)
    if b is None:
        return None, ex
    return float(np.mean(~b.active[ex])), f"of {int(ex.sum())} periods"


def _excursions(results, run):
    r = results.robot.runs[run]
    if _stopped(r):
        return None, _stopped(r)
    ev = excursions(r, CLAIM_LEVEL, CLAIM_TIME)
    if not ev:
        return 0, "none"
    lengths = [e.samples for e in ev]
    return len(ev), (f"{sum(lengths)} samples above 0.1 in {len(ev)} excursions of "
                     f"{min(lengths)}–{max(lengths)} samples (peak {max(e.peak for e in ev):.3f});"
                     f" {sum(e.after_dead_zone for e in ev)} of {len(ev)} start after a sample in "
                     f"the dead zone; at every sample above 0.1 (4.9) is active, by "
                     f"construction (D > D_s there)")


def _budget_closure(results, run):
    b = results.robot.budgets.get(run)
    if b is None:
        return None, "not computed"
    return float(np.max(np.abs(b.closure))), f"{len(b.t)} periods"


def _c(id, paper, source, quantity, measure, group="robot", **kw):
    return Claim(id, paper, source, quantity, measure, group=group, **kw)


def _robot_claims():
    out = []
    integrator = f"{period_settings(PERIOD).method} 1e-10 per period"
    for run, name in HOLDS.items():
        reading = {"hold": name, "period": PERIOD, "reconstruction": "paper_robot()",
                   "integrator": integrator if run == "torque" else "exact"}
        out.append(_c(f"fig2_end_{run}", "p approaches p*", "Fig. 2",
                      f"worst ‖p* − p‖ over the last {APPROACH_WINDOW:g} s of the run (the "
                      f"bound is the package's)", partial(_approach, run=run), unit="m",
                      rule="below", threshold=REACH_TOL, reading=reading, fmt=".4f"))
        out.append(_c(f"fig3_{run}", "d_a < 0.1 for t > 2.5 s", "Fig. 3",
                      "max d_a for t > 2.5 s, at the samples", partial(_late_max, run=run),
                      rule="below", threshold=CLAIM_LEVEL, reading=reading))
        out.append(_c(f"fig3_dense_{run}", "d_a < 0.1 for t > 2.5 s", "Fig. 3",
                      "max d_a for t > 2.5 s, at and between the samples",
                      partial(_dense_max, run=run), rule="below", threshold=CLAIM_LEVEL,
                      reading=reading))
        out.append(_c(f"angle_{run}", "angle between p* − p and n below 6° for t > 2.5 s",
                      "Section 5", "max angle for t > 2.5 s", partial(_angle, run=run),
                      unit="°", rule="below", threshold=6.0, reading=reading, fmt=".2f"))
        out.append(_c(f"speed_{run}", "not shown", "not in the paper", "max ‖θ̇‖",
                      partial(_joint_speed, run=run), unit="rad/s", reading=reading,
                      fmt=".2f"))
        out.append(_c(f"budget_closure_{run}", "—", "(4.6)",
                      "max |Σ terms − ΔD| over the periods", partial(_budget_closure, run=run),
                      rule="at_most", threshold=1e-8, reading=reading, fmt=".1e"))
        out.append(_c(f"budget_dead_zone_{run}", "not in the paper", "Fig. 3 mechanism",
                      "fraction of the periods (t > 2.5 s) in which d_a rises to 0.1 that "
                      "start in the dead zone", partial(_budget_start_in_dead_zone, run=run),
                      reading=reading, fmt=".2f"))
        for term in TERMS:
            out.append(_c(f"budget_{term}_{run}", "not in the paper", "Fig. 3 mechanism",
                          f"share of the {term} term in ΔD over those periods",
                          partial(_budget_share, run=run, term=term), reading=reading,
                          fmt=".2f"))
        out.append(_c(f"excursions_{run}", "not in the paper", "Fig. 3 mechanism",
                      "excursions of d_a to 0.1 or above after 2.5 s, at the samples",
                      partial(_excursions, run=run), reading=reading, fmt="d"))
    cont = {"hold": "continuous time, sliding at D = D_s", "reconstruction": "paper_robot()"}
    out += [
        _c("fig2_continuous_prediction", "(4.5) holds whatever the robot", "(4.5)",
           "max |‖e‖ − the (4.5) prediction|", _prediction_gap, unit="m", rule="at_most",
           threshold=1e-6, reading=cont, fmt=".1e"),
        _c("fig3_continuous", "d_a < 0.1 for t > 2.5 s", "Fig. 3",
           "max d_a for t > 2.5 s", partial(_late_max, run="continuous"), rule="below",
           threshold=CLAIM_LEVEL, reading=cont),
        _c("angle_continuous", "angle between p* − p and n below 6° for t > 2.5 s",
           "Section 5", "max angle for t > 2.5 s", partial(_angle, run="continuous"), unit="°",
           rule="below", threshold=6.0, reading=cont, fmt=".2f"),
        _c("switch_time", "D = D(0) e^(−λ2 t) while the law is active", "(4.7)",
           "|first switch time − ln(D(0)/D_s)/λ2|", _switch_time_gap, unit="s",
           rule="at_most", threshold=1e-6, reading=cont, fmt=".1e"),
        _c("fig3_grasp", "not in the paper", "not in the paper",
           "max d_a for t > 2.5 s", partial(_late_max, run="grasp"), rule="below",
           threshold=CLAIM_LEVEL, reading={"hold": HOLDS["torque"], "period": PERIOD,
                                           "grasp radius": f"{GRASP_RADIUS:g} m"}),
        _c("erratum5_alpha", "α = sin⁻¹√(D_s/2)", "end of Section 4 (erratum 5)",
           "the angle the law's dead zone allows minus the printed α", _alpha_gap, unit="°",
           rule="erratum", threshold=1e-9, reading={"D_s": 0.0018}, fmt=".2f"),
        _c("theorem32_robot", "‖p* − p‖ ≥ a = 2l", "Theorem 3.2, Section 4",
           "inf ‖p* − p‖ / 2l in an independent solve, (4.4) without p̈*, p* = p(θ̃ + Δ)",
           _robot_theorem32, rule="at_least", threshold=1 - SOLVE_RTOL,
           reading={"reconstruction": "paper_robot() (l = 0.5 m)"}, fmt=".10f"),
        _c("density_invariance", "—", "reconstruction",
           "|Δ final ‖p* − p‖| with density 1000 instead of 300 kg/m³",
           partial(_choice_gap, name="density 1000 kg/m³"), unit="m", rule="at_most",
           threshold=1e-9, reading={"hold": HOLDS["torque"]}, fmt=".1e"),
        _c("no_gravity_end", "—", "reconstruction", "‖p* − p‖ at the end without gravity",
           partial(_choice_end, name="no gravity"), unit="m", reading={"hold": HOLDS["torque"]},
           fmt=".4f"),
    ]
    for run, name in HOLDS.items():
        for T in SWEEP_PERIODS:
            out.append(_c(f"fig3_{run}_T{T:g}", "d_a < 0.1 for t > 2.5 s", "Fig. 3",
                          "max d_a for t > 2.5 s, at the samples",
                          partial(_sweep_late, hold=run, period=T), rule="below",
                          threshold=CLAIM_LEVEL, reading={"hold": name, "period": T}))
    for name, claim_id in LONG_CLAIMS.items():
        out.append(_c(claim_id, "not shown", "not in the paper",
                      "the time the 40 s run reaches", partial(_long_end, name=name), unit="s",
                      reading={"hold": name, "horizon": "40 s"}, fmt=".2f"))
    return out


#: the long-horizon runs' claims: run → the claim's id (the ids the registry keeps)
LONG_CLAIMS = dict(zip(LONG_RUNS, ("long_Q_held", "long_thetadd_held",
                                   "long_Q_held_null-space_damping_k__2")))


def _theory_claims():
    return [
        _c("theorem33_corrected", "the law (3.8) gives the linear error equation",
           "Theorem 3.3", "worked examples whose symbolic residual is not zero",
           partial(_symbolic_failures, key="corrected"), rule="at_most", threshold=0,
           reading={"law": "(3.8) with −f̃ (corrected)"}, fmt="d", group="theory"),
        _c("erratum2_reading_a", "(3.8) as printed", "Theorem 3.3 (erratum 2)",
           "worked examples whose residual is not zero, f = φ", _printed_reading_a,
           rule="erratum", threshold=0, reading={"reading": "A: f = φ (the package's)"},
           fmt="d", group="theory"),
        _c("erratum2_reading_b", "(3.8) as printed", "Theorem 3.3 (erratum 2)",
           "worked examples whose residual is not zero, f = J f̃ + φ",
           partial(_symbolic_failures, key="B"), rule="erratum", threshold=0,
           reading={"reading": "B: f = J f̃ + φ"}, fmt="d", group="theory"),
        _c("theorem31_constant", "the error stays at g(x0) − y0", "Theorem 3.1",
           "max ‖e(t) − (g(x0) − y0)‖ / max(1, ‖g(x0) − y0‖) in an independent solve",
           _theorem31_deviation, rule="at_most", threshold=CONSTANT_TOL,
           reading={"integrator": "Radau 1e-10 (the construction: DOP853 1e-12)"},
           fmt=".1e", group="theory"),
        _c("theorem31_feedforward", "adding y*^(l) tracks the same target", "Theorem 3.3",
           "decay rate of ‖e‖ over the second half of the run / the slowest pole's",
           _feedforward_decay, rule="at_least", threshold=0.9,
           reading={"integrator": "Radau 1e-10"}, fmt=".3f", group="theory"),
        _c("theorem32_two_link", "‖y − y*‖ ≥ a = 2 l2", "Theorem 3.2",
           "inf ‖y − y*‖ / a in an independent solve", _theorem32_infimum, rule="at_least",
           threshold=1 - SOLVE_RTOL,
           reading={"system": "two-link arm, l2 = 0.6 m"}, fmt=".12f", group="theory"),
        _c("critical_period", "not discussed", "not in the paper",
           "T_c of the idealised sampled loop, λ1 = 3, μ1 = 2", _critical_period, unit="s",
           fmt=".4f", group="theory"),
        _c("steady_lag", "not discussed", "not in the paper",
           "steady lag of the idealised sampled loop on the circle at T = 0.05 s",
           _steady_lag, unit="m", reading={"period": PERIOD}, fmt=".4f"),
    ]


def claims():
    """The paper's claims: Section 3 (group ``"theory"``) and Sections 4–5 (``"robot"``).

    Returns
    -------
    list of paper_figures.claims.registry.Claim
    """
    return _theory_claims() + _robot_claims()
