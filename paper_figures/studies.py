"""The studies behind ``python -m paper_figures --all`` (issue: claims held to numbers):
convergence in T, the remedies for the Fig. 3 claim, and other reconstructions. The
computing is in :mod:`robot.studies`; this module runs it and declares the claims."""
from __future__ import annotations

import re
from functools import partial

from robot.controller import VelocityAccelerationController
from robot.metrics import CLAIM_LEVEL, late_direction_error
from robot.model import paper_robot
from robot.simulate import simulate
from robot.studies import path_reach, period_convergence, remedy_list, remedy_runs
from theory.claims import Claim

__all__ = ["compute_studies", "claims", "CONVERGENCE_PERIODS", "RECONSTRUCTIONS"]

CONVERGENCE_PERIODS = (0.05, 0.02, 0.01, 0.005, 0.0025, 0.001)
HOLDS = {"torque": "Q held", "acceleration": "θ̈ held"}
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


def compute_studies(t_final=10.0, convergence_periods=CONVERGENCE_PERIODS, pairs=True,
                    progress=print) -> dict:
    """Run the three studies on the paper's scenario; returns plain data for the claims."""
    ctrl = VelocityAccelerationController(paper_robot())
    out = {"convergence": {}, "remedies": {}, "reconstructions": {}}
    for hold in HOLDS:
        out["convergence"][hold] = period_convergence(ctrl, convergence_periods, t_final, hold)
        progress(f"  convergence in T, {HOLDS[hold]}: done")
    for row in remedy_runs(ctrl, pairs=pairs, t_final=t_final):
        out["remedies"][f"{slug(row['name'])}_{row['hold']}"] = row
    progress(f"  remedies: {len(out['remedies'])} runs")
    for name, kw in RECONSTRUCTIONS.items():
        model = paper_robot(**kw)
        c = VelocityAccelerationController(model)
        rc = path_reach(model, c, t_final)
        rec = {"reach_margin": rc.margin, "needed": rc.needed, "reach": rc.reach}
        for hold in HOLDS:
            r = simulate(c, t_final, hold=hold)
            late = late_direction_error(r)
            rec[hold] = {"max_d_a": late.max if late else None, "end_error": float(r.err[-1]),
                         "status": r.status, "t_end": float(r.t[-1])}
        out["reconstructions"][name] = rec
    progress("  reconstructions: done")
    return out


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


def claims():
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
    return out
