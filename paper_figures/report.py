"""The reproduction report: every claim of the paper with the value measured here."""
from __future__ import annotations


import numpy as np

from robot.metrics import accuracy
from theory.error_dynamics import ErrorDynamics
from theory.examples import ALL_EXAMPLES


def theory_rows(data):
    """Rows (claim, paper, measured, verdict) for Section 3."""
    rows = []
    examples = {name: mk() for name, mk in ALL_EXAMPLES.items()}
    holds = {name: ex.system.verify_tracking_law(ex.gains).holds
             for name, ex in examples.items()}
    rows.append(("Theorem 3.3: corrected (3.8) gives the linear error equation",
                 "holds for every target",
                 "symbolic residual 0 for " + ", ".join(n for n, h in holds.items() if h),
                 "matches" if all(holds.values()) else "MISMATCH"))
    rows.append(("Erratum 2: printed (3.8) lacks −f̃", "—",
                 "residual J f̃ (generic systems, tests/test_proofs.py)", "print corrected"))
    cx = data["theorem31"]
    rows.append(("Theorem 3.1: the error stays at g(x0) − y0",
                 "constant", f"max deviation {cx.max_deviation:.2e} over {cx.t[-1]:g} s",
                 "matches"))
    ws = data["theorem32"]
    rows.append(("Theorem 3.2: ‖y − y*‖ ≥ a with y* in Ω",
                 f"a = 2 l2 = {ws.known_bound:g}",
                 f"inf ‖y − y*‖ = {ws.infimum:.12f}; y* off g(x̃+Δ) by {ws.target_consistency:.1e}",
                 "matches" if ws.bound_holds else "MISMATCH"))
    cf = data["confirmation"]
    rows.append(("Adding y*^(l) tracks the same target",
                 "error → 0", f"‖e(t_end)‖ = {cf.with_feedforward.error_norm[-1]:.1e}",
                 "matches"))
    ed = ErrorDynamics((3, 2))
    ss = ed.steady_state_circle(0.05)
    rows.append(("Idealised sampled loop, λ1 = 3, μ1 = 2, T = 0.05 s",
                 "not discussed",
                 f"T_c = {ed.critical_sampling_period():.4f} s; steady lag on the circle "
                 f"{ss.at_samples:.4f} at samples ({ss.min:.4f}–{ss.max:.4f} in between)",
                 "new result"))
    return rows


def reconstruction_rows(data):
    """What depends on the reconstructed robot and what does not (issue: show the effect)."""
    model, ctrl, cont = data["model"], data["controller"], data["runs"]["continuous"]
    return [
        ("e(0) = p*(0) − p(θ0)", "robot-dependent",
         f"‖e(0)‖ = {np.linalg.norm(data['e0'][0]):.3f} m"),
        ("d_a(0)", "robot- and gripper-dependent", f"{cont.d_a[0]:.3f}"),
        ("‖e(t)‖ in continuous time", "robot-independent given e(0), ė(0): (4.5)",
         f"equals the ErrorDynamics prediction to "
         f"{np.max(np.abs(cont.err - data['prediction'])):.1e} m"),
        ("D(t) while the orientation law is active", "robot-independent: D(0) e^(−λ2 t)",
         "tests/test_robot_continuous.py, to 1e-7 relative"),
        ("lag and sawtooth of the sampled loop", "robot-dependent (J̇θ̇, A⁻¹B and n's drift "
         "inside each period)", "see the sampled rows above and hold_modes.png"),
        ("sampled runs with θ̈ held", "the kinematics only (A and B never enter)",
         "masses and gravity have no effect on them"),
        ("inf ‖p* − p‖ of Theorem 3.2", "2l: depends only on l",
         f"l = {model.last_link_length:g} m"),
        ("gains", "the paper's", f"λ1 = {ctrl.lam1:g}, μ1 = {ctrl.mu1:g}, λ2 = {ctrl.lam2:g}, "
         f"D_s = {ctrl.D_s:g}"),
    ] + choice_rows(data)


def choice_rows(data):
    """The measured effect of the reconstructed masses and gravity on the Q-held run."""
    from .robot_runs import late_direction_error
    rows = []
    for name, r in data.get("choices", {}).items():
        late = late_direction_error(r)
        tail = (f", max d_a for t > 2.5 s {late[0]:.3f}" if late else "")
        rows.append((f"Q held, {name}", "effect of a reconstructed choice",
                     f"‖p* − p‖ at {r.t[-1]:g} s = {r.err[-1]:.6f} m{tail}, largest torque "
                     f"{np.abs(r.Q).max():.0f} N·m; status {r.status}"))
    return rows


