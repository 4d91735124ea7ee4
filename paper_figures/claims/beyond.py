"""The claims of the studies beyond the paper (``python -m paper_figures --all``): the
remedies, convergence in T, the reconstructions, the real arms, the degradation and the
comparison of laws; all in group ``"all"``, measured on the plain data of
:func:`paper_figures.beyond.compute_studies`.
"""
from __future__ import annotations

from functools import partial

from robot.arms import ARMS
from robot.paper import (APPROACH_BOUND, APPROACH_RATIO, APPROACH_WINDOW, CLAIM_LEVEL,
                         HOLDS, PERIOD)
from robot.studies.alternatives import ALTERNATIVES
from robot.studies.comparison import LABELS
from robot.studies.degradation import IMPERFECTIONS, LOSS_FACTOR, imperfection_cases
from robot.studies.metrics import Approach
from robot.studies.remedies import REMEDIES, remedy_list
from robot.studies.robustness import LAW_LABELS, LAWS
from .registry import Claim

from ..beyond import (ARM_TEXT, case_text, ARM_THEOREM32_T, MASS_FACTORS, MR6_OFFSET,
                      MR6_T, RECON_TEXT, RECONSTRUCTIONS, slug)
from ..comparison import IMPORTED_ARM
from .paper import SOLVE_RTOL

__all__ = ["claims"]


def _get(results, *keys):
    v = results.studies
    if v is None:
        return None
    for k in keys:
        if not isinstance(v, dict) or k not in v:
            return None
        v = v[k]
    return v


def _remedy(results, key):
    row = _get(results, "remedies", key)
    if row is None:
        return None, "run python -m paper_figures --all"
    if row["status"] != "ok":
        return None, f"the run stopped ({row['status']}) at {row['t_end']:g} s"
    return row["max_d_a_dense"], (f"at the samples {row['max_d_a']:.3f}; final ‖p* − p‖ "
                                  f"{row['final_error']:.4f} m; {row['status']} at "
                                  f"{row['t_end']:g} s")


def _pair_count(results):
    """How many of the pair runs of the remedy study make the Fig. 3 claim hold (each pair
    in both holds; one representative per family of change)."""
    rows = _get(results, "remedies")
    if rows is None:
        return None, "run python -m paper_figures --all"
    single = {r.name for r in REMEDIES}
    pairs = {k: r for k, r in rows.items() if r["name"] not in single
             and r["name"] != "the paper's law"}
    held = sorted(f"{r['name']} ({HOLDS[r['hold']]})" for r in pairs.values()
                  if r["status"] == "ok" and r["max_d_a_dense"] < CLAIM_LEVEL)
    names = {r["name"] for r in pairs.values()}
    return len(held), (f"{len(held)} of {len(pairs)} pair runs ({len(names)} pairs × "
                       f"{len(HOLDS)} holds): {'; '.join(held) or 'none'}")


def _robust(results, law, rule):
    """How many imperfections a law loses under one rule ("absolute", "relative"), or how
    many of its runs stop ("stopped", with the self-motion speed and cond J there)."""
    rec = _get(results, "robustness")
    if rec is None:
        return None, "run python -m paper_figures --all"
    rows = [(tuple(c), r, la, lr) for c, name, r, la, lr in rec["cases"] if name == law]
    if rule == "stopped":
        hit = [(c, r) for c, r, _, _ in rows if r["status"] != "ok"]
        if not hit:
            return 0, f"none of {len(rows)}"
        return len(hit), (f"{len(hit)} of {len(rows)}: {'; '.join(case_text(c) for c, _ in hit)};"
                          f" self-motion at the stop "
                          f"{min(r['self_motion_end'] for _, r in hit):.3g}–"
                          f"{max(r['self_motion_end'] for _, r in hit):.3g} rad/s, cond J "
                          f"{min(r['cond_end'] for _, r in hit):.3g}–"
                          f"{max(r['cond_end'] for _, r in hit):.3g}")
    lost = [c for c, r, la, lr in rows if (la if rule == "absolute" else lr)]
    kept = [c for c, r, la, lr in rows if not (la if rule == "absolute" else lr)]
    which, listed = ("kept", kept) if len(kept) <= len(lost) else ("lost", lost)
    return len(lost), (f"{len(lost)} of {len(rows)} lost (nominal late error "
                       f"{rec['nominal'][law]['late']:.3g} m); {which}: "
                       f"{'; '.join(case_text(c) for c in listed) or 'none'}")


