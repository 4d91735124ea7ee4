"""One guarded ODE integration loop for the package.

``scipy.integrate.solve_ivp`` cannot stop gracefully when the right-hand side
meets a singular matrix, and its default tolerances silently skip short features.
:func:`integrate` steps a scipy ``OdeSolver`` by hand, with explicit settings that
are recorded, checks every step (finite, bounded, step size not collapsed) and
keeps everything computed up to a stop, with the reason and the time.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import integrate as _si

from .status import STATUSES, check_status

__all__ = ["SolverSettings", "Integration", "StopIntegration", "integrate", "STATUSES"]


_METHODS = {"RK45": _si.RK45, "RK23": _si.RK23, "DOP853": _si.DOP853, "Radau": _si.Radau,
            "BDF": _si.BDF, "LSODA": _si.LSODA}


@dataclass(frozen=True)
class SolverSettings:
    """Integrator settings, always explicit and recorded with the results.

    Parameters
    ----------
    method : {"DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA"}
    rtol, atol : float
    max_step : float
        Largest step (``inf``: no limit).
    max_norm : float
        The run stops with status ``"diverged"`` when ‖state‖∞ exceeds it.
    first_step : float or None
        First step size (None: scipy's estimate, which costs two evaluations). A
        sampled-data loop knows its period and can start with it.
    max_steps : int
        Step budget; the run stops with status ``"step_budget"`` beyond it (a
        stiff or nearly singular run would otherwise seem to hang).
    min_step : float
        Relative step size (to max(1, |t|)) below which the run stops with
        status ``"step_size"``.
    """

    method: str = "DOP853"
    rtol: float = 1e-12
    atol: float = 1e-12
    max_step: float = np.inf
    max_norm: float = 1e8
    min_step: float = 1e-13
    max_steps: int = 500_000
    first_step: float | None = None

    def __post_init__(self):
        if self.method not in _METHODS:
            raise ValueError(f"method must be one of {sorted(_METHODS)}, got {self.method!r}")
        for name in ("rtol", "atol", "max_step", "max_norm", "min_step", "max_steps"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and value > 0):
                raise ValueError(f"{name} must be a positive number, got {value!r}")
        if self.first_step is not None and not (isinstance(self.first_step, (int, float))
                                                and self.first_step > 0):
            raise ValueError(f"first_step must be None or a positive number, "
                             f"got {self.first_step!r}")


class StopIntegration(Exception):
    """Raised by a right-hand side to stop a run with a status and a reason."""

    def __init__(self, status: str, message: str):
        super().__init__(message)
        self.status = check_status(status)
        self.message = message


@dataclass(frozen=True)
class Integration:
    """What :func:`integrate` returns.

    ``t``/``y`` are the solver's own steps (``y[i]`` the state at ``t[i]``);
    ``solution`` is the dense interpolant on [t[0], t_stop]. ``status`` is one of
    :data:`theory.status.STATUSES`; anything but ``"ok"`` comes with ``message`` and ``t_stop``.
    """

    t: np.ndarray
    y: np.ndarray
    solution: object
    status: str
    message: str
    t_stop: float
    nfev: int
    njev: int
    nlu: int
    settings: SolverSettings = field(default_factory=SolverSettings)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def __call__(self, t):
        """Dense state at ``t`` (scalar or array), within [t[0], t_stop]."""
        t = np.asarray(t, dtype=float)
        if np.any(t < self.t[0] - 1e-12) or np.any(t > self.t_stop + 1e-12):
            raise ValueError(
                f"t must lie in [{self.t[0]}, {self.t_stop}] (the integrated range), got "
                f"{t.min() if t.size else t}..{t.max() if t.size else t}")
        return self.solution(np.clip(t, self.t[0], self.t_stop))


def integrate(rhs, t_span, y0, settings: SolverSettings | None = None,
              dense: bool = True) -> Integration:
    """Integrate ``dy/dt = rhs(t, y)`` over ``t_span`` with guarded steps.

    ``rhs`` may raise :class:`StopIntegration`; the run then ends at the last
    accepted step with that status. With ``dense=False`` no interpolant is built
    (DOP853's costs three extra evaluations per step); the result then only holds the
    steps, and calling it raises.
    """
    settings = settings or SolverSettings()
    t0, t1 = map(float, t_span)
    if not t1 > t0:
        raise ValueError(f"t_span must be increasing, got ({t0}, {t1})")
    y0 = np.asarray(y0, dtype=float)
    if not np.all(np.isfinite(y0)):
        raise ValueError(f"the initial state contains non-finite values: {y0}")
    solver = _METHODS[settings.method](rhs, t0, y0, t1, rtol=settings.rtol, atol=settings.atol,
                                       max_step=settings.max_step, vectorized=False,
                                       **({} if settings.first_step is None else
                                          {"first_step": min(settings.first_step, t1 - t0)}))
    ts, ys, interpolants = [t0], [y0.copy()], []
    status, message = "ok", "reached t_final"
    while solver.status == "running":
        try:
            solver.step()
        except StopIntegration as stop:
            status, message = stop.status, stop.message
            break
        if solver.status == "failed":
            status, message = "solver_failed", "the solver could not take a step"
            break
        y = solver.y
        if not np.all(np.isfinite(y)):
            status, message = "nonfinite", f"non-finite state at t = {solver.t:.6g}"
            break
        if dense:
            interpolants.append(solver.dense_output())
        ts.append(solver.t)
        ys.append(y.copy())
        if np.max(np.abs(y)) > settings.max_norm:
            status, message = "diverged", (
                f"‖state‖∞ = {np.max(np.abs(y)):.3g} exceeded max_norm = {settings.max_norm:.3g} "
                f"at t = {solver.t:.6g}")
            break
        if len(ts) > settings.max_steps and solver.status == "running":
            status, message = "step_budget", (
                f"more than max_steps = {settings.max_steps} steps by t = {solver.t:.6g} "
                f"(stiff, or close to a singularity)")
            break
        if solver.status == "running" and solver.step_size is not None and \
                solver.step_size < settings.min_step * max(1.0, abs(solver.t)):
            status, message = "step_size", (
                f"step size collapsed to {solver.step_size:.3g} at t = {solver.t:.6g} "
                f"(finite escape or a singularity near)")
            break
    if check_status(status) != "ok":
        message = f"{message} (stopped at t = {ts[-1]:.6g} of {t1:.6g})"
    if interpolants:
        solution = _si.OdeSolution(np.array(ts), interpolants)
    elif not dense and len(ts) > 1:
        def solution(t):
            raise ValueError("integrate(..., dense=False) keeps no interpolant; "
                             "use .t and .y, or dense=True")
    else:
        solution = (lambda t, _y=y0: np.repeat(_y[:, None], np.size(t), axis=1)
                    if np.ndim(t) else _y.copy())
    return Integration(
        t=np.array(ts), y=np.array(ys), solution=solution, status=status, message=message,
        t_stop=float(ts[-1]), nfev=int(solver.nfev), njev=int(solver.njev), nlu=int(solver.nlu),
        settings=settings)
