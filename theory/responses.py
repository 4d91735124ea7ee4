"""Results as python-control ``TimeResponseData``: the one conversion behind every
``to_time_response()`` of the package (theory and robot).

``success`` is ``status == "ok"`` (:mod:`theory.status`) and ``message`` the run's own
words, so a stopped run says so in python-control's terms too; ``to_pandas()`` gives a
data frame whose columns are the signal labels.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .status import check_status

if TYPE_CHECKING:               # python-control loads where a conversion needs it
    import control



def system_name(text: str) -> str:
    """``text`` as a python-control system name (which may not contain '.')."""
    return str(text).replace(".", "_")


def jet_labels(names, order: int) -> list[str]:
    """``names`` and their derivatives up to ``order - 1``, derivative by derivative:
    x1, x2, x1_d1, x2_d1, … (the order of a flattened (order, n) jet)."""
    return [name if k == 0 else f"{name}_d{k}" for k in range(order) for name in names]


def time_response(t, outputs, output_labels, states=None, state_labels=None, inputs=None,
                  input_labels=None, status="ok", message="", title=None,
                  sysname=None) -> control.TimeResponseData:
    """A ``control.TimeResponseData`` from arrays shaped (len(t), k) (time first, as the
    package logs them), with ``success = (status == "ok")`` and the run's message."""
    import control            # here, not at import: python-control is a second to load
    check_status(status)

    def signals(arr, labels, what):
        if arr is None:
            return None
        a = np.asarray(arr, dtype=float).reshape(len(t), -1).T
        if a.shape[0] != len(labels):
            raise ValueError(f"{what}: {a.shape[0]} signals but {len(labels)} labels")
        return a

    return control.TimeResponseData(
        np.asarray(t, dtype=float), signals(outputs, output_labels, "outputs"),
        states=signals(states, state_labels or [], "states"),
        inputs=signals(inputs, input_labels or [], "inputs"),
        output_labels=list(output_labels), state_labels=state_labels,
        input_labels=input_labels, title=title, sysname=sysname, issiso=False,
        success=status == "ok", message=f"{status}: {message}" if message else status)
