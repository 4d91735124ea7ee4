"""Sliders for the course notebooks (ipywidgets, the ``notebooks`` extra).

Each explorer is an ``ipywidgets.interactive`` around a plain function of
:mod:`paper_figures.explore`: moving a slider redraws the figure, and the widget's
``result`` holds what was computed (a :class:`theory.error_dynamics.SampledDesign`, or
the run's :class:`robot.studies.metrics.SweepPoint`), so the tests drive the sliders without a
browser. On the rendered site (``notebooks/build_site.py``) a slider cannot move: the
site shows the figure the widget drew at its starting values, marked "Live in Jupyter".
"""
from __future__ import annotations

__all__ = ["sampled_design_explorer", "scenario_explorer"]


def _widgets():
    try:
        import ipywidgets
    except ImportError as exc:      # pragma: no cover - the notebooks extra installs it
        raise ImportError("the sliders need ipywidgets: pip install ipywidgets") \
            from exc
    return ipywidgets


def sampled_design_explorer(lam1=3.0, mu1=2.0, T=0.05):
    """Sliders λ1, μ1, T → continuous and sampled poles, spectral radius, T_c and the
    steady lag (notebook 02).

    Parameters
    ----------
    lam1, mu1, T : float
        The sliders' starting values (the paper's gains and period by default).

    Returns
    -------
    ipywidgets.interactive
        ``.result`` is the :class:`~theory.error_dynamics.SampledDesign` last drawn.
    """
    import matplotlib.pyplot as plt

    from .explore import plot_sampled_design
    w = _widgets()
    fig = plt.figure(figsize=(11, 3.6))
    plt.close(fig)                   # drawn by the widget's output, not twice

    def draw(lam1, mu1, T):
        _, design = plot_sampled_design(lam1, mu1, T, fig=fig)
        _show(fig)
        return design

    slider = dict(continuous_update=False, readout_format=".3g")
    return w.interactive(
        draw,
        lam1=w.FloatSlider(value=lam1, min=0.5, max=10.0, step=0.1, description="λ1",
                           **slider),
        mu1=w.FloatSlider(value=mu1, min=0.5, max=30.0, step=0.1, description="μ1", **slider),
        T=w.FloatLogSlider(value=T, base=10, min=-2.5, max=0.3, step=0.02, description="T [s]",
                           **slider))


def scenario_explorer(controller=None, T=0.05, lam2=2.0, D_s=0.0018, t_final=10.0):
    """Sliders T, λ2, D_s → one θ̈-held run of the paper's scenario, its error, direction
    error and time-to-grasp (notebooks 04 and 05; about 0.1–0.2 s a run).

    Parameters
    ----------
    controller : robot.controller.VelocityAccelerationController, optional
        Default: the paper's controller on the reconstructed arm.
    T, lam2, D_s : float
        The sliders' starting values (the paper's by default).
    t_final : float
        Horizon of each run in seconds.

    Returns
    -------
    ipywidgets.interactive
        ``.result`` is the :class:`~robot.studies.metrics.SweepPoint` of the run last drawn.
    """
    import matplotlib.pyplot as plt

    from robot.studies.metrics import scenario

    from .explore import plot_scenario
    w = _widgets()
    if controller is None:
        from robot.controller import VelocityAccelerationController
        from robot.model import paper_robot
        controller = VelocityAccelerationController(paper_robot())
    fig = plt.figure(figsize=(10, 3.4))
    plt.close(fig)

    def draw(T, lam2, D_s):
        run, point = scenario(controller, T, t_final, lam2=lam2, D_s=D_s)
        plot_scenario(run, point, fig=fig)
        _show(fig)
        return point

    slider = dict(continuous_update=False, readout_format=".3g")
    return w.interactive(
        draw,
        T=w.FloatLogSlider(value=T, base=10, min=-2.3, max=-0.9, step=0.02, description="T [s]",
                           **slider),
        lam2=w.FloatSlider(value=lam2, min=0.5, max=10.0, step=0.1, description="λ2", **slider),
        D_s=w.FloatLogSlider(value=D_s, base=10, min=-4, max=-2, step=0.05, description="D_s",
                             **slider))


def _show(fig):
    """Display ``fig`` in the widget's output area (a no-op outside IPython)."""
    try:
        from IPython import get_ipython
        from IPython.display import display
    except ImportError:             # pragma: no cover
        return
    if get_ipython() is not None:
        display(fig)
