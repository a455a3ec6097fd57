"""Analyses that reproduce the paper's figures as labelled datasets.

:mod:`morphowound.analyses.static` holds the static (time-independent)
analyses of Sec 2, Figs 3-8.
"""

from __future__ import annotations

from .static import (
    GROWTH_REGIONS,
    contraction_alone_profiles,
    contraction_alone_stress,
    homogeneous_growth_map,
    homogeneous_growth_profiles,
    residual_stress_vs_domain,
    residual_stress_vs_modulus,
)

__all__ = [
    "GROWTH_REGIONS",
    "contraction_alone_profiles",
    "contraction_alone_stress",
    "homogeneous_growth_map",
    "homogeneous_growth_profiles",
    "residual_stress_vs_domain",
    "residual_stress_vs_modulus",
]
