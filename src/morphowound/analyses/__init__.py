"""The paper's studies, as labelled datasets: what Figs 3-16 show.

* :mod:`.static` - the static (time-independent) studies of Sec 2, Figs 3-8;
* :mod:`.healing` - the runs of Figs 9-16;
* :mod:`.studies` - one-at-a-time studies and :func:`.studies.simulate_each`.

Inference (sensitivity, calibration, identifiability, experiment design) is
:mod:`morphowound.inference`; the modules ``analyses.calibration``, ``.sensitivity``,
``.identifiability`` and ``.experiment_design`` are its old import paths, kept for
existing code. Data flow one way: parameters, laws, reference state, simulation,
results, then the studies, the inference and the figures.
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
