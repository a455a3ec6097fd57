"""The old import path of :mod:`morphowound.inference.experiment_design`, kept for existing code.

The module moved to :mod:`morphowound.inference` (inference apart from the paper's
studies).
"""

from __future__ import annotations

from ..inference.experiment_design import (
    DEFAULT_AFTER,
    DEFAULT_CUT_DAYS,
    DEFAULT_CUT_RADII,
    DEFAULT_SD,
    DEFAULT_UNTIL,
    MAX_CANDIDATES,
    REL_STEP,
    CandidateDesign,
    ExperimentDesign,
    Partner,
    d_gain,
    design_experiment,
    fisher_information,
    log_det,
    rank_by_information,
    ridge_partner,
    sensitivities,
)

__all__ = [
    "DEFAULT_AFTER",
    "DEFAULT_CUT_DAYS",
    "DEFAULT_CUT_RADII",
    "DEFAULT_SD",
    "DEFAULT_UNTIL",
    "MAX_CANDIDATES",
    "REL_STEP",
    "CandidateDesign",
    "ExperimentDesign",
    "Partner",
    "d_gain",
    "design_experiment",
    "fisher_information",
    "log_det",
    "rank_by_information",
    "ridge_partner",
    "sensitivities",
]
