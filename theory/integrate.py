"""One guarded ODE integration loop for the package.

``scipy.integrate.solve_ivp`` cannot stop gracefully when the right-hand side
meets a singular matrix, and its default tolerances silently skip short features.
:func:`integrate` steps a scipy ``OdeSolver`` by hand, with explicit settings that
are recorded, checks every step (finite, bounded, step size not collapsed) and
keeps everything computed up to a stop, with the reason and the time. The method
``"DOP853-Fortran"`` is Hairer's DOP853 as SciPy ships it (``scipy.integrate.ode``),
stepped in compiled code, with the same checks made after each accepted step
(:func:`stepper` keeps one solver for many short runs, such as a sampled loop's periods).
It reads two of SciPy's private attributes of that solver (its first step, and its
evaluation count in ``iwork``); ``tests/test_integrate.py`` fails if a SciPy release
moves them.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy import integrate as _si

from .status import STATUSES, check_status

__all__ = ["SolverSettings", "Integration", "StopIntegration", "integrate", "stepper",
           "STATUSES"]


_METHODS = {"RK45": _si.RK45, "RK23": _si.RK23, "DOP853": _si.DOP853, "Radau": _si.Radau,
            "BDF": _si.BDF, "LSODA": _si.LSODA, "DOP853-Fortran": None}
#: Hairer's DOP853 in Fortran (``scipy.integrate.ode``): its return codes → statuses
_FORTRAN_STOPS = {-1: ("solver_failed", "the input is not consistent"),
                  -2: ("step_budget", "more than max_steps steps (stiff, or close to a "
                                      "singularity)"),
                  -3: ("step_size", "the step size collapsed (finite escape or a singularity "
                                    "near)"),
                  -4: ("solver_failed", "the problem is probably stiff")}


@dataclass(frozen=True)
class SolverSettings:
    """Integrator settings, always explicit and recorded with the results.

    Parameters
    ----------
    method : {"DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA", "DOP853-Fortran"}
        SciPy's ``solve_ivp`` solvers, stepped from Python; ``"DOP853-Fortran"`` is
        Hairer's DOP853 as SciPy ships it (``scipy.integrate.ode``), the same method
        stepped in compiled code (no dense output; see :func:`integrate`).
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
        Relative step size (to max(1, abs(t))) below which the run stops with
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

    Parameters
    ----------
    rhs : callable
        ``rhs(t, y)`` → dy/dt, an array of the shape of ``y0``.
    t_span : (float, float)
        (t0, t1), with t1 > t0.
    y0 : array
        The state at t0 (finite).
    settings : SolverSettings, optional
        The method and its tolerances (default ``SolverSettings()``).
    dense : bool
        Keep the interpolant of every step (needed to evaluate the run between its steps;
        ``"DOP853-Fortran"`` has none).

    Returns
    -------
    Integration
        The accepted steps, the status (``"ok"`` or why it stopped, with a message that
        says when and where) and, with ``dense``, the interpolant.

    Examples
    --------
    ẏ = −y from y(0) = 1 ends at e⁻¹; a right-hand side that raises
    :class:`StopIntegration` ends the run with its status, and the message says when:

    >>> import numpy as np
    >>> run = integrate(lambda t, y: -y, (0.0, 1.0), [1.0], SolverSettings(rtol=1e-10, atol=1e-12))
    >>> run.status, bool(abs(run(1.0)[0] - np.exp(-1)) < 1e-9)
    ('ok', True)
    >>> def growth(t, y):
    ...     if y[0] > 2.0:
    ...         raise StopIntegration("diverged", f"y = {y[0]:.3g} > 2")
    ...     return y
    >>> stopped = integrate(growth, (0.0, 5.0), [1.0])
    >>> stopped.status, bool(stopped.t_stop < np.log(2.0) + 0.1)
    ('diverged', True)
    """
    settings = settings or SolverSettings()
    t0, t1 = map(float, t_span)
    if not t1 > t0:
        raise ValueError(f"t_span must be increasing, got ({t0}, {t1})")
    y0 = np.asarray(y0, dtype=float)
    if not np.all(np.isfinite(y0)):
        raise ValueError(f"the initial state contains non-finite values: {y0}")
    if settings.method == "DOP853-Fortran":
        if dense:
            raise ValueError('method "DOP853-Fortran" keeps no interpolant: pass dense=False, '
                             'or use method "DOP853"')
        return _FortranDOP853(settings)(rhs, (t0, t1), y0)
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



def stepper(settings: SolverSettings):
    """A reusable :func:`integrate` for many short runs of one size under ``settings``
    (a sampled loop's periods): ``step(rhs, t_span, y0)`` → :class:`Integration`, without
    dense output. For ``"DOP853-Fortran"`` it keeps one compiled solver for every call;
    for the other methods it is :func:`integrate` itself.

    Parameters
    ----------
    settings : SolverSettings
        The integrator.

    Returns
    -------
    callable
    """
    if settings.method == "DOP853-Fortran":
        return _FortranDOP853(settings)
    return lambda rhs, t_span, y0: integrate(rhs, t_span, y0, settings, dense=False)


class _FortranDOP853:
    """Hairer's DOP853 stepped in Fortran (``scipy.integrate.ode``), with
    :func:`integrate`'s checks made after each accepted step by the solver's ``solout``
    call. A :class:`StopIntegration` raised by ``rhs`` cannot cross the Fortran: it is kept,
    the step it spoiled is thrown away, and the run ends at the step before, as
    :func:`integrate` does. One solver serves every call."""

    def __init__(self, settings: SolverSettings):
        self.settings = st = settings
        self.solver = _si.ode(self._f).set_integrator(
            "dop853", rtol=st.rtol, atol=st.atol, nsteps=st.max_steps,
            max_step=st.max_step if np.isfinite(st.max_step) else 0.0)
        self.solver.set_solout(self._solout)

    def _f(self, t, y):
        if self.stop:
            return self.zeros
        try:
            return self.rhs(t, y)
        except StopIntegration as e:
            self.stop = (e.status, e.message)
            return self.zeros

    def _solout(self, t, y):
        if t == self.t0:
            return 0
        if self.stop:
            return -1
        big = np.abs(y).max()           # NaN or inf where the state is not finite
        if not big < np.inf:
            self.stop = ("nonfinite", f"non-finite state at t = {t:.6g}")
            return -1
        h = t - self.ts[-1]
        self.ts.append(t)
        self.ys.append(y.copy())
        st = self.settings
        if t < self.t1 and h < st.min_step * max(1.0, abs(t)):
            self.stop = ("step_size", f"step size collapsed to {h:.3g} at t = {t:.6g} "
                                      f"(finite escape or a singularity near)")
            return -1
        if big > st.max_norm:
            self.stop = ("diverged", f"‖state‖∞ = {big:.3g} exceeded max_norm = "
                                     f"{st.max_norm:.3g} at t = {t:.6g}")
            return -1
        return 0

    def __call__(self, rhs, t_span, y0) -> Integration:
        t0, t1 = map(float, t_span)
        y0 = np.asarray(y0, dtype=float)
        self.rhs, self.t0, self.t1, self.stop = rhs, t0, t1, None
        self.zeros = np.zeros(y0.size)
        self.ts, self.ys = [t0], [y0.copy()]
        st, solver = self.settings, self.solver
        solver._integrator.first_step = (0.0 if st.first_step is None
                                         else min(st.first_step, t1 - t0))
        solver.set_initial_value(y0, t0)
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)    # its stops are ours to report
            solver.integrate(t1)
        code = solver.get_return_code()
        if self.stop:
            status, message = self.stop
        elif code < 0:
            status, message = _FORTRAN_STOPS.get(code, ("solver_failed", f"return code {code}"))
            message = f"{message} by t = {self.ts[-1]:.6g}"
        else:
            status, message = "ok", "reached t_final"
        if check_status(status) != "ok":
            message = f"{message} (stopped at t = {self.ts[-1]:.6g} of {t1:.6g})"
        ts, ys = np.array(self.ts), np.array(self.ys)
        self.rhs = None
        return Integration(t=ts, y=ys, solution=_no_interpolant, status=status,
                           message=message, t_stop=float(ts[-1]),
                           nfev=int(solver._integrator.iwork[16]), njev=0, nlu=0,
                           settings=st)


def _no_interpolant(t):
    raise ValueError('method "DOP853-Fortran" keeps no interpolant; use .t and .y')
