r"""Protocols: what happens when during a run (the experiments of Secs 3.5-3.6).

The healing itself is fixed by the parameters: contraction f*a*H(t; t_c, t_m) at
the wound edge (Eqs 27-28), growth from the option ``growth_onset`` on (Eq 29e-g),
the axial condition of the option ``axial`` (Eq 29j, docs/model.md §8). A
:class:`Protocol` adds the experiments, each a step:

* :class:`AxialCondition` - a window [start, end) [day] with another axial condition,
  e.g. a prescribed load N_z (pressure therapy, Sec 3.6.2); after the window the
  condition in force before it returns;
* :class:`Halt` - from ``time`` [day] on the wound edge, the outer edge and lambda
  are held (Eq 31) and the tissue remodels (Sec 3.5), in the mode of the option
  ``remodel`` or of the step;
* :class:`Cut` - at ``time`` [day] the material whose current radius is below
  ``radius`` [mm] is removed and the new edge is traction free (rewounding,
  Sec 3.6.1);
* :class:`ParameterChange` - from ``time`` [day] on, some rate or material
  parameters take other values (the paper's Fig 14 varies them from day 25 on).

:func:`compile_protocol` turns the parameters and a protocol into
:class:`Segment` s: intervals on which the boundary kinds, growth and mechanics do
not change and every coefficient is affine in time. Parameters appear in one place
only: steps never copy f, t_c, t_m or eta.
"""

from __future__ import annotations

import itertools
import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, Literal

import numpy as np
import numpy.typing as npt

from ._io import atomic_write, read_text
from .contraction import LinearSwitch, contraction_from_parameters
from .errors import ParameterError
from .validation import check_number

if TYPE_CHECKING:
    from .parameters import Parameters

__all__ = [
    "AxialCondition",
    "Cut",
    "Halt",
    "ParameterChange",
    "Protocol",
    "Segment",
    "Step",
    "compile_protocol",
    "contraction_switch",
]

AXIAL_KINDS = ("spring", "spring_intact", "free", "load", "stretch")
#: Parameters a :class:`ParameterChange` may change mid-run: they enter the right-hand
#: side only. The geometry (A, a_R, B, L), t_c, t_m and q are fixed by the start.
#: The laws' constants (materials.py, growth.py) are changeable too: a change acts on
#: the law that reads it.
CHANGEABLE = ("k", "m", "n", "f", "mu", "eta", "c2", "gent_Jm", "fung_b", "basal_r",
              "basal_theta", "basal_z", "T_sat")
REMODEL_MODES = ("paper", "equilibrium")


def contraction_switch(t: float, t_c: float, t_m: float) -> float:
    """The linear switch H(t; t_c, t_m) of Eq 28 [-]: 0 before t_c, 1 after t_m
    (:class:`~morphowound.contraction.LinearSwitch`)."""
    return float(LinearSwitch(t_c, t_m)(t))


def _finite(field: str, value: Any, low: float, unit: str, *, open_low: bool = False,
            infinite_ok: bool = False) -> float:
    """A step's number (``field`` such as ``Cut.radius``: ``err.name``), checked by
    :func:`~morphowound.validation.check_number`."""
    return check_number(value, field, low=low, low_open=open_low, unit=unit,
                        what=field.replace(".", " "), infinite_ok=infinite_ok)


class Step:
    """One experiment of a protocol (a frozen dataclass with a ``type`` name)."""

    type: ClassVar[str] = ""

    def times(self) -> tuple[float, ...]:
        """The times [day] at which this step switches something."""
        raise NotImplementedError

    def describe(self) -> str:
        """The step in words (``cut to r = 2 mm at day 10 (reheal)``)."""
        raise NotImplementedError

    def as_dict(self) -> dict[str, Any]:
        d = {"type": self.type}
        for k, v in asdict(self).items():  # type: ignore[call-overload]
            if v is not None and not (isinstance(v, float) and math.isinf(v)):
                d[k] = v
        return d


