"""Typed exceptions: every failure says what was asked, what was found and what is allowed."""

__all__ = [
    "TrimoptError",
    "ModelFileError",
    "ProblemFileError",
    "InputError",
    "TrimError",
    "SolverError",
    "ModelFileWarning",
]


class TrimoptError(Exception):
    """Base class of every error trimopt raises on purpose."""


class InputError(TrimoptError, ValueError):
    """A value given by the caller (API or CLI) is outside what is allowed."""


class ModelFileError(TrimoptError):
    """A model file cannot be read or fails validation (names the file, key, value, rule)."""


class ProblemFileError(TrimoptError):
    """A problem file cannot be read or fails validation."""


class TrimError(TrimoptError):
    """A flight condition cannot be trimmed; the message names the bound or equation."""

    def __init__(self, message: str, *, reason: str = "", result=None):
        super().__init__(message)
        self.reason = reason or message
        self.result = result


class SolverError(TrimoptError):
    """A numerical solver did not converge; carries its status."""

    def __init__(self, message: str, *, status: str = "", result=None):
        super().__init__(message)
        self.status = status
        self.result = result


class ModelFileWarning(UserWarning):
    """A model-file value that is legal but physically unusual (names the key and why)."""
