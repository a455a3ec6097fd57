"""The old import path of :mod:`morphowound.inference.identifiability`, kept for existing code.

The module moved to :mod:`morphowound.inference` (inference apart from the paper's
studies; the report writers are in :mod:`morphowound.figures.identifiability`).
"""

from __future__ import annotations

from ..figures.identifiability import write_datasets, write_study
from ..inference.identifiability import (
    CASES,
    DAILY_RADII,
    DEFAULT_CUT,
    DEFAULT_SEED,
    DEFAULT_TRUTH,
    FIG15_CASES,
    MAX_GRID,
    SAMPLINGS,
    WEEKLY_AREAS,
    IdentifiabilityStudy,
    JointProfile,
    Sampling,
    SyntheticData,
    datasets_readme,
    identifiability_study,
    joint_profile,
    synthetic_data,
)

__all__ = [
    "CASES",
    "DAILY_RADII",
    "DEFAULT_CUT",
    "DEFAULT_SEED",
    "DEFAULT_TRUTH",
    "FIG15_CASES",
    "MAX_GRID",
    "SAMPLINGS",
    "WEEKLY_AREAS",
    "IdentifiabilityStudy",
    "JointProfile",
    "Sampling",
    "SyntheticData",
    "datasets_readme",
    "identifiability_study",
    "joint_profile",
    "synthetic_data",
    "write_datasets",
    "write_study",
]
