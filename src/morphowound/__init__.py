"""morphowound: a morphoelastic model of dermal wound closure.

Reference implementation of L. G. Bowden, H. M. Byrne, P. K. Maini and
D. E. Moulton, "A morphoelastic model for dermal wound closure",
Biomech. Model. Mechanobiol. 15 (2016) 663-681, doi:10.1007/s10237-015-0716-7.
Units: mm, MPa, day, N.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ._version import __version__
from .batch import simulate_many
from .errors import (
    AccuracyWarning,
    MorphowoundError,
    MorphowoundWarning,
    ParameterError,
    PlausibilityWarning,
    RegimeWarning,
    SolverError,
)
from .options import SolverOptions
from .parameters import (
    Parameters,
    available_parameter_sets,
    check_plausible,
    load_parameters,
    parameters,
    save_parameters,
)
from .protocols import AxialCondition, Cut, Halt, ParameterChange, Protocol
from .reference_state import ReferenceState, solve_reference_state
from .result import Result, Status
from .simulation import open_run, simulate
from .sweeps import sweep
from .wrinkling import stability

if TYPE_CHECKING:
    from .inference.bayes import posterior
    from .inference.comparison import compare
    from .planar import simulate_planar


def __getattr__(name: str) -> Any:
    """Attributes imported on first use: the planar model (SciPy's sparse solvers and the
    finite elements cost a third of a second to import, which no other command needs), and
    the posterior and the model comparison (emcee and ArviZ take seconds)."""
    if name == "simulate_planar":
        from .planar import simulate_planar

        return simulate_planar
    if name == "posterior":
        from .inference.bayes import posterior

        return posterior
    if name == "compare":
        from .inference.comparison import compare

        return compare
    raise AttributeError(f"module 'morphowound' has no attribute {name!r}")


__all__ = [
    "AccuracyWarning",
    "AxialCondition",
    "Cut",
    "Halt",
    "MorphowoundError",
    "MorphowoundWarning",
    "ParameterChange",
    "ParameterError",
    "Parameters",
    "PlausibilityWarning",
    "Protocol",
    "ReferenceState",
    "RegimeWarning",
    "Result",
    "SolverError",
    "SolverOptions",
    "Status",
    "__version__",
    "available_parameter_sets",
    "check_plausible",
    "compare",
    "load_parameters",
    "open_run",
    "parameters",
    "posterior",
    "save_parameters",
    "simulate",
    "simulate_many",
    "simulate_planar",
    "solve_reference_state",
    "stability",
    "sweep",
]
