"""Parameters: Table 1 defaults, shipped sets, overrides, validation, TOML round trip.

The expected values are typed in from the paper (Bowden et al. 2016, Table 1, with
m = n = 0.1 as adopted after Sec 3.4), not read from the package, so a wrong
default in the code or in a shipped file fails here.
"""

from __future__ import annotations

import dataclasses
import math
import re
import tomllib
from importlib import resources

import pytest

import morphowound as mw
from morphowound import ParameterError
from morphowound.parameters import (
    OPTIONS,
    PARAMETERS,
    Parameters,
    load_parameters,
    parameters,
    parse_assignment,
    resolve_name,
    save_parameters,
)

# Table 1 of the paper (m = n = 0.1 after Sec 3.4) [units of each parameter, see UNITS].
TABLE1 = {
    "k": 0.2,
    "m": 0.1,
    "n": 0.1,
    "f": 0.2,
    "t_c": 2.0,
    "t_m": 14.0,
    "q": 0.002,
    "mu": 0.2,
    "eta": 10.0,
    "A": 4.0,
    "a_R": 4.4,
    "B": 20.0,
    "L": 0.1,
}

# Units of Table 1 in the package's canonical system (mm, MPa, day, N), UDUNITS spelling.
UNITS = {
    "k": "MPa-1 day-1",
    "m": "MPa-1 day-1",
    "n": "MPa-1 day-1",
    "f": "MPa mm-1",
    "t_c": "day",
    "t_m": "day",
    "q": "MPa day mm-2",
    "mu": "MPa",
    "eta": "N",
    "A": "mm",
    "a_R": "mm",
    "B": "mm",
    "L": "mm",
}

BY_SYMBOL = {p.symbol: p for p in PARAMETERS}


def _shipped_toml(name: str) -> dict:
    """The raw TOML of a shipped set, read without going through the package's loader."""
    text = resources.files("morphowound.parameters").joinpath("sets", f"{name}.toml").read_text()
    return tomllib.loads(text)


def _valid_value(symbol: str) -> float:
    """A valid non-default value for one parameter (keeps every relation satisfied)."""
    default = BY_SYMBOL[symbol].default
    return 0.01 if default == 0.0 else default * 1.01


# -- defaults and shipped sets ------------------------------------------------


def test_defaults_equal_table1() -> None:
    p = parameters()
    assert p.values() == {**TABLE1, "c2": 0.0, "gent_Jm": 10.0, "fung_b": 1.0, "basal_r": 0.0,
                          "basal_theta": 0.0, "basal_z": 0.0, "T_sat": 1.0,
                          "t_d": 7.0}
    for symbol, value in TABLE1.items():
        # Exact: these are decimal literals typed in a file, no arithmetic involved.
        assert getattr(p, symbol) == value, symbol
    assert p.c2 == 0.0
    assert p.material == "neo_hookean"


def test_dataclass_defaults_equal_table1() -> None:
    p = Parameters()
    for symbol, value in TABLE1.items():
        assert getattr(p, symbol) == value, symbol


def test_default_set_is_bowden2016() -> None:
    assert parameters() == load_parameters("bowden2016") == Parameters()
    assert "bowden2016" in mw.available_parameter_sets()


def test_equal_rates_set() -> None:
    p = parameters("bowden2016_equal_rates")
    assert (p.k, p.m, p.n) == (0.2, 0.2, 0.2)
    # Everything else is Table 1.
    for symbol, value in TABLE1.items():
        if symbol not in {"k", "m", "n"}:
            assert getattr(p, symbol) == value, symbol
    assert p != parameters()


def test_available_sets() -> None:
    assert {"bowden2016", "bowden2016_equal_rates"} <= set(mw.available_parameter_sets())


