"""What a run returns: the log of the sampled (or continuous) loop, one row per sample t_k,
as :class:`SimulationResult`, and its CSV file (``simulation.csv``).

The loops of :mod:`robot.simulate` and :mod:`robot.continuous` append to a :class:`Log`
and close it into a result.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from theory.integrate import SolverSettings
from theory.responses import time_response
from theory.status import check_status


__all__ = ["SimulationResult", "Log", "CSV_COLUMNS", "csv_columns", "read_csv"]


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

    Examples
    --------
    A run written at full precision reads back exactly:

    >>> import tempfile
    >>> from pathlib import Path
    >>> import numpy as np
    >>> from robot import paper_robot
    >>> from robot.controller import VelocityAccelerationController
    >>> from robot.simulate import simulate
    >>> run = simulate(VelocityAccelerationController(paper_robot()), 0.5)
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     data = read_csv(run.write_csv(Path(folder) / "run.csv"))
    >>> data["theta"].shape, bool((data["theta"] == run.theta).all())
    ((11, 6), True)
    >>> bool((data["d_a"] == run.d_a).all())
    True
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



class Log:
    """The rows of a run as they are appended: the state at t_k and the controls computed
    there (a :class:`robot.controller.ControlOutput`, whose ``p_star`` is what the log
    measures against)."""

    KEYS = ("t", "theta", "dtheta", "phi", "Q", "dphi", "ddtheta", "p", "p_star", "err", "d_a",
            "active", "cond_J")

    def __init__(self):
        self.rows = {k: [] for k in self.KEYS}
        self.jacobians = []

    def append(self, t, theta, dtheta, phi, out) -> None:
        """Append one row.

        Parameters
        ----------
        t : float
            The sample time t_k.
        theta, dtheta : array (N,)
            The arm's state at t_k.
        phi : array (3,)
            The gripper angles at t_k.
        out : ControlOutput
            The controls computed at t_k (Q, φ̇, θ̈_cmd, p, p*, D, J, …).
        """
        ps = out.p_star
        e = ps - out.p
        # the state is copied (it may be a view of the integrator's arrays); the law's
        # outputs are its own and never changed after, so the rows keep them as they are
        for key, val in (("t", float(t)), ("theta", np.array(theta, dtype=float)),
                         ("dtheta", np.array(dtheta, dtype=float)),
                         ("phi", np.array(phi, dtype=float)), ("Q", out.Q), ("dphi", out.dphi),
                         ("ddtheta", out.ddtheta), ("p", out.p), ("p_star", ps),
                         ("err", math.sqrt(e @ e)), ("d_a", math.sqrt(2 * out.D)),
                         ("active", out.active), ("cond_J", float(out.cond_J))):
            self.rows[key].append(val)
        self.jacobians.append(out.J)

    def null_speeds(self) -> np.ndarray:
        """‖(I − J⁺J) θ̇‖ of every row, all rows at once: θ̇ less J⁺Jθ̇, the part that
        moves p.

        Returns
        -------
        ndarray (rows,)
        """
        if not self.jacobians:
            return np.zeros(0)
        J = np.array(self.jacobians)
        dth = np.array(self.rows["dtheta"])
        y = np.linalg.solve(J @ J.transpose(0, 2, 1), (J @ dth[:, :, None]))
        return np.linalg.norm(dth - (J.transpose(0, 2, 1) @ y)[:, :, 0], axis=1)

    def result(self, **kw) -> "SimulationResult":
        """The log as a :class:`SimulationResult`.

        Parameters
        ----------
        **kw
            The result's other fields (status, message, hold, period, …).

        Returns
        -------
        SimulationResult
        """
        return SimulationResult(**{k: np.array(v, dtype=bool if k == "active" else float)
                                   for k, v in self.rows.items()},
                                null_speed=self.null_speeds(), **kw)
