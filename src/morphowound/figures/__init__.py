"""Reproductions of the paper's figures as matplotlib Figures.

``make_figure(number, params)`` computes and plots figure ``number``;
:data:`STATIC_FIGURES` holds the static figures of Sec 2 (Figs 3-8) as
``{number: (compute, plot)}``.
"""

from __future__ import annotations

from .static import (
    STATIC_FIGURES,
    make_figure,
    plot_contraction_alone_profiles,
    plot_contraction_alone_stress,
    plot_homogeneous_growth_map,
    plot_homogeneous_growth_profiles,
    plot_residual_stress_vs_domain,
    plot_residual_stress_vs_modulus,
)

__all__ = [
    "STATIC_FIGURES",
    "make_figure",
    "plot_contraction_alone_profiles",
    "plot_contraction_alone_stress",
    "plot_homogeneous_growth_map",
    "plot_homogeneous_growth_profiles",
    "plot_residual_stress_vs_domain",
    "plot_residual_stress_vs_modulus",
]
