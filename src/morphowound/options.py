"""How a simulation is solved (not what is simulated): one frozen, validated object.

:class:`SolverOptions` holds the integrator's tolerances, the radial grid, the method, the
backend and the time limit. :func:`morphowound.simulate` takes one (``options=``) or the
same names as keywords; every command that runs simulations passes it on unchanged
(:func:`morphowound.sweep`, :func:`morphowound.sensitivity`, :func:`morphowound.fit`,
:func:`morphowound.one_at_a_time`, :func:`morphowound.simulate_many`, the CLI's ``--rtol``,
``--nodes``, ``--time-limit``), so a study records, and runs with, exactly the options of
one run. The checks live here, once: a value out of range is refused when the object is
built, naming the option, its value and the valid range.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import ParameterError

__all__ = ["BACKENDS", "DEFAULT_CLUSTER", "DEFAULT_TIME_LIMIT", "MAX_NODES", "METHODS",
           "RESOLUTIONS", "SolverOptions", "expand"]

DEFAULT_CLUSTER = 0.001  # mm; see docs/numerics.md for the convergence study
DEFAULT_TIME_LIMIT = 60.0  # s of wall-clock time a run may take
MAX_NODES = 160
METHODS = ("radau", "bdf")
BACKENDS = ("auto", "compiled", "interpreted")
RESOLUTIONS = ("adaptive", "fixed")


def _real(name: str, value: Any, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(f"{name} = {value!r} must be a real number [{unit}]", name=name,
                             value=value)
    return float(value)


@dataclass(frozen=True)
class SolverOptions:
    """How :func:`morphowound.simulate` solves a run.

    Parameters
    ----------
    rtol, atol : float
        Error tolerances of the time integrator: rtol in [1e-13, 1e-2] [-], atol in
        (0, 1e-2] in the units of the state (ln gamma [-], a [mm], lambda [-]). rtol also
        sets the radial resolution (the Chebyshev tail accepted is 10 rtol).
    nodes : int, optional
        Nodes of the starting radial grid, in [8, MAX_NODES] (default: from rtol).
    cluster : float, optional
        Clustering length of the grid at the wound edge [mm], in (0, 100]; None: none.
    method : {"radau", "bdf"}
        The project's Radau IIA, or SciPy's BDF on the same right-hand side.
    backend : {"auto", "compiled", "interpreted"}
        Where the right-hand side runs (the same source either way).
    resolution : {"adaptive", "fixed"}
        Refine the grid until the Chebyshev tail is below 10 rtol, or keep ``nodes``.
    time_limit : float, optional
        Wall-clock time a run may take [s] (> 0); None: no limit.
    """

    rtol: float = 1e-6
    atol: float = 1e-8
    nodes: int | None = None
    cluster: float | None = DEFAULT_CLUSTER
    method: str = "radau"
    backend: str = "auto"
    resolution: str = "adaptive"
    time_limit: float | None = DEFAULT_TIME_LIMIT

    def __post_init__(self) -> None:
        r, a = _real("rtol", self.rtol, "-"), _real("atol", self.atol, "state units")
        if not 1e-13 <= r <= 1e-2:
            raise ParameterError(f"rtol = {self.rtol!r} must lie in [1e-13, 1e-2]",
                                 name="rtol", value=self.rtol, valid="[1e-13, 1e-2]")
        if not (math.isfinite(a) and 0 < a <= 1e-2):
            raise ParameterError(f"atol = {self.atol!r} must lie in (0, 1e-2]", name="atol",
                                 value=self.atol, valid="(0, 1e-2]")
        nodes = self.nodes
        if nodes is not None and (isinstance(nodes, bool) or not isinstance(
                nodes, (int, np.integer)) or not 8 <= nodes <= MAX_NODES):
            raise ParameterError(f"nodes = {nodes!r} must be None or an integer in [8, "
                                 f"{MAX_NODES}]", name="nodes", value=nodes,
                                 valid=f"None or an integer in [8, {MAX_NODES}]")
        if self.cluster is not None:
            c = _real("cluster", self.cluster, "mm")
            if not (math.isfinite(c) and 0 < c <= 100):
                raise ParameterError(f"cluster = {self.cluster!r} mm must be None or in "
                                     "(0, 100] mm", name="cluster", value=self.cluster,
                                     valid="None or (0, 100] mm")
        for name, choices in (("method", METHODS), ("backend", BACKENDS),
                              ("resolution", RESOLUTIONS)):
            value = getattr(self, name)
            if value not in choices:
                raise ParameterError(f"{name} = {value!r}; choose one of "
                                     f"{', '.join(map(repr, choices))}", name=name,
                                     value=value, valid=", ".join(choices))
        t = self.time_limit
        if t is not None and (isinstance(t, bool) or not isinstance(
                t, (int, float, np.integer, np.floating)) or not t > 0):
            raise ParameterError(f"time_limit = {t!r} must be None (no limit) or a time "
                                 "> 0 [s]", name="time_limit", value=t,
                                 valid="None or > 0 s")

    def as_dict(self) -> dict[str, Any]:
        """The options by name (the keywords of :func:`morphowound.simulate`)."""
        return dataclasses.asdict(self)

    def replace(self, **changes: Any) -> SolverOptions:
        """A copy with ``changes`` (validated)."""
        return dataclasses.replace(self, **changes)

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The option names."""
        return tuple(f.name for f in dataclasses.fields(cls))


def expand(options: Any) -> dict[str, Any]:
    """A mapping of :func:`morphowound.simulate` keywords with an ``options`` entry (a
    :class:`SolverOptions`) replaced by its fields; a field given both ways is refused."""
    out = dict(options)
    given = out.pop("options", None)
    if given is None:
        return out
    if not isinstance(given, SolverOptions):
        raise ParameterError(f"options = {given!r} must be a SolverOptions or None",
                             name="options", value=given)
    twice = sorted(set(out) & set(SolverOptions.names()))
    if twice:
        raise ParameterError(f"{', '.join(twice)} given both in options= and as a keyword: "
                             "give each once", name=twice[0], value=out[twice[0]])
    return {**out, **given.as_dict()}
