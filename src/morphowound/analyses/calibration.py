"""The old import path of :mod:`morphowound.inference.calibration`, kept for existing code.

The module moved to :mod:`morphowound.inference` (inference apart from the paper's
studies).
"""

from __future__ import annotations

from ..inference.calibration import (
    CAP_FACTOR,
    MAX_PROFILE_POINTS,
    MAX_STARTS,
    OBSERVABLES,
    FitResult,
    Observable,
    Profile,
    WoundData,
    fit,
    fit_bounds,
    parse_bounds,
    read_wound_data,
    wound_data_from_table,
)

__all__ = [
    "CAP_FACTOR",
    "MAX_PROFILE_POINTS",
    "MAX_STARTS",
    "OBSERVABLES",
    "FitResult",
    "Observable",
    "Profile",
    "WoundData",
    "fit",
    "fit_bounds",
    "parse_bounds",
    "read_wound_data",
    "wound_data_from_table",
]
