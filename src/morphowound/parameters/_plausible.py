"""Physical plausibility: the ranges the paper supports for each parameter, and the likely
unit slip when a value lies far outside.

The code accepts any value in a parameter's *mathematical* range (``ParameterInfo.low``
to ``high``: k >= 0, mu > 0); the paper supports narrower ones (Table 1 and Sec 2.5). A
value outside those is allowed (a study may want it) but is more often a slip: a shear
modulus typed in kPa (``mu = 200``) runs, opens the wound to 776 mm and reports a
residual tension of 36.6 MPa. :func:`plausibility` lists what lies outside, with the
range, its source and, when a unit's factor brings the value inside, that slip.

The ranges:

* k, m, n > 0 [MPa-1 day-1], A > 0 [mm], L > 0 [mm] (Table 1: lower bounds only);
* 0 < f < 1.325 MPa mm-1 (Table 1; Uhal et al 1998, Wrobel et al 2002);
* t_c 2-5 day, t_m 5-14 day (Table 1; Monaco and Lawrence 2003);
* q = O(1e-3) MPa day mm-2 (Table 1, Sec 2.9), read as 1e-4 to 1e-2;
* 0.02 < mu < 0.52 MPa (Table 1, from Sec 2.5: the residual tension within its reported
  range; the literature reports 0.006-20 MPa);
* the residual tension T_res 0.005-0.1 MPa (Sec 2.5: Diridollou et al 2000, Jacquet et al
  2008, Flynn et al 2011), computed from the recoil or imposed (``residual_stress``).

Parameters without a numeric range (eta, a_R, B, and the constants of the laws that are
not the paper's) are not checked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ._core import Parameters, parameter_info

__all__ = ["PLAUSIBLE", "Implausible", "PlausibleRange", "plausibility"]


@dataclass(frozen=True)
class PlausibleRange:
    """The values of a parameter the paper supports [the parameter's unit]; ``None``: no
    bound on that side; ``*_open``: the bound itself is outside (Table 1's ``k > 0``)."""

    low: float | None
    high: float | None
    source: str
    low_open: bool = False
    high_open: bool = False

    def contains(self, value: float) -> bool:
        if self.low is not None and (value <= self.low if self.low_open else value < self.low):
            return False
        return not (self.high is not None
                    and (value >= self.high if self.high_open else value > self.high))

    def text(self, name: str, unit: str) -> str:
        """``0.02 < mu < 0.52 MPa``, ``k > 0 MPa-1 day-1``, ``2-5 day``."""
        u = f" {unit}" if unit and unit != "1" else ""
        lo = "<" if self.low_open else "<="
        hi = "<" if self.high_open else "<="
        if self.low is not None and self.high is not None:
            if self.low_open or self.high_open:
                return f"{self.low:g} {lo} {name} {hi} {self.high:g}{u}"
            return f"{self.low:g}-{self.high:g}{u}"
        if self.low is not None:
            return f"{name} {'>' if self.low_open else '>='} {self.low:g}{u}"
        assert self.high is not None
        return f"{name} {hi} {self.high:g}{u}"


#: The plausible range of each checked parameter (symbol; ``T_res`` the residual tension).
PLAUSIBLE: dict[str, PlausibleRange] = {
    "k": PlausibleRange(0.0, None, "Table 1", low_open=True),
    "m": PlausibleRange(0.0, None, "Table 1", low_open=True),
    "n": PlausibleRange(0.0, None, "Table 1", low_open=True),
    "f": PlausibleRange(0.0, 1.325, "Table 1", low_open=True, high_open=True),
    "t_c": PlausibleRange(2.0, 5.0, "Table 1"),
    "t_m": PlausibleRange(5.0, 14.0, "Table 1"),
    "q": PlausibleRange(1e-4, 1e-2, "Table 1 gives O(1e-3), Sec 2.9"),
    "mu": PlausibleRange(0.02, 0.52, "Table 1 and Sec 2.5; the literature reports 0.006-20 "
                                     "MPa", low_open=True, high_open=True),
    "A": PlausibleRange(0.0, None, "Table 1", low_open=True),
    "L": PlausibleRange(0.0, None, "Table 1", low_open=True),
    "T_res": PlausibleRange(0.005, 0.1, "Sec 2.5"),
}

#: Unit slips by the unit a parameter is read in: (what was typed, factor to our unit).
_SLIPS: dict[str, tuple[tuple[str, float], ...]] = {
    "MPa": (("kPa", 1e-3), ("Pa", 1e-6), ("GPa", 1e3)),
    "MPa mm-1": (("kPa mm-1", 1e-3), ("MPa m-1", 1e-3), ("MPa cm-1", 0.1)),
    "MPa day mm-2": (("kPa day mm-2", 1e-3), ("MPa h mm-2", 1.0 / 24.0)),
    "MPa-1 day-1": (("kPa-1 day-1", 1e3), ("MPa-1 h-1", 24.0)),
    "day": (("hours", 1.0 / 24.0), ("weeks", 7.0)),
    "mm": (("um", 1e-3), ("cm", 10.0), ("m", 1e3)),
}
#: A slip is named only when the value lies this far (a factor) beyond the nearer bound.
SLIP_FACTOR = 3.0

_NAMES = {"T_res": ("residual tension", "MPa")}
#: What a derived quantity follows from (no unit of it was typed, so no slip is named).
_DERIVED = {"T_res": "it follows from the recoil (mu, A, a_R, B; Eqs 16-20): check those"}


@dataclass(frozen=True)
class Implausible:
    """A value outside its plausible range: ``name`` (symbol), ``value``, ``unit``, the
    ``range`` and its ``source``, the likely ``slip`` (``""`` when none fits) and the
    ``message`` that says all of it."""

    name: str
    value: float
    unit: str
    range: str
    source: str
    slip: str
    message: str


def _slip(value: float, unit: str, allowed: PlausibleRange) -> str:
    """``"kPa for MPa? 200 kPa = 0.2 MPa"`` when a unit's factor brings a value far
    outside into the range; else ``""``."""
    far = False
    if allowed.high is not None and value > allowed.high:
        far = allowed.high <= 0 or value / allowed.high > SLIP_FACTOR
    elif allowed.low is not None and value < allowed.low:
        far = value > 0 and allowed.low / value > SLIP_FACTOR
    if not far:
        return ""
    for typed, factor in _SLIPS.get(unit, ()):
        converted = value * factor
        if allowed.contains(converted):
            return (f"{typed} typed for {unit}? {value:g} {typed} = {converted:g} {unit}")
    return ""


def _check(name: str, value: float, unit: str, what: str, derived: bool = False
           ) -> Implausible | None:
    allowed = PLAUSIBLE[name]
    if not math.isfinite(value) or allowed.contains(value):
        return None
    rng = allowed.text(name, unit)
    slip = "" if derived else _slip(value, unit, allowed)
    note = slip or (_DERIVED.get(name, "") if derived else "")
    message = (f"{name} ({what}) = {value:g} {unit} is outside its physical range {rng} "
               f"({allowed.source})" + (f": {note}" if note else ""))
    return Implausible(name, value, unit, rng, allowed.source, slip, message)


def plausibility(params: Parameters, T_res: float | None = None) -> list[Implausible]:
    """The values of ``params`` outside the ranges the paper supports (:data:`PLAUSIBLE`),
    and the residual tension ``T_res`` [MPa] when it is given (the reference state's),
    or when ``params`` imposes it (option ``residual_stress``). Empty when all is
    plausible."""
    out = []
    for name in PLAUSIBLE:
        if name == "T_res":
            continue
        info = parameter_info(name)
        found = _check(name, float(getattr(params, name)), info.unit,
                       info.name.replace("_", " "))
        if found is not None:
            out.append(found)
    imposed = isinstance(params.residual_stress, float)
    if imposed:  # typed by the user (a slip may be named); else computed from the recoil
        T_res = float(params.residual_stress)
    if T_res is not None:
        what, unit = _NAMES["T_res"]
        found = _check("T_res", float(T_res), unit,
                       what + (" imposed by residual_stress" if imposed else ""),
                       derived=not imposed)
        if found is not None:
            out.append(found)
    return out
