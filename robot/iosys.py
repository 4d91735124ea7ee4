"""The arm's loops as python-control systems.

* :func:`continuous_iosys`: the continuous closed loop of (4.1), (4.4), (4.9) as a
  ``control.NonlinearIOSystem`` (states θ, θ̇, φ; outputs p, e = p* − p, d_a). The dead
  zone is the paper's instantaneous rule (φ̇ = 0 while D < D_s); python-control's
  solver has no events, so this system agrees with
  :func:`robot.continuous.simulate_continuous` (which locates each switch and slides
  along D = D_s) up to the first switch only.
* :func:`sampled_iosys`: the sampled loop of :func:`robot.simulate.simulate`, Q held or
  θ̈ held, as a discrete-time ``control.nlsys(..., dt=T)``. Its update is one period of
  the package's own step (:func:`robot.simulate.hold_period`, with the run's recorded
  integrator settings), so ``control.input_output_response`` on it reproduces
  ``simulate`` sample by sample. python-control cannot build this loop from its parts
  (it refuses to connect a continuous plant with a discrete controller).

Signal names follow ``simulation.csv``: theta1 …, dtheta1 …, phi1 …; px, py, pz;
ex, ey, ez; d_a.
"""

from __future__ import annotations

import control
import numpy as np

from theory.integrate import SolverSettings, StopIntegration, stepper
from theory.responses import system_name

from .controller import ControllerSingularity, VelocityAccelerationController, papers_rules
from .paper import PERIOD, check_hold
from .preflight import check_seconds
from .results import csv_columns
from .simulate import hold_period, period_settings, resolve_plant

__all__ = ["continuous_iosys", "sampled_iosys", "OUTPUTS"]

#: the outputs of both systems
OUTPUTS = ["px", "py", "pz", "ex", "ey", "ez", "d_a"]


def _labels(model):
    cols = csv_columns(model.dof, model.gripper_dof)
    return cols[1:1 + 2 * model.dof + model.gripper_dof]


def _split(model, x):
    N = model.dof
    x = np.asarray(x, dtype=float)
    return x[:N], x[N:2 * N], x[2 * N:]


def _outputs(controller, t, x):
    th, dth, ph = _split(controller.model, x)
    f = controller.dynamics.frames(th, dth, ph)
    try:
        D = controller.orientation_terms(t, th, dth, ph, frames=f)[5]
    except ControllerSingularity:       # p = p*: the direction is undefined
        D = np.nan
    return np.concatenate([f.p, controller.target.jet(t)[0] - f.p, [np.sqrt(2 * D)]])


def _refuse_memory(controller, what):
    replaced = [m for m in papers_rules(controller) if m in ("dead_zone_level", "sampled")]
    if replaced:
        raise ValueError(f"{what}: the controller changes its rules {replaced}, one that "
                         f"carries the law's state from one sample to the next (hysteresis, "
                         f"a frozen n*, a delay); use robot.simulate.simulate")


def continuous_iosys(controller: VelocityAccelerationController, plant=None,
                     name: str | None = None) -> control.NonlinearIOSystem:
    """The continuous-time loop as a ``control.NonlinearIOSystem`` (no inputs; the target
    is the controller's). ``plant``: as in :func:`robot.simulate.simulate`.

    Parameters
    ----------
    controller : VelocityAccelerationController
        The paper's controller (its model, gains and target).
    plant : optional
        What the arm really is, as in :func:`robot.simulate.simulate`.
    name : str, optional
        The system's name.

    Returns
    -------
    control.NonlinearIOSystem
        States θ, θ̇, φ; outputs p, e = p* − p and d_a.
    """
    replaced = [m for m in papers_rules(controller) if m != "commanded_acceleration"]
    if replaced:
        raise ValueError(f"continuous_iosys runs the paper's law only: the controller "
                         f"changes its rules {replaced}, which act on sampled runs")
    plant = resolve_plant(controller, plant, "torque")
    model = controller.model

    def updfcn(t, x, u, params):
        th, dth, ph = _split(model, x)
        try:
            Q = controller.torques(t, th, dth)[0]
            dphi = controller.gripper_rates(t, th, dth, ph)[0]
        except ControllerSingularity as exc:
            raise StopIntegration("singular", str(exc)) from exc
        return np.concatenate([dth, plant.forward_dynamics_unchecked(th, dth, Q), dphi])

    return control.nlsys(updfcn, lambda t, x, u, p: _outputs(controller, t, x),
                         states=_labels(model), outputs=OUTPUTS, inputs=0,
                         name=system_name(name or f"continuous loop of {model.name}"))


