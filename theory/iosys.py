"""The package's loops as python-control systems, and its results as ``TimeResponseData``.

* :func:`closed_loop_iosys`: the closed loop (3.3) of any system and law as a
  ``control.NonlinearIOSystem``, with the target's jet as inputs (to interconnect) or as
  a function of time (no inputs);
* :func:`sampled_error_iosys`: the idealised sampled loop of :class:`ErrorDynamics`
  (y^(l) = v held over each period, v = r_k − K y-jet) as a discrete-time
  ``control.nlsys(..., dt=T)`` whose update is one period of the package's own guarded
  integration, so it is a flow, not a matrix (the matrix is
  :meth:`ErrorDynamics.sampled_closed_loop`, against which it is tested);
* every result type of the package converts itself with ``to_time_response()``
  (:func:`theory.responses.time_response`).

Signal names: ``x1``, ``x1_d1`` … for the jet of x (``_dk``: the k-th derivative),
``ystar1``, ``ystar1_d1`` … for the target's jet, ``y1`` … for g(x), ``e1`` … for
e = y − y* (Section 3's sign). A symbolic system's own state names replace ``x1`` ….
"""

from __future__ import annotations

import control
import numpy as np

from .closed_loop import closed_loop_acceleration
from .errors import InputShapeError
from .integrate import SolverSettings, StopIntegration, integrate
from .numeric import numeric_law, numeric_system
from .responses import jet_labels, system_name

__all__ = ["jet_labels", "closed_loop_iosys", "sampled_error_iosys"]


def _state_names(system, n):
    x = getattr(system, "x", None)
    if x is not None:
        return [s.name for s in x[0]]
    return [f"x{i + 1}" for i in range(n)]


def closed_loop_iosys(system, law, target=None, parameter_values=None,
                      name: str | None = None) -> control.NonlinearIOSystem:
    """The closed loop (3.3) as a ``control.NonlinearIOSystem``.

    Parameters
    ----------
    system : TrackingSystem or NumericSystem
    law : sympy Matrix, callable ``law(t, x_jet, y_star_jet)`` or FeedbackLaw
    target : None or callable ``t -> (l + 1, m)``
        None: the target's jet y*, ẏ*, …, y*^(l) is the system's input
        (``ystar1``, …, ``ystar1_dl``), so the loop can be interconnected with a target
        generator. A callable: the target is built in, and the system has no input.

    States: the jet of x up to order l − 1; outputs: that jet, y = g(x) and e = y − y*.
    A step where J Jᵀ or P is singular, or the law returns non-finite values, raises
    :class:`~theory.integrate.StopIntegration` with the time and the reason
    (python-control's solver cannot stop a run by itself).
    parameter_values : dict, optional
        Values of the system's symbolic parameters (symbol or name → number).
    name : str, optional
        The system's name.

    Returns
    -------
    control.NonlinearIOSystem
    """
    ns = numeric_system(system, parameter_values)
    fl = numeric_law(system, law, parameter_values)
    l, n, m = ns.order, ns.n, ns.m
    xnames = _state_names(system, n)
    states = jet_labels(xnames, l)
    target_names = jet_labels([f"ystar{i + 1}" for i in range(m)], l + 1)
    outputs = states + [f"y{i + 1}" for i in range(m)] + [f"e{i + 1}" for i in range(m)]
    if target is not None and not callable(target):
        raise TypeError("target must be None (the target's jet as inputs) or a callable "
                        "t -> (l + 1, m) array")

    def target_jet(t, u):
        if target is None:
            return np.asarray(u, dtype=float).reshape(l + 1, m)
        jet = np.asarray(target(t), dtype=float)
        if jet.ndim != 2 or jet.shape[1] != m or jet.shape[0] < fl.target_order + 1:
            raise InputShapeError(f"target({t}) has shape {jet.shape}; expected "
                                  f"({l + 1}, {m})")
        return jet

    def updfcn(t, x, u, params):
        xj = np.asarray(x, dtype=float).reshape(l, n)
        xl, _ = closed_loop_acceleration(ns, fl, t, xj, target_jet(t, u))
        return np.concatenate([xj[1:].reshape(-1), xl])

    def outfcn(t, x, u, params):
        xj = np.asarray(x, dtype=float).reshape(l, n)
        y = ns.output(xj[0])
        return np.concatenate([xj.reshape(-1), y, y - target_jet(t, u)[0]])

    return control.nlsys(updfcn, outfcn, states=states, outputs=outputs,
                         inputs=target_names if target is None else 0,
                         name=system_name(name or f"closed loop of {ns.name}"))


def sampled_error_iosys(error_dynamics, T, settings: SolverSettings | None = None,
                        name: str | None = None) -> control.NonlinearIOSystem:
    """The idealised sampled loop of ``error_dynamics`` (an :class:`ErrorDynamics`) as a
    discrete-time ``control.nlsys(..., dt=T)``.

    State: the output jet (y, ẏ, …, y^(l−1)) per axis (axis by axis, as
    :class:`ErrorDynamics`); input: r_k = y*^(l)(t_k) + Σ λ_i y*^(l−i)(t_k) per axis;
    output: y. The update integrates y^(l) = v_k = r_k − Σ λ_i y^(l−i)(t_k), held over the
    period, with :func:`theory.integrate.integrate` (DOP853, rtol = atol = 1e-12 by
    default; ``settings`` recorded in the system's ``params``).

    Parameters
    ----------
    error_dynamics : ErrorDynamics
        The gains and the order.
    T : float
        The sampling period.
    settings : SolverSettings, optional
        The integrator of a period (default DOP853, rtol = atol = 1e-12).
    name : str, optional
        The system's name.

    Returns
    -------
    control.NonlinearIOSystem
        Discrete-time, ``dt = T``.
    """
    ed = error_dynamics
    ed._check_period(T)
    settings = settings or SolverSettings(rtol=1e-12, atol=1e-12)
    l, dim = ed.order, ed.dim
    K = np.array(ed.gains[::-1])
    names = [f"y{a + 1}" if k == 0 else f"y{a + 1}_d{k}" for a in range(dim) for k in range(l)]

    def updfcn(t, x, u, params):
        jets = np.asarray(x, dtype=float).reshape(dim, l)
        v = np.asarray(u, dtype=float).reshape(dim) - jets @ K

        def rhs(_t, z):
            zj = z.reshape(dim, l)
            return np.column_stack([zj[:, 1:], v]).reshape(-1)

        run = integrate(rhs, (t, t + T), jets.reshape(-1), settings, dense=False)
        if not run.ok:
            raise StopIntegration(run.status, f"sampled loop, period at t = {t:.6g}: "
                                  f"{run.message}")
        return run.y[-1]

    def outfcn(t, x, u, params):
        return np.asarray(x, dtype=float).reshape(dim, l)[:, 0]

    return control.nlsys(updfcn, outfcn, states=names, inputs=[f"r{a + 1}" for a in range(dim)],
                         outputs=[f"y{a + 1}" for a in range(dim)], dt=T,
                         params={"settings": settings},
                         name=system_name(name or f"sampled error loop, T = {T} s"))