@dataclass(frozen=True)
class AxialCondition(Step):
    """Another axial condition on [start, end) [day] (docs/model.md §8).

    ``kind``: ``load`` (N_z = ``value`` [N], pressure therapy: +10 N negative-pressure
    therapy, -10 N a pressure bandage), ``free`` (N_z = 0), ``spring``
    (eta (1 - lambda), Eq 29j), ``spring_intact`` (eta (1 - lambda/lambda_1)) or
    ``stretch`` (lambda held at its value at ``start``). eta comes from the parameters.
    A later step overrides an earlier one where their windows overlap.
    """

    type: ClassVar[str] = "load"
    kind: Literal["spring", "spring_intact", "free", "load", "stretch"] = "load"
    value: float = 0.0
    start: float = 0.0
    end: float = math.inf

    def __post_init__(self) -> None:
        if self.kind not in AXIAL_KINDS:
            raise ParameterError(
                f"AxialCondition kind = {self.kind!r} is not valid; choose one of "
                f"{', '.join(AXIAL_KINDS)}", name="AxialCondition.kind", value=self.kind,
                valid=", ".join(AXIAL_KINDS))
        object.__setattr__(self, "value", _finite("AxialCondition.value", self.value,
                                                  -math.inf, "N"))
        start = _finite("AxialCondition.start", self.start, 0.0, "day")
        end = _finite("AxialCondition.end", self.end, 0.0, "day", infinite_ok=True)
        if not end > start:
            raise ParameterError(
                f"AxialCondition window [{start:g}, {end:g}) day is empty: end must exceed start",
                name="AxialCondition.end", value=end, valid=f"> start = {start:g} day")
        if self.kind != "load" and self.value != 0.0:
            raise ParameterError(
                f"AxialCondition value = {self.value:g} N acts only with kind 'load', "
                f"not {self.kind!r}", name="AxialCondition.value", value=self.value,
                valid="0 unless kind = 'load'")
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "end", end)

    def times(self) -> tuple[float, ...]:
        return tuple(t for t in (self.start, self.end) if math.isfinite(t))

    def describe(self) -> str:
        window = f"[{self.start:g}, {self.end:g}) day"
        if self.kind == "load":
            return f"N_z = {self.value:g} N on {window}"
        return f"axial {self.kind} on {window}"


@dataclass(frozen=True)
class Halt(Step):
    """Remodelling from ``time`` [day] on (Sec 3.5, Eq 31; docs/model.md §9).

    ``mode``: ``paper`` (the whole deformation fixed, stress from Eq 33) or
    ``equilibrium`` (edges and lambda fixed, interior in radial balance, edge tractions
    and N_z as reactions); ``None`` takes the option ``remodel``. Steady state is an
    event (every |d gamma_i/dt| below the option ``steady_state_threshold``); with
    ``stop_at_steady_state`` the run ends there.
    """

    type: ClassVar[str] = "halt"
    time: float = 25.0
    mode: Literal["paper", "equilibrium"] | None = None
    stop_at_steady_state: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "time", _finite("Halt.time", self.time, 0.0, "day",
                                                 open_low=True))
        if self.mode is not None and self.mode not in REMODEL_MODES:
            raise ParameterError(
                f"Halt mode = {self.mode!r} is not valid; choose 'paper' or 'equilibrium'")
        if not isinstance(self.stop_at_steady_state, bool):
            raise ParameterError(
                f"Halt stop_at_steady_state = {self.stop_at_steady_state!r} must be true/false")

    def times(self) -> tuple[float, ...]:
        return (self.time,)

    def describe(self) -> str:
        return f"halt at day {self.time:g} ({self.mode or 'option remodel'})"


@dataclass(frozen=True)
class Cut(Step):
    """Rewounding (Sec 3.6.1; docs/model.md §11): at ``time`` [day] cut a wound of current
    radius ``radius`` [mm].

    Material with current radius below ``radius`` is removed (if a >= radius the cut
    only frees the edge); the new edge is traction free and recoils with drag. After
    it contraction is off, or with ``reheal`` restarts as f a H(t - time); ``None``
    takes the option ``rewound``. Growth and the axial condition in force go on.
    """

    type: ClassVar[str] = "cut"
    radius: float = 1.0
    time: float = 25.0
    reheal: bool | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", _finite("Cut.radius", self.radius, 0.0, "mm",
                                                   open_low=True))
        object.__setattr__(self, "time", _finite("Cut.time", self.time, 0.0, "day",
                                                 open_low=True))
        if self.reheal is not None and not isinstance(self.reheal, bool):
            raise ParameterError(f"Cut reheal = {self.reheal!r} must be true/false")

    def times(self) -> tuple[float, ...]:
        return (self.time,)

    def describe(self) -> str:
        after = {True: "reheal", False: "no contraction", None: "option rewound"}[self.reheal]
        return f"cut to r = {self.radius:g} mm at day {self.time:g} ({after})"


