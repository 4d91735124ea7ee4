"""The studies behind ``python -m paper_figures --all`` (issue: claims held to numbers):
convergence in T, the remedies for the Fig. 3 claim, other reconstructions, the paper's
scenario on two real arms (UR5, Franka Panda), and how the law degrades (model mismatch, a
computation delay), and the paper's law against its alternatives. The computing is in
:mod:`robot.studies`, :mod:`robot.arms`, :mod:`robot.studies.degradation` and
:mod:`robot.studies.comparison`; this module runs it and declares the claims."""
from __future__ import annotations

import concurrent.futures as cf
import re
from functools import partial

import numpy as np

from robot.arms import ARMS, START_POSTURES, joint_limit_violations, scaled_circle
from robot.controller import VelocityAccelerationController
from robot.model import paper_robot
from robot.paper import CLAIM_LEVEL, HOLDS, PERIOD
from robot.parallel import pmap
from robot.preflight import preflight
from robot.simulate import simulate
from robot.studies.degradation import (IMPERFECTIONS, LOSS_FACTOR, imperfection_cases,
                                       imperfection_study, mismatch_sweep)
from robot.studies.convergence import path_reach, period_convergence
from robot.studies.imperfect import Delayed
from robot.studies.metrics import late_direction_error
from robot.studies.remedies import remedy_list, remedy_runs
from robot.tracking_system import theorem32_demo
from theory.claims import Claim
from theory.error_dynamics import ErrorDynamics

from .comparison import claims as comparison_claims
from .comparison import IMPORTED_ARM, comparison_study

__all__ = ["compute_studies", "claims", "CONVERGENCE_PERIODS", "RECONSTRUCTIONS",
           "real_arm_study", "ARM_TEXT"]

CONVERGENCE_PERIODS = (0.05, 0.02, 0.01, 0.005, 0.0025, 0.001)
#: arms that all satisfy the stated reconstruction rules (6 revolute joints, p at l from
#: the last axis, the predicted path reached with ≥ 10 % margin): name → paper_robot kwargs
RECONSTRUCTIONS = {
    "paper": {},
    "zyz_gripper": {"gripper": "zyz"},
    "other_lengths": {"lengths": (0.8, 3.2, 3.6, 0.9, 0.5)},
}
RECON_TEXT = {"paper": "paper_robot()",
              "zyz_gripper": "paper_robot(gripper='zyz'): every gripper joint turns n",
              "other_lengths": "paper_robot(lengths=(0.8, 3.2, 3.6, 0.9, 0.5))"}


def slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "_", text.lower().replace("λ2", "lam2")
                  .replace("φ̇", "dphi")).strip("_")


ARM_TEXT = {"ur5": "UR5 (robot.arms.ur5())", "panda": "Franka Panda (robot.arms.panda())"}
#: the degradation study: plant mass factors (the law keeps the nominal model), and the
#: horizon of the delay runs with the window of their late error (s)
MASS_FACTORS = (0.7, 0.8, 0.9, 0.95, 1.05, 1.1, 1.2, 1.3)
DELAY_T, DELAY_WINDOW = 20.0, 2.0
#: the Theorem 3.2 demo's horizon on the real arms (s)
ARM_THEOREM32_T = 5.0


def real_arm_study(name, t_final=10.0) -> dict:
    """The paper's scenario on a real arm (robot/arms.py's stated choices): both holds at
    T = 0.05 s, joint limits, and the Theorem 3.2 demo. Plain data for the claims.

    Parameters
    ----------
    name : str
        A key of :data:`robot.arms.ARMS` (``"ur5"``, ``"panda"``).
    t_final : float
        Horizon in seconds.

    Returns
    -------
    dict
        The circle's size, the reach check, per hold the run's status, end error,
        late d_a and joint-limit violations, and the Theorem 3.2 demo's infimum and
        bound.
    """
    model = ARMS[name]()
    th0 = START_POSTURES[name]
    target = scaled_circle(model, th0)
    c = VelocityAccelerationController(model, target=target)
    pre = preflight(c, t_final, theta0=th0, phi0=np.zeros(model.gripper_dof))
    rec = {"dof": model.dof, "radius": target.radius, "height": target.height,
           "reach_ok": pre["reach"].ok, "reach": pre["reach"].message}
    for hold in HOLDS:
        r = simulate(c, t_final, hold=hold, theta0=th0, phi0=np.zeros(model.gripper_dof))
        late = late_direction_error(r)
        bad = joint_limit_violations(model, r)
        rec[hold] = {"status": r.status, "t_end": float(r.t[-1]), "message": r.message,
                     "end_error": float(r.err[-1]),
                     "max_d_a": late.max if late else None,
                     "limits": [[v.joint, v.first_time, v.worst] for v in bad]}
    demo = theorem32_demo(model, ARM_THEOREM32_T, theta0=th0)
    cx = demo.counterexample
    rec["theorem32"] = {"status": cx.status, "infimum": float(cx.infimum),
                        "bound": float(demo.bound),
                        "confirmed": float(demo.confirmation.max_deviation)}
    return rec