def test_default_options() -> None:
    p = parameters()
    assert p.options() == {
        "material": "neo_hookean",
        "growth": "mechanosensitive",
        "contraction": "switch",
        "growth_onset": "contraction",
        "axial": "spring",
        "start": "intact",
        "residual_stress": "computed",
        "remodel": "paper",
        "steady_state_threshold": 2e-4,
        "rewound": "remove",
    }
    assert p.growth_onset_time == p.t_c


# -- overrides ----------------------------------------------------------------


def test_override_by_symbol_and_by_name_agree() -> None:
    assert parameters(mu=0.3) == parameters(shear_modulus=0.3)
    assert parameters(mu=0.3).mu == 0.3
    assert parameters(mu=0.3) != parameters()


@pytest.mark.parametrize("info", PARAMETERS, ids=lambda i: i.symbol)
def test_every_parameter_overridable_by_symbol_and_name(info) -> None:
    v = _valid_value(info.symbol)
    by_symbol = parameters(**{info.symbol: v})
    by_name = parameters(**{info.name: v})
    assert by_symbol == by_name
    assert getattr(by_name, info.symbol) == v
    assert by_name[info.name] == v
    assert resolve_name(info.name) == info.symbol
    assert resolve_name(info.symbol) == info.symbol


def test_override_of_a_named_set() -> None:
    p = parameters("bowden2016_equal_rates", shear_modulus=0.3)
    assert (p.mu, p.m) == (0.3, 0.2)


def test_with_values_returns_a_copy() -> None:
    p = parameters()
    q = p.with_values(mu=0.3)
    assert p.mu == 0.2
    assert q.mu == 0.3


def test_unknown_name_lists_valid_names() -> None:
    with pytest.raises(ParameterError) as exc:
        parameters(shear_modulos=0.3)
    msg = str(exc.value)
    assert "shear_modulos" in msg
    for info in PARAMETERS:
        assert info.symbol in msg
        assert info.name in msg
    for opt in OPTIONS:
        assert opt.name in msg


def test_unknown_name_via_resolve_name() -> None:
    with pytest.raises(ParameterError, match="valid names"):
        resolve_name("youngs_modulus")


# -- validation: every message names the parameter, its value and the valid range --


def _assert_message(exc: pytest.ExceptionInfo, *fragments: str) -> None:
    msg = str(exc.value)
    for frag in fragments:
        assert frag in msg, f"{frag!r} missing from message {msg!r}"


@pytest.mark.parametrize("a_R", [4.0, 3.9, 1.0])
def test_recoiled_radius_must_exceed_wound_radius(a_R: float) -> None:
    with pytest.raises(ParameterError) as exc:
        parameters(a_R=a_R)
    _assert_message(exc, "a_R", repr(a_R), "a_R > A")


@pytest.mark.parametrize("B", [4.4, 4.3])
def test_domain_must_exceed_recoiled_radius(B: float) -> None:
    with pytest.raises(ParameterError) as exc:
        parameters(B=B)
    _assert_message(exc, "B", repr(B), "B > a_R")


@pytest.mark.parametrize("mu", [0.0, -0.1])
def test_shear_modulus_must_be_positive(mu: float) -> None:
    with pytest.raises(ParameterError) as exc:
        parameters(mu=mu)
    _assert_message(exc, "mu", repr(mu), "(0, inf)")


@pytest.mark.parametrize("symbol", ["k", "m", "n", "f", "q", "eta", "c2", "t_c"])
def test_nonnegative_parameters_refuse_negative_values(symbol: str) -> None:
    with pytest.raises(ParameterError) as exc:
        parameters(**{symbol: -0.01})
    _assert_message(exc, symbol, "-0.01", "[0, inf)")


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf], ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize("info", PARAMETERS, ids=lambda i: i.symbol)
def test_non_finite_values_refused(info, bad: float) -> None:
    with pytest.raises(ParameterError) as exc:
        parameters(**{info.symbol: bad})
    _assert_message(exc, info.symbol, repr(bad))


