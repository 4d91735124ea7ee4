"""The studies behind ``python -m paper_figures --all``, beyond the paper: convergence in T,
the remedies for the Fig. 3 claim, other reconstructions, the paper's scenario on two real
arms (UR5, Franka Panda), how the law degrades, and the paper's law against its
alternatives. The computing is in :mod:`robot.studies` and :mod:`robot.arms`; this module
runs it and returns plain data, which :mod:`paper_figures.claims.beyond` measures."""
from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import functools
import re

import numpy as np

from robot.arms import ARMS, START_POSTURES, joint_limit_violations, scaled_circle
from robot.controller import VelocityAccelerationController
from robot.model import paper_robot
from robot.paper import APPROACH_BOUND, APPROACH_RATIO, HOLDS, PERIOD
from robot.preflight import preflight
from robot.simulate import simulate
from robot.studies.degradation import imperfection_study, mismatch_sweep, scaled_plant
from robot.studies.convergence import path_reach, period_convergence
from robot.studies.imperfect import Delayed
from robot.studies.metrics import approach, late_direction_error
from robot.studies.remedies import remedy_runs
from robot.studies.robustness import LAW_LABELS, LAWS, robustness_study
from robot.tracking_system import theorem32_demo

from theory.error_dynamics import ErrorDynamics

from .comparison import IMPORTED_ARM, comparison_study

__all__ = ["compute_studies", "imperfection_table", "robustness_table", "case_text",
           "CONVERGENCE_PERIODS", "RECONSTRUCTIONS", "real_arm_study", "reconstruction_study",
           "theorem32_record", "ARM_TEXT"]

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


def _moved(target, speed):
    """``target`` with its angular speed scaled by ``speed`` (a flip test's input)."""
    if speed == 1.0:
        return target
    return dataclasses.replace(target, omega=target.omega * speed)


def _plant(model, scale, hold):
    """The plant of a run: None (the law's own model; always with θ̈ held, which imposes
    the law's acceleration) or ``model`` scaled by ``scale``."""
    return None if scale == 1.0 or hold != "torque" else scaled_plant(model, scale)


def real_arm_study(name, t_final=10.0, law=None, period=PERIOD, speed=1.0,
                   plant_scale=1.0, theorem32=True) -> dict:
    """The paper's scenario on a real arm (robot/arms.py's stated choices): both holds at
    T = 0.05 s, joint limits, and the Theorem 3.2 demo. Plain data for the claims.

    Parameters
    ----------
    name : str
        A key of :data:`robot.arms.ARMS` (``"ur5"``, ``"panda"``).
    t_final : float
        Horizon in seconds.
    law : dict, optional
        Keyword arguments of the controller other than the paper's (gains, D_s; a flip
        test passes slower gains).
    period : float
        The sampling period (s); the study's is the paper's 0.05 s.
    speed : float
        The target's angular speed as a multiple of the scaled circle's (1: the study's).
    plant_scale : float
        The plant's masses and inertias as a multiple of the law's model's, with Q held
        (1: the study's).
    theorem32 : bool
        Also the Theorem 3.2 demo (the slowest part).

    Returns
    -------
    dict
        The circle's size, the reach check, per hold the run's status, end error,
        late d_a and joint-limit violations, and the Theorem 3.2 demo's infimum and
        bound.
    """
    model = ARMS[name]()
    th0 = START_POSTURES[name]
    target = _moved(scaled_circle(model, th0), speed)
    c = VelocityAccelerationController(model, target=target, **(law or {}))
    pre = preflight(c, t_final, period=period, theta0=th0, phi0=np.zeros(model.gripper_dof))
    rec = {"dof": model.dof, "radius": target.radius, "height": target.height,
           "reach_ok": pre["reach"].ok, "reach": pre["reach"].message}
    for hold in HOLDS:
        r = simulate(c, t_final, period=period, hold=hold, theta0=th0,
                     phi0=np.zeros(model.gripper_dof), plant=_plant(model, plant_scale, hold))
        late = late_direction_error(r)
        bad = joint_limit_violations(model, r)
        rec[hold] = {"status": r.status, "t_end": float(r.t[-1]), "message": r.message,
                     "end_error": float(r.err[-1]),
                     "approach": approach(r, APPROACH_RATIO * target.radius)._asdict()
                     if r.ok else None,
                     "max_d_a": late.max if late else None,
                     "limits": [[v.joint, v.first_time, v.worst] for v in bad]}
    if theorem32:
        rec["theorem32"] = theorem32_record(theorem32_demo(model, ARM_THEOREM32_T,
                                                           theta0=th0))
    return rec


