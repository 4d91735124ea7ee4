"""Exception classes of the package.

They subclass ``ValueError`` or ``TypeError`` so that ordinary ``except ValueError``
code keeps working; messages name the argument and say what was expected.
"""

__all__ = [
    "TrackingError",
    "InputShapeError",
    "SymbolicSystemError",
    "NotHurwitzError",
    "LawOrderError",
]


class TrackingError(ValueError):
    """Base class of the package's input errors."""


class InputShapeError(TrackingError):
    """An array or matrix argument has the wrong shape or non-finite entries."""


class SymbolicSystemError(TrackingError):
    """A symbolic description is inconsistent (foreign symbols, singular P, …)."""


class NotHurwitzError(TrackingError):
    """Gains whose characteristic polynomial has roots with non-negative real part."""

    def __init__(self, message, roots=()):
        super().__init__(message)
        self.roots = tuple(roots)


class LawOrderError(TrackingError):
    """A feedback law uses target derivatives it is not allowed to use."""