def test_conflicting_synonyms_are_refused() -> None:
    with pytest.raises(ParameterError, match="shear_modulus"):
        parameters(mu=0.3, shear_modulus=0.4)
    assert parameters(mu=0.3, shear_modulus=0.3).mu == 0.3


def test_non_finite_message_states_valid_range() -> None:
    missing = []
    for info in PARAMETERS:
        with pytest.raises(ParameterError) as exc:
            parameters(**{info.symbol: math.nan})
        if info.range_text() not in str(exc.value):
            missing.append(info.symbol)
    assert not missing, f"no valid range in the NaN message of {missing}"


@pytest.mark.parametrize("option", ["growth_onset", "residual_stress", "steady_state_threshold"])
@pytest.mark.parametrize("bad", [math.nan, math.inf], ids=["nan", "inf"])
def test_non_finite_numeric_options_refused(option: str, bad: float) -> None:
    with pytest.raises(ParameterError) as exc:
        parameters(**{option: bad})
    _assert_message(exc, option, repr(bad))


@pytest.mark.parametrize("t_c, t_m", [(2.0, 2.0), (15.0, 14.0), (3.0, 2.5)])
def test_contraction_maximum_after_onset(t_c: float, t_m: float) -> None:
    with pytest.raises(ParameterError) as exc:
        parameters(t_c=t_c, t_m=t_m)
    _assert_message(exc, "t_m", repr(t_m), repr(t_c), "t_m > t_c")


def test_t_m_zero_refused() -> None:
    with pytest.raises(ParameterError) as exc:
        parameters(t_c=0.0, t_m=0.0)
    _assert_message(exc, "t_m", "0.0")


@pytest.mark.parametrize("c2", [0.1000001, 0.2, 1.0])
def test_mooney_rivlin_c2_at_most_half_mu(c2: float) -> None:
    with pytest.raises(ParameterError) as exc:
        parameters(c2=c2, material="mooney_rivlin")
    _assert_message(exc, "c2", repr(c2), "mu/2")


def test_mooney_rivlin_c2_at_half_mu_accepted() -> None:
    # c1 = 0 is a valid (degenerate) law; the bound is inclusive.
    assert parameters(c2=0.1, material="mooney_rivlin").c2 == 0.1


@pytest.mark.parametrize(
    "option, bad",
    [
        ("material", "neohookean"),
        ("axial", "springs"),
        ("start", "cut"),
        ("remodel", "none"),
        ("rewound", "keep"),
        ("growth_onset", "soon"),
        ("residual_stress", "paper"),
    ],
)
def test_bad_option_strings_refused(option: str, bad: str) -> None:
    info = {o.name: o for o in OPTIONS}[option]
    with pytest.raises(ParameterError) as exc:
        parameters(**{option: bad})
    _assert_message(exc, option, repr(bad), *info.choices)


@pytest.mark.parametrize("option", ["material", "axial", "start", "remodel", "rewound"])
def test_string_options_refuse_numbers(option: str) -> None:
    with pytest.raises(ParameterError) as exc:
        parameters(**{option: 1.0})
    _assert_message(exc, option)


@pytest.mark.parametrize("onset", [-1.0, -1e-9, "-2"])
def test_negative_growth_onset_refused(onset) -> None:
    with pytest.raises(ParameterError) as exc:
        parameters(growth_onset=onset)
    _assert_message(exc, "growth_onset", repr(float(onset)), ">= 0")


def test_numeric_growth_onset_accepted() -> None:
    p = parameters(growth_onset=1.0)
    assert p.growth_onset_time == 1.0
    assert parameters(growth_onset="0").growth_onset_time == 0.0


@pytest.mark.parametrize("value", [0.0, -0.0376])
def test_imposed_residual_stress_must_be_positive(value: float) -> None:
    with pytest.raises(ParameterError) as exc:
        parameters(residual_stress=value)
    _assert_message(exc, "residual_stress", repr(value), "> 0")