def _payload_scale(results):
    rec = _get(results, "robustness")
    if rec is None:
        return None, "run python -m paper_figures --all"
    smallest = min(c[2] for c, *_ in rec["cases"] if c[0] == "payload") * rec["arm_mass"]
    return smallest / rec["operational_mass"], (
        f"the smallest payload, {smallest:.3g} kg ({smallest / rec['arm_mass']:g} of the arm's "
        f"{rec['arm_mass']:.4g} kg), against the smallest operational-space mass at p over the "
        f"nominal run, {rec['operational_mass']:.3g} kg")


def _order(results, hold, which):
    c = _get(results, "convergence", hold)
    if c is None:
        return None, "run python -m paper_figures --all"
    errs = ", ".join(f"{T:g} s: {e:.3g} m" for T, e in zip(c["periods"], c["errors"]))
    succ = " → ".join(f"{o:.2f}" for o in c["successive"])
    value = c["slope"] if which == "slope" else (c["successive"][-1] if c["successive"]
                                                 else None)
    return value, (f"RMS of ‖e_T − e_c‖ over the last {APPROACH_WINDOW:g} s for T = {errs} "
                   f"(‖e_c‖(10 s) = {c['continuous']:.3g} m); successive orders {succ}")


def _recon(results, name, key, hold=None):
    rec = _get(results, "reconstructions", name)
    if rec is None:
        return None, "run python -m paper_figures --all"
    if key == "reach_margin":
        return rec["reach_margin"], f"path needs {rec['needed']:.2f} m, reach {rec['reach']:.2f} m"
    row = rec[hold]
    if row["status"] != "ok":
        return None, f"the run stopped ({row['status']}) at {row['t_end']:g} s"
    if key == "approach":
        a = Approach(**row["approach"])
        return a.late_max, a.describe()
    return row[key], f"status {row['status']} at {row['t_end']:g} s"


def _arm(results, name, key, hold=None):
    rec = _get(results, "real_arms", name)
    if rec is None:
        return None, "run python -m paper_figures --all"
    if key == "theorem32":
        th = rec["theorem32"]
        if th["status"] != "ok":
            return None, f"the run stopped ({th['status']})"
        return th["solve_infimum"] / th["bound"], (
            f"a = 2l = {th['bound']:.3g} m, over {ARM_THEOREM32_T:g} s: a Radau solve of (3.3) "
            f"fed the constructed target; the construction's own infimum "
            f"{th['infimum']:.12g} m; the full law on the same target: "
            f"{th['full_law_end']:.2g} m at the end")
    row = rec[hold]
    if key == "limits":
        names = ", ".join(f"{j} ({w:.2f} rad beyond, from {t:.2f} s)"
                          for j, t, w in row["limits"]) or "none"
        return len(row["limits"]), f"{names}; run {row['status']} at {row['t_end']:g} s"
    if row["status"] != "ok":
        # on a real arm the stop is the result: the claim fails (value ∞), and says why
        return float("inf"), f"the run stopped ({row['status']}) at {row['t_end']:g} s"
    if key == "approach_ratio":
        a = Approach(**row["approach"])
        return a.late_max / rec["radius"], (
            f"{a.describe()}, on a circle of radius {rec['radius']:.3f} m")
    return row[key], f"status {row['status']} at {row['t_end']:g} s"


def _mass(results, factor):
    rec = _get(results, "degradation", "mismatch")
    if rec is None:
        return None, "run python -m paper_figures --all"
    nominal = next(r for r in rec if r["factor"] == 1.0)
    row = next(r for r in rec if r["factor"] == factor)
    if row["status"] != "ok":
        return float("inf"), f"the run stopped ({row['status']}) at {row['t_end']:g} s"
    return row["late"] / nominal["late"], (f"max ‖p* − p‖ over the last 2 s {row['late']:.4g} m "
                                           f"against {nominal['late']:.4g} m nominal")


