r"""Contraction at the wound edge (paper Eqs 27-28), each law written once.

Fibroblasts at the edge pull it inwards with the traction :math:`T_{rr}(a) = f\,a\,H(t)`
[MPa] (Eq 27): ``f`` [MPa/mm] the contraction coefficient, ``a`` the current wound radius
[mm] and :math:`H(t)` [-] a switch in time. A contraction law is that switch, given by its
knots :math:`(t_i, H_i)` [day, -]: H is linear between knots and constant beyond the first
and the last. The protocol compiler (:mod:`morphowound.protocols`) splits the run at every
knot and the kernel integrates each segment with H linear in t, so H is exact, never
sampled; after a rewounding cut with ``rewound = reheal`` it restarts as H(t - t_cut).

A new law is a frozen dataclass with :func:`~morphowound.lawgen.law_parameter` fields and
a ``knots`` method::

    @dataclass(frozen=True)
    class Pulse(ContractionLaw):
        t_on: float = law_parameter(3.0, unit="day", low=0.0)
        t_off: float = law_parameter(10.0, unit="day", low=0.0)

        def knots(self):
            return ((self.t_on, 0.0), (self.t_on + 1, 1.0), (self.t_off, 1.0),
                    (self.t_off + 1, 0.0))
"""

from __future__ import annotations

import itertools
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .errors import ParameterError
from .lawgen import check_law, law_from_parameters, law_parameter

if TYPE_CHECKING:
    from .parameters import Parameters

__all__ = ["CONTRACTION_LAWS", "ContractionLaw", "DecayingContraction", "LinearSwitch",
           "contraction_from_parameters"]


class ContractionLaw(ABC):
    """The switch H(t) [-] of the edge traction f a H(t) (Eq 27), piecewise linear."""

    def __post_init__(self) -> None:
        check_law(self)
        t = [k[0] for k in self.knots()]
        if any(b <= a for a, b in itertools.pairwise(t)):
            raise ParameterError(f"{type(self).__name__}: its knot times {t} day must "
                                 "increase strictly")

    @abstractmethod
    def knots(self) -> tuple[tuple[float, float], ...]:
        """The knots (t [day], H [-]) in increasing time."""

    def switch_times(self) -> tuple[float, ...]:
        """The times [day] at which H changes slope (the protocol splits a run there)."""
        return tuple(float(t) for t, _ in self.knots())

    def __call__(self, t: Any) -> Any:
        """H(t) [-] at time(s) t [day]."""
        ts, hs = zip(*self.knots(), strict=True)
        value = np.interp(t, ts, hs)
        return float(value) if np.ndim(value) == 0 else value


@dataclass(frozen=True)
class LinearSwitch(ContractionLaw):
    """Eq 28: H = 0 before the onset t_c, rising linearly to 1 at t_m, then 1."""

    t_c: float = law_parameter(2.0, unit="day", low=0.0, parameter="t_c")
    t_m: float = law_parameter(14.0, unit="day", low=0.0, low_open=True, parameter="t_m")

    def knots(self) -> tuple[tuple[float, float], ...]:
        return ((self.t_c, 0.0), (self.t_m, 1.0))


@dataclass(frozen=True)
class DecayingContraction(LinearSwitch):
    """Eq 28's rise, then a linear decay to 0 over ``t_d`` days after t_m (the
    myofibroblasts' apoptosis once the wound has contracted; a morphoelastic extension,
    not in the paper)."""

    t_d: float = law_parameter(7.0, unit="day", low=0.0, low_open=True,
                               parameter="t_d")

    def knots(self) -> tuple[tuple[float, float], ...]:
        return ((self.t_c, 0.0), (self.t_m, 1.0), (self.t_m + self.t_d, 0.0))


#: The shipped contraction laws by the name of the option ``contraction``.
CONTRACTION_LAWS: dict[str, type[ContractionLaw]] = {
    "switch": LinearSwitch, "decay": DecayingContraction}


def contraction_from_parameters(params: Parameters) -> ContractionLaw:
    """The contraction law the parameters choose (option ``contraction``), with its fields
    from the parameters of the same name (t_c, t_m, t_d [day])."""
    law: ContractionLaw = law_from_parameters(CONTRACTION_LAWS[str(params.contraction)],
                                              params)
    return law