@pytest.mark.parametrize("value", [0.0, -1e-4])
def test_steady_state_threshold_must_be_positive(value: float) -> None:
    with pytest.raises(ParameterError) as exc:
        parameters(steady_state_threshold=value)
    _assert_message(exc, "steady_state_threshold", repr(value), "> 0")


@pytest.mark.parametrize("value", ["abc", True, None, [0.2]])
def test_non_numbers_refused(value) -> None:
    with pytest.raises(ParameterError) as exc:
        parameters(mu=value)
    _assert_message(exc, "mu", repr(value))


def test_parameter_error_is_a_value_error() -> None:
    # Callers that catch ValueError (the Python convention for bad input) still work.
    with pytest.raises(ValueError):
        parameters(mu=-1.0)


# -- files and assignments ----------------------------------------------------


@pytest.mark.parametrize(
    "overrides",
    [
        {},
        {"mu": 0.3, "k": 0.8, "f": 0.3},
        {
            "material": "mooney_rivlin",
            "c2": 0.05,
            "axial": "free",
            "growth_onset": 1.0,
            "residual_stress": 0.0376,
            "start": "recoiled",
            "remodel": "equilibrium",
            "steady_state_threshold": 1e-5,
            "rewound": "reheal",
        },
    ],
    ids=["defaults", "values", "options"],
)
def test_toml_round_trip(tmp_path, overrides) -> None:
    p = parameters(**overrides)
    path = tmp_path / "params.toml"
    save_parameters(p, path)
    back = load_parameters(path)
    assert back == p
    assert back.name == p.name
    # Floats survive exactly (TOML writes repr-round-trippable floats).
    assert back.values() == p.values()
    # Nothing but the target file is left behind (the write is atomic via a temp file).
    assert [f.name for f in tmp_path.iterdir()] == ["params.toml"]


def test_load_from_file_with_descriptive_names(tmp_path) -> None:
    path = tmp_path / "custom.toml"
    path.write_text('[values]\nshear_modulus = 0.3\nk = 0.5\n[options]\naxial = "free"\n')
    p = load_parameters(path)
    assert p == parameters(mu=0.3, k=0.5, axial="free")
    assert p.name == "custom"