def theorem32_record(demo) -> dict:
    """The plain data of a Theorem 3.2 demo (:func:`robot.tracking_system.theorem32_demo`,
    or one whose confirmation was re-solved): the construction's status and infimum, the
    bound a, the infimum of the independent solve without p̈* and the full law's end error.

    Parameters
    ----------
    demo : robot.tracking_system.Theorem32Demo
        The demo.

    Returns
    -------
    dict
    """
    cx, cf = demo.counterexample, demo.confirmation
    return {"status": cx.status, "infimum": float(cx.infimum), "bound": float(demo.bound),
            "solve_infimum": float(np.linalg.norm(cf.without_feedforward.error,
                                                  axis=-1).min()),
            "full_law_end": float(cf.with_feedforward.error_norm[-1])}


def reconstruction_study(name, t_final=10.0, law=None, period=PERIOD, speed=1.0,
                         plant_scale=1.0) -> dict:
    """One reconstruction of :data:`RECONSTRUCTIONS`: the reach rule and both holds.

    Parameters
    ----------
    name : str
        A key of :data:`RECONSTRUCTIONS`.
    t_final : float
        Horizon in seconds.
    law : dict, optional
        Keyword arguments of the controller other than the paper's (a flip test passes
        other gains).
    period : float
        The sampling period (s); the study's is the paper's 0.05 s.
    speed : float
        The target's angular speed as a multiple of the paper's (1: the study's).
    plant_scale : float
        The plant's masses and inertias as a multiple of the law's model's, with Q held
        (1: the study's).

    Returns
    -------
    dict
        The reach margin, and per hold the run's status, end error, approach and late d_a.
    """
    model = paper_robot(**RECONSTRUCTIONS[name])
    c = VelocityAccelerationController(model, **(law or {}))
    c = dataclasses.replace(c, target=_moved(c.target, speed))
    rc = path_reach(model, c, t_final)
    rec = {"reach_margin": rc.margin, "needed": rc.needed, "reach": rc.reach}
    for hold in HOLDS:
        r = simulate(c, t_final, period=period, hold=hold, plant=_plant(model, plant_scale, hold))
        late = late_direction_error(r)
        rec[hold] = {"max_d_a": late.max if late else None, "end_error": float(r.err[-1]),
                     "approach": approach(r, APPROACH_BOUND)._asdict() if r.ok else None,
                     "status": r.status, "t_end": float(r.t[-1])}
    return rec


