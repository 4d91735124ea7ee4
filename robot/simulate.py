"""The sampled-data simulation of Section 5: the controller runs at t_k = kT, its outputs
are held until t_{k+1}, the continuous arm is integrated in between.

Hold modes
----------
``"torque"``
    Zero-order hold of Q and φ̇ (the natural reading of the paper): between samples
    θ̈ = A⁻¹(θ)(Q_k − B(θ, θ̇)) is integrated with :func:`theory.integrate.integrate`
    (DOP853, rtol = atol = 1e-10, one first step of T, no dense output, by default;
    recorded); φ moves by φ̇_k (t − t_k). The right-hand side is the plant's forward
    dynamics: by default the controller's own :class:`~robot.backends.Dynamics`
    (``controller.backend``), or ``plant=`` (another backend, another model of the same
    sizes, any :class:`~robot.backends.Dynamics` object).
``"acceleration"``
    Hold of the commanded θ̈ (the idealised reading of "the control directly changes
    θ̈"): θ is exactly quadratic in each period, no integrator needed.

The third reading, continuous time with an explicit dead-zone rule, is
:func:`robot.continuous.simulate_continuous`; it returns the same
:class:`SimulationResult`.
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass, field

import numpy as np

from theory.integrate import SolverSettings, integrate
from theory.responses import time_response
from theory.status import check_status

from . import kinematics
from .backends import BACKENDS, Dynamics, make_dynamics
from .controller import ControllerSingularity, VelocityAccelerationController
from .model import PHI0, THETA0, ArmModel
from .preflight import check_run, unreachable_message

__all__ = ["SimulationResult", "simulate", "hold_period", "CSV_COLUMNS", "csv_columns",
           "read_csv"]


def csv_columns(dof: int, gripper_dof: int) -> list:
    """The columns of ``simulation.csv`` for an arm of ``dof`` joints and a gripper of
    ``gripper_dof`` joints: t, θ, θ̇, φ, Q, φ̇, p, p*, ‖p* − p‖, d_a.

    Parameters
    ----------
    dof : int
        Number of arm joints N.
    gripper_dof : int
        Number of gripper joints.

    Returns
    -------
    list of str
        The column names, in order.
    """
    def num(name, k):
        return [f"{name}{i}" for i in range(1, k + 1)]
    return (["t"] + num("theta", dof) + num("dtheta", dof) + num("phi", gripper_dof)
            + num("Q", dof) + num("dphi", gripper_dof)
            + ["px", "py", "pz", "pstar_x", "pstar_y", "pstar_z", "err", "d_a"])


#: the columns for the paper's arm (6 joints, 3 gripper joints)
CSV_COLUMNS = csv_columns(6, 3)


@dataclass(frozen=True)
class SimulationResult:
    """One logged row per sample t_k: the state at t_k and the controls computed there.

    ``status`` is "ok" or why the run stopped (one of :data:`theory.status.STATUSES`), and
    ``message`` says when and where; everything up to the stop is kept.
    """

    t: np.ndarray
    theta: np.ndarray
    dtheta: np.ndarray
    phi: np.ndarray
    Q: np.ndarray
    dphi: np.ndarray
    ddtheta: np.ndarray        # the commanded θ̈ of (4.4) (what θ̈-held holds)
    p: np.ndarray
    p_star: np.ndarray
    err: np.ndarray            # ‖p* − p‖
    d_a: np.ndarray            # ‖n* − n‖
    active: np.ndarray         # orientation law active
    cond_J: np.ndarray
    null_speed: np.ndarray     # ‖(I − J⁺J) θ̇‖
    status: str
    message: str
    hold: str
    period: float
    settings: SolverSettings = field(default_factory=SolverSettings)
    nfev: int = 0
    grasp_time: float | None = None   # when n* was frozen (grasp-radius option)
    events: tuple = ()                # (t, from mode, to mode) of the continuous run

    def __post_init__(self):
        check_status(self.status)

    @property
    def ok(self):
        return self.status == "ok"

    @property
    def columns(self) -> list:
        """The CSV columns of this run (sizes from the logged arrays)."""
        return csv_columns(self.theta.shape[1], self.phi.shape[1])

    def table(self) -> np.ndarray:
        """The rows of ``simulation.csv`` (columns :attr:`columns`).

        Returns
        -------
        ndarray (K, columns)
            One row per sample.
        """
        return np.column_stack([self.t, self.theta, self.dtheta, self.phi, self.Q, self.dphi,
                                self.p, self.p_star, self.err, self.d_a])

    def to_time_response(self):
        """This run as ``control.TimeResponseData``: states θ, θ̇, φ; input p*; outputs p,
        e = p* − p, ‖e‖, d_a, Q, φ̇ (labels as the CSV columns); ``success`` and
        ``message`` from the run's status.

        Returns
        -------
        control.TimeResponseData
        """
        N, m = self.theta.shape[1], self.phi.shape[1]
        cols = self.columns
        state_labels = cols[1:1 + 2 * N + m]
        control_labels = cols[1 + 2 * N + m:1 + 3 * N + 2 * m]
        return time_response(
            self.t, np.column_stack([self.p, self.p_star - self.p, self.err, self.d_a,
                                     self.Q, self.dphi]),
            ["px", "py", "pz", "ex", "ey", "ez", "err", "d_a"] + control_labels,
            states=np.column_stack([self.theta, self.dtheta, self.phi]),
            state_labels=state_labels, inputs=self.p_star,
            input_labels=["pstar_x", "pstar_y", "pstar_z"], status=self.status,
            message=self.message, title=f"{self.hold} run, T = {self.period} s")

    def write_csv(self, path, fmt="%.17g"):
        """Write :meth:`table` as CSV. The default ``%.17g`` round-trips every float64
        exactly, so an outside check can recompute the law from the logged state.

        Parameters
        ----------
        path : str or pathlib.Path
            The file to write.
        fmt : str
            The number format of :func:`numpy.savetxt`.

        Returns
        -------
        pathlib.Path
            The file written.
        """
        np.savetxt(path, self.table(), delimiter=",", header=",".join(self.columns),
                   comments="", fmt=fmt)
        return path


def read_csv(path) -> dict:
    """Read a CSV written by :meth:`SimulationResult.write_csv` back into arrays:
    ``{"t", "theta", "dtheta", "phi", "Q", "dphi", "p", "p_star", "err", "d_a"}``.

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV file.

    Returns
    -------
    dict of ndarray
        One array per quantity, one row per sample.
    """
    with open(path, encoding="utf-8") as fh:
        header = fh.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if data.shape[1] != len(header):
        raise ValueError(f"{path}: {data.shape[1]} values per row but {len(header)} columns")
    out = {}
    for key in ("t", "err", "d_a"):
        out[key] = data[:, header.index(key)]
    for key in ("theta", "dtheta", "phi", "Q", "dphi"):
        idx = [i for i, h in enumerate(header) if re.fullmatch(key + r"\d+", h)]
        out[key] = data[:, idx]
    out["p"] = data[:, [header.index(c) for c in ("px", "py", "pz")]]
    out["p_star"] = data[:, [header.index(c) for c in ("pstar_x", "pstar_y", "pstar_z")]]
    return out


_LOG_KEYS = ("t", "theta", "dtheta", "phi", "Q", "dphi", "ddtheta", "p", "p_star", "err", "d_a",
             "active",
             "cond_J", "null_speed")


def _new_log():
    return {k: [] for k in _LOG_KEYS}


def _log_row(log, target, t, theta, dtheta, phi, out):
    """Append the state at t and the controls ``out`` computed there (p*, from ``target``)."""
    J = out.J
    Jp = J.T @ np.linalg.solve(J @ J.T, J)
    ps = target.jet(t)[0]
    for key, val in (("t", t), ("theta", theta), ("dtheta", dtheta), ("phi", phi),
                     ("Q", out.Q), ("dphi", out.dphi), ("ddtheta", out.ddtheta), ("p", out.p),
                     ("p_star", ps),
                     ("err", np.linalg.norm(ps - out.p)), ("d_a", np.sqrt(2 * out.D)),
                     ("active", out.active), ("cond_J", out.cond_J),
                     ("null_speed", np.linalg.norm(dtheta - Jp @ dtheta))):
        log[key].append(np.array(val, dtype=float) if key != "active" else val)


def _as_true(controller, target, out, t, theta, phi, n_star):
    """``out`` with p, J and D of the true state and target, for the log (the controller
    computed from measurements or estimates)."""
    backend = controller.backend
    f = backend.frames(theta)
    J = backend.jacobian(theta, f)
    n = backend.pointing(theta, phi, f)[0]
    if n_star is None:
        d = np.asarray(target.jet(t)[0]) - f.p
        n_star = d / np.linalg.norm(d)
    D = 0.5 * float((n_star - n) @ (n_star - n))
    return dataclasses.replace(out, p=f.p, J=J, D=D)


def _torque_limit(torque_limit, dof, hold):
    if torque_limit is None:
        return None
    if hold != "torque":
        raise ValueError("torque_limit: the held-θ̈ run (hold='acceleration') applies no "
                         "torque; pass torque_limit only with hold='torque'")
    lim = np.broadcast_to(np.asarray(torque_limit, dtype=float), (dof,)) \
        if np.ndim(torque_limit) == 0 else np.asarray(torque_limit, dtype=float)
    if lim.shape != (dof,) or not np.all(np.isfinite(lim)) or not np.all(lim > 0):
        raise ValueError(f"torque_limit must be a positive number or {dof} positive numbers "
                         f"(N·m), got {torque_limit!r}")
    return lim


def _result(log, **kw):
    return SimulationResult(**{k: np.array(v) for k, v in log.items()}, **kw)


def _plant(controller, plant, hold) -> Dynamics:
    """The plant's :class:`~robot.backends.Dynamics` for ``simulate(..., plant=)``."""
    if plant is None:
        return controller.backend
    if hold != "torque":
        raise ValueError("plant: the held-θ̈ run (hold='acceleration') has no plant to "
                         "replace; pass plant only with hold='torque'")
    if isinstance(plant, str):
        plant = make_dynamics(controller.model, plant)
    elif isinstance(plant, ArmModel):
        kind = controller.backend.name          # a custom Dynamics may have another name
        plant = make_dynamics(plant, kind if kind in BACKENDS else "generated")
    elif not isinstance(plant, Dynamics):
        raise TypeError(f"plant must be None, a backend name, an ArmModel or a robot.Dynamics "
                        f"object, got {type(plant).__name__}")
    if plant.model.dof != controller.model.dof:
        raise ValueError(f"plant has {plant.model.dof} joints; the controller's model has "
                         f"{controller.model.dof}")
    return plant


