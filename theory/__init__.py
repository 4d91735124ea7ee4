"""Section 3 of Zhang & Huang (1985): the class of systems (3.1) and Theorems 3.1–3.3."""
from .errors import (InputShapeError, LawOrderError, NotHurwitzError, SymbolicSystemError,
                     TrackingError)
from .system import TrackingSystem, jet_symbols
from .laws import check_hurwitz, drop_feedforward, printed_tracking_law, tracking_law
from .proofs import VerificationResult, verify_tracking_law
from .numeric import FeedbackLaw, NumericSystem, compile_expr