@dataclass(frozen=True)
class ParameterChange(Step):
    """From ``time`` [day] on, the parameters ``values`` ({symbol or name: value}) change.

    Only those that enter the rates may change: k, m, n [MPa-1 day-1], f [MPa mm-1],
    mu, c2 [MPa] and eta [N]. The reference state, and with it the resting stress
    T_res of the growth law (Eq 24), stay those of the start: the tissue's
    homeostatic target is not re-derived. A later change of the same parameter
    overrides an earlier one.
    """

    type: ClassVar[str] = "change"
    time: float = 25.0
    values: Mapping[str, float] = None  # type: ignore[assignment]

    def __post_init__(self) -> None:
        from .parameters import parameter_info, resolve_name

        object.__setattr__(self, "time", _finite("ParameterChange.time", self.time, 0.0,
                                                 "day", open_low=True))
        if not isinstance(self.values, Mapping) or not self.values:
            raise ParameterError(
                f"ParameterChange values = {self.values!r} must be a non-empty table "
                "{name: value}")
        clean: dict[str, float] = {}
        for name, value in self.values.items():
            symbol = resolve_name(str(name))
            if symbol not in CHANGEABLE:
                raise ParameterError(
                    f"ParameterChange of {name!r} at t = {self.time:g} day cannot act: only "
                    f"{', '.join(CHANGEABLE)} may change during a run (the geometry, t_c, t_m, "
                    "q and the options are fixed at the start)")
            if symbol in clean:
                raise ParameterError(f"ParameterChange sets {symbol!r} twice")
            v = _finite(f"ParameterChange.{symbol}", value, -math.inf, "")
            parameter_info(symbol).check(v)
            clean[symbol] = v
        object.__setattr__(self, "values", dict(sorted(clean.items())))

    def __hash__(self) -> int:
        return hash((self.time, tuple(self.values.items())))

    def times(self) -> tuple[float, ...]:
        return (self.time,)

    def describe(self) -> str:
        values = ", ".join(f"{k} = {v:g}" for k, v in self.values.items())
        return f"from day {self.time:g}: {values}"

    def as_dict(self) -> dict[str, Any]:
        return {"type": self.type, "time": self.time, "values": dict(self.values)}


STEP_TYPES: dict[str, type[Step]] = {"load": AxialCondition, "halt": Halt, "cut": Cut,
                                     "change": ParameterChange}