def hold_period(plant: Dynamics, hold, t, theta, dtheta, out, period, settings):
    """One period of the held loop from (θ, θ̇) at t_k with the controls ``out`` of t_k:
    the plant's integration under held Q (an :class:`~theory.integrate.Integration`), or
    None for the held θ̈ (then θ is exactly quadratic over the period).

    Parameters
    ----------
    plant : Dynamics
        What the arm really is.
    hold : {"torque", "acceleration"}
        What is held.
    t : float
        The sample time t_k.
    theta, dtheta : array (N,)
        The state at t_k.
    out : ControlOutput
        The controls computed at t_k (its ``Q``).
    period : float
        The sampling period T.
    settings : SolverSettings
        The integrator of a held-Q period.

    Returns
    -------
    Integration or None
    """
    if hold == "acceleration":
        return None
    N, Q, fd = len(theta), out.Q, plant.forward_dynamics_unchecked
    if plant.quiet:            # compiled code raises no floating-point warnings
        def rhs(_t, s):
            return np.concatenate([s[N:], fd(s[:N], s[N:], Q)])
    else:
        def rhs(_t, s):
            # a diverging run overflows inside the solver's stages; the integrator's own
            # checks (non-finite, max_norm) then stop it
            with np.errstate(over="ignore", invalid="ignore"):
                return np.concatenate([s[N:], fd(s[:N], s[N:], Q)])
    return integrate(rhs, (t, t + period), np.concatenate([theta, dtheta]), settings,
                     dense=False)


