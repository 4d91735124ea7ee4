"""Figures for exploring a design: what the sliders of notebooks 02, 04 and 05 redraw.

Plain functions (no widgets): :mod:`paper_figures.widgets` wraps them in ipywidgets
sliders, and the tests call them directly.
"""
from __future__ import annotations

import numpy as np

__all__ = ["plot_sampled_design", "plot_scenario"]


def plot_sampled_design(lam1=3.0, mu1=2.0, T=0.05, fig=None):
    """The error equation ë + λ1 ė + μ1 e = 0 and its idealised sampled loop at period T.

    Three panels: the continuous poles (s-plane), the sampled poles with the unit circle
    (z-plane), and the spectral radius against T with T_c and the chosen T marked; the
    title gives T_c and the steady lag on the paper's circle (or says the loop is
    unstable).

    Parameters
    ----------
    lam1, mu1 : float
        Gains of s² + λ1 s + μ1 (Hurwitz: both > 0).
    T : float
        Sampling period in seconds.
    fig : matplotlib Figure, optional
        Drawn into (cleared first); a new figure otherwise.

    Returns
    -------
    (Figure, theory.error_dynamics.SampledDesign)
    """
    import matplotlib.pyplot as plt

    from theory.error_dynamics import ErrorDynamics, sampled_design
    design = sampled_design((lam1, mu1), T)
    fig = fig or plt.figure(figsize=(11, 3.6))
    fig.clf()
    ax = fig.subplots(1, 3)
    p = design.poles
    ax[0].plot(p.real, p.imag, "kx", ms=9)
    ax[0].axvline(0, color="0.6", lw=1)
    ax[0].set(xlabel="Re s [1/s]", ylabel="Im s [1/s]", title="continuous poles")
    circle = np.exp(1j * np.linspace(0, 2 * np.pi, 200))
    z = design.sampled_poles
    ax[1].plot(circle.real, circle.imag, color="0.6", lw=1)
    ax[1].plot(z.real, z.imag, "x", color="C0" if design.stable else "C3", ms=9)
    ax[1].set(xlabel="Re z", ylabel="Im z", title=f"sampled poles, T = {T:g} s", aspect="equal")
    Tc = design.critical_period
    Ts = np.linspace(0.005, 1.3 * min(Tc, 2.0) if np.isfinite(Tc) else 2.0, 300)
    ed = ErrorDynamics((lam1, mu1))
    ax[2].plot(Ts, [ed.spectral_radius(t) for t in Ts], label="spectral radius")
    ax[2].axhline(1, color="k", ls=":", lw=1)
    if np.isfinite(Tc):
        ax[2].axvline(Tc, color="C3", lw=1, label=rf"$T_c$ = {Tc:.3g} s")
    ax[2].plot([T], [design.spectral_radius], "o", color="C0" if design.stable else "C3",
               label=f"T = {T:g} s")
    ax[2].set(xlabel="T [s]", ylabel="max |z|", title="spectral radius against T")
    ax[2].legend(fontsize=8)
    lag = (f"steady lag on the circle {design.steady_lag:.4f} m" if design.stable
           else "unstable: T ≥ T_c, no steady state")
    fig.suptitle(rf"$\lambda_1$ = {lam1:g}, $\mu_1$ = {mu1:g}: {lag}")
    fig.tight_layout()
    return fig, design


def plot_scenario(run, point, fig=None, criterion=None):
    """One run of the paper's scenario: ‖p* − p‖ and d_a against t, the grasp time and
    the paper's 0.1 level marked, the outcome in the title.

    Parameters
    ----------
    run : robot.results.SimulationResult
    point : robot.studies.metrics.SweepPoint
        Its measures (from :func:`robot.studies.metrics.scenario`).
    fig : matplotlib Figure, optional
        Drawn into (cleared first); a new figure otherwise.
    criterion : robot.studies.metrics.GraspCriterion, optional
        Its radius and direction levels are drawn (default criterion otherwise).

    Returns
    -------
    Figure
    """
    import matplotlib.pyplot as plt

    from robot.studies.metrics import GraspCriterion
    crit = criterion or GraspCriterion()
    fig = fig or plt.figure(figsize=(10, 3.4))
    fig.clf()
    ax = fig.subplots(1, 2)
    ax[0].semilogy(run.t, np.maximum(run.err, 1e-12))
    ax[0].axhline(crit.radius, color="C2", ls="--", lw=1, label=f"r = {crit.radius:g} m")
    ax[0].set(xlabel="t [s]", ylabel=r"$\|p^* - p\|$ [m]")
    ax[1].plot(run.t, run.d_a)
    ax[1].axhline(crit.direction, color="C3", lw=1, label=f"d = {crit.direction:g}")
    ax[1].set(xlabel="t [s]", ylabel=r"$d_a$")
    for a in ax:
        if point.time_to_grasp is not None:
            a.axvline(point.time_to_grasp, color="k", ls=":", lw=1, label="grasp")
        a.legend(fontsize=8)
    ttg = "" if point.time_to_grasp is None else f" at {point.time_to_grasp:.2f} s"
    fig.suptitle(f"T = {run.period:g} s, {run.hold} held: {point.outcome}{ttg}")
    fig.tight_layout()
    return fig