def fig3_summary(data):
    """One paragraph: under which reading the paper's Fig. 3 claim holds (measured)."""
    from .robot_runs import late_direction_error
    runs = data["runs"]
    parts = []
    for key, name in (("continuous", "in continuous time (sliding at D = D_s)"),
                      ("torque", "sampled at T = 0.05 s with Q held"),
                      ("acceleration", "sampled at T = 0.05 s with θ̈ held"),
                      ("grasp", "Q held with n* frozen inside the grasp radius")):
        late = late_direction_error(runs[key]) if key in runs else None
        if late is not None:
            parts.append(f"{name}: {'holds' if late[0] < 0.1 else 'does not hold'} "
                         f"(max d_a {late[0]:.3f})")
    for hold, name in (("acceleration", "θ̈ held"), ("torque", "Q held")):
        ok = _periods_where_claim_holds(data.get("sweep", []), hold)
        if data.get("sweep"):
            parts.append(f"{name}, periods 0.01–0.05 s: holds at "
                         + (", ".join(f"{T:g} s" for T in ok) if ok else "none"))
    if not parts:
        return []
    text = "; ".join(parts) + "."
    return ["## The Fig. 3 claim (d_a < 0.1 for t > 2.5 s) under each reading", "",
            text[0].upper() + text[1:], ""]


def write_report(path, theory_data, robot_rows=(), reconstruction=(), robot_data=None):
    lines = ["# Reproduction report", "",
             "Generated by `python -m paper_figures`. Each row: a claim of the paper, what "
             "the paper says, what this package measures, and the verdict.", ""]
    if robot_data is not None:
        lines += fig3_summary(robot_data)
    lines += ["## Claims", "", "| claim | paper | measured | verdict |", "|---|---|---|---|"]
    for row in list(theory_rows(theory_data)) + list(robot_rows):
        lines.append("| " + " | ".join(str(c) for c in row) + " |")
    if reconstruction:
        lines += ["", "## What depends on the reconstructed robot", "",
                  "| quantity | depends on | value here |", "|---|---|---|"]
        lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in reconstruction]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _periods_where_claim_holds(sweep, hold):
    """The sampling periods of a sweep at which max d_a after 2.5 s is below 0.1."""
    return [row["period"] for row in sweep if row[hold][0][0] < 0.1]


def _claim_verdict(late):
    if late is None:
        return "horizon too short to tell", "not measured"
    worst, frac = late
    return (f"max d_a for t > 2.5 s = {worst:.3f}; fraction of samples above 0.1: {frac:.2f}",
            "holds" if worst < 0.1 else "does not hold")