@dataclass(frozen=True)
class Protocol:
    """The experiments of a run: a tuple of steps (see the module docstring)."""

    steps: tuple[Step, ...] = ()

    def __post_init__(self) -> None:
        if isinstance(self.steps, (str, bytes, Mapping)) or not hasattr(self.steps, "__iter__"):
            raise ParameterError(f"Protocol steps = {self.steps!r} must be a sequence of steps "
                                 "(AxialCondition, Halt, Cut, ParameterChange)")
        object.__setattr__(self, "steps", tuple(self.steps))
        for s in self.steps:
            if not isinstance(s, Step) or type(s) not in STEP_TYPES.values():
                raise ParameterError(
                    f"protocol step {s!r} is not a step; use AxialCondition, Halt, Cut or "
                    "ParameterChange")
        if sum(isinstance(s, Halt) for s in self.steps) > 1:
            raise ParameterError("a protocol may halt the wound edge once (one Halt step)")
        set_at: dict[tuple[float, str], float] = {}
        for s in self.steps:
            if isinstance(s, ParameterChange):
                for symbol, value in s.values.items():
                    if (s.time, symbol) in set_at:  # (any alias: values hold symbols)
                        raise ParameterError(
                            f"{symbol} is changed twice at t = {s.time:g} day (to "
                            f"{set_at[s.time, symbol]:g} and {value:g}); change it once")
                    set_at[s.time, symbol] = value

    def describe(self) -> str:
        """The steps in words, ``; `` between them (empty for no steps), e.g.
        ``N_z = 10 N on [2, 14) day; halt at day 25 (paper)``."""
        return "; ".join(s.describe() for s in self.steps)

    def with_steps(self, *steps: Step) -> Protocol:
        """A copy with more steps appended (later steps override earlier ones)."""
        return Protocol(self.steps + tuple(steps))

    def resolved(self, params: Parameters) -> Protocol:
        """The protocol with every option a step leaves open taken from ``params``."""
        out: list[Step] = []
        for s in self.steps:
            if isinstance(s, Halt) and s.mode is None:
                s = replace(s, mode=params.remodel)
            if isinstance(s, Cut) and s.reheal is None:
                s = replace(s, reheal=params.rewound == "reheal")
            out.append(s)
        return Protocol(tuple(out))

    # -- files --------------------------------------------------------------------------------
    def as_dict(self) -> dict[str, Any]:
        return {"step": [s.as_dict() for s in self.steps]}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Protocol:
        """Build from ``{"step": [{"type": "halt", "time": 25}, ...]}`` (see docs/protocols.md)."""
        if not isinstance(data, Mapping):
            raise ParameterError(f"protocol = {data!r} must be a table with a 'step' list")
        unknown = set(data) - {"step"}
        if unknown:
            raise ParameterError(f"protocol: unknown keys {sorted(unknown)}; expected 'step'")
        listed = data.get("step", [])
        if not isinstance(listed, (list, tuple)):
            raise ParameterError(f"protocol: step = {listed!r} must be a list of tables "
                                 "([[step]] entries)")
        steps = []
        for i, entry in enumerate(listed):
            if not isinstance(entry, Mapping):
                raise ParameterError(f"protocol step {i + 1} = {entry!r} must be a table "
                                     "(type = ..., and its fields)")
            entry = dict(entry)
            kind = entry.pop("type", None)
            if kind not in STEP_TYPES:
                raise ParameterError(
                    f"protocol step {i + 1}: type = {kind!r}; choose one of "
                    f"{', '.join(STEP_TYPES)}")
            cls_ = STEP_TYPES[kind]
            names = {f.name for f in fields(cls_)}  # type: ignore[arg-type]
            bad = set(entry) - names
            if bad:
                raise ParameterError(
                    f"protocol step {i + 1} ({kind}): unknown keys {sorted(bad)}; valid: "
                    f"{', '.join(sorted(names))}")
            steps.append(cls_(**entry))
        return cls(tuple(steps))

    def to_toml(self) -> str:
        import tomli_w

        return tomli_w.dumps(self.as_dict())

    def save(self, path: str | Path) -> Path:
        """Write the protocol as TOML, atomically."""
        text = self.to_toml()

        def write(tmp: str) -> None:
            Path(tmp).write_text(text)

        return atomic_write(path, write)

    @classmethod
    def load(cls, path: str | Path) -> Protocol:
        """Read a protocol TOML file (schema: docs/protocols.md)."""
        text = read_text(path, f"protocol file {str(path)!r}")
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ParameterError(f"protocol file {path}: {exc}") from None
        except RecursionError:  # arrays nested thousands deep
            raise ParameterError(f"protocol file {path}: nested too deeply") from None
        return cls.from_dict(data)


@dataclass(frozen=True)
class Segment:
    """An interval [t0, t1] [day] of constant boundary kinds (docs/model.md §3, §9, §11).

    ``inner``: ``traction`` (f a H(t), H = h0 + h1 t inside the segment) or ``fixed``;
    ``outer``: ``traction`` (T_res) or ``fixed``; ``axial``: one of the axial kinds
    (``load`` with ``load`` [N]); ``mechanics``: ``balance`` (Eq 29b) or ``pointwise``
    (Eq 33); ``steady_state``: the event is watched; ``cut``: the radius [mm] of a cut
    made at t0 before the segment starts (a transition of the state); ``values``: the
    parameters changed by :class:`ParameterChange` steps, in force on the segment.
    """

    t0: float
    t1: float
    inner: Literal["traction", "fixed"] = "traction"
    contraction: tuple[float, float] = (0.0, 0.0)
    outer: Literal["traction", "fixed"] = "traction"
    axial: str = "spring"
    load: float = 0.0
    growth: bool = False
    mechanics: Literal["balance", "pointwise"] = "balance"
    steady_state: bool = False
    stop_at_steady_state: bool = False
    cut: float | None = None
    values: tuple[tuple[str, float], ...] = ()

    def vector(self) -> npt.NDArray[np.float64]:
        """The segment as the kernel's ``seg`` vector (:mod:`morphowound.annulus`)."""
        from . import annulus as K

        v = np.zeros(K.N_SEG)
        v[K.S_INNER] = K.INNER_FIXED if self.inner == "fixed" else K.INNER_TRACTION
        v[K.S_H0], v[K.S_H1] = self.contraction
        v[K.S_OUTER] = K.OUTER_FIXED if self.outer == "fixed" else K.OUTER_TRACTION
        v[K.S_AXIAL] = {"free": K.AXIAL_FREE, "spring": K.AXIAL_SPRING,
                        "spring_intact": K.AXIAL_SPRING_INTACT, "load": K.AXIAL_LOAD,
                        "stretch": K.AXIAL_STRETCH}[self.axial]
        v[K.S_LOAD] = self.load
        v[K.S_GROWTH] = float(self.growth)
        v[K.S_MECH] = K.MECH_POINTWISE if self.mechanics == "pointwise" else K.MECH_BALANCE
        v[K.S_SS_ON] = float(self.steady_state)
        v[K.S_SS_STOP] = float(self.stop_at_steady_state)
        return v

    def mass(self, q: float) -> npt.NDArray[np.float64]:
        """Mass of (a, lambda): 1 differential, 0 algebraic (q = 0 and free)."""
        balance = self.mechanics == "balance"
        alg_a = q == 0.0 and balance and self.inner == "traction"
        alg_l = q == 0.0 and balance and self.axial != "stretch"
        return np.array([0.0 if alg_a else 1.0, 0.0 if alg_l else 1.0])

    def describe(self) -> dict[str, Any]:
        d = asdict(self)
        d["contraction"] = list(self.contraction)
        d["values"] = dict(self.values)
        return d