def reconstruction_study(name, t_final=10.0) -> dict:
    """One reconstruction of :data:`RECONSTRUCTIONS`: the reach rule and both holds."""
    model = paper_robot(**RECONSTRUCTIONS[name])
    c = VelocityAccelerationController(model)
    rc = path_reach(model, c, t_final)
    rec = {"reach_margin": rc.margin, "needed": rc.needed, "reach": rc.reach}
    for hold in HOLDS:
        r = simulate(c, t_final, hold=hold)
        late = late_direction_error(r)
        rec[hold] = {"max_d_a": late.max if late else None, "end_error": float(r.err[-1]),
                     "status": r.status, "t_end": float(r.t[-1])}
    return rec


def compute_studies(t_final=10.0, convergence_periods=CONVERGENCE_PERIODS, pairs=True,
                    progress=print, executor=None) -> dict:
    """Run the five studies on the paper's scenario; returns plain data for the claims.
    Every run goes to ``executor`` (default the local process pool).

    Parameters
    ----------
    t_final : float
        Horizon of every run, in seconds.
    convergence_periods : sequence of float
        The sampling periods of the convergence study (decreasing).
    pairs : bool
        Also run the pairs of remedies (one change per family).
    progress : callable
        Called with one line of text as each study starts.
    executor : concurrent.futures.Executor, optional
        Where the runs go (default :func:`robot.parallel.default_executor`, the
        local process pool).

    Returns
    -------
    dict
        ``convergence``, ``remedies``, ``reconstructions``, ``real_arms``,
        ``degradation``, ``comparison`` and ``comparison_ur5``: plain data (numbers,
        strings, lists) for the claims.
    """
    from robot.parallel import SerialExecutor, default_executor
    executor = executor or default_executor()
    ctrl = VelocityAccelerationController(paper_robot())
    tasks = {   # key → (label, the study); each sends its runs to ``executor``
        "mr_six_joint": ("Theorem 3.1 on Modern Robotics' law, six joints",
                         lambda: executor.submit(mr_six_joint_study).result()),
        "remedies": ("remedies", lambda: remedy_runs(ctrl, pairs=pairs, t_final=t_final,
                                                     executor=executor)),
        "convergence_torque": ("convergence in T, Q held", lambda: period_convergence(
            ctrl, convergence_periods, t_final, "torque", executor=executor)),
        "convergence_acceleration": ("convergence in T, θ̈ held", lambda: period_convergence(
            ctrl, convergence_periods, t_final, "acceleration", executor=executor)),
        "reconstructions": ("reconstructions", lambda: dict(zip(RECONSTRUCTIONS, pmap(
            reconstruction_study, list(RECONSTRUCTIONS), executor, t_final=t_final)))),
        "real_arms": ("real arms", lambda: dict(zip(ARMS, pmap(
            real_arm_study, list(ARMS), executor, t_final=t_final)))),
        "degradation": ("degradation", lambda: degradation_study(ctrl, t_final, executor)),
        "comparison": ("the paper's law against its alternatives",
                       lambda: comparison_study(t_final, executor)),
        f"comparison_{IMPORTED_ARM}": (f"the same on {IMPORTED_ARM.upper()}",
                                       lambda: comparison_study(t_final, executor,
                                                                arm=IMPORTED_ARM)),
    }
    done = {}
    if isinstance(executor, SerialExecutor):       # --jobs 1: one after the other, here
        for key, (label, study) in tasks.items():
            done[key] = study()
            progress(f"  {label}: done")
    else:
        # the studies run side by side (threads that wait on the one process pool), so the
        # pool is never idle at the end of one study while the next has runs to start
        with cf.ThreadPoolExecutor(max_workers=len(tasks)) as threads:
            futures = {threads.submit(study): key for key, (_, study) in tasks.items()}
            for future in cf.as_completed(futures):
                done[futures[future]] = future.result()
                progress(f"  {tasks[futures[future]][0]}: done")
    remedies = {f"{slug(row['name'])}_{row['hold']}": row for row in done.pop("remedies")}
    convergence = {hold: done.pop(f"convergence_{hold}") for hold in HOLDS}
    return {"convergence": convergence, "remedies": remedies, **done}


