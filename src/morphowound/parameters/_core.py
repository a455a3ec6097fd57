"""The model's parameters and options: one frozen, validated object.

Every Table 1 parameter of Bowden et al. (2016) is a field named by its paper
symbol; each also has a descriptive name (``shear_modulus`` for ``mu``), a unit,
a valid range that is enforced and the physical range that the paper quotes.
The model options of docs/model.md §11 are validated choices on the same object.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

from ..errors import ParameterError

__all__ = [
    "OPTIONS",
    "PARAMETERS",
    "OptionInfo",
    "ParameterInfo",
    "Parameters",
    "is_option",
    "is_parameter",
    "parameter_info",
    "parameter_label",
    "resolve_name",
    "resolve_names",
]


@dataclass(frozen=True)
class ParameterInfo:
    """Metadata of one numeric parameter.

    ``low``/``high`` bound the values the code accepts (``*_open`` excludes the
    bound itself); ``physical_range`` is the paper's range, as text, for information.
    ``physical_low``/``physical_high`` are that range as numbers [same unit], ``None``
    where the paper gives no numeric bound (``k > 0`` has no upper bound; ``q =
    O(1e-3)`` and ``a_R > A`` give none). They are the default ranges of a sampled
    design (:mod:`morphowound.designs`), which needs both.
    """

    symbol: str
    name: str
    unit: str
    default: float
    description: str
    low: float = -math.inf
    high: float = math.inf
    low_open: bool = False
    high_open: bool = False
    physical_range: str = ""
    source: str = "Bowden2016, Table 1"
    physical_low: float | None = None
    physical_high: float | None = None

    def range_text(self) -> str:
        lo = "(" if self.low_open else "["
        hi = ")" if self.high_open or math.isinf(self.high) else "]"
        high = "inf" if math.isinf(self.high) else f"{self.high:g}"
        return f"{lo}{self.low:g}, {high}{hi}"

    def check(self, value: float) -> None:
        """Refuse a value outside the valid range (``err.name`` is the symbol)."""
        ok = self.low < value if self.low_open else self.low <= value
        ok = ok and (value < self.high if self.high_open else value <= self.high)
        if not ok:
            raise ParameterError(
                f"{self.symbol} ({self.name}) = {value!r} {self.unit} is outside its valid "
                f"range {self.range_text()} {self.unit}",
                name=self.symbol, value=value, valid=f"{self.range_text()} {self.unit}"
            )


@dataclass(frozen=True)
class OptionInfo:
    """Metadata of one model option (docs/model.md §11)."""

    name: str
    default: Any
    choices: tuple[str, ...]
    description: str
    allows_number: str = ""  # description of the numeric alternative, if any


# Table 1 of the paper, with m = n = 0.1 as adopted after Sec 3.4 (the default set).
PARAMETERS: tuple[ParameterInfo, ...] = (
    ParameterInfo("k", "radial_growth_rate", "MPa-1 day-1", 0.2,
                  "Radial growth sensitivity to stress (Eq 24a)", low=0.0,
                  # Table 1 "k > 0": a lower bound only
                  physical_range="k > 0", physical_low=0.0),
    ParameterInfo("m", "circumferential_growth_rate", "MPa-1 day-1", 0.1,
                  "Circumferential growth sensitivity to stress (Eq 24b)", low=0.0,
                  # Table 1 "m > 0": a lower bound only
                  physical_range="m > 0", source="Bowden2016, Table 1 and Sec 3.4",
                  physical_low=0.0),
    ParameterInfo("n", "axial_growth_rate", "MPa-1 day-1", 0.1,
                  "Axial growth sensitivity to stress (Eq 24c)", low=0.0,
                  # Table 1 "n > 0": a lower bound only
                  physical_range="n > 0", source="Bowden2016, Table 1 and Sec 3.4",
                  physical_low=0.0),
    ParameterInfo("f", "contraction_coefficient", "MPa mm-1", 0.2,
                  "Contraction coefficient: edge traction f*a*H(t) (Eq 27)", low=0.0,
                  # Table 1 "0 < f < 1.325" (Uhal et al 1998; Wrobel et al 2002)
                  physical_range="0 < f < 1.325", physical_low=0.0, physical_high=1.325),
    ParameterInfo("t_c", "contraction_onset", "day", 2.0,
                  "Time at which contraction starts (Eq 28)", low=0.0,
                  # Table 1 "2 - 5" days and Sec 1 (Monaco and Lawrence 2003)
                  physical_range="2-5", physical_low=2.0, physical_high=5.0),
    ParameterInfo("t_m", "contraction_maximum", "day", 14.0,
                  "Time at which contraction reaches its maximum (Eq 28)", low=0.0,
                  # Table 1 "5 - 14" days (Monaco and Lawrence 2003)
                  low_open=True, physical_range="5-14", physical_low=5.0, physical_high=14.0),
    ParameterInfo("q", "drag_coefficient", "MPa day mm-2", 0.002,
                  "Friction of the dermis on the subdermis (Eq 25)", low=0.0,
                  # Table 1 "q = O(1e-3)", an order of magnitude (Sec 2.9): no numeric range
                  physical_range="O(1e-3)"),
    ParameterInfo("mu", "shear_modulus", "MPa", 0.2,
                  "Shear modulus of the dermis (Eq 8)", low=0.0, low_open=True,
                  # Table 1 "0.02 < mu < 0.52" (Sec 2.5, Fig 4: residual stress 0.005-0.1
                  # MPa); the wider literature range 0.006-20 MPa (Sec 2.5) is not used
                  physical_range="0.02 < mu < 0.52 (literature 0.006-20)",
                  physical_low=0.02, physical_high=0.52),
    ParameterInfo("eta", "axial_load_coefficient", "N", 10.0,
                  "Epidermal spring constant of the axial load (Eq 29j)", low=0.0),
    # (eta: Table 1 gives no physical range)
    ParameterInfo("A", "initial_wound_radius", "mm", 4.0,
                  "Radius of the wound as cut, in the intact skin S1", low=0.0, low_open=True,
                  # Table 1 "A > 0": a lower bound only
                  physical_range="A > 0", physical_low=0.0),
    ParameterInfo("a_R", "recoiled_wound_radius", "mm", 4.4,
                  "Radius of the wound after recoil, S2 (must exceed A)", low=0.0, low_open=True,
                  # Table 1 "a_R > A": a relation, no numeric bound
                  physical_range="a_R > A"),
    ParameterInfo("B", "domain_radius", "mm", 20.0,
                  "Outer radius of the modelled annulus in S1 (must exceed a_R)", low=0.0,
                  # Table 1 "B > a_R": a relation, no numeric bound
                  low_open=True, physical_range="B > a_R"),
    ParameterInfo("L", "thickness", "mm", 0.1,
                  "Dermal thickness in vivo (S1)", low=0.0, low_open=True,
                  # Table 1 "L > 0": a lower bound only
                  physical_range="L > 0", physical_low=0.0),
    ParameterInfo("c2", "mooney_rivlin_c2", "MPa", 0.0,
                  "Second Mooney-Rivlin constant; c1 = mu/2 - c2 (used only with "
                  "material = mooney_rivlin)", low=0.0, source="morphowound extension"),
    # (c2: not in the paper, no physical range)
    # -- the constants of the other shipped laws (materials.py, growth.py): not in the
    # paper, no physical range; each acts only with the law that reads it
    ParameterInfo("gent_Jm", "gent_limit", "1", 10.0,
                  "Gent limit of I1 - 3 (used only with material = gent)", low=0.0,
                  low_open=True, source="morphowound extension (Gent 1996)"),
    ParameterInfo("fung_b", "fung_exponent", "1", 1.0,
                  "Fung exponential stiffening b (used only with material = fung)", low=0.0,
                  low_open=True, source="morphowound extension (Sec 4 of the paper)"),
    ParameterInfo("basal_r", "basal_radial_rate", "day-1", 0.0,
                  "Stress-independent radial growth rate (used only with growth = basal)",
                  source="morphowound extension (Sec 4 of the paper)"),
    ParameterInfo("basal_theta", "basal_circumferential_rate", "day-1", 0.0,
                  "Stress-independent circumferential growth rate (growth = basal)",
                  source="morphowound extension (Sec 4 of the paper)"),
    ParameterInfo("basal_z", "basal_axial_rate", "day-1", 0.0,
                  "Stress-independent axial growth rate (growth = basal)",
                  source="morphowound extension (Sec 4 of the paper)"),
    ParameterInfo("T_sat", "growth_saturation_stress", "MPa", 1.0,
                  "Stress at which the growth response saturates (growth = saturating)",
                  low=0.0, low_open=True, source="morphowound extension"),
    ParameterInfo("t_d", "contraction_decay", "day", 7.0,
                  "Duration of the linear decay of contraction after t_m (used only with "
                  "contraction = decay)", low=0.0, low_open=True,
                  source="morphowound extension"),
)

OPTIONS: tuple[OptionInfo, ...] = (
    OptionInfo("material", "neo_hookean", ("neo_hookean", "mooney_rivlin", "gent", "fung"),
               "Strain-energy function of the dermis (materials.MATERIALS)"),
    OptionInfo("growth", "mechanosensitive", ("mechanosensitive", "basal", "saturating"),
               "Growth law: Eq 24, Eq 24 with basal rates, or Eq 24 with a saturating "
               "stress response (growth.GROWTH_LAWS)"),
    OptionInfo("contraction", "switch", ("switch", "decay"),
               "Contraction switch H(t) of the edge traction f*a*H(t): Eq 28's linear rise "
               "from t_c to t_m, or that rise then a linear decay to 0 over t_d "
               "(contraction.CONTRACTION_LAWS)"),
    OptionInfo("growth_onset", "contraction", ("contraction",),
               "When growth starts: at contraction onset t_c, or a time in days",
               allows_number="a time in days >= 0"),
    OptionInfo("axial", "spring", ("spring", "spring_intact", "free"),
               "Axial load: eta*(1 - lambda) from S0 (Eq 29j), eta*(1 - lambda/lambda_1), or 0"),
    OptionInfo("start", "intact", ("intact", "recoiled"),
               "Initial state: intact skin S1 then recoil with drag, or the recoiled equilibrium"),
    OptionInfo("residual_stress", "computed", ("computed",),
               "Residual tension T_res: from the recoil (Eqs 16-20) or imposed in MPa",
               allows_number="an imposed T_res in MPa > 0"),
    OptionInfo("remodel", "paper", ("paper", "equilibrium"),
               "Remodelling after the edge halts: whole deformation fixed (Eqs 32-33), or "
               "edges fixed with the interior in equilibrium"),
    OptionInfo("steady_state_threshold", 2e-4, (),
               "Steady state of remodelling: every |d gamma/dt| below this [day-1]",
               allows_number="a rate in day-1 > 0"),
    OptionInfo("rewound", "remove", ("remove", "reheal"),
               "After a rewounding cut: contraction stays off, or restarts with H(t - t_cut)"),
)

_BY_SYMBOL = {p.symbol: p for p in PARAMETERS}
_BY_NAME = {p.name: p for p in PARAMETERS}
_OPTIONS = {o.name: o for o in OPTIONS}
_DEFAULTS = {p.symbol: p.default for p in PARAMETERS}


def _valid_names() -> str:
    syms = ", ".join(p.symbol for p in PARAMETERS)
    names = ", ".join(p.name for p in PARAMETERS)
    opts = ", ".join(o.name for o in OPTIONS)
    return f"symbols: {syms}; names: {names}; options: {opts}"


def resolve_name(name: str) -> str:
    """Return the field name (paper symbol or option name) for a symbol or a descriptive name.

    >>> resolve_name("shear_modulus"), resolve_name("mu"), resolve_name("axial")
    ('mu', 'mu', 'axial')

    Raises
    ------
    ParameterError
        If ``name`` is neither; the message lists every valid name (``err.name`` is
        ``name``, ``err.valid`` the valid names).
    """
    if name in _BY_SYMBOL or name in _OPTIONS:
        return name
    if name in _BY_NAME:
        return _BY_NAME[name].symbol
    hint = did_you_mean(str(name), [*_BY_SYMBOL, *_BY_NAME, *_OPTIONS])
    raise ParameterError(f"unknown parameter {name!r}{hint}; valid names are {_valid_names()}",
                         name=str(name), value=name, valid=_valid_names())


def did_you_mean(name: str, known: Sequence[str]) -> str:
    """``" (did you mean 'mu'?)"`` for the known names nearest to ``name`` (a misspelling
    or a letter's case away), or ``""`` when none is near."""
    import difflib

    by_lower = {k.lower(): k for k in known}
    close = [by_lower[c] for c in difflib.get_close_matches(name.lower(), list(by_lower),
                                                             n=3, cutoff=0.6)]
    if not close:
        return ""
    return f" (did you mean {' or '.join(repr(c) for c in close)}?)"


def resolve_names(names: Sequence[Any], where: str = "") -> tuple[str, ...]:
    """The field names (:func:`resolve_name`) of ``names``, in order; two names of one
    field (``mu`` and ``shear_modulus``, or ``mu`` twice) are refused. ``where`` starts
    the messages (``"free: "``)."""
    seen: dict[str, str] = {}
    out = []
    for raw in names:
        if not isinstance(raw, str):
            raise ParameterError(f"{where}parameter names must be strings, got {raw!r}",
                                 name=None, value=raw, valid="parameter names (strings)")
        symbol = resolve_name(raw)
        if symbol in seen:
            first = seen[symbol]
            both = f"{first!r} and {raw!r} both name" if first != raw else f"{raw!r} repeats"
            raise ParameterError(
                f"{where}{both} {parameter_label(symbol)}; give each parameter once",
                name=symbol, value=raw, valid="each parameter once")
        seen[symbol] = raw
        out.append(symbol)
    return tuple(out)


def is_parameter(name: str) -> bool:
    """Whether ``name`` is a numeric parameter (its symbol or its descriptive name)."""
    return name in _BY_SYMBOL or name in _BY_NAME


def is_option(name: str) -> bool:
    """Whether ``name`` is a model option (:data:`OPTIONS`)."""
    return name in _OPTIONS


def parameter_info(name: str) -> ParameterInfo:
    """The metadata (unit, default, valid and physical ranges, description, source) of
    the numeric parameter ``name`` (symbol or descriptive name).

    >>> parameter_info("shear_modulus").unit
    'MPa'

    Raises
    ------
    ParameterError
        An unknown name, or an option (options have :class:`OptionInfo`).
    """
    symbol = resolve_name(name)
    if symbol in _OPTIONS:
        raise ParameterError(f"{name} is a model option, not a numeric parameter",
                             name=symbol, value=name, valid="a numeric parameter")
    return _BY_SYMBOL[symbol]


def parameter_label(name: str) -> str:
    """``mu (shear_modulus)`` for a numeric parameter, the bare name for anything else."""
    info = _BY_SYMBOL.get(name) or _BY_NAME.get(name)
    return f"{info.symbol} ({info.name})" if info else name


def _as_float(symbol: str, value: Any, valid: str = "a finite number",
              name: str | None = None) -> float:
    """``value`` (a number or numeric text) as a finite float; ``symbol`` starts the
    message, ``name`` (default: its first word) is ``err.name``."""
    field_name = name or symbol.split()[0]
    if isinstance(value, bool):
        raise ParameterError(f"{symbol} must be a number in {valid}, got {value!r}",
                             name=field_name, value=value, valid=valid)
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{symbol} must be a number in {valid}, got {value!r}",
                             name=field_name, value=value, valid=valid) from None
    except OverflowError:  # an int beyond a float (10**400)
        digits = len(str(abs(int(value))))
        raise ParameterError(f"{symbol} = an integer of {digits} digits is not finite as a "
                             f"float; valid range {valid}", name=field_name, value=value,
                             valid=valid) from None
    if not math.isfinite(x):
        raise ParameterError(f"{symbol} = {value!r} is not finite; valid range {valid}",
                             name=field_name, value=value, valid=valid)
    return x