def sampled_iosys(controller: VelocityAccelerationController, period=PERIOD, hold="torque",
                  settings: SolverSettings | None = None, plant=None,
                  name: str | None = None) -> control.NonlinearIOSystem:
    """The sampled loop as a discrete-time ``control.nlsys(..., dt=period)``.

    The update from x_k = (θ, θ̇, φ)(t_k) computes Q and φ̇ at t_k, holds Q (``hold="torque"``,
    integrated with ``settings``: by default those of :func:`robot.simulate.simulate`) or θ̈
    (``hold="acceleration"``, exact) over the period, and moves φ by φ̇ T. A singular law or
    a failed period raises :class:`~theory.integrate.StopIntegration` with the time.

    Parameters
    ----------
    controller : VelocityAccelerationController
        The paper's controller (its model, gains and target).
    period : float
        The sampling period T (s).
    hold : {"torque", "acceleration"}
        What is held over a period: Q or θ̈.
    settings : SolverSettings, optional
        The integrator of a held-Q period.
    plant : optional
        As in :func:`robot.simulate.simulate`.
    name : str, optional
        The system's name.

    Returns
    -------
    control.NonlinearIOSystem
        Discrete-time, ``dt = period``; states θ, θ̇, φ.

    Examples
    --------
    The loop as python-control runs it takes the same 20 samples as
    :func:`robot.simulate.simulate`:

    >>> import control
    >>> import numpy as np
    >>> from robot import PHI0, THETA0, paper_robot
    >>> from robot.controller import VelocityAccelerationController
    >>> from robot.simulate import simulate
    >>> ctrl = VelocityAccelerationController(paper_robot())
    >>> loop = sampled_iosys(ctrl)
    >>> x0 = np.concatenate([THETA0, np.zeros(6), PHI0])
    >>> resp = control.input_output_response(loop, np.arange(21) * 0.05, 0, x0)
    >>> run = simulate(ctrl, 1.0)
    >>> bool(np.allclose(resp.states[:6].T, run.theta, rtol=0, atol=1e-12))
    True
    >>> loop.output_labels
    ['px', 'py', 'pz', 'ex', 'ey', 'ez', 'd_a']
    """
    check_seconds("period", period)
    check_hold(hold)
    _refuse_memory(controller, "sampled_iosys")
    plant = resolve_plant(controller, plant, hold)
    settings = settings or period_settings(period)
    step = stepper(settings)
    model = controller.model
    N = model.dof

    def updfcn(t, x, u, params):
        th, dth, ph = _split(model, x)
        try:
            out = controller(t, th, dth, ph, period=period)
        except ControllerSingularity as exc:
            raise StopIntegration("singular", str(exc)) from exc
        run = hold_period(plant, hold, t, th, dth, out, period, settings, step)
        if run is None:
            th_next = th + dth * period + 0.5 * out.ddtheta * period**2
            dth_next = dth + out.ddtheta * period
        elif not run.ok:
            raise StopIntegration(run.status, f"interval [{t:.3f}, {t + period:.3f}]: "
                                  f"{run.message}")
        else:
            th_next, dth_next = run.y[-1, :N], run.y[-1, N:]
        return np.concatenate([th_next, dth_next, ph + out.dphi * period])

    return control.nlsys(updfcn, lambda t, x, u, p: _outputs(controller, t, x),
                         states=_labels(model), outputs=OUTPUTS, inputs=0, dt=period,
                         params={"hold": hold, "settings": settings},
                         name=system_name(name or f"sampled loop ({hold} held, T = {period} "
                                                  f"s) of {model.name}"))
