"""One status vocabulary for every run of the package.

:func:`theory.integrate.integrate`, :func:`theory.closed_loop.simulate_closed_loop`,
the counter-example runs, :func:`robot.simulate.simulate` and
:func:`robot.continuous.simulate_continuous` all end with one of these statuses, and
anything but ``"ok"`` comes with a message that says when, where and why.
"""

from __future__ import annotations

__all__ = ["STATUSES", "check_status"]

#: status → what it means (the message of a run adds the time, the state and the numbers)
STATUSES = {
    "ok": "the run reached the end of its horizon",
    "diverged": "a state grew beyond its bound (‖state‖∞ or a joint speed)",
    "nonfinite": "a non-finite value appeared in the state or the control",
    "singular": "a matrix the law or the plant inverts lost rank (J Jᵀ, P, A, ∂n/∂φ)",
    "unreachable": "the target left the set of points the arm can reach",
    "chattering": "the dead-zone rule switched too often to settle",
    "step_size": "the integrator's step collapsed (a finite escape or a singularity near)",
    "step_budget": "the integrator used up its step budget (stiff, or near a singularity)",
    "solver_failed": "the integrator could not take a step",
}


def check_status(status: str) -> str:
    """``status`` itself, or a ValueError if it is not in :data:`STATUSES`.

    Parameters
    ----------
    status : str

    Returns
    -------
    str
        ``status``.

    Examples
    --------
    >>> check_status("diverged")
    'diverged'
    >>> check_status("exploded")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: status must be one of [...], got 'exploded'
    """
    if status not in STATUSES:
        raise ValueError(f"status must be one of {sorted(STATUSES)}, got {status!r}")
    return status
