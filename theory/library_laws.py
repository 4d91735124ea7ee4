"""Laws built by other libraries, as laws of this package: python-control's state feedback.

``control.create_statefbk_iosystem(plant, K)`` returns a controller
u = u_d − K (x − x_d) whose inputs are the reference state x_d, the feedforward input u_d
and the plant state x. For a chain of integrators x^(l) = u with the state as output, the
reference state is the target's jet (y*, …, y*^(l-1)) and the feedforward that makes it
exact is u_d = y*^(l). Without it (u_d = 0) the controller is a law of the form (3.2), and
Theorem 3.1 builds a target it never catches (:func:`statefbk_law` with
``feedforward=False`` and :func:`theory.untrackable_target`); with it, it is the law of
Theorem 3.3 for this plant.
"""
from __future__ import annotations

import numpy as np

from .numeric import FeedbackLaw

__all__ = ["statefbk_law"]


def statefbk_law(controller, order: int, n: int, feedforward: bool = False) -> FeedbackLaw:
    """python-control's state-feedback controller as a law u(t, x_jet, y*_jet).

    Parameters
    ----------
    controller : control.InputOutputSystem
        The first system that ``control.create_statefbk_iosystem`` returns, for a plant
        whose state is the jet (x, ẋ, …, x^(l-1)), x ∈ ℝⁿ, in that order, and whose
        output is the state.
    order : int
        l, the plant's order.
    n : int
        The dimension of x (and of u).
    feedforward : bool
        False: u_d = 0, a law of the form (3.2) (target order l − 1). True: u_d = y*^(l)
        (target order l).

    Returns
    -------
    FeedbackLaw
        It calls ``controller.output`` at every evaluation.
    """
    expected = 2 * order * n + n
    if getattr(controller, "ninputs", None) != expected:
        raise ValueError(f"controller must take (x_d, u_d, x) = {expected} inputs for "
                         f"order = {order}, n = {n}; got {getattr(controller, 'ninputs', None)}")
    if getattr(controller, "nstates", 0) != 0:
        raise ValueError("controller must be static (no states): an integral action gives "
                         "the law a state, outside the class (3.2)")
    zero = np.zeros(n)

    def law(t, x_jet, y_star_jet):
        ud = y_star_jet[order] if feedforward else zero
        u = np.concatenate([np.ravel(y_star_jet[:order]), ud, np.ravel(x_jet)])
        return np.asarray(controller.output(t, [], u), dtype=float).reshape(n)

    name = "python-control state feedback" + (" with u_d = y*^(l)" if feedforward else "")
    return FeedbackLaw(law, order if feedforward else order - 1, name)
