"""Parameters, options and named parameter sets.

>>> import morphowound as mw
>>> p = mw.parameters(mu=0.3)               # default set 'bowden2016' with mu = 0.3 MPa
>>> p = mw.parameters("bowden2016_equal_rates", shear_modulus=0.3)
"""

from __future__ import annotations

import contextlib
import os
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

import tomli_w

from .._io import atomic_write, read_text
from ..errors import ParameterError
from ._core import (
    OPTIONS,
    PARAMETERS,
    OptionInfo,
    ParameterInfo,
    Parameters,
    check_parameters,
    is_option,
    is_parameter,
    parameter_info,
    parameter_label,
    resolve_name,
    resolve_names,
)

__all__ = [
    "DEFAULT_SET",
    "OPTIONS",
    "PARAMETERS",
    "OptionInfo",
    "ParameterInfo",
    "Parameters",
    "available_parameter_sets",
    "check_parameters",
    "check_plausible",
    "describe_set",
    "is_option",
    "is_parameter",
    "load_parameters",
    "parameter_info",
    "parameter_label",
    "parameters",
    "parameters_toml",
    "parse_assignment",
    "resolve_name",
    "resolve_names",
    "save_parameters",
]

DEFAULT_SET = "bowden2016"


def available_parameter_sets() -> list[str]:
    """Names of the parameter sets shipped with the package."""
    files = resources.files(__package__).joinpath("sets")
    return sorted(p.name.removesuffix(".toml") for p in files.iterdir() if p.name.endswith(".toml"))


def load_parameters(source: str | os.PathLike[str] = DEFAULT_SET) -> Parameters:
    """Load a shipped parameter set by name, or a TOML file by path.

    The file has a ``[values]`` table (symbols or descriptive names) and an
    optional ``[options]`` table; missing entries take the defaults of the
    ``bowden2016`` set.
    """
    text: str
    name: str
    if not isinstance(source, (str, os.PathLike)) or not str(source).strip():
        raise ParameterError(f"parameter set = {source!r}: give a shipped set's name "
                             f"({', '.join(available_parameter_sets())}) or a TOML file")
    shipped = isinstance(source, str) and source in available_parameter_sets()
    if shipped:
        text = resources.files(__package__).joinpath("sets", f"{source}.toml").read_text()
        name = str(source)
    else:
        path = Path(source)
        if not path.is_file():
            raise ParameterError(
                f"parameter set {str(source)!r} is neither a file nor a shipped set; "
                f"shipped sets: {', '.join(available_parameter_sets())}"
            )
        text = read_text(path, f"parameter file {str(source)!r}")
        name = path.stem
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"cannot read parameter file {str(source)!r}: {exc}") from None
    except RecursionError:  # arrays nested thousands deep
        raise ParameterError(f"cannot read parameter file {str(source)!r}: nested too deeply"
                             ) from None
    try:
        return Parameters.from_dict(data, name=str(data.get("name", name)))
    except ParameterError as exc:
        if shipped:
            raise
        raise ParameterError(f"parameter file {str(source)!r}: {exc}") from None


def parameters(set_name: str | os.PathLike[str] = DEFAULT_SET, /, **overrides: Any) -> Parameters:
    """The parameter set ``set_name`` (default ``bowden2016``) with overrides.

    Overrides use paper symbols (``mu=0.3``) or descriptive names
    (``shear_modulus=0.3``) and options (``axial="free"``). An unknown name
    raises :class:`ParameterError` listing every valid name.
    """
    return load_parameters(set_name).with_values(**overrides)