def simulate(controller: VelocityAccelerationController, t_final=10.0, period=0.05,
             hold="torque", theta0=THETA0, dtheta0=None, phi0=PHI0,
             settings: SolverSettings | None = None, max_speed=1e3, plant=None,
             grasp_radius=None, dphi0=None, reach="refuse", delay=0, sensor=None,
             torque_limit=None):
    """Run the sampled closed loop from (θ0, θ̇0, φ0) for ``t_final`` seconds.

    ``delay`` (0 or 1 periods, not in the paper): a computation delay. With 1 the controls
    computed from the samples at t_k act on [t_{k+1}, t_{k+2}); on the first period the
    controls of t = 0 act at once. The log then holds, per sample, the controls that act in
    the period that follows (computed one period earlier).

    ``grasp_radius`` r (off by default, as in the paper): at the first sample with
    ‖p* − p‖ < r the orientation target is frozen at the n* of that sample, so the
    gripper keeps its approach direction instead of following the direction of a
    small, turning lag vector; d_a is then measured against the frozen n*.

    ``sensor`` (not in the paper): a :class:`robot.sensing.JointSensor`; the controller
    then computes from the measured θ and the estimated θ̇, while the log keeps the true
    state, p, p*, ‖p* − p‖ and d_a. A target that estimates another
    (:class:`robot.sensing.SampledTarget`, whose ``truth`` is the true target) is logged
    against its truth too.

    ``torque_limit`` (held-torque runs only, not in the paper): ``|Q_i| ≤ limit_i``, a number or
    one per joint; the applied, saturated Q is what the log holds.

    ``plant`` (held-torque runs only): what the arm really is, when it differs from what
    the law assumes. None: the controller's backend; a backend name of
    :data:`robot.backends.BACKENDS` for the controller's model; an
    :class:`~robot.model.ArmModel` (a payload, other masses) with the controller's
    backend kind; or any :class:`~robot.backends.Dynamics` object.

    Parameters
    ----------
    controller : VelocityAccelerationController
        The paper's controller (its model, gains and target).
    t_final : float
        The horizon (s), a whole number of periods.
    period : float
        The sampling period T (s; the paper's 0.05).
    hold : {"torque", "acceleration"}
        Hold Q (the plant integrated over each period) or θ̈ (exact) between
        samples.
    theta0 : array (N,)
        Initial joint angles (default the paper's scenario's).
    dtheta0 : array (N,), optional
        Initial joint rates (default 0).
    phi0 : array (3,)
        Initial gripper angles.
    settings : SolverSettings, optional
        The integrator of a held-Q period (default DOP853, rtol = atol = 1e-10).
    max_speed : float
        A joint speed above this (rad/s) stops the run as diverged.
    plant : optional
        See above.
    grasp_radius : float, optional
        See above.
    dphi0 : array (3,), optional
        The gripper rates of the first period (the paper's φ̇(0) = 0 when given
        zeros; default the law's).
    reach : {"refuse", "stop"}
        Refuse a target that leaves the arm's reach before the run, or stop the run
        there with status ``unreachable``.
    delay : {0, 1}
        See above.
    sensor : JointSensor, optional
        See above.
    torque_limit : float or array (N,), optional
        See above.

    Returns
    -------
    SimulationResult
        The log, one row per sample, with ``status`` and ``message`` (a stopped run
        says when and why).
    """
    if hold not in ("torque", "acceleration"):
        raise ValueError(f"hold must be 'torque' or 'acceleration', got {hold!r}")
    plant = _plant(controller, plant, hold)
    if grasp_radius is not None and not grasp_radius > 0:
        raise ValueError(f"grasp_radius must be None or > 0 (metres), got {grasp_radius!r}")
    if dphi0 is not None:
        dphi0 = np.array(dphi0, dtype=float)
        if dphi0.shape != (controller.model.gripper_dof,) or not np.all(np.isfinite(dphi0)):
            raise ValueError(f"dphi0 must be None or {controller.model.gripper_dof} finite "
                             f"gripper rates, got {dphi0!r}")
    if delay not in (0, 1):
        raise ValueError(f"delay must be 0 or 1 (periods), got {delay!r}")
    limit = _torque_limit(torque_limit, controller.model.dof, hold)
    if sensor is not None and not hasattr(sensor, "stream"):
        raise ValueError(f"sensor must be a robot.sensing.JointSensor, got "
                         f"{type(sensor).__name__}")
    steps, theta, dtheta, phi = check_run(controller, t_final, period, theta0, dtheta0, phi0,
                                          reach)
    measure = None if sensor is None else sensor.stream(period, theta, dtheta)
    truth = getattr(controller.target, "truth", None)
    pending = None
    model = controller.model
    N = model.dof
    settings = settings or SolverSettings(rtol=1e-10, atol=1e-10, first_step=period)
    log = _new_log()
    status, message, nfev = "ok", f"reached t = {t_final} s", 0
    n_star, grasp_time, was_active = None, None, True
    for k in range(steps + 1):
        t = k * period
        if reach == "stop":
            far = unreachable_message(model, t, controller.target.jet(t)[0])
            if far and k == 0:
                raise ValueError(f"target: {far}; a run with reach='stop' needs p*(0) "
                                 f"within reach (nothing was simulated)")
            if far:
                status, message = "unreachable", far
                break
        try:
            if grasp_radius is not None and n_star is None:
                d = controller.target.jet(t)[0] - kinematics.gripper_root(model, theta)
                if np.linalg.norm(d) < grasp_radius:
                    n_star, grasp_time = d / np.linalg.norm(d), t
            th_c, dth_c = (theta, dtheta) if measure is None else measure(k, theta, dtheta)
            out = controller(t, th_c, dth_c, phi, n_star=n_star, period=period,
                             was_active=was_active)
            was_active = out.active
            if k == 0 and dphi0 is not None:
                out = dataclasses.replace(out, dphi=dphi0)
        except ControllerSingularity as exc:
            if k == 0:
                raise ControllerSingularity(f"theta0: the law is singular at the start "
                                            f"(t = 0, nothing was simulated): {exc}") from None
            status, message = "singular", str(exc)
            break
        if limit is not None:
            out = dataclasses.replace(out, Q=np.clip(out.Q, -limit, limit))
        if delay:                   # act with the previous period's controls
            out, pending = (out if pending is None else pending), out
        target = truth or controller.target
        logged = out if measure is None and truth is None else \
            _as_true(controller, target, out, t, theta, phi, n_star)
        _log_row(log, target, t, theta, dtheta, phi, logged)
        if k == steps:
            break
        run = hold_period(plant, hold, t, theta, dtheta, out, period, settings)
        if run is not None:
            nfev += run.nfev
            if not run.ok:
                status, message = run.status, f"interval [{t:.3f}, {t + period:.3f}]: " \
                    f"{run.message}"
                break
            theta, dtheta = run.y[-1, :N], run.y[-1, N:]
        else:
            theta = theta + dtheta * period + 0.5 * out.ddtheta * period**2
            dtheta = dtheta + out.ddtheta * period
        phi = phi + out.dphi * period
        if not np.max(np.abs(dtheta)) < max_speed:
            status, message = "diverged", (
                f"joint speed ‖θ̇‖∞ = {np.max(np.abs(dtheta)):.3g} rad/s exceeded {max_speed:g} "
                f"at t = {t + period:.3f} s (cond J = {out.cond_J:.3g})")
            break
    return _result(log, status=status, message=message, hold=hold, period=period,
                   settings=settings, nfev=nfev, grasp_time=grasp_time)
