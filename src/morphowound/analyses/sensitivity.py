"""The old import path of :mod:`morphowound.inference.sensitivity`, kept for existing code.

The module moved to :mod:`morphowound.inference` (inference apart from the paper's
studies).
"""

from __future__ import annotations

from ..inference.sensitivity import (
    DEFAULT_N,
    MAX_RESAMPLES,
    METHODS,
    MORRIS_INDICES,
    ON_FAILURE,
    SCALAR_OUTPUTS,
    SOBOL_INDICES,
    load_spec,
    report,
    sensitivity,
    summary,
)

__all__ = [
    "DEFAULT_N",
    "MAX_RESAMPLES",
    "METHODS",
    "MORRIS_INDICES",
    "ON_FAILURE",
    "SCALAR_OUTPUTS",
    "SOBOL_INDICES",
    "load_spec",
    "report",
    "sensitivity",
    "summary",
]
