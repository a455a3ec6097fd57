r"""Protocols: what happens when during a healing run.

A :class:`Protocol` is a start state and a tuple of steps. Each step declares
the times at which it switches (``breakpoints``) and how it changes the
boundary and growth conditions in force at a time (``apply``). The solver
integrates piecewise between breakpoints, so every kink of the contraction
switch (Eq 28) and every protocol switch is resolved exactly; inside one
piece the conditions vary smoothly. Later experiments (halting and
remodelling, prescribed load windows, rewounding cuts) are new step types.

Conditions at an instant (:class:`Conditions`):

* ``contraction`` c(t) [MPa mm-1]: the wound-edge traction is c*a (Eq 27);
* ``growth``: whether the growth law acts (Eq 29e-29g);
* ``load`` (n0 [N], n1 [N]): the axial condition N_z = n0 + n1*lambda (Eq 29j).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Literal, NamedTuple

from .errors import ParameterError

if TYPE_CHECKING:
    from .parameters import Parameters
    from .reference_state import ReferenceState

__all__ = [
    "AxialCondition",
    "Conditions",
    "Contraction",
    "GrowthOnset",
    "Protocol",
    "Step",
    "contraction_switch",
    "default_protocol",
]


class Conditions(NamedTuple):
    """Boundary and growth conditions in force at one instant."""

    contraction: float = 0.0
    growth: bool = False
    load: tuple[float, float] = (0.0, 0.0)


class Step(ABC):
    """One element of a protocol.

    To add a step: subclass (frozen dataclass), implement ``breakpoints`` (the
    times [day] at which it switches) and ``apply(conditions, t, reference)``
    returning the conditions with this step's effect at time t [day].
    """

    @abstractmethod
    def breakpoints(self) -> tuple[float, ...]:
        """Times at which this step switches [day]."""

    @abstractmethod
    def apply(
        self, cond: Conditions, t: float, t_piece: float, reference: ReferenceState
    ) -> Conditions:
        """Conditions at time t [day] with this step applied.

        ``t_piece`` is a time strictly inside the current piece between
        breakpoints: switches decide on it, so that a piece's end points see
        the piece's own conditions; continuous laws use ``t``.
        """


def contraction_switch(t: float, t_c: float, t_m: float) -> float:
    """The linear switch H(t; t_c, t_m) of Eq 28 [-]: 0 before t_c, 1 after t_m."""
    if t <= t_c:
        return 0.0
    if t >= t_m:
        return 1.0
    return (t - t_c) / (t_m - t_c)


@dataclass(frozen=True)
class Contraction(Step):
    """Wound-edge traction f*a*H(t; t_c, t_m) (Eqs 27-28); f [MPa mm-1], times [day].

    H is continuous, so it is evaluated at t itself.
    """

    f: float
    t_c: float
    t_m: float

    def __post_init__(self) -> None:
        if not (self.f >= 0 and 0 <= self.t_c < self.t_m):
            raise ParameterError(
                f"Contraction needs f >= 0 and 0 <= t_c < t_m; got f = {self.f}, "
                f"t_c = {self.t_c}, t_m = {self.t_m}"
            )

    def breakpoints(self) -> tuple[float, ...]:
        return (self.t_c, self.t_m)

    def apply(
        self, cond: Conditions, t: float, t_piece: float, reference: ReferenceState
    ) -> Conditions:
        c = self.f * contraction_switch(t, self.t_c, self.t_m)
        return Conditions(c, cond.growth, cond.load)


@dataclass(frozen=True)
class GrowthOnset(Step):
    """Growth acts from ``time`` [day] on (option ``growth_onset``)."""

    time: float

    def breakpoints(self) -> tuple[float, ...]:
        return (self.time,)

    def apply(
        self, cond: Conditions, t: float, t_piece: float, reference: ReferenceState
    ) -> Conditions:
        return Conditions(cond.contraction, True, cond.load) if t_piece >= self.time else cond


@dataclass(frozen=True)
class AxialCondition(Step):
    """Axial condition from ``start`` to ``end`` [day] (SPEC §8).

    kind ``spring``: N_z = eta (1 - lambda), lambda measured from S0 (Eq 29j);
    ``spring_intact``: N_z = eta (1 - lambda/lambda_1), so the intact skin is an
    exact equilibrium; ``free``: N_z = 0; ``load``: N_z = ``value`` [N]. Later
    steps override earlier ones inside their window.
    """

    kind: Literal["spring", "spring_intact", "free", "load"]
    eta: float = 0.0
    value: float = 0.0
    start: float = 0.0
    end: float = math.inf

    def breakpoints(self) -> tuple[float, ...]:
        return tuple(t for t in (self.start, self.end) if math.isfinite(t))

    def apply(
        self, cond: Conditions, t: float, t_piece: float, reference: ReferenceState
    ) -> Conditions:
        if not (self.start <= t_piece < self.end):
            return cond
        if self.kind == "spring":
            load = (self.eta, -self.eta)
        elif self.kind == "spring_intact":
            load = (self.eta, -self.eta / reference.lambda_1)
        elif self.kind == "free":
            load = (0.0, 0.0)
        else:
            load = (self.value, 0.0)
        return Conditions(cond.contraction, cond.growth, load)


@dataclass(frozen=True)
class Protocol:
    """A start state and the steps that act during the run.

    ``start``: ``intact`` (S1 at t = 0, then the cut recoils with drag) or
    ``recoiled`` (the drag-free equilibrium with no growth or contraction).
    """

    start: Literal["intact", "recoiled"] = "intact"
    steps: tuple[Step, ...] = ()

    def breakpoints(self, t0: float, t1: float) -> list[float]:
        """Sorted switch times strictly inside (t0, t1) [day]."""
        ts = {t for s in self.steps for t in s.breakpoints() if t0 < t < t1}
        return sorted(ts)

    def conditions(
        self, t: float, reference: ReferenceState, t_piece: float | None = None
    ) -> Conditions:
        """Conditions in force at time t [day] (``t_piece``: a time inside the current piece)."""
        cond = Conditions()
        tp = t if t_piece is None else t_piece
        for s in self.steps:
            cond = s.apply(cond, t, tp, reference)
        return cond

    def with_steps(self, *steps: Step) -> Protocol:
        """A copy with more steps appended (they act after, so override, earlier ones)."""
        return replace(self, steps=self.steps + tuple(steps))


def default_protocol(params: Parameters) -> Protocol:
    """The healing protocol of the paper from the parameters and their options."""
    return Protocol(
        start=params.start,
        steps=(
            Contraction(params.f, params.t_c, params.t_m),
            GrowthOnset(params.growth_onset_time),
            AxialCondition(params.axial, eta=params.eta),
        ),
    )