def _number_or_choice(info: OptionInfo, value: Any) -> str | float:
    valid = ", ".join(info.choices) + (f" or {info.allows_number}" if info.allows_number
                                        else "")
    if isinstance(value, str):
        if value in info.choices:
            return value
        try:
            value = float(value)
        except ValueError:
            raise ParameterError(
                f"option {info.name} = {value!r} is not valid; choose one of {valid}",
                name=info.name, value=value, valid=valid) from None
    if not info.allows_number:
        raise ParameterError(
            f"option {info.name} = {value!r} is not valid; choose one of {valid}",
            name=info.name, value=value, valid=valid)
    return _as_float(info.name, value)


@dataclass(frozen=True)
class Parameters:
    """All parameters [units as in Table 1 of the paper] and model options.

    Create with :func:`morphowound.parameters` (default set plus overrides) or
    :func:`morphowound.load_parameters`. The object is immutable; ``with_values``
    returns a modified copy. Fields are the paper's symbols; ``p["shear_modulus"]``
    reads a value by its descriptive name.
    """

    k: float = _DEFAULTS["k"]
    m: float = _DEFAULTS["m"]
    n: float = _DEFAULTS["n"]
    f: float = _DEFAULTS["f"]
    t_c: float = _DEFAULTS["t_c"]
    t_m: float = _DEFAULTS["t_m"]
    q: float = _DEFAULTS["q"]
    mu: float = _DEFAULTS["mu"]
    eta: float = _DEFAULTS["eta"]
    A: float = _DEFAULTS["A"]
    a_R: float = _DEFAULTS["a_R"]
    B: float = _DEFAULTS["B"]
    L: float = _DEFAULTS["L"]
    c2: float = _DEFAULTS["c2"]
    gent_Jm: float = _DEFAULTS["gent_Jm"]
    fung_b: float = _DEFAULTS["fung_b"]
    basal_r: float = _DEFAULTS["basal_r"]
    basal_theta: float = _DEFAULTS["basal_theta"]
    basal_z: float = _DEFAULTS["basal_z"]
    T_sat: float = _DEFAULTS["T_sat"]
    t_d: float = _DEFAULTS["t_d"]
    material: Literal["neo_hookean", "mooney_rivlin", "gent", "fung"] = "neo_hookean"
    growth: Literal["mechanosensitive", "basal", "saturating"] = "mechanosensitive"
    contraction: Literal["switch", "decay"] = "switch"
    growth_onset: str | float = "contraction"
    axial: Literal["spring", "spring_intact", "free"] = "spring"
    start: Literal["intact", "recoiled"] = "intact"
    residual_stress: str | float = "computed"
    remodel: Literal["paper", "equilibrium"] = "paper"
    steady_state_threshold: float = 2e-4
    rewound: Literal["remove", "reheal"] = "remove"
    name: str = field(default="custom", compare=False)

    def __post_init__(self) -> None:
        for info in PARAMETERS:
            value = getattr(self, info.symbol)
            if type(value) is float and math.isfinite(value):  # (no message text to build)
                x = value
            else:
                x = _as_float(f"{info.symbol} ({info.name})", value,
                              f"{info.range_text()} {info.unit}")
            info.check(x)
            object.__setattr__(self, info.symbol, x)
        for opt in OPTIONS:
            v = getattr(self, opt.name)
            if opt.name == "steady_state_threshold":
                v = _as_float(opt.name, v, "(0, inf) day-1")
                if v <= 0:
                    raise ParameterError(
                        f"steady_state_threshold = {v!r} day-1 must be > 0",
                        name=opt.name, value=v, valid="(0, inf) day-1")
            else:
                v = _number_or_choice(opt, v)
            object.__setattr__(self, opt.name, v)
        self._check_relations()

    def _check_relations(self) -> None:
        """Refuse values that are valid alone but not together; ``err.name`` is the one
        the message names first."""
        def refuse(name: str, value: Any, valid: str, message: str) -> None:
            raise ParameterError(message, name=name, value=value, valid=valid)

        if not self.a_R > self.A:
            refuse("a_R", self.a_R, f"a_R > A = {self.A!r} mm",
                   f"a_R (recoiled_wound_radius) = {self.a_R!r} mm must exceed "
                   f"A (initial_wound_radius) = {self.A!r} mm: valid range a_R > A")
        if not self.a_R < self.B:
            refuse("B", self.B, f"B > a_R = {self.a_R!r} mm",
                   f"B (domain_radius) = {self.B!r} mm must exceed a_R (recoiled_wound_radius) "
                   f"= {self.a_R!r} mm: valid range B > a_R")
        if not self.t_m > self.t_c:
            refuse("t_m", self.t_m, f"t_m > t_c = {self.t_c!r} day",
                   f"t_m (contraction_maximum) = {self.t_m!r} day must exceed t_c "
                   f"(contraction_onset) = {self.t_c!r} day: valid range t_m > t_c")
        if self.c2 > 0.5 * self.mu:
            refuse("c2", self.c2, f"[0, mu/2 = {0.5 * self.mu!r}] MPa",
                   f"c2 (mooney_rivlin_c2) = {self.c2!r} MPa must not exceed mu/2 = "
                   f"{0.5 * self.mu!r} MPa (c1 = mu/2 - c2 must be >= 0)")
        if isinstance(self.growth_onset, float) and self.growth_onset < 0:
            refuse("growth_onset", self.growth_onset, "contraction or a time in days >= 0",
                   f"option growth_onset = {self.growth_onset!r} day must be >= 0")
        if isinstance(self.residual_stress, float) and self.residual_stress <= 0:
            refuse("residual_stress", self.residual_stress,
                   "computed or an imposed T_res in MPa > 0",
                   f"option residual_stress = {self.residual_stress!r} MPa must be > 0")

    # -- access ---------------------------------------------------------------
    def __getitem__(self, name: str) -> Any:
        return getattr(self, resolve_name(name))

    def with_values(self, **overrides: Any) -> Parameters:
        """Return a copy with some values replaced (symbols or descriptive names)."""
        if not overrides:
            return self
        fields: dict[str, Any] = {}
        for key, value in overrides.items():
            field_name = resolve_name(key)
            if field_name in fields and fields[field_name] != value:
                raise ParameterError(
                    f"{key} and another name for {field_name} were both given, with different "
                    f"values ({fields[field_name]!r} and {value!r})"
                )
            fields[field_name] = value
        return dataclasses.replace(self, **fields, name=f"{self.name}+overrides")

    @property
    def growth_onset_time(self) -> float:
        """Time at which growth starts [day] (option ``growth_onset``)."""
        return self.t_c if self.growth_onset == "contraction" else float(self.growth_onset)

    def values(self) -> dict[str, float]:
        """Numeric parameters by symbol [Table 1 units]."""
        return {p.symbol: getattr(self, p.symbol) for p in PARAMETERS}

    def options(self) -> dict[str, Any]:
        """Model options by name."""
        return {o.name: getattr(self, o.name) for o in OPTIONS}

    def to_dict(self) -> dict[str, Any]:
        """Everything as plain Python values (for TOML/JSON/NetCDF attributes)."""
        return {"name": self.name, "values": self.values(), "options": self.options()}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, name: str | None = None) -> Parameters:
        """Build from ``{"values": {...}, "options": {...}}`` (unknown keys are refused)."""
        unknown = set(data) - {"name", "description", "source", "values", "options"}
        if unknown:
            raise ParameterError(
                f"unknown top-level keys {sorted(unknown)}; expected values, options, "
                "name, description, source"
            )
        if not isinstance(data.get("name", ""), str):
            raise ParameterError(f"name must be a string, got {data['name']!r}")
        fields: dict[str, Any] = {}
        given: dict[str, str] = {}
        numbers = {p.symbol for p in PARAMETERS}
        for table in ("values", "options"):
            part = data.get(table, {})
            if not isinstance(part, Mapping):
                raise ParameterError(
                    f"{table} must be a table of name = value entries ([{table}]), got "
                    f"{type(part).__name__} {part!r}")
            for key, value in part.items():
                field_name = resolve_name(str(key))
                if (field_name in numbers) != (table == "values"):
                    where = "[values]" if field_name in numbers else "[options]"
                    raise ParameterError(
                        f"{key!r} belongs in {where}, not in [{table}] (values are the "
                        "numbers of Table 1, options the model's choices)")
                if field_name in given:
                    raise ParameterError(
                        f"{field_name} is given twice, as {given[field_name]!r} and {key!r}; "
                        "give it once")
                given[field_name] = str(key)
                fields[field_name] = value
        return cls(**fields, name=name or str(data.get("name", "custom")))

    def __repr__(self) -> str:
        vals = ", ".join(f"{k}={v:g}" for k, v in self.values().items())
        opts = ", ".join(f"{k}={v!r}" for k, v in self.options().items())
        return f"Parameters<{self.name}>({vals}; {opts})"

    def table(self) -> str:
        """A readable table: symbol, name, value, unit, physical range."""
        rows = [f"{'symbol':<7}{'name':<30}{'value':>10}  {'unit':<14}physical range"]
        for p in PARAMETERS:
            rows.append(
                f"{p.symbol:<7}{p.name:<30}{getattr(self, p.symbol):>10g}  {p.unit:<14}"
                f"{p.physical_range}"
            )
        rows.append("")
        rows.extend(f"{o.name:<37}{getattr(self, o.name)!s}" for o in OPTIONS)
        return "\n".join(rows)


def check_parameters(params: Any) -> Parameters:
    """``params`` itself if it is a :class:`Parameters`; else a ParameterError that says
    how to get one (for a shipped set's name: ``mw.parameters(name)``)."""
    if not isinstance(params, Parameters):
        hint = (f" (for a shipped set: mw.parameters({params!r}))" if isinstance(params, str)
                else " (from mw.parameters())")
        raise ParameterError(f"params = {params!r} must be a Parameters object{hint}")
    return params