#: the six-joint Modern Robotics run: horizon (s) and the offset y0 − θ0 of every joint (rad)
MR6_T, MR6_OFFSET = 2.0, 0.05


def mr_six_joint_study() -> dict:
    """Theorem 3.1 against Modern Robotics' ``ComputedTorque`` (``ddthetalistd = 0``,
    ``Ki = 0``) on the paper's six-joint arm in its screw-axis form, confirmed by LSODA, and
    the same function given θ̈_d on that target.

    Returns
    -------
    dict
        ``{"status": "missing"}`` without ``modern_robotics`` (the ``studies`` extra);
        else ``status``, ``relative_deviation`` (of the error from g(x0) − y0, construction),
        ``confirmed`` (the separate solve's deviation / ‖e0‖), ``tracking_gap`` (max over t
        of | ‖e(t)‖ − ‖e0‖(2e^−t − e^−2t) | / ‖e0‖ with θ̈_d) and ``seconds``.
    """
    import importlib.util
    import time

    from robot.studies.foreign_laws import mr_theorem31
    from robot.paper import THETA0
    if importlib.util.find_spec("modern_robotics") is None:
        return {"status": "missing"}
    t0 = time.perf_counter()
    offset = np.full(6, MR6_OFFSET)
    r = mr_theorem31(paper_robot(), THETA0, offset, MR6_T)
    e0 = float(np.linalg.norm(offset))
    w = r.confirmation.with_feedforward
    gap = np.abs(w.error_norm - e0 * (2 * np.exp(-w.t) - np.exp(-2 * w.t))).max() / e0
    return {"status": r.counterexample.status,
            "relative_deviation": float(r.counterexample.relative_deviation),
            "confirmed": float(r.confirmation.max_deviation / e0),
            "tracking_gap": float(gap), "seconds": time.perf_counter() - t0}


def _delay_run(case, ctrl):
    hold, delay = case
    r = simulate(Delayed(ctrl) if delay else ctrl, DELAY_T, hold=hold)
    late = r.t > r.t[-1] - DELAY_WINDOW
    return {"status": r.status, "t_end": float(r.t[-1]), "late": float(r.err[late].max())}


def degradation_study(ctrl, t_final=10.0, executor=None) -> dict:
    """The paper's law on a plant of other masses (Q held), with a one-period delay, and
    under the imperfections of :func:`robot.studies.degradation.imperfection_study`."""
    mismatch = mismatch_sweep(ctrl, MASS_FACTORS, t_final, executor=executor)
    cases = [(h, d) for h in HOLDS for d in (0, 1)]
    runs = pmap(_delay_run, cases, executor, ctrl=ctrl)
    ed0, ed1 = ErrorDynamics((ctrl.lam1, ctrl.mu1)), ErrorDynamics((ctrl.lam1, ctrl.mu1),
                                                                   delay=1)
    return {"mismatch": [{"factor": m.factor, "status": m.point.status,
                          "t_end": m.point.t_end, "late": m.point.final_error, "lost": m.lost}
                         for m in mismatch],
            "delay": {f"{h}_{d}": r for (h, d), r in zip(cases, runs)},
            "theory": {"Tc": (ed0.critical_sampling_period(), ed1.critical_sampling_period()),
                       "lag": (ed0.steady_state_circle(0.05).at_samples,
                               ed1.steady_state_circle(0.05).at_samples)},
            "imperfections": imperfection_study(ctrl, t_final, executor)}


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