def check_plausible(params: Parameters, *, strict: bool = False,
                    T_res: float | None = None, stacklevel: int = 2) -> list[str]:
    """Check ``params`` against the physical ranges the paper supports before a run
    (the ranges of ``PLAUSIBLE``; the residual tension T_res [MPa] too: ``T_res`` if given,
    else that of the reference state the parameters imply).

    Each value outside its range is a :class:`~morphowound.errors.PlausibilityWarning`
    (Python's ``warnings``) naming the parameter, the value, the range and the likely
    unit slip; the messages are returned (a run's ``Result.warnings`` holds them too).
    ``strict=True`` refuses instead: a ParameterError naming the first, and listing all.
    """
    import warnings

    from ..errors import PlausibilityWarning
    from ._plausible import plausibility

    if T_res is None and not isinstance(params.residual_stress, float):
        from ..reference_state import solve_reference_state

        try:
            T_res = solve_reference_state(params).T_res
        except ParameterError:
            T_res = None  # the run itself reports why it has no reference state
    found = plausibility(params, T_res)
    if strict and found:
        first = found[0]
        raise ParameterError(
            "; ".join(f.message for f in found) + " (refused by --strict / strict=True; "
            "without it the run goes ahead with a warning)",
            name=first.name, value=first.value, valid=f"{first.range}")
    for f in found:
        warnings.warn(PlausibilityWarning(f.message, f.name, f.value, f.range),
                      stacklevel=stacklevel)
    return [f.message for f in found]


def parameters_toml(params: Parameters, description: str = "") -> str:
    """``params`` as the text of a parameter file (the format of the shipped sets):
    ``name`` and ``description``, then a ``[values]`` table with every numeric parameter
    by its paper symbol (the unit and Table 1's physical range as a comment) and an
    ``[options]`` table with every model option. :func:`load_parameters` (and
    ``--params FILE``) reads it back to the same :class:`Parameters`: each number is
    written with the digits that read back to the same float."""
    if not isinstance(params, Parameters):
        raise ParameterError(f"params = {params!r} is not a Parameters (mw.parameters())")
    head = {"name": params.name,
            "description": description or f"written by morphowound from {params.name}"}
    lines = [tomli_w.dumps(head).rstrip("\n"), "", "[values]"]
    info = {p.symbol: p for p in PARAMETERS}
    for symbol, value in params.values().items():
        entry = tomli_w.dumps({symbol: float(value)}).strip()
        p = info[symbol]
        note = f"{p.unit}; {p.physical_range}" if p.physical_range else p.unit
        lines.append(f"{entry:<24} # {note}")
    lines += ["", "[options]"]
    for option, value in params.options().items():
        lines.append(tomli_w.dumps({option: value}).strip())
    return "\n".join(lines) + "\n"


def save_parameters(params: Parameters, path: str | os.PathLike[str]) -> None:
    """Write ``params`` to a TOML file (atomically, :func:`parameters_toml`) that
    :func:`load_parameters` reads back."""
    if not isinstance(params, Parameters):
        raise ParameterError(f"params = {params!r} is not a Parameters (mw.parameters())")
    if not str(path).strip():
        raise ParameterError("path is empty; give a .toml file")
    text = parameters_toml(params)

    def write(tmp: str) -> None:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)

    atomic_write(path, write)


def parse_assignment(text: str) -> tuple[str, Any]:
    """Parse ``NAME=VALUE`` as given to ``--set``; numbers become floats."""
    if "=" not in text:
        raise ParameterError(f"--set expects NAME=VALUE, got {text!r}")
    key, _, raw = text.partition("=")
    key = resolve_name(key.strip())
    raw = raw.strip()
    value: Any = raw
    with contextlib.suppress(ValueError):
        value = float(raw)
    return key, value


def describe_set(params: Parameters) -> str:
    """The set's name, or its base set and what differs, e.g. ``bowden2016, axial = free``."""
    name = params.name
    base_name = name.split("+overrides")[0]
    if name == base_name:
        return name
    try:
        base = load_parameters(base_name)
    except (ParameterError, OSError):
        return name
    new, old = params.to_dict(), base.to_dict()
    diffs = [f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}"
             for part in ("values", "options") for k, v in new[part].items()
             if old[part].get(k) != v]
    return ", ".join([base_name, *diffs])