def _delay(results, hold):
    rec = _get(results, "degradation")
    if rec is None:
        return None, "run python -m paper_figures --all"
    now, late = rec["delay"][f"{hold}_0"], rec["delay"][f"{hold}_1"]
    lag = rec["theory"]["lag"]
    if late["status"] != "ok":
        return late["t_end"], (f"the delayed run stopped ({late['status']}) at "
                               f"{late['t_end']:g} s; without the delay it reaches "
                               f"{now['t_end']:g} s")
    return late["late"], (f"{late['late'] / now['late']:.3g} × the run without the delay "
                          f"({now['late']:.4g} m); the idealised sampled loop, which holds p̈ "
                          f"instead of θ̈, predicts {lag[1]:.4g} m with the delay and "
                          f"{lag[0]:.4g} m without")


def _mr6(results, key):
    rec = _get(results, "mr_six_joint")
    if rec is None:
        return None, "run python -m paper_figures --all"
    if rec["status"] == "missing":
        return None, 'modern_robotics is not installed: pip install modern_robotics'
    if rec["status"] != "ok":
        return None, f"the construction stopped ({rec['status']})"
    return rec[key], (f"over {MR6_T:g} s, y0 = θ0 + {MR6_OFFSET:g} rad on every joint; "
                      f"in the construction itself (DOP853) the error stays to "
                      f"{rec['relative_deviation']:.2g} of ‖e0‖; in LSODA solves fed the built "
                      f"target, to {rec['confirmed']:.2g} without θ̈_d, and with θ̈_d it "
                      f"follows ‖e0‖(2e^−t − e^−2t) to {rec['tracking_gap']:.2g} of ‖e0‖")


def _imperfection(results, family, variant, level):
    rec = _get(results, "degradation", "imperfections")
    if rec is None:
        return None, "run python -m paper_figures --all"
    nominal = rec["nominal"]["steady_error"]
    rows = [m for (f, v, lv, _), m, _ in rec["cases"] if (f, v, lv) == (family, variant, level)]
    stopped = [m for m in rows if m["status"] != "ok"]
    done = [m["steady_error"] for m in rows if m["status"] == "ok"]
    seeds = f"{len(rows)} seeds: " if len(rows) > 1 else ""
    parts = []
    if done:
        span = f"{min(done):.4g}" if len(done) == 1 else f"{min(done):.4g}–{max(done):.4g}"
        parts.append(f"max ‖p* − p‖ over the last 2 s {span} m against {nominal:.4g} m nominal")
    if stopped:
        times = ", ".join(f"{m['t_end']:g} s" for m in stopped)
        parts.append(f"{len(stopped)} of {len(rows)} stopped ({stopped[0]['status']} at "
                     f"{times})")
    value = float("inf") if stopped else max(done) / nominal
    return value, seeds + "; ".join(parts)


def _delay_tc(results):
    rec = _get(results, "degradation", "theory")
    if rec is None:
        return None, "run python -m paper_figures --all"
    tc0, tc1 = rec["Tc"]
    return tc1 / tc0, f"T_c {tc1:.4g} s with the delay against {tc0:.4g} s without"