def _order(results, hold, which):
    c = _get(results, "convergence", hold)
    if c is None:
        return None, "run python -m paper_figures --all"
    errs = ", ".join(f"{T:g} s: {e:.3g} m" for T, e in zip(c["periods"], c["errors"]))
    succ = " → ".join(f"{o:.2f}" for o in c["successive"])
    value = c["slope"] if which == "slope" else (c["successive"][-1] if c["successive"]
                                                 else None)
    return value, (f"‖e_T − e_c‖ at 10 s for T = {errs} (‖e_c‖ = {c['continuous']:.3g} m); "
                   f"successive orders {succ}")


def _recon(results, name, key, hold=None):
    rec = _get(results, "reconstructions", name)
    if rec is None:
        return None, "run python -m paper_figures --all"
    if key == "reach_margin":
        return rec["reach_margin"], f"path needs {rec['needed']:.2f} m, reach {rec['reach']:.2f} m"
    row = rec[hold]
    if row["status"] != "ok":
        return None, f"the run stopped ({row['status']}) at {row['t_end']:g} s"
    return row[key], f"status {row['status']} at {row['t_end']:g} s"


def _arm(results, name, key, hold=None):
    rec = _get(results, "real_arms", name)
    if rec is None:
        return None, "run python -m paper_figures --all"
    if key == "theorem32":
        th = rec["theorem32"]
        if th["status"] != "ok":
            return None, f"the run stopped ({th['status']})"
        return th["infimum"] / th["bound"], (
            f"inf ‖e‖ = {th['infimum']:.6g} m, a = 2 × 0.1 m = {th['bound']:.3g} m over "
            f"{ARM_THEOREM32_T:g} s; the full law on the same target tracks it to "
            f"{th['confirmed']:.2g} m")
    row = rec[hold]
    if key == "limits":
        names = ", ".join(f"{j} ({w:.2f} rad beyond, from {t:.2f} s)"
                          for j, t, w in row["limits"]) or "none"
        return len(row["limits"]), f"{names}; run {row['status']} at {row['t_end']:g} s"
    if row["status"] != "ok":
        # on a real arm the stop is the result: the claim fails (value ∞), and says why
        return float("inf"), f"the run stopped ({row['status']}) at {row['t_end']:g} s"
    if key == "end_error_ratio":
        return row["end_error"] / rec["radius"], (
            f"‖p* − p‖ = {row['end_error']:.4g} m on a circle of radius {rec['radius']:.3f} m")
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
    return late["late"], (f"without the delay {now['late']:.4g} m; the idealised sampled loop "
                          f"predicts {lag[1]:.4g} m with the delay, {lag[0]:.4g} m without")


