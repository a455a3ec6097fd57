"""Exceptions raised by morphowound.

Bad input is an exception raised early (``ParameterError``); a numerical failure
during a run is data in the result and becomes ``SolverError`` only when the
caller asks for it (``simulate(..., throw=True)``, the default).

The checks that raise ``ParameterError`` live in :mod:`morphowound.validation`.
"""

from __future__ import annotations

from typing import Any

__all__ = ["AccuracyWarning", "ConvergenceWarning", "MorphowoundError", "MorphowoundWarning",
           "ParameterError", "PlausibilityWarning", "RegimeWarning", "SolverError"]


class MorphowoundError(Exception):
    """Base class of every error raised by morphowound."""


class ParameterError(MorphowoundError, ValueError):
    """A parameter or option is unknown, non-finite or outside its valid range.

    The message names the parameter, the value given and the valid range; the same
    three are fields, for programs (the explorer puts a message beside the control
    that ``name`` names):

    Attributes
    ----------
    name : str or None
        What was wrong: a parameter's symbol (``mu``), an option (``axial``), a keyword
        of a function (``until``, ``workers``), or a step's field (``Cut.radius``).
        ``None`` when the raiser did not say (``ParameterError("message")`` still works).
    value : object
        The value given (``None`` when not set).
    valid : str or None
        The valid range or choices, as text (``(0, inf) MPa``, ``an integer >= 1``).
    """

    def __init__(self, *args: Any, name: str | None = None, value: Any = None,
                 valid: str | None = None) -> None:
        super().__init__(*args)
        self.name = name
        self.value = value
        self.valid = valid


class SolverError(MorphowoundError, RuntimeError):
    """A solver failed: no convergence, a closed wound, a non-finite state.

    ``result`` holds the partial result up to the failure when there is one.
    """

    def __init__(self, message: str, result: object | None = None) -> None:
        super().__init__(message)
        self.result = result


class MorphowoundWarning(UserWarning):
    """Base class of every warning morphowound issues: ``warnings.simplefilter("ignore",
    MorphowoundWarning)`` silences them all (a run's ``Result.warnings`` keeps them)."""


class PlausibilityWarning(MorphowoundWarning):
    """A value the model accepts but the paper does not support: outside its physical
    range (Table 1, Sec 2.5), often a unit slip (kPa typed for MPa, hours for days).

    ``name`` is the parameter's symbol (or ``T_res``), ``value`` the value given and
    ``valid`` the plausible range, as for :class:`ParameterError`. Filter it as any
    warning: ``warnings.simplefilter("ignore", PlausibilityWarning)``.
    """

    def __init__(self, message: str, name: str | None = None, value: Any = None,
                 valid: str | None = None) -> None:
        super().__init__(message)
        self.name = name
        self.value = value
        self.valid = valid


class RegimeWarning(MorphowoundWarning):
    """A run left the regime the model was made for (``morphowound.simulation.REGIME``,
    docs/validity.md): elastic or growth stretches, thinning or an opening wound beyond
    their bounds, found at some accepted step of the integrator."""


class AccuracyWarning(MorphowoundWarning):
    """A run did not reach its accuracy target: the adaptive grid stopped at its finest
    (160 nodes) with the Chebyshev tail above 10 rtol in some segment."""


class ConvergenceWarning(MorphowoundWarning):
    """A sampler's chains failed a convergence check (R-hat above its limit, too few
    effective samples, an acceptance rate out of range): the posterior summaries may be
    wrong. Run longer (more draws or tuning steps); see docs/bayes.md."""