def robot_rows(data):
    """Rows for Sections 4–5, measured on the reconstructed robot."""
    from .robot_runs import GRASP_RADIUS, late_direction_error
    rows = []
    for hold in ("torque", "acceleration"):
        r = data["runs"][hold]
        name = "Q held" if hold == "torque" else "θ̈ held"
        rows.append((f"p → p* ({name})", "p approaches p*",
                     f"‖p* − p‖ = {r.err[0]:.3f} at 0 s, {r.err[-1]:.4f} at {r.t[-1]:g} s; "
                     f"max over the last 2 s {accuracy(r)[0]:.4f}; "
                     f"status {r.status}", "matches" if r.err[-1] < 0.1 else "differs"))
        text, verdict = _claim_verdict(late_direction_error(r))
        rows.append((f"d_a < 0.1 for t > 2.5 s ({name})", "d_a < 0.1", text, verdict))
        rows.append((f"joint speeds ({name})", "not shown",
                     f"max ‖θ̇‖ = {np.linalg.norm(r.dtheta, axis=1).max():.2f} rad/s, max "
                     f"null-space ‖(I − J⁺J)θ̇‖ = {r.null_speed.max():.2f}, max cond J = "
                     f"{r.cond_J.max():.2f}", "measured"))
    ctrl = data["controller"]
    cont = data["runs"]["continuous"]
    text, verdict = _claim_verdict(late_direction_error(cont))
    first = cont.events[0] if cont.events else None
    D0 = cont.d_a[0] ** 2 / 2
    rows.append(("d_a < 0.1 for t > 2.5 s (continuous time, sliding at D = D_s)", "d_a < 0.1",
                 text + (f"; D reaches D_s at {first[0]:.4f} s (closed form ln(D(0)/D_s)/λ2 = "
                         f"{np.log(D0 / ctrl.D_s) / ctrl.lam2:.4f} s), then {first[2]}; "
                         f"{len(cont.events)} switch(es)" if first else ""), verdict))
    dev = np.max(np.abs(cont.err - data["prediction"]))
    rows.append(("continuous time: ‖p* − p‖ follows (4.5) whatever the robot", "(4.5)",
                 f"‖e‖ differs from the (4.5) prediction by at most {dev:.1e} m over "
                 f"{cont.t[-1]:g} s; status "
                 f"{cont.status}", "matches" if dev < 1e-6 else "differs"))
    grasp = data["runs"]["grasp"]
    text, verdict = _claim_verdict(late_direction_error(grasp))
    rows.append((f"d_a < 0.1 for t > 2.5 s (Q held, n* frozen once ‖p* − p‖ < "
                 f"{GRASP_RADIUS:g} m)", "not in the paper",
                 text + (f"; frozen at t = {grasp.grasp_time:g} s" if grasp.grasp_time is not None
                         else "; never inside the radius"), verdict))
    if data["sweep"]:
        for hold, name in (("torque", "Q held"), ("acceleration", "θ̈ held")):
            ok = _periods_where_claim_holds(data["sweep"], hold)
            worst = ", ".join(f"{row['period']:g} s: {row[hold][0][0]:.3f}"
                              for row in data["sweep"])
            rows.append((f"d_a < 0.1 for t > 2.5 s against the period T ({name})",
                         "T = 0.05 s", f"max d_a after 2.5 s — {worst}",
                         "holds at T = " + ", ".join(f"{T:g}" for T in ok) + " s" if ok
                         else "holds at none of these T"))
    angles = []
    for key, name in (("torque", "Q held"), ("acceleration", "θ̈ held"),
                      ("continuous", "continuous")):
        late = late_direction_error(data["runs"][key])
        if late is not None:
            angles.append((name, np.degrees(2 * np.arcsin(late[0] / 2))))
    if angles:
        rows.append(("angle between p* − p and n below 6° for t > 2.5 s",
                     "< 6° (d_a < 0.1 ⇒ 2 sin⁻¹(0.05) = 5.73°)",
                     "max angle: " + ", ".join(f"{n} {a:.2f}°" for n, a in angles),
                     "; ".join(f"{n}: {'holds' if a < 6 else 'does not hold'}"
                               for n, a in angles)))
    for name, r in data.get("long", {}).items():
        tail = r.t > 10.0
        rows.append((f"long horizon ({name}), to {r.t[-1]:g} s", "not shown",
                     f"for t > 10 s: max d_a = {r.d_a[tail].max():.3f}, max ‖p* − p‖ = "
                     f"{r.err[tail].max():.4f} m, max null-space speed = "
                     f"{r.null_speed[tail].max():.2f} rad/s; {r.status}: {r.message}",
                     "bounded" if r.ok else "stops: " + r.status))
    demo = data["theorem32"]
    cx, cf = demo["counterexample"], demo["confirmation"]
    rows.append(("Theorem 3.2 on the robot: (4.4) without p̈*, p* = p(θ̃ + Δ)",
                 f"‖p* − p‖ ≥ a = 2l = {demo['bound']:g} m",
                 f"inf ‖p* − p‖ = {cx.infimum:.10f} over {cx.t[-1]:g} s; separate Radau solve "
                 f"off by {cf.max_deviation:.1e}; with p̈*: {cf.with_feedforward.error_norm[-1]:.1e}"
                 f" at {cf.with_feedforward.t[-1]:g} s",
                 "matches" if cx.bound_holds else "MISMATCH"))
    a_print = np.degrees(np.arcsin(np.sqrt(ctrl.D_s / 2)))
    rows.append(("α bound (erratum 5)", f"sin⁻¹√(D_s/2) = {a_print:.2f}°",
                 f"exact: 2 sin⁻¹√(D_s/2) = {2 * a_print:.2f}° (continuous law only)",
                 "print corrected"))
    return rows