def _mr6(results, key):
    rec = _get(results, "mr_six_joint")
    if rec is None:
        return None, "run python -m paper_figures --all"
    if rec["status"] == "missing":
        return None, 'modern_robotics is not installed: pip install -e ".[studies]"'
    if rec["status"] != "ok":
        return None, f"the construction stopped ({rec['status']})"
    return rec[key], (f"over {MR6_T:g} s, y0 = θ0 + {MR6_OFFSET:g} rad on every joint; "
                      f"LSODA confirms to {rec['confirmed']:.2g} of ‖e0‖; with θ̈_d the error "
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


def imperfection_table(rec) -> list:
    """The imperfection study as Markdown lines, one row per run (every seed), with the
    measures of the comparison (:func:`paper_figures.comparison.table`).

    Parameters
    ----------
    rec : dict
        ``compute_studies()["degradation"]["imperfections"]``.

    Returns
    -------
    list of str
    """
    from .comparison import table
    rows = {"nominal": dict(rec["nominal"], label="nominal (exact θ, θ̇, p*, no limit)")}
    for (family, variant, level, seed), m, _ in rec["cases"]:
        what = {"joint": f"θ̇ differenced{' + filter' if variant == 'filtered' else ''}, "
                         f"σ(θ) = {level:g} rad, seed {seed}",
                "target": f"p* sampled{' + filter' if variant == 'filtered' else ''}, "
                          f"σ(p*) = {level:g} m, seed {seed}",
                "torque": f"each Q_i saturated at {level:g} × its nominal peak",
                "payload": f"payload {level:g} × arm mass"}[family]
        rows[f"{family}_{variant}_{level}_{seed}"] = dict(m, label=what)
    return table(rows, first="case")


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
    list of theory.claims.Claim
        Their measures read the plain data of :func:`compute_studies`.
    """
    out = []
    for remedy in [None] + remedy_list():
        name = "the paper's law" if remedy is None else remedy.name
        for hold, hname in HOLDS.items():
            key = f"{slug(name)}_{hold}"
            out.append(Claim(f"remedy_{key}", "d_a < 0.1 for t > 2.5 s", "Fig. 3",
                             "max d_a for t > 2.5 s, at and between the samples",
                             partial(_remedy, key=key), rule="below", threshold=CLAIM_LEVEL,
                             reading={"change": name, "hold": hname, "period": 0.05},
                             group="all"))
    for hold, hname in HOLDS.items():
        for which, text in (("slope", "slope of log ‖e_T − e_c‖(10 s) against log T "
                                      "(e_c: continuous time)"),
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
                             "‖p* − p‖ at the end", partial(_recon, name=name, key="end_error",
                                                            hold=hold),
                             unit="m", rule="below", threshold=0.1, reading=r, fmt=".4f",
                             group="all"))
            out.append(Claim(f"recon_{name}_fig3_{hold}", "d_a < 0.1 for t > 2.5 s", "Fig. 3",
                             "max d_a for t > 2.5 s, at the samples",
                             partial(_recon, name=name, key="max_d_a", hold=hold),
                             rule="below", threshold=CLAIM_LEVEL, reading=r, group="all"))
    for name in ARMS:
        reading = {"arm": ARM_TEXT[name], "period": 0.05}
        out.append(Claim(f"arm_{name}_theorem32", "‖e‖ ≥ a for all t",
                         "Theorem 3.2", "inf ‖e‖ / a, p* = p(θ̃ + Δ), Δ = (0, …, 0, π)",
                         partial(_arm, name=name, key="theorem32"), rule="at_least",
                         threshold=1 - 1e-9, reading={"arm": ARM_TEXT[name]}, fmt=".12f",
                         group="all"))
        for hold, hname in HOLDS.items():
            r = dict(reading, hold=hname)
            out.append(Claim(f"arm_{name}_fig2_{hold}", "p approaches p* (Fig. 2's 0.1 m on a "
                             "4 m circle, scaled: 2.5 % of the radius)", "Fig. 2",
                             "‖p* − p‖ at 10 s / circle radius",
                             partial(_arm, name=name, key="end_error_ratio", hold=hold),
                             rule="below", threshold=0.025, reading=r, fmt=".5f",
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
                         reading={"plant masses": f"× {factor:g}", "hold": "Q held",
                                  "law": "nominal model"}, fmt=".3g", group="all"))
    for hold, hname in HOLDS.items():
        out.append(Claim(f"degr_delay_{hold}", "not in the paper", "robustness",
                         "max ‖p* − p‖ over the last 2 s of 20 s" if hold == "acceleration"
                         else "the time the 20 s run reaches",
                         partial(_delay, hold=hold), unit="m" if hold == "acceleration"
                         else "s", rule="new",
                         reading={"delay": "one period", "hold": hname, "period": 0.05},
                         fmt=".4g", group="all"))
    out.append(Claim("degr_delay_Tc", "not in the paper", "robustness",
                     "T_c of the idealised loop with a one-period delay / without",
                     _delay_tc, rule="new", reading={"gains": "(3, 2)"}, fmt=".3f",
                     group="all"))
    out += _imperfection_claims()
    reading = {"law": "Modern Robotics' ComputedTorque, ddthetalistd = 0, Ki = 0",
               "arm": "paper_robot() in screw-axis form (6 joints)"}
    out.append(Claim("mr6_theorem31", "the error stays at g(x0) − y0", "Theorem 3.1",
                     "max |e(t) − (g(x0) − y0)| / ‖g(x0) − y0‖",
                     partial(_mr6, key="relative_deviation"), rule="below", threshold=1e-8,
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