def claims():
    """The registry's claims on the studies of ``--all`` (remedies, convergence in T,
    reconstructions, real arms, degradation, the comparison), all in group ``"all"``.

    Returns
    -------
    list of paper_figures.claims.registry.Claim
        Their measures read the plain data of
        :func:`paper_figures.beyond.compute_studies`.
    """
    out = []
    for remedy in [None] + remedy_list():
        name = "the paper's law" if remedy is None else remedy.name
        for hold, hname in HOLDS.items():
            key = f"{slug(name)}_{hold}"
            out.append(Claim(f"remedy_{key}", "d_a < 0.1 for t > 2.5 s", "Fig. 3",
                             "max d_a for t > 2.5 s, at and between the samples",
                             partial(_remedy, key=key), rule="below", threshold=CLAIM_LEVEL,
                             reading={"change": name, "hold": hname, "period": PERIOD},
                             group="all"))
    out.append(Claim("remedy_pairs_count", "not in the paper", "Fig. 3",
                     "pair runs of the remedy study in which d_a < 0.1 for t > 2.5 s",
                     _pair_count, rule="new", reading={"period": PERIOD}, fmt="d",
                     group="all"))
    for hold, hname in HOLDS.items():
        for which, text in (("slope", "slope of log RMS ‖e_T − e_c‖ (last 2 s) against "
                                      "log T (e_c: continuous time)"),
                            ("last", "observed order between the two smallest T")):
            out.append(Claim(f"order_{hold}_{which}", "not in the paper", "Fig. 2",
                             text, partial(_order, hold=hold, which=which),
                             reading={"hold": hname, "periods": "0.05 … 0.001 s"},
                             fmt=".2f", group="all"))
    for name in RECONSTRUCTIONS:
        reading = {"reconstruction": RECON_TEXT[name]}
        out.append(Claim(f"recon_{name}_reach", "stated rule: the predicted path within reach "
                         "with a 10 % margin", "reconstruction", "reach / needed − 1",
                         partial(_recon, name=name, key="reach_margin"), rule="at_least",
                         threshold=0.1, reading=reading, fmt=".3f", group="all"))
        for hold, hname in HOLDS.items():
            r = dict(reading, hold=hname)
            out.append(Claim(f"recon_{name}_fig2_{hold}", "p approaches p*", "Fig. 2",
                             f"worst ‖p* − p‖ over the last {APPROACH_WINDOW:g} s (the bound "
                             f"is the package's)",
                             partial(_recon, name=name, key="approach", hold=hold),
                             unit="m", rule="below", threshold=APPROACH_BOUND, reading=r,
                             fmt=".4f", group="all"))
            out.append(Claim(f"recon_{name}_fig3_{hold}", "d_a < 0.1 for t > 2.5 s", "Fig. 3",
                             "max d_a for t > 2.5 s, at the samples",
                             partial(_recon, name=name, key="max_d_a", hold=hold),
                             rule="below", threshold=CLAIM_LEVEL, reading=r, group="all"))
    for name in ARMS:
        reading = {"arm": ARM_TEXT[name], "period": PERIOD}
        out.append(Claim(f"arm_{name}_theorem32", "‖e‖ ≥ a for all t",
                         "Theorem 3.2", "inf ‖e‖ / a in an independent solve, p* = p(θ̃ + Δ), "
                         "Δ = (0, …, 0, π)",
                         partial(_arm, name=name, key="theorem32"), rule="at_least",
                         threshold=1 - SOLVE_RTOL, reading={"arm": ARM_TEXT[name]}, fmt=".12f",
                         group="all"))
        for hold, hname in HOLDS.items():
            r = dict(reading, hold=hname)
            out.append(Claim(f"arm_{name}_fig2_{hold}", "p approaches p* (the package's "
                             "bound, 2.5 % of the circle's radius)", "Fig. 2",
                             f"worst ‖p* − p‖ over the last {APPROACH_WINDOW:g} s / circle "
                             "radius",
                             partial(_arm, name=name, key="approach_ratio", hold=hold),
                             rule="below", threshold=APPROACH_RATIO, reading=r, fmt=".5f",
                             group="all"))
            out.append(Claim(f"arm_{name}_fig3_{hold}", "d_a < 0.1 for t > 2.5 s", "Fig. 3",
                             "max d_a for t > 2.5 s, at the samples",
                             partial(_arm, name=name, key="max_d_a", hold=hold),
                             rule="below", threshold=CLAIM_LEVEL, reading=r, group="all"))
            out.append(Claim(f"arm_{name}_limits_{hold}", "not in the paper", "URDF limits",
                             "joints beyond their URDF limits during the run",
                             partial(_arm, name=name, key="limits", hold=hold), rule="new",
                             reading=r, fmt="d", group="all"))
    for factor in MASS_FACTORS:
        out.append(Claim(f"degr_mass_{slug(f'{factor:g}')}", "not in the paper",
                         "robustness", "late error / the nominal run's (∞: the run stopped)",
                         partial(_mass, factor=factor), rule="below", threshold=LOSS_FACTOR,
                         reading={"plant masses": f"× {factor:g}", "hold": HOLDS["torque"],
                                  "law": "nominal model"}, fmt=".3g", group="all"))
    for hold, hname in HOLDS.items():
        out.append(Claim(f"degr_delay_{hold}", "not in the paper", "robustness",
                         "max ‖p* − p‖ over the last 2 s of 20 s" if hold == "acceleration"
                         else "the time the 20 s run reaches",
                         partial(_delay, hold=hold), unit="m" if hold == "acceleration"
                         else "s", rule="new",
                         reading={"delay": "one period", "hold": hname, "period": PERIOD},
                         fmt=".4g", group="all"))
    out.append(Claim("degr_delay_Tc", "not in the paper", "robustness",
                     "T_c of the idealised loop with a one-period delay / without",
                     _delay_tc, rule="new", reading={"gains": "(3, 2)"}, fmt=".3f",
                     group="all"))
    out += _imperfection_claims()
    for law in LAWS:
        reading = {"law": LAW_LABELS[law], "hold": HOLDS["torque"], "period": PERIOD}
        for rule, text in (("absolute", f"imperfections under which the worst ‖p* − p‖ over "
                                         f"the last {APPROACH_WINDOW:g} s is not below the "
                                         f"package's bound"),
                           ("relative", f"imperfections under which it exceeds "
                                         f"{LOSS_FACTOR:g} × the law's nominal run"),
                           ("stopped", "imperfections under which the run stops")):
            out.append(Claim(f"robust_{law}_{rule}", "not in the paper", "robustness", text,
                             partial(_robust, law=law, rule=rule), rule="new",
                             reading=reading, fmt="d", group="all"))
    out.append(Claim("robust_payload_scale", "not in the paper", "robustness",
                     "the smallest payload / the smallest operational-space mass at p",
                     _payload_scale, rule="new", reading={"arm": "paper_robot()"}, fmt=".3g",
                     group="all"))
    reading = {"law": "Modern Robotics' ComputedTorque, ddthetalistd = 0, Ki = 0",
               "arm": "paper_robot() in screw-axis form (6 joints)"}
    # the value is the separate solve's (the construction's is an identity up to rounding);
    # LSODA at rtol = atol = 1e-10 over 2 s sees about 1e-7 of ‖e0‖, the law given θ̈_d
    # leaves e0 by 0.75 of it: 1e-6, as for the θ̈_d claim, lies between the two
    out.append(Claim("mr6_theorem31", "the error stays at g(x0) − y0", "Theorem 3.1",
                     "max |e(t) − (g(x0) − y0)| / ‖g(x0) − y0‖ in a separate LSODA solve of "
                     "the law fed the built target",
                     partial(_mr6, key="confirmed"), rule="below", threshold=1e-6,
                     reading=reading, fmt=".2g", group="all"))
    out.append(Claim("mr6_feedforward", "adding y*^(l) tracks the same target", "Theorem 3.3",
                     "max |‖e(t)‖ − ‖e0‖(2e^−t − e^−2t)| / ‖e0‖, the same function given θ̈_d",
                     partial(_mr6, key="tracking_gap"), rule="below", threshold=1e-6,
                     reading=dict(reading, law="Modern Robotics' ComputedTorque given θ̈_d"),
                     fmt=".2g", group="all"))
    return out + comparison_claims()


