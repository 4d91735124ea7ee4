"""Figures for Section 3: counter-examples against the Theorem 3.3 law, error dynamics,
and the sampled loop's pole magnitude against the sampling period.

Computing lives in :mod:`theory`; this module only calls it and plots.
"""
from __future__ import annotations

import numpy as np

from theory.closed_loop import confirm_untrackable
from theory.counterexamples import untrackable_target, workspace_untrackable_target
from theory.error_dynamics import ErrorDynamics
from theory.examples import ALL_EXAMPLES, pendulum, two_link_arm
from theory.laws import damped_law

from .style import paper_style, save


def pendulum_counterexample(t_final=10.0) -> dict:
    """The Theorem 3.1 pendulum run and its confirmation."""
    pend = pendulum()
    law_p = damped_law(pend.system, pend.gains, (2.5, 1.2))
    cx = untrackable_target(pend.system, law_p, pend.x0, pend.y0, t_final, pend.parameter_values)
    cf = confirm_untrackable(pend.system, cx, law_p, pend.system.tracking_law(pend.gains),
                             parameter_values=pend.parameter_values)
    return {"theorem31": cx, "confirmation": cf, "pendulum": pend}


def two_link_counterexample(t_final=10.0) -> dict:
    """The Theorem 3.2 two-link run and its confirmation (the law fed the constructed target
    in a separate Radau solve, and the full law (3.8) on the same target)."""
    arm = two_link_arm()
    law_a = damped_law(arm.system, arm.gains, (2.5, 1.2))
    ws = workspace_untrackable_target(arm.system, law_a, arm.shift, arm.x0, t_final,
                                      arm.parameter_values, known_bound=arm.workspace_bound)
    cf = confirm_untrackable(arm.system, ws, law_a, arm.system.tracking_law(arm.gains),
                             parameter_values=arm.parameter_values)
    return {"theorem32": ws, "confirmation32": cf, "arm": arm}


def compute_counterexamples(t_final=10.0):
    """The Theorem 3.1 pendulum and Theorem 3.2 two-link runs, with their confirmations."""
    return {**pendulum_counterexample(t_final), **two_link_counterexample(t_final)}


def plot_counterexamples(data, ax=None):
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    cx, cf, ws = data["theorem31"], data["confirmation"], data["theorem32"]
    a = ax[0]
    a.plot(cx.t, np.abs(cx.error[:, 0]), label="law without y*'' (Theorem 3.1 target)")
    a.plot(cf.without_feedforward_perturbed.t,
           np.abs(cf.without_feedforward_perturbed.error[:, 0]), "--",
           label="same law, perturbed start")
    a.semilogy(cf.with_feedforward.t, np.maximum(cf.with_feedforward.error_norm, 1e-16),
               label="Theorem 3.3 law (with y*'')")
    a.set(xlabel="t [s]", ylabel="|y − y*|", title="Theorem 3.1: pendulum")
    a.legend(fontsize=8)
    b = ax[1]
    b.plot(ws.t, np.linalg.norm(ws.error, axis=1), label="‖y − y*‖ (Theorem 3.2 target)")
    b.axhline(ws.known_bound, color="k", ls=":", label=f"a = 2 l2 = {ws.known_bound:g}")
    b.set(xlabel="t [s]", ylabel="‖y − y*‖ [m]", title="Theorem 3.2: two-link arm, Δ = (0, π)",
          ylim=(0, 1.5 * ws.known_bound))
    b.legend(fontsize=8)
    return ax[0].figure


