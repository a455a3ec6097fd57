"""Exceptions raised by morphowound.

Bad input is an exception raised early (``ParameterError``); a numerical failure
during a run is data in the result and becomes ``SolverError`` only when the
caller asks for it (``simulate(..., throw=True)``, the default).
"""

from __future__ import annotations

__all__ = ["MorphowoundError", "ParameterError", "SolverError"]


class MorphowoundError(Exception):
    """Base class of every error raised by morphowound."""


class ParameterError(MorphowoundError, ValueError):
    """A parameter or option is unknown, non-finite or outside its valid range.

    The message names the parameter, the value given and the valid range.
    """


class SolverError(MorphowoundError, RuntimeError):
    """A solver failed: no convergence, a closed wound, a non-finite state.

    ``result`` holds the partial result up to the failure when there is one.
    """

    def __init__(self, message: str, result: object | None = None) -> None:
        super().__init__(message)
        self.result = result