def test_load_refuses_unknown_keys(tmp_path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text("[values]\nshear_modulos = 0.3\n")
    with pytest.raises(ParameterError, match="shear_modulos"):
        load_parameters(path)


def test_load_refuses_missing_set() -> None:
    with pytest.raises(ParameterError) as exc:
        load_parameters("bowden2017")
    _assert_message(exc, "bowden2017", "bowden2016", "bowden2016_equal_rates")


def test_load_refuses_broken_toml(tmp_path) -> None:
    path = tmp_path / "broken.toml"
    path.write_text("[values\nmu = \n")
    with pytest.raises(ParameterError, match="cannot read"):
        load_parameters(path)


@pytest.mark.parametrize("text", ["mu=0.3", "shear_modulus=0.3", " mu = 0.3 "])
def test_parse_assignment_number(text: str) -> None:
    assert parse_assignment(text) == ("mu", 0.3)


def test_parse_assignment_option() -> None:
    assert parse_assignment("axial=free") == ("axial", "free")
    key, value = parse_assignment("growth_onset=1")
    assert (key, value) == ("growth_onset", 1.0)
    assert parameters(**{key: value}).growth_onset_time == 1.0


@pytest.mark.parametrize("text", ["mu", "shear_modulos=0.3", "=0.3"])
def test_parse_assignment_refuses(text: str) -> None:
    with pytest.raises(ParameterError):
        parse_assignment(text)


# -- immutability and metadata ------------------------------------------------


def test_parameters_are_immutable() -> None:
    p = parameters()
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.mu = 0.3  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.axial = "free"  # type: ignore[misc]
    assert p.mu == 0.2


def test_metadata_is_immutable() -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        PARAMETERS[0].default = 1.0  # type: ignore[misc]


def test_parameters_hashable_and_equal_by_value() -> None:
    # Frozen value objects can key caches (e.g. one reference state per parameter set).
    assert hash(parameters(mu=0.3)) == hash(parameters(shear_modulus=0.3))


_UNIT_TOKEN = re.compile(r"^(mm|MPa|day|N|1)(-?[0-9]+)?$")


@pytest.mark.parametrize("info", PARAMETERS, ids=lambda i: i.symbol)
def test_parameter_info_units_and_defaults(info) -> None:
    # A UDUNITS-style unit string built from the canonical units mm, MPa, day, N.
    assert info.unit, info.symbol
    assert all(_UNIT_TOKEN.match(tok) for tok in info.unit.split()), info.unit
    if info.symbol in UNITS:
        assert info.unit == UNITS[info.symbol]
    # Metadata default == dataclass default.
    assert Parameters.__dataclass_fields__[info.symbol].default == info.default
    # Metadata default == the value in the shipped bowden2016 file. Every Table 1
    # parameter must be in the file; only package extensions (not from the paper)
    # may be absent, and then the loaded set uses the default.
    values = _shipped_toml("bowden2016")["values"]
    if info.symbol in values:
        assert values[info.symbol] == info.default
    else:
        assert info.symbol not in TABLE1
        assert not info.source.startswith("Bowden2016")
    assert info.description
    assert info.default == getattr(parameters(), info.symbol)


def test_metadata_covers_exactly_the_dataclass_fields() -> None:
    numeric = {p.symbol for p in PARAMETERS}
    opts = {o.name for o in OPTIONS}
    fields = {f.name for f in dataclasses.fields(Parameters)} - {"name"}
    assert numeric | opts == fields
    assert numeric.isdisjoint(opts)
    assert set(TABLE1) <= numeric


@pytest.mark.parametrize("opt", OPTIONS, ids=lambda o: o.name)
def test_option_defaults_match_dataclass_and_file(opt) -> None:
    assert Parameters.__dataclass_fields__[opt.name].default == opt.default
    options = _shipped_toml("bowden2016").get("options", {})
    if opt.name in options:
        assert options[opt.name] == opt.default


def test_shipped_files_only_use_known_names() -> None:
    for name in mw.available_parameter_sets():
        data = _shipped_toml(name)
        for key in {**data.get("values", {}), **data.get("options", {})}:
            resolve_name(key)  # raises on an unknown key
        assert data.get("source", "").startswith("Bowden2016")


# Physical ranges of Table 1 as numbers (low, high); None where the paper gives no bound
# ("k > 0" has no upper bound, "q = O(1e-3)" and "a_R > A" are not numeric ranges).
PHYSICAL = {
    "k": (0.0, None),
    "m": (0.0, None),
    "n": (0.0, None),
    "f": (0.0, 1.325),
    "t_c": (2.0, 5.0),
    "t_m": (5.0, 14.0),
    "q": (None, None),
    "mu": (0.02, 0.52),
    "eta": (None, None),
    "A": (0.0, None),
    "a_R": (None, None),
    "B": (None, None),
    "L": (0.0, None),
    "c2": (None, None),
    # the other shipped laws' constants: not in the paper, no physical range
    "gent_Jm": (None, None),
    "fung_b": (None, None),
    "basal_r": (None, None),
    "basal_theta": (None, None),
    "basal_z": (None, None),
    "T_sat": (None, None),
    "t_d": (None, None),
}


@pytest.mark.parametrize("info", PARAMETERS, ids=lambda i: i.symbol)
def test_numeric_physical_ranges_are_table1(info) -> None:
    assert (info.physical_low, info.physical_high) == PHYSICAL[info.symbol]
    lo, hi = info.physical_low, info.physical_high
    if lo is not None and hi is not None:
        assert lo < hi
        info.check(lo)  # both ends are values the code accepts
        info.check(hi)
        assert lo <= info.default <= hi  # the default lies in the paper's range
    if lo is not None or hi is not None:
        assert info.physical_range  # a numeric range comes with the paper's text