def plot_error_dynamics(gains=(3, 2), T_values=(0.05, 0.3, 0.6), ax=None):
    import matplotlib.pyplot as plt
    ed = ErrorDynamics(gains)
    if ax is None:
        _, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    resp = ed.free_response([1.0, 0.0], t_final=8.0)
    ax[0].plot(resp.time, resp.outputs, label="e(0) = 1, ė(0) = 0")
    resp = ed.free_response([0.0, 1.0], t_final=8.0)
    ax[0].plot(resp.time, resp.outputs, label="e(0) = 0, ė(0) = 1")
    ax[0].set(xlabel="t [s]", ylabel="e", title=f"ë + {gains[0]}ė + {gains[1]}e = 0")
    ax[0].legend(fontsize=8)
    Ts = np.linspace(1e-3, 1.0, 600)
    rho = [ed.spectral_radius(T) for T in Ts]
    tc = ed.critical_sampling_period()
    ax[1].plot(Ts, rho)
    ax[1].axhline(1.0, color="k", ls=":")
    ax[1].axvline(tc, color="C3", ls="--", label=f"T_c = {tc:.4g} s")
    ax[1].axvline(0.05, color="C2", ls="--", label="paper's T = 0.05 s")
    ax[1].set(xlabel="sampling period T [s]", ylabel="max |z|",
              title="idealised sampled loop: pole magnitude")
    ax[1].legend(fontsize=8)
    return ax[0].figure


#: worked examples whose Theorem 3.3 and erratum-2 checks the main command repeats (the
#: two- and three-link arms take 5-15 s each and are checked by tests/test_proofs.py)
SYMBOLIC_EXAMPLES = ("pendulum", "first_order", "third_order")


def symbolic_checks(names=SYMBOLIC_EXAMPLES, printed=None, corrected=None):
    """Theorem 3.3 for the corrected (3.8) and both readings of the printed one, per example:
    ``{name: {"corrected": bool, "A": bool, "A_is_J_drift": bool, "B": bool}}`` (True: the
    residual of the error equation is identically zero; for reading A, whether it equals
    J f̃ exactly). ``printed(system, gains, reading)`` gives the law checked as the print's
    (default :meth:`theory.system.TrackingSystem.printed_tracking_law`; a test passes the
    corrected law there to show the erratum claims flip); ``corrected(system, gains)`` the
    law checked as the corrected (3.8) (default :meth:`~theory.system.TrackingSystem.
    tracking_law`; a test passes a wrong one there to show Theorem 3.3's claim fails)."""
    import sympy as sp
    printed = printed or (lambda s, gains, reading: s.printed_tracking_law(gains, reading))
    corrected = corrected or (lambda s, gains: s.tracking_law(gains))
    out = {}
    for name in names:
        ex = ALL_EXAMPLES[name]()
        s = ex.system
        res_a = s.verify_tracking_law(ex.gains, printed(s, ex.gains, "A"))
        gap = (res_a.residual - s.J * s.drift).applyfunc(lambda e: sp.simplify(sp.cancel(e)))
        out[name] = {"corrected": s.verify_tracking_law(ex.gains, corrected(s, ex.gains)).holds,
                     "A": res_a.holds,
                     "A_is_J_drift": gap == sp.zeros(*gap.shape),
                     "B": s.verify_tracking_law(ex.gains, printed(s, ex.gains, "B")).holds}
    return out


def plan(run, fast=False):
    """Declare on ``run`` (a :class:`paper_figures.parallel.Runner`) the theory's three
    computations, and the task of their data (:func:`assemble`)."""
    t_final = 5.0 if fast else 10.0
    return run.submit(assemble, run.submit(pendulum_counterexample, t_final, cost=3.0),
                      run.submit(two_link_counterexample, t_final, cost=5.0),
                      run.submit(symbolic_checks, cost=0.6), here=True)


def assemble(theorem31: dict, theorem32: dict, symbolic: dict) -> dict:
    """The theory data: both counter-examples and the symbolic checks."""
    return {**theorem31, **theorem32, "symbolic": symbolic}


def draw(data, out_dir):
    """Save the theory figures from ``data`` (:func:`assemble`'s)."""
    return make(out_dir, data=data)


def make(out_dir, fast=False, data=None):
    """Save the theory figures (computing them unless ``data`` is given, the output of
    :func:`assemble`); return the numbers the report needs."""
    import matplotlib.pyplot as plt
    if data is None:
        data = compute_counterexamples(t_final=5.0 if fast else 10.0)
        data["symbolic"] = symbolic_checks()
    with paper_style():
        fig = plot_counterexamples(data)
        save(fig, out_dir, "theory_counterexamples")
        plt.close(fig)
        fig = plot_error_dynamics()
        save(fig, out_dir, "theory_error_dynamics")
        plt.close(fig)
    return data