def _imperfection_claims():
    tau = IMPERFECTIONS["filter_tau"]
    seen, out = set(), []
    for family, variant, level, _ in imperfection_cases():
        if (family, variant, level) in seen:
            continue
        seen.add((family, variant, level))
        if family == "joint":
            reading = {"θ̇": "backward difference of the measured θ"
                       + (f", filtered (τ = {tau:g} s)" if variant == "filtered" else ""),
                       "noise on θ": f"σ = {level:g} rad"}
        elif family == "target":
            reading = {"target": "known by its samples; ṗ*, p̈* differenced"
                       + (f", filtered (τ = {tau:g} s)" if variant == "filtered" else ""),
                       "noise on p*": f"σ = {level:g} m"}
        elif family == "torque":
            reading = {"torque limit": f"{level:g} × each joint's nominal peak"}
        else:
            reading = {"payload at p": f"{level:g} × the arm's mass"}
        key = "_".join(x for x in (family, variant, slug(f"{level:g}")) if x)
        out.append(Claim(f"degr_{key}", "not in the paper", "robustness",
                         "late error / the nominal run's (∞: a run stopped)",
                         partial(_imperfection, family=family, variant=variant, level=level),
                         rule="below", threshold=LOSS_FACTOR,
                         reading=dict(reading, hold=HOLDS["torque"], period=PERIOD), fmt=".3g",
                         group="all"))
    return out