def compile_protocol(params: Parameters, protocol: Protocol | None, until: float
                     ) -> list[Segment]:
    """The segments of a run of ``params`` with ``protocol`` from t = 0 to ``until`` [day].

    Refuses steps that could not act: at or after the end time, a cut after the halt
    (the held edge cannot also be traction free), a load window across the halt.
    """
    until = float(until)
    proto = (protocol or Protocol()).resolved(params)
    steps = proto.steps
    for s in steps:
        first = s.start if isinstance(s, AxialCondition) else s.time  # type: ignore[attr-defined]
        if first >= until:
            field = "start" if isinstance(s, AxialCondition) else "time"
            raise ParameterError(
                f"{type(s).__name__} at t = {first:g} day would not act: the run ends at "
                f"until = {until:g} day", name=f"{type(s).__name__}.{field}", value=first,
                valid=f"< until = {until:g} day")
    halts = [s for s in steps if isinstance(s, Halt)]
    cuts = sorted((s for s in steps if isinstance(s, Cut)), key=lambda s: s.time)
    windows = [s for s in steps if isinstance(s, AxialCondition)]
    halt = halts[0] if halts else None
    if halt is not None:
        for c in cuts:
            if c.time >= halt.time:
                raise ParameterError(
                    f"Cut at t = {c.time:g} day comes after the Halt at {halt.time:g} day: a held "
                    "edge cannot be cut free; cut first, or halt later", name="Cut.time",
                    value=c.time, valid=f"< Halt time = {halt.time:g} day")
        for w in windows:
            if w.end > halt.time:
                raise ParameterError(
                    f"AxialCondition window [{w.start:g}, {w.end:g}) day reaches past the Halt at "
                    f"{halt.time:g} day, when lambda is held (Eq 31)", name="AxialCondition.end",
                    value=w.end, valid=f"<= Halt time = {halt.time:g} day")
    if len({c.time for c in cuts}) != len(cuts):
        raise ParameterError("two cuts at the same time")
    H = contraction_from_parameters(params)  # the switch H(t) of Eq 27, piecewise linear

    def switch_times() -> set[float]:
        ts = set(H.switch_times())
        for c in cuts:
            if c.reheal:
                ts |= {c.time + t for t in H.switch_times()}
        return ts

    changes = sorted((s for s in steps if isinstance(s, ParameterChange)), key=lambda s: s.time)
    edges = {0.0, until, params.growth_onset_time, *switch_times()}
    for s in steps:
        edges |= set(s.times())
    change_times = {c.time for c in changes}
    ts = sorted(float(t) for t in edges if 0.0 <= t <= until
                and (halt is None or t <= halt.time or t == until or t in change_times))

    def values_at(t_mid: float) -> tuple[tuple[str, float], ...]:
        now: dict[str, float] = {}
        for c in changes:
            if c.time < t_mid:
                now.update(c.values)
        return tuple(sorted(now.items()))

    def contraction_at(t: float, t_mid: float) -> float:
        last = [c for c in cuts if c.time < t_mid]
        if not last:
            return float(H(t))
        if last[-1].reheal:
            return float(H(t - last[-1].time))
        return 0.0

    segments = []
    for t0, t1 in itertools.pairwise(ts):
        mid = 0.5 * (t0 + t1)
        cut = next((c.radius for c in cuts if c.time == t0), None)
        if halt is not None and mid > halt.time:
            pointwise = halt.mode == "paper"
            segments.append(Segment(
                t0, t1, inner="fixed", outer="fixed", axial="stretch", growth=True,
                mechanics="pointwise" if pointwise else "balance", steady_state=True,
                stop_at_steady_state=halt.stop_at_steady_state, cut=cut,
                values=values_at(mid)))
            continue
        h0_, h1_ = contraction_at(t0, mid), contraction_at(t1, mid)
        slope = (h1_ - h0_) / (t1 - t0)
        axial: str = params.axial
        load = 0.0
        for w in windows:
            if w.start <= mid < w.end:
                axial, load = w.kind, w.value
        segments.append(Segment(
            t0, t1, contraction=(h0_ - slope * t0, slope), axial=axial, load=load,
            growth=mid > params.growth_onset_time, cut=cut, values=values_at(mid)))
    for change in changes:
        _check_change_acts(params, change, [s for s in segments if s.t0 >= change.time])
    return segments


