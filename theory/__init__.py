"""Section 3 of Zhang & Huang (1985): the class of systems (3.1) and Theorems 3.1–3.3.

Public API
----------
jet_symbols, TrackingSystem                     system (3.1), g_i, J, φ
tracking_law, printed_tracking_law,             the Theorem 3.3 law (3.8) corrected / as printed
drop_feedforward, damped_law, check_hurwitz
verify_tracking_law, VerificationResult         the symbolic check of Theorem 3.3
identity_test, IdentityTestResult               exact values at random points (not a proof)
untrackable_target, workspace_untrackable_target  Theorems 3.1 and 3.2
simulate_closed_loop, confirm_untrackable       the closed loop (3.3) against a given target
NumericSystem, FeedbackLaw, numeric_tracking_law  numeric systems and laws
ErrorDynamics                                   error dynamics with python-control
SolverSettings                                  explicit, recorded integrator settings
"""
from .errors import (InputShapeError, LawOrderError, NotHurwitzError, SymbolicSystemError,
                     TrackingError)
from .system import TrackingSystem, jet_symbols
from .hurwitz import check_hurwitz
from .laws import (damped_law, drop_feedforward, numeric_tracking_law,
                   printed_tracking_law, tracking_law)
from .proofs import VerificationResult, verify_tracking_law
from .identity_test import IdentityTestResult, identity_test
from .numeric import FeedbackLaw, NumericSystem, compile_expr
from .integrate import SolverSettings
from .counterexamples import untrackable_target, workspace_untrackable_target
from .closed_loop import confirm_untrackable, simulate_closed_loop
from .error_dynamics import ErrorDynamics

__all__ = [
    "TrackingSystem", "jet_symbols", "check_hurwitz", "damped_law",
    "drop_feedforward", "numeric_tracking_law", "printed_tracking_law", "tracking_law",
    "VerificationResult", "verify_tracking_law", "IdentityTestResult", "identity_test",
    "FeedbackLaw", "NumericSystem",
    "compile_expr", "SolverSettings", "untrackable_target", "workspace_untrackable_target",
    "confirm_untrackable", "simulate_closed_loop", "ErrorDynamics",
    "TrackingError", "InputShapeError", "LawOrderError", "NotHurwitzError",
    "SymbolicSystemError",
]