def _measure(results, name, key, study="comparison"):
    studies = getattr(results, "studies", None)
    row = (studies or {}).get(study, {}).get(name)
    if row is None:
        return None, "run python -m paper_figures --all"
    detail = (f"peak ‖Q‖∞ {row['peak_torque']:.4g} N·m, RMS {row['rms_torque']:.4g} N·m, "
              f"peak ‖θ̇‖∞ {row['peak_speed']:.3g} rad/s, peak self-motion "
              f"{row['peak_self_motion']:.3g} rad/s, time-to-grasp "
              + (f"{row['grasp_time']:.3g} s" if row["grasp_time"] is not None else "never"))
    if row["status"] != "ok":
        return float("inf"), f"the run stopped ({row['status']}) at {row['t_end']:g} s"
    if key == "steady_ratio":
        return row["steady_error"] / row["radius"], (
            f"{row['steady_error']:.4g} m on a circle of radius {row['radius']:.3f} m; "
            + detail)
    return row[key], detail


def comparison_claims():
    """Two claims per law and arm (the paper's, and :data:`IMPORTED_ARM`): Fig. 2's error
    and Fig. 3's d_a, with Q held at T = 0.05 s.

    Returns
    -------
    list of paper_figures.claims.registry.Claim
        In group ``"all"``; their measures read :func:`comparison_study`'s data.
    """
    out = []
    for name in ALTERNATIVES:
        reading = {"law": LABELS[name], "hold": HOLDS["torque"], "period": PERIOD}
        out.append(Claim(f"compare_{name}_fig2", "p approaches p*", "Fig. 2",
                         f"worst ‖p* − p‖ over the last {APPROACH_WINDOW:g} s of 10 s",
                         partial(_measure, name=name, key="steady_error"), unit="m",
                         rule="below", threshold=APPROACH_BOUND, reading=reading, fmt=".4g",
                         group="all"))
        out.append(Claim(f"compare_{name}_fig3", "d_a < 0.1 for t > 2.5 s", "Fig. 3",
                         "max d_a for t > 2.5 s, at the samples",
                         partial(_measure, name=name, key="late_d_a"), rule="below",
                         threshold=CLAIM_LEVEL, reading=reading, fmt=".3g", group="all"))
    arm_text = f"{IMPORTED_ARM.upper()} (robot.arms.{IMPORTED_ARM}())"
    for name in ALTERNATIVES:
        reading = {"law": LABELS[name], "arm": arm_text, "hold": HOLDS["torque"],
                   "period": PERIOD}
        out.append(Claim(f"compare_{IMPORTED_ARM}_{name}_fig2", "p approaches p* (the "
                         "package's bound, 2.5 % of the circle's radius)", "Fig. 2",
                         f"worst ‖p* − p‖ over the last {APPROACH_WINDOW:g} s / circle radius",
                         partial(_measure, name=name, key="steady_ratio",
                                 study=f"comparison_{IMPORTED_ARM}"),
                         rule="below", threshold=APPROACH_RATIO, reading=reading, fmt=".4g",
                         group="all"))
        out.append(Claim(f"compare_{IMPORTED_ARM}_{name}_fig3", "d_a < 0.1 for t > 2.5 s",
                         "Fig. 3", "max d_a for t > 2.5 s, at the samples",
                         partial(_measure, name=name, key="late_d_a",
                                 study=f"comparison_{IMPORTED_ARM}"), rule="below",
                         threshold=CLAIM_LEVEL, reading=reading, fmt=".3g", group="all"))
    return out