def compute_studies(t_final=10.0, convergence_periods=CONVERGENCE_PERIODS, pairs=True,
                    progress=print, executor=None) -> dict:
    """Run the five studies on the paper's scenario; returns plain data for the claims.
    Every run goes to ``executor`` (default the local process pool), through
    :func:`paper_figures.parallel.pmap`.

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
        Where the runs go (default :func:`paper_figures.parallel.default_executor`, the
        local process pool).

    Returns
    -------
    dict
        ``convergence``, ``remedies``, ``reconstructions``, ``real_arms``,
        ``degradation``, ``robustness``, ``comparison`` and ``comparison_ur5``: plain data
        (numbers, strings, lists) for the claims.
    """
    from .parallel import SerialExecutor, default_executor, pmap
    executor = executor or default_executor()
    mapper = functools.partial(pmap, executor=executor)
    ctrl = VelocityAccelerationController(paper_robot())
    tasks = {   # key → (label, the study); each sends its runs to ``executor``
        "mr_six_joint": ("Theorem 3.1 on Modern Robotics' law, six joints",
                         lambda: executor.submit(mr_six_joint_study).result()),
        "remedies": ("remedies", lambda: remedy_runs(ctrl, pairs=pairs, t_final=t_final,
                                                     mapper=mapper)),
        "convergence_torque": ("convergence in T, Q held", lambda: period_convergence(
            ctrl, convergence_periods, t_final, "torque", mapper=mapper)),
        "convergence_acceleration": ("convergence in T, θ̈ held", lambda: period_convergence(
            ctrl, convergence_periods, t_final, "acceleration", mapper=mapper)),
        "reconstructions": ("reconstructions", lambda: dict(zip(RECONSTRUCTIONS, mapper(
            functools.partial(reconstruction_study, t_final=t_final), RECONSTRUCTIONS)))),
        "real_arms": ("real arms", lambda: dict(zip(ARMS, mapper(
            functools.partial(real_arm_study, t_final=t_final), ARMS)))),
        "degradation": ("degradation", lambda: degradation_study(ctrl, t_final, mapper)),
        "robustness": ("the degradation on five laws",
                       lambda: robustness_study(ctrl, t_final, mapper=mapper)),
        "comparison": ("the paper's law against its alternatives",
                       lambda: comparison_study(t_final, mapper)),
        f"comparison_{IMPORTED_ARM}": (f"the same on {IMPORTED_ARM.upper()}",
                                       lambda: comparison_study(t_final, mapper,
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


def mr_six_joint_study(model=None, t_final=MR6_T) -> dict:
    """Theorem 3.1 against Modern Robotics' ``ComputedTorque`` (``ddthetalistd = 0``,
    ``Ki = 0``) on the paper's six-joint arm in its screw-axis form, confirmed by LSODA, and
    the same function given θ̈_d on that target.

    Parameters
    ----------
    model : robot.model.ArmModel, optional
        The arm (default :func:`robot.model.paper_robot`); it starts at rest at θ0 (the
        paper's for six joints, else zero).
    t_final : float
        The horizon (s).

    Returns
    -------
    dict
        ``{"status": "missing"}`` without ``modern_robotics`` (the ``studies`` extra);
        else :func:`mr_six_joint_record` of the run and ``seconds``.
    """
    import importlib.util
    import time

    from robot.studies.foreign_laws import mr_theorem31
    from robot.paper import THETA0
    if importlib.util.find_spec("modern_robotics") is None:
        return {"status": "missing"}
    t0 = time.perf_counter()
    model = model or paper_robot()
    theta0 = THETA0 if model.dof == len(THETA0) else np.zeros(model.dof)
    offset = np.full(model.dof, MR6_OFFSET)
    r = mr_theorem31(model, theta0, offset, t_final)
    return dict(mr_six_joint_record(r, float(np.linalg.norm(offset))),
                seconds=time.perf_counter() - t0)


def mr_six_joint_record(r, e0) -> dict:
    """The plain data of a :func:`robot.studies.foreign_laws.mr_theorem31` result.

    Parameters
    ----------
    r : MRTheorem31
        The construction and its confirmation.
    e0 : float
        ‖g(x0) − y0‖.

    Returns
    -------
    dict
        ``status``; ``confirmed``: max_t ‖e(t) − (g(x0) − y0)‖ / ‖e0‖ in the separate
        LSODA solve of the law without θ̈_d fed the built target (the claim's value);
        ``relative_deviation``: the same in the construction itself (an identity up to
        the solver's rounding); ``tracking_gap``: max_t | ‖e(t)‖ − ‖e0‖(2e^−t − e^−2t) | /
        ‖e0‖ in the solve of the law given θ̈_d.
    """
    c = r.confirmation
    without, w = c.without_feedforward, c.with_feedforward
    stays = np.linalg.norm(without.error - c.expected_error, axis=-1).max() / e0
    gap = np.abs(w.error_norm - e0 * (2 * np.exp(-w.t) - np.exp(-2 * w.t))).max() / e0
    return {"status": r.counterexample.status,
            "relative_deviation": float(r.counterexample.relative_deviation),
            "confirmed": float(stays), "tracking_gap": float(gap)}


def _delay_run(case, ctrl):
    hold, delay = case
    r = simulate(Delayed(ctrl) if delay else ctrl, DELAY_T, hold=hold)
    late = r.t > r.t[-1] - DELAY_WINDOW
    return {"status": r.status, "t_end": float(r.t[-1]), "late": float(r.err[late].max())}


def degradation_study(ctrl, t_final=10.0, mapper=map) -> dict:
    """The paper's law on a plant of other masses (Q held), with a one-period delay, and
    under the imperfections of :func:`robot.studies.degradation.imperfection_study`."""
    mismatch = mismatch_sweep(ctrl, MASS_FACTORS, t_final, mapper=mapper)
    return {"mismatch": [{"factor": m.factor, "status": m.point.status,
                          "t_end": m.point.t_end, "late": m.point.final_error, "lost": m.lost}
                         for m in mismatch],
            **delay_study(ctrl, mapper=mapper),
            "imperfections": imperfection_study(ctrl, t_final, mapper)}


def delay_study(ctrl, delays=(0, 1), mapper=map) -> dict:
    """The paper's law in each hold without and with a one-period delay (``delays``: the
    delay of the runs stored as ``HOLD_0`` and ``HOLD_1``; a test passes (0, 0)), and the
    idealised sampled loop's critical period and steady lag without and with it."""
    cases = [(h, d) for h in HOLDS for d in delays]
    runs = list(mapper(functools.partial(_delay_run, ctrl=ctrl), cases))
    eds = [ErrorDynamics((ctrl.lam1, ctrl.mu1), delay=d) for d in delays]
    keys = [f"{h}_{i}" for h in HOLDS for i in range(len(delays))]
    return {"delay": dict(zip(keys, runs)),
            "theory": {"Tc": tuple(ed.critical_sampling_period() for ed in eds),
                       "lag": tuple(ed.steady_state_circle(0.05).at_samples for ed in eds)}}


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


def case_text(case) -> str:
    """A case of :func:`robot.studies.robustness.robustness_cases` in a few words.

    Parameters
    ----------
    case : tuple
        ``(family, variant, level)``.

    Returns
    -------
    str
    """
    family, variant, level = case
    if family == "mass":
        return f"plant masses × {level:g}"
    if family == "payload":
        return f"payload {level:g} × the arm's mass"
    if family == "torque":
        return f"torques limited to {level:g} × the law's peak"
    if family == "delay":
        return "a one-period delay"
    what = "θ̇ from differenced θ" if family == "joint" else "p* known by its samples"
    return f"{what}, {'raw' if variant == 'raw' else 'filtered'}, σ = {level:g}"


def robustness_table(rec) -> list:
    """The lines of ``robustness.md``: one row per imperfection, one column per law; each
    cell the late error (or where the run stopped, with its self-motion speed and cond J
    there) and its verdicts under the absolute (A) and relative (R) rules.

    Parameters
    ----------
    rec : dict
        What :func:`robot.studies.robustness.robustness_study` returns.

    Returns
    -------
    list of str
    """
    laws = [law for law in LAWS if law in rec["nominal"]]

    def cell(r, lost_abs, lost_rel):
        if r["status"] != "ok":
            what = (f"{r['status']} at {r['t_end']:g} s (self-motion "
                    f"{r['self_motion_end']:.3g} rad/s, cond J {r['cond_end']:.3g})")
        else:
            what = f"{r['late']:.3g} m"
        return f"{what}; A {'✗' if lost_abs else '✓'} R {'✗' if lost_rel else '✓'}"

    head = ["| case | " + " | ".join(LAW_LABELS[law] for law in laws) + " |",
            "|---|" + "---|" * len(laws)]
    nominal = ["| nominal | " + " | ".join(
        f"{rec['nominal'][law]['late']:.3g} m" for law in laws) + " |"]
    rows, by_case = [], {}
    for case, law, r, la, lr in rec["cases"]:
        by_case.setdefault(tuple(case), {})[law] = cell(r, la, lr)
    for case, cells in by_case.items():
        rows.append(f"| {case_text(case)} | " + " | ".join(cells[law] for law in laws) + " |")
    return head + nominal + rows



def write_studies(studies: dict, out, figures: bool = True) -> list:
    """The studies' figures and tables in ``out``: the comparison of the laws (on the
    paper's arm and on :data:`IMPORTED_ARM`), the imperfections and the robustness tables,
    each number with the digits its measured spread supports.

    Parameters
    ----------
    studies : dict
        :func:`compute_studies`' data.
    out : pathlib.Path
        The folder.
    figures : bool
        Draw the comparisons' figures too (else the tables only).

    Returns
    -------
    list of str
        The files' names.
    """
    from . import comparison
    from .claims.reproducibility import DOCUMENTS, load_record, round_document
    imported = studies[f"comparison_{IMPORTED_ARM}"]
    if figures:
        comparison.make(studies["comparison"], out)
        comparison.make(imported, out, f"comparison_{IMPORTED_ARM}")
    comparison.write_table(studies["comparison"], out / "comparison.md", imported)
    (out / "imperfections.md").write_text(
        "# The paper's law under imperfections (Q held, T = 0.05 s, 10 s)\n\n"
        + "\n".join(imperfection_table(studies["degradation"]["imperfections"])) + "\n",
        encoding="utf-8")
    rb = studies["robustness"]
    (out / "robustness.md").write_text(
        "# Every imperfection on five laws (Q held, T = 0.05 s, 10 s)\n\n"
        f"A: the worst ‖p* − p‖ over the last 2 s below {rb['bound']:g} m (the package's "
        f"Fig. 2 bound); R: at most {rb['factor']:g} × the same law's nominal run; a run "
        "that stops fails both.\n\n" + "\n".join(robustness_table(rb)) + "\n",
        encoding="utf-8")
    tables = load_record(part="documents")
    for name in DOCUMENTS:        # each number with the digits its spread supports
        path = out / name
        path.write_text(round_document(path.read_text(encoding="utf-8"), tables.get(name)),
                        encoding="utf-8")
    return ["comparison.png"] * figures + ["comparison.md", "imperfections.md", "robustness.md"]