def _check_change_acts(params: Parameters, change: ParameterChange,
                       later: list[Segment]) -> None:
    """Refuse a change of a parameter that no later segment uses."""
    from .growth import growth_from_parameters
    from .lawgen import parameter_names
    from .materials import material_from_parameters

    material = set(parameter_names(material_from_parameters(params)).values())
    growth = set(parameter_names(growth_from_parameters(params, 0.0)).values())

    def used(symbol: str, s: Segment) -> bool:
        if symbol == "f":
            return s.inner == "traction" and s.contraction != (0.0, 0.0)
        if symbol == "eta":
            return s.axial in ("spring", "spring_intact")
        if symbol in growth:
            return s.growth
        return symbol in material  # the stress of every segment

    for symbol in change.values:
        if not any(used(symbol, s) for s in later):
            why = ("contraction is off or the wound edge is held" if symbol == "f" else
                   "no axial spring acts" if symbol == "eta" else
                   "growth is off" if symbol in growth else
                   f"neither the material {params.material} nor the growth law "
                   f"{params.growth} reads it")
            raise ParameterError(
                f"ParameterChange of {symbol} at t = {change.time:g} day would not act: after "
                f"it {why}")


def parse_load(text: str) -> AxialCondition:
    """``N@T1:T2`` -> a load window of N [N] on [T1, T2) [day] (the CLI's ``--load``)."""
    try:
        value, window = text.split("@")
        start, end = window.split(":")
        return AxialCondition("load", value=float(value), start=float(start), end=float(end))
    except ValueError:
        raise ParameterError(
            f"--load expects N@T1:T2 (newtons on [T1, T2) days), got {text!r}") from None


def parse_cut(text: str, reheal: bool | None = None) -> Cut:
    """``R@T`` -> a cut of current radius R [mm] at day T (the CLI's ``--cut``)."""
    try:
        radius, time = text.split("@")
        return Cut(radius=float(radius), time=float(time), reheal=reheal)
    except ValueError:
        raise ParameterError(f"--cut expects R@T (mm at day T), got {text!r}") from None


def parse_change(text: str) -> ParameterChange:
    """``NAME=VALUE@T`` -> a :class:`ParameterChange` at day T (the CLI's ``--change``)."""
    try:
        assignment, time = text.rsplit("@", 1)
        name, value = assignment.split("=")
        t, v = float(time), float(value)
    except ValueError:
        raise ParameterError(
            f"--change expects NAME=VALUE@T (e.g. mu=0.22@25), got {text!r}") from None
    return ParameterChange(time=t, values={name.strip(): v})


def protocol_from_options(loads: Sequence[str] = (), cuts: Sequence[str] = (),
                          halt_at: float | None = None, reheal: bool | None = None,
                          base: Protocol | None = None, changes: Sequence[str] = ()
                          ) -> Protocol:
    """The protocol of the CLI options, appended to ``base`` (a protocol file)."""
    steps: list[Step] = list(base.steps) if base else []
    steps += [parse_load(s) for s in loads]
    steps += [parse_cut(s, reheal) for s in cuts]
    steps += [parse_change(s) for s in changes]
    if halt_at is not None:
        steps.append(Halt(time=halt_at))
    return Protocol(tuple(steps))
