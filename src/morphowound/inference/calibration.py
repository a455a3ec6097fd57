r"""Calibration: fit free parameters to measured wound radii or areas.

:func:`fit` estimates some parameters (``free``) of the model from data: the wound
radius :math:`a(t)` [mm] or the wound area :math:`\pi a(t)^2` [mm²] measured on some
days, for one wound or several. It minimises the weighted sum of squares

.. math:: \mathrm{cost}(\theta) = \tfrac12 \sum_i \big((y_i^{model}(\theta) - y_i)/s_i\big)^2

with :func:`scipy.optimize.least_squares` (trust-region reflective, bounds) from several
starts, and gives

* the estimates (the best start),
* profile-likelihood confidence intervals: for each free parameter, the profile of
  :math:`D = -2 \ln(L/L_{max})` over the parameter, the other free parameters
  re-optimised at every point; the interval is where :math:`D` stays below the
  :math:`\chi^2_1` quantile at ``level``. An end that the profile does not reach within
  the parameter's bounds is ``None``: the data do not bound the parameter on that side,
  it is *not identifiable* there;
* the covariance and correlation matrices of the linearised problem at the estimate;
* the residuals.

The data (:class:`WoundData`, read by :func:`read_wound_data` or
:func:`wound_data_from_table`) are rows of (wound, day, observable, value, sd). Every
wound has the same parameters; each may have its own protocol (e.g. some rewounded by a
:class:`~morphowound.protocols.Cut`): wounds that share a protocol share one run. A
row's observable is one of :data:`OBSERVABLES`; a later observable (the recoil after a
rewounding cut, say) is one more entry there, its rows naming it in an ``observable``
column and its wound's protocol holding the cut. See docs/calibration.md.
"""

from __future__ import annotations

import math
import numbers
import os
import threading
import time as _time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import numpy as np
import numpy.typing as npt

from .._io import read_csv_rows
from ..batch import Sample, run_batch
from ..designs import Design, free_parameters, resolve_ranges
from ..errors import ParameterError
from ..parameters import (
    Parameters,
    load_parameters,
    parameter_info,
    parameter_label,
    resolve_names,
)
from ..protocols import Protocol, compile_protocol
from ..validation import (
    MAX_UNTIL,
    check_executor,
    check_integer,
    check_number,
    check_positive,
    check_threads,
)

__all__ = [
    "CAP_FACTOR",
    "MAX_PROFILE_POINTS",
    "MAX_STARTS",
    "OBSERVABLES",
    "REJECT_P",
    "FitResult",
    "ForwardModel",
    "Observable",
    "Profile",
    "WoundData",
    "fit",
    "fit_bounds",
    "parse_bounds",
    "read_wound_data",
    "wound_data_from_table",
]

if TYPE_CHECKING:
    import xarray as xr

Array = npt.NDArray[np.float64]
T = TypeVar("T")
R = TypeVar("R")

#: Where a parameter's range has no upper end (k, m, n > 0 in Table 1), the search is
#: capped at this multiple of its base value (give ``bounds`` to search elsewhere).
CAP_FACTOR = 10.0
#: Relative finite-difference step of the Jacobian (see :func:`fit`, ``diff_step``).
DIFF_STEP = 1e-3
#: ftol, xtol and gtol of the re-optimisations along a profile: D to about 1e-3 (the
#: intervals need D to ~0.01 near the threshold 3.84).
PROFILE_TOL = 1e-4
#: Optimiser starts at most: each start is a least-squares fit (tens to hundreds of runs),
#: so 1000 starts are 10**4-10**5 runs; a multistart search gains little beyond a few
#: dozen. Refused beyond it before any run.
MAX_STARTS = 1000
#: Profile points per direction at most (each is a re-optimisation).
MAX_PROFILE_POINTS = 1000
#: A row whose run failed gets the residual PENALTY * (max |y| + 1) / s (in sd units).
PENALTY = 10.0
#: A fit whose goodness-of-fit p-value (chi-square of the weighted residuals on n - p
#: degrees of freedom, the sd known) is below this has the status ``poor_fit``: the
#: model is rejected by the data. A strict threshold: a correctly specified model is
#: flagged in one fit in a thousand, while a misfit such as a rewounding curve fitted with
#: the wrong growth rate (chi2 ~ 20 times its degrees of freedom) has p far below it.
REJECT_P = 1e-3
#: The failed runs a fit keeps (parameters and reason) for its report.
MAX_FAILURES_KEPT = 50
#: The id of the one wound of a data set without a ``wound`` column.
DEFAULT_WOUND = "1"
_COLUMNS = ("day", "radius", "area", "sd", "wound", "observable", "value")
#: The units a column header may name in brackets (``radius [mm]``), by column; the sd and
#: value columns take the unit of their observable, the others none.
_HEADER_UNITS: dict[str, tuple[str, ...]] = {
    "day": ("day", "days", "d"), "radius": ("mm",), "area": ("mm2", "mm^2", "mm²"),
    "sd": ("mm", "mm2", "mm^2", "mm²"), "value": ("mm", "mm2", "mm^2", "mm²"),
    "wound": (), "observable": ()}
#: Units of other scales a header may name, with the factor to our unit (for the message).
_OTHER_UNITS = {"cm": ("mm", 10.0), "m": ("mm", 1000.0), "um": ("mm", 1e-3),
                "µm": ("mm", 1e-3), "cm2": ("mm2", 100.0), "cm^2": ("mm2", 100.0),
                "h": ("day", 1.0 / 24.0), "hour": ("day", 1.0 / 24.0),
                "hours": ("day", 1.0 / 24.0), "week": ("day", 7.0), "weeks": ("day", 7.0)}


def _header_label(raw: str, col_at: str) -> str:
    """A header cell's column name, lower case, without a unit in brackets or parentheses
    (``radius [mm]`` -> ``radius``); a unit that is not the column's own is refused,
    saying what the column is read in and how to convert."""
    import re

    m = re.fullmatch(r"\s*([^\[\(]*?)\s*[\[\(]\s*([^\]\)]*?)\s*[\]\)]\s*", raw)
    if m is None:
        return raw.strip().lower()
    name, unit = m.group(1).lower(), m.group(2)
    allowed = _HEADER_UNITS.get(name)
    if allowed is None:  # an unknown column: the caller names it
        return name
    if unit.lower() in allowed or unit in allowed:
        return name
    if not allowed:
        raise ParameterError(f"{col_at}: column {raw!r}: {name} has no unit; write {name!r}")
    ours = allowed[0]
    other = _OTHER_UNITS.get(unit.lower())
    how = (f"; convert the values to {ours} (1 {unit} = {other[1]:g} {ours}) and write "
           f"'{name} [{ours}]'" if other is not None and other[0] in allowed
           else f"; write the values in {ours} and the header as '{name} [{ours}]'")
    raise ParameterError(f"{col_at}: column {raw!r} is in {unit!r}, but {name} is read in "
                         f"{' or '.join(allowed[:2])}{how}")
_SERIES = "wound_radius"


# -- observables -------------------------------------------------------------------------
def _identity(a: Array) -> Array:
    return a


def _area(a: Array) -> Array:
    return np.pi * a**2


@dataclass(frozen=True)
class Observable:
    """What a data row measures, as a function of the run's wound radius a(t) [mm]."""

    name: str
    unit: str
    label: str
    transform: Callable[[Array], Array] = _identity

    def predict(self, radius: Array) -> Array:
        """The model's value of this observable from the wound radius [mm]."""
        return self.transform(np.asarray(radius, dtype=float))


#: The observables a data row may name: ``radius`` a [mm] and ``area`` pi a^2 [mm2].
OBSERVABLES: dict[str, Observable] = {
    "radius": Observable("radius", "mm", "wound radius $a$ [mm]"),
    "area": Observable("area", "mm2", r"wound area $\pi a^2$ [mm$^2$]", _area),
}


# -- data --------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class WoundData:
    """Measurements: one row per (wound, day, observable) with its value and sd.

    ``day`` [day] counts from the wounding (the cut, t = 0 of the model); ``value`` is in
    the unit of the row's observable (``radius`` mm, ``area`` mm2); ``sd`` is its
    standard deviation in the same unit, NaN where none was given; ``where`` locates
    each row in its source (``line 5``, ``row 3``) for messages; ``source`` names it.
    """

    day: Array
    value: Array
    sd: Array
    observable: tuple[str, ...]
    wound: tuple[str, ...]
    where: tuple[str, ...]
    source: str = "data"

    def __post_init__(self) -> None:
        n = len(self.day)
        for name in ("value", "sd", "observable", "wound", "where"):
            if len(getattr(self, name)) != n:
                raise ParameterError(f"WoundData: {name} has {len(getattr(self, name))} "
                                     f"entries for {n} days")
        for name in ("day", "value", "sd"):
            arr = np.array(getattr(self, name), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        for name in ("observable", "wound", "where"):
            object.__setattr__(self, name, tuple(str(x) for x in getattr(self, name)))

    def __len__(self) -> int:
        return int(self.day.size)

    @property
    def wounds(self) -> tuple[str, ...]:
        """The wound ids in the order of their first row."""
        return tuple(dict.fromkeys(self.wound))

    @property
    def observables(self) -> tuple[str, ...]:
        """The observables in the order of their first row."""
        return tuple(dict.fromkeys(self.observable))

    @property
    def has_sd(self) -> bool:
        """Whether every row has its own sd."""
        return bool(np.all(np.isfinite(self.sd)))

    def span(self) -> str:
        """Where the rows are, e.g. ``lines 2-26``."""
        if not self.where:
            return "no rows"
        first, last = self.where[0], self.where[-1]
        if first == last:
            return first
        kind = first.split(" ")[0]
        return f"{kind}s {first.split(' ')[-1]}-{last.split(' ')[-1]}"


def _number(cell: Any, at: str) -> float:
    if cell is None or (isinstance(cell, str) and not cell.strip()):
        raise ParameterError(f"{at}: empty cell; every row needs a value here")
    if isinstance(cell, bool | np.bool_):
        raise ParameterError(f"{at}: {cell!r} is not a number")
    if isinstance(cell, str):
        try:
            x = float(cell)
        except ValueError:
            import re

            comma = re.fullmatch(r"\s*[+-]?\d*,\d+\s*", cell) is not None
            why = (f" (a decimal comma? write {cell.strip().replace(',', '.')!r})" if comma
                   else "")
            raise ParameterError(f"{at}: {cell.strip()!r} is not a number{why}") from None
    elif isinstance(cell, numbers.Real):
        x = float(cell)
    else:
        raise ParameterError(f"{at}: {cell!r} is not a number")
    if not math.isfinite(x):
        raise ParameterError(f"{at}: {cell!r} is not a finite number")
    return x


def _text(cell: Any) -> str:
    if isinstance(cell, float) and cell.is_integer():
        return str(int(cell))
    return "" if cell is None else str(cell).strip()


def _build(source: str, header: Sequence[Any], head: str,
           rows: Sequence[tuple[str, Sequence[Any]]], observable: str | None,
           numbered: bool) -> WoundData:
    """Validate a header and rows (CSV lines or table rows) into :class:`WoundData`."""
    if observable is not None and observable not in OBSERVABLES:
        raise ParameterError(f"observable = {observable!r}; choose one of "
                             f"{', '.join(OBSERVABLES)}")
    cols: dict[str, int] = {}
    labels = [str(h).strip() for h in header]
    for j, raw in enumerate(labels):
        col_at = (f"{source}, {head}, column {j + 1}" if numbered
                  else f"{source}, column {raw!r}")
        name = _header_label(raw, col_at)
        if not name:
            raise ParameterError(f"{col_at}: empty column name in the header")
        if name not in _COLUMNS:
            from ..parameters._core import did_you_mean

            raise ParameterError(
                f"{col_at}: unknown column {raw!r}{did_you_mean(name, _COLUMNS)}; the columns "
                "are day [day], radius [mm] or area [mm2], optional sd, optional wound (or "
                "observable and value); a unit may follow in brackets, e.g. 'radius [mm]'")
        if name in cols:
            raise ParameterError(f"{col_at}: column {raw!r} repeats column {cols[name] + 1}")
        cols[name] = j
    has = ", ".join(labels) or "no columns"

    def missing(what: str) -> ParameterError:
        return ParameterError(f"{source}, {head}: missing column {what} (the header has {has})")

    if "day" not in cols:
        raise missing("'day' [day]")
    long = "observable" in cols or "value" in cols
    kind: str | None
    if long:
        for need in ("observable", "value"):
            if need not in cols:
                raise missing(f"{need!r} (an observable column needs a value column, and "
                              "the other way round)")
        for clash in ("radius", "area"):
            if clash in cols:
                raise ParameterError(
                    f"{source}, {head}, column {cols[clash] + 1}: a {clash!r} column does "
                    "not go with observable and value columns; give one format")
        kind, value_col = None, cols["value"]
    else:
        present = [c for c in ("radius", "area") if c in cols]
        if observable is None:
            if not present:
                raise missing("'radius' [mm] or 'area' [mm2]")
            if len(present) == 2:
                raise ParameterError(
                    f"{source}, {head}: both a radius and an area column; choose one with "
                    "observable = 'radius' or 'area' (--observable)")
            kind = present[0]
        else:
            if observable not in cols:
                raise missing(f"{observable!r} (observable = {observable!r})")
            kind = observable
        value_col = cols[kind]
    day, value, sd, obs, wound, where = [], [], [], [], [], []
    for loc, cells in rows:
        if len(cells) != len(labels):
            raise ParameterError(
                f"{source}, {loc}: {len(cells)} cells, the header has {len(labels)}")

        def at(j: int, loc: str = loc) -> str:
            return (f"{source}, {loc}, column {j + 1} ({labels[j]})" if numbered
                    else f"{source}, {loc}, column {labels[j]!r}")

        if kind is None:
            o = _text(cells[cols["observable"]]).lower()
            if o not in OBSERVABLES:
                raise ParameterError(f"{at(cols['observable'])}: observable {o!r} is not "
                                     f"one of {', '.join(OBSERVABLES)}")
            if observable is not None and o != observable:
                continue
        else:
            o = kind
        d = _number(cells[cols["day"]], at(cols["day"]))
        if d < 0:
            raise ParameterError(f"{at(cols['day'])}: day = {d:g} is negative; days count "
                                 "from the wounding (day 0)")
        v = _number(cells[value_col], at(value_col))
        if v < 0:
            raise ParameterError(f"{at(value_col)}: {o} = {v:g} {OBSERVABLES[o].unit} is "
                                 "negative")
        s = math.nan
        if "sd" in cols:
            s = _number(cells[cols["sd"]], at(cols["sd"]))
            if not s > 0:
                raise ParameterError(f"{at(cols['sd'])}: sd = {s:g} must be > 0")
        w = DEFAULT_WOUND
        if "wound" in cols:
            w = _text(cells[cols["wound"]])
            if not w:
                raise ParameterError(f"{at(cols['wound'])}: empty wound id")
        day.append(d)
        value.append(v)
        sd.append(s)
        obs.append(o)
        wound.append(w)
        where.append(loc)
    if not day:
        extra = f" of observable {observable!r}" if observable is not None else ""
        raise ParameterError(f"{source} has no data rows{extra}")
    return WoundData(np.array(day), np.array(value), np.array(sd), tuple(obs), tuple(wound),
                     tuple(where), source)


def read_wound_data(path: str | os.PathLike[str], *, observable: str | None = None
                    ) -> WoundData:
    """Read measurements from a CSV file.

    The header names the columns (any order, case-insensitive): ``day`` [day since the
    wounding], one of ``radius`` [mm] or ``area`` [mm2], optional ``sd`` (of the value,
    same unit, > 0) and optional ``wound`` (an id: several wounds in one file). Instead
    of a radius or area column, ``observable`` and ``value`` columns give each row's
    observable (``radius`` or ``area``). A header may give a column's unit in brackets or
    parentheses, ``radius [mm]``, ``day (day)``; it must be the column's own unit (a
    radius in cm is refused, with the factor to mm). The columns may be separated by
    commas, semicolons or tabs (whichever the header holds); other separators are
    refused with the reason. Blank lines and lines starting with ``#`` are skipped.
    ``observable`` chooses the column when both radius and area are present (and keeps
    only its rows of a file with an observable column).

    Raises
    ------
    ParameterError
        Naming the file, line and column: a missing or unknown column (with the nearest
        known name: ``raduis``, did you mean ``radius``), a unit that is not the column's,
        columns separated by spaces, an empty or non-numeric cell (a decimal comma named),
        a negative day, radius or area, an sd <= 0, no data rows.
    """
    where = f"data file {str(Path(path))!r}"
    header, head, rows = read_csv_rows(path, where, delimiters="auto")
    if header is None:
        raise ParameterError(f"{where} is empty: expected a header (day, radius or area, ...)")
    return _build(where, header, head, rows, observable, numbered=True)


def wound_data_from_table(table: Any, *, observable: str | None = None,
                          source: str = "data table") -> WoundData:
    """Measurements from a table: a pandas DataFrame, an xarray Dataset (1-D variables
    along one dimension) or a mapping ``{column: sequence}``; the columns as for
    :func:`read_wound_data`. Messages name the row (1-based) and the column."""
    if isinstance(table, WoundData):
        return table
    columns: dict[str, Any] = {}
    if hasattr(table, "data_vars"):  # xarray.Dataset: variables and the known coordinates
        for name in [*table.data_vars, *table.coords]:
            if name in table.coords and str(name).lower() not in _COLUMNS:
                continue  # an index coordinate
            columns[str(name)] = np.asarray(table[name].values, dtype=object)
    elif hasattr(table, "columns") and hasattr(table, "index"):  # a pandas DataFrame
        index_name = getattr(table.index, "name", None)
        if index_name is not None and str(index_name).lower() in _COLUMNS:
            columns[str(index_name)] = np.asarray(table.index, dtype=object)
        for name in table.columns:
            columns[str(name)] = np.asarray(table[name].to_numpy(), dtype=object)
    elif isinstance(table, Mapping):
        for name, col in table.items():
            if isinstance(col, str | bytes):
                raise ParameterError(f"{source}, column {name!r}: a sequence of values, not "
                                     f"the string {col!r}")
            columns[str(name)] = np.asarray(col, dtype=object)
    else:
        raise ParameterError(
            f"data = {type(table).__name__}: give a CSV path, a pandas DataFrame, an xarray "
            "Dataset or a mapping {column: values}")
    lengths = {}
    for name, col in columns.items():
        if col.ndim != 1:
            raise ParameterError(f"{source}, column {name!r}: values must be 1-D, got shape "
                                 f"{col.shape}")
        lengths[name] = col.size
    if len(set(lengths.values())) > 1:
        raise ParameterError(f"{source}: the columns have different lengths {lengths}")
    n = next(iter(lengths.values()), 0)
    names = list(columns)
    rows = [(f"row {i + 1}", [columns[c][i] for c in names]) for i in range(n)]
    return _build(source, names, "columns", rows, observable, numbered=False)


def _as_data(data: Any, observable: str | None) -> WoundData:
    if isinstance(data, WoundData):
        if observable is None:
            return data
        keep = [i for i, o in enumerate(data.observable) if o == observable]
        if not keep:
            raise ParameterError(f"{data.source} has no data rows of observable "
                                 f"{observable!r} (it has {', '.join(data.observables)})")
        idx = np.array(keep)
        return WoundData(data.day[idx], data.value[idx], data.sd[idx],
                         tuple(data.observable[i] for i in keep),
                         tuple(data.wound[i] for i in keep),
                         tuple(data.where[i] for i in keep), data.source)
    if isinstance(data, str | os.PathLike):
        return read_wound_data(data, observable=observable)
    return wound_data_from_table(data, observable=observable)


# -- bounds ------------------------------------------------------------------------------
def fit_bounds(free: Sequence[str], base: Parameters,
               bounds: Mapping[str, Sequence[float]] | None = None
               ) -> dict[str, tuple[float, float]]:
    """The search range (low, high) of each free parameter [its unit].

    ``bounds`` if given for it (checked as a design range: both ends valid values, low <
    high), else the physical range of Table 1 (``ParameterInfo.physical_low/high``);
    where that has no end, the valid range; an infinite upper end is capped at
    :data:`CAP_FACTOR` times the base value. An open valid end (mu > 0) is moved inside
    by 1e-6 of the range.
    """
    names = resolve_names(list(free), "free: ")
    explicit = resolve_ranges(dict(bounds)) if bounds else {}
    extra = [k for k in explicit if k not in names]
    if extra:
        raise ParameterError(f"bounds for {', '.join(extra)}, which are not free "
                             f"(free: {', '.join(names)})")
    out: dict[str, tuple[float, float]] = {}
    for name in names:
        if name in explicit:
            out[name] = explicit[name]
            continue
        info = parameter_info(name)
        lo = info.physical_low if info.physical_low is not None else info.low
        hi = info.physical_high if info.physical_high is not None else info.high
        if not math.isfinite(lo):
            raise ParameterError(f"{parameter_label(name)} has no lower bound; give bounds "
                                 f"{{{name!r}: (low, high)}} [{info.unit}]")
        if not math.isfinite(hi):
            value = float(getattr(base, name))
            hi = CAP_FACTOR * abs(value)
            if not hi > lo:
                raise ParameterError(
                    f"{parameter_label(name)} has no upper bound and its base value {value:g} "
                    f"gives no cap ({CAP_FACTOR:g} x); give bounds {{{name!r}: (low, high)}} "
                    f"[{info.unit}]")
        width = hi - lo
        if lo == info.low and info.low_open:
            lo += 1e-6 * width
        if hi == info.high and info.high_open:
            hi -= 1e-6 * width
        out[name] = (float(lo), float(hi))
    return out


def parse_bounds(texts: Sequence[str]) -> dict[str, tuple[float, float]]:
    """Parse ``NAME=LOW,HIGH`` (as given to ``--bounds``) into ``{name: (low, high)}``."""
    out: dict[str, tuple[float, float]] = {}
    for text in texts:
        name, eq, rest = text.partition("=")
        parts = rest.split(",")
        if not eq or len(parts) != 2 or not name.strip():
            raise ParameterError(f"--bounds expects NAME=LOW,HIGH, got {text!r}")
        try:
            out[name.strip()] = (float(parts[0]), float(parts[1]))
        except ValueError:
            raise ParameterError(f"--bounds {text!r}: LOW and HIGH must be numbers") from None
    return out


# -- the model at the data ---------------------------------------------------------------
def _parallel(fn: Callable[[T], R], items: Sequence[T], workers: int) -> list[R]:
    if workers <= 1 or len(items) <= 1:
        return [fn(x) for x in items]
    with ThreadPoolExecutor(min(workers, len(items))) as pool:
        return list(pool.map(fn, items))


class ForwardModel:
    """The model's values at the data rows for vectors x of the free parameters.

    The forward map of a fit, y(theta) at every row of ``data`` (radius [mm] or area
    [mm2], as each row's observable), for a parameter vector ``x`` in the order of
    ``names`` [units of the parameter table]. Wounds that share a protocol share one
    run; every batch of vectors goes through :func:`morphowound.batch.run_batch` (threads
    of this process over the compiled kernels, or ``executor``). ``sd`` [unit of each
    row] weights the residuals. :func:`fit` builds one; :meth:`of_fit` builds the same
    model from a :class:`FitResult` (the posterior of :mod:`.bayes` samples on it).

    ``groups`` lists ``(protocol, rows)`` for each distinct protocol (one run per vector
    each); ``runs`` and ``failed`` count the runs made and those that failed or were
    refused; ``failures`` keeps the first few ``(x, reason)``.
    """

    def __init__(self, data: WoundData, names: tuple[str, ...], base: Parameters,
                 protocols: Mapping[str, Protocol | None], until: float, sd: Array,
                 options: Mapping[str, Any], executor: Executor | None = None) -> None:
        self.data, self.names, self.base, self.until = data, names, base, until
        self.executor = executor
        self.sd = sd
        self.options = dict(options)
        self.t_out = np.unique(data.day)
        self.t_index = np.searchsorted(self.t_out, data.day)
        groups: dict[int, tuple[Protocol | None, list[int]]] = {}
        keys: list[Protocol | None] = []
        for i, w in enumerate(data.wound):
            proto = protocols.get(w)
            for g, key in enumerate(keys):
                if key == proto:
                    groups[g][1].append(i)
                    break
            else:
                keys.append(proto)
                groups[len(keys) - 1] = (proto, [i])
        self.groups = [(p, np.array(rows)) for p, rows in groups.values()]
        obs = np.array(data.observable)
        self.masks = {name: obs == name for name in data.observables}
        self.penalty = PENALTY * (float(np.abs(data.value).max()) + 1.0) / sd
        self._lock = threading.Lock()
        self.runs = 0
        self.failed = 0
        self.failures: list[tuple[Array, str]] = []  # (x, reason), the first few

    @classmethod
    def of_fit(cls, result: FitResult, executor: Executor | None = None) -> ForwardModel:
        """The forward model of a fit: its data, free names, base parameters, protocols,
        end time, sd per row and run options."""
        return cls(result.data, result.names, result.base, result.protocols, result.until,
                   np.asarray(result.sd, dtype=float), result.options, executor)

    def params(self, x: Array) -> Parameters:
        """The base parameters with the free ones set to ``x`` (raises
        :class:`~morphowound.errors.ParameterError` for a value out of its range)."""
        return self.base.with_values(**{n: float(v) for n, v in zip(self.names, x,
                                                                     strict=True)})

    def predict_many(self, X: Sequence[Array], workers: int) -> list[Array]:
        """Model values at the rows for each x (one batch, ``workers`` threads) [unit of
        each row]; NaN where the run failed or was refused. A wound that closed has
        a = 0 from its closure on."""
        samples: list[Sample] = []
        for x in X:
            try:
                p = self.params(x)
            except ParameterError as exc:
                samples += [Sample(None, invalid=str(exc)) for _ in self.groups]
                continue
            samples += [Sample(p, proto) for proto, _ in self.groups]
        outs = run_batch(samples, executor=self.executor, until=self.until, times=self.t_out,
                         outputs=(_SERIES,), workers=workers, **self.options)
        ng = len(self.groups)
        with self._lock:
            self.runs += len(outs)
            self.failed += sum(o.status in ("failed", "invalid") for o in outs)
            for i, o in enumerate(outs):
                if o.status in ("failed", "invalid") and len(self.failures) < MAX_FAILURES_KEPT:
                    self.failures.append((np.array(X[i // ng], dtype=float), o.message))
        result = []
        for k in range(len(X)):
            model = np.full(len(self.data), np.nan)
            for g, (_, rows) in enumerate(self.groups):
                out = outs[k * ng + g]
                a = np.array(out.series[_SERIES], dtype=float)
                if out.status == "closed":  # closed: a = 0 from the closure on
                    a = np.where(np.isnan(a), 0.0, a)
                model[rows] = a[self.t_index[rows]]
            for name, mask in self.masks.items():
                model[mask] = OBSERVABLES[name].predict(model[mask])
            result.append(model)
        return result

    def residuals_many(self, X: Sequence[Array], workers: int) -> list[tuple[Array, bool]]:
        """Weighted residuals (model - data)/sd for each x, and whether any run failed."""
        out = []
        for model in self.predict_many(X, workers):
            r = (model - self.data.value) / self.sd
            bad = ~np.isfinite(r)
            r[bad] = self.penalty[bad]
            out.append((r, bool(bad.any())))
        return out


@dataclass
class _Solved:
    x: Array
    cost: float
    status: int
    penalised: bool
    jac: Array | None
    residuals: Array


def _solve(model: ForwardModel, x0: Array, idx: Sequence[int], lo: Array, hi: Array,
           scale: Array,
           diff_step: float, workers: int, tol: float) -> _Solved:
    """Minimise the cost over the entries ``idx`` of x, the others held at x0's."""
    from scipy.optimize import least_squares

    fixed = np.array(x0, dtype=float)
    sel = np.asarray(idx, dtype=int)
    if sel.size == 0:
        r, pen = model.residuals_many([fixed], workers)[0]
        return _Solved(fixed, 0.5 * float(r @ r), 1, pen, None, r)
    lo_s, hi_s = lo[sel], hi[sel]
    floor = 0.01 * (hi_s - lo_s)

    def full(z: Array) -> Array:
        x = fixed.copy()
        x[sel] = z
        return x

    cache: dict[bytes, tuple[Array, bool]] = {}

    def evaluate(z: Array) -> tuple[Array, bool]:
        key = np.asarray(z, dtype=float).tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = model.residuals_many([full(z)], workers)[0]
        return cache[key]

    def fun(z: Array) -> Array:
        return evaluate(z)[0]

    def jac(z: Array) -> Array:
        r0 = fun(z)
        h = diff_step * np.maximum(np.abs(z), floor)
        h = np.where(z + h > hi_s, -h, h)  # one-sided, inside the bounds
        points = []
        for j in range(sel.size):
            zj = np.array(z, dtype=float)
            zj[j] += h[j]
            points.append(full(zj))
        cols = model.residuals_many(points, workers)
        return np.column_stack([(rj - r0) / h[j] for j, (rj, _) in enumerate(cols)])

    z0 = np.clip(fixed[sel], lo_s, hi_s)
    res = least_squares(fun, z0, jac=jac, bounds=(lo_s, hi_s), x_scale=scale[sel],
                        method="trf", ftol=tol, xtol=tol, gtol=tol)
    r, pen = evaluate(res.x)
    return _Solved(full(res.x), 0.5 * float(r @ r), int(res.status), pen,
                   np.asarray(res.jac, dtype=float), r)


# -- results -----------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Profile:
    """The profile likelihood of one free parameter.

    ``values`` [its unit], sorted; ``statistic`` D = -2 ln(L/L_max) there [-] (the
    other free parameters re-optimised; ``others`` holds them); ``threshold`` the
    chi-square(1) quantile at the level; ``interval`` the ends where D crosses it, None
    where it does not within the bounds; ``notes`` why an end is open.
    """

    name: str
    values: Array
    statistic: Array
    others: dict[str, Array]
    threshold: float
    interval: tuple[float | None, float | None]
    notes: tuple[str, ...] = ()


@dataclass(frozen=True, eq=False)
class FitResult:
    """What :func:`fit` found. Values are in the units of the parameter table.

    ``cost`` is 1/2 the weighted sum of squares at the estimates (unweighted when the
    sd is estimated); ``residuals`` the weighted residuals (model - data)/sd there;
    ``fitted`` the model's values at the rows; ``sd`` the sd used per row (``sd_source``:
    ``column``, ``given`` or ``estimated`` = sqrt(2 cost / (n - p)) for every row).
    ``status``: ``success``; ``poor_fit`` (the model is rejected by the data: the
    goodness-of-fit ``p_value`` is below :data:`REJECT_P`; the estimates are the best the
    model can do, and its intervals, which assume the model is right, are not to be
    trusted); ``non_identifiable`` (some interval end is None: see ``non_identifiable``
    and ``message``); or ``failed`` (the optimiser did not converge, or the model failed
    at the estimates). A fit both rejected and not identifiable is ``poor_fit`` (its
    ``non_identifiable`` still lists the names).

    ``correlation`` is an :class:`xarray.DataArray` [-] on the dimensions ``parameter``
    and ``other`` labelled by the free names (``r.correlation.sel(parameter="k",
    other="f")``); ``covariance`` the matrix in the order of ``names`` [units of the
    parameters, multiplied]. ``failures`` holds the first runs that failed or were
    refused during the search (``{"params": {name: value}, "message": ..., "near":
    bool}``; ``near``: inside the reported intervals, where the runs shape the answer).
    """

    names: tuple[str, ...]
    estimates: dict[str, float]
    intervals: dict[str, tuple[float | None, float | None]]
    cost: float
    status: str
    message: str
    non_identifiable: tuple[str, ...]
    standard_errors: dict[str, float]
    covariance: Array
    correlation: xr.DataArray
    profiles: dict[str, Profile]
    residuals: Array
    fitted: Array
    data: WoundData
    sd: Array
    sd_source: str
    level: float
    threshold: float
    bounds: dict[str, tuple[float, float]]
    base: Parameters
    protocols: dict[str, Protocol | None]
    until: float
    starts: tuple[dict[str, Any], ...] = ()
    runs: int = 0
    failed_runs: int = 0
    seconds: float = 0.0
    options: dict[str, Any] = field(default_factory=dict)
    failures: tuple[dict[str, Any], ...] = ()

    @property
    def n_data(self) -> int:
        """The number of data points."""
        return len(self.data)

    @property
    def params(self) -> Parameters:
        """The base parameters with the estimates."""
        return self.base.with_values(**self.estimates)

    @property
    def chi2(self) -> float:
        """2 cost: the weighted sum of squares [-] (n - p degrees of freedom)."""
        return 2.0 * self.cost

    @property
    def dof(self) -> int:
        """Degrees of freedom of the residuals: data points less free parameters."""
        return self.n_data - len(self.names)

    @property
    def reduced_chi2(self) -> float:
        """chi2 / (n - p) [-]: about 1 for a model that fits within the sd. NaN when the
        sd is estimated from the residuals (it is 1 by construction) or n = p."""
        if self.sd_source == "estimated" or self.dof <= 0:
            return math.nan
        return self.chi2 / self.dof

    @property
    def p_value(self) -> float:
        """Goodness of fit [-]: the probability that a correct model with the given sd
        leaves a chi2 at least this large (chi-square on n - p degrees of freedom; the
        linearised count of degrees of freedom). NaN when the sd is estimated or n = p."""
        from scipy.stats import chi2

        if math.isnan(self.reduced_chi2):
            return math.nan
        return float(chi2.sf(self.chi2, self.dof))

    @property
    def log_likelihood(self) -> float:
        """ln L at the estimates for independent Gaussian errors [-]: -chi2/2 - sum ln
        (sqrt(2 pi) s_i) with the sd known; with the sd estimated (maximum likelihood,
        RSS/n), -n/2 (ln(2 pi RSS/n) + 1)."""
        n = self.n_data
        if self.sd_source == "estimated":
            rss = max(self.chi2, 1e-300)  # the cost is unweighted then
            return -0.5 * n * (math.log(2.0 * math.pi * rss / n) + 1.0)
        return float(-0.5 * self.chi2 - np.sum(np.log(math.sqrt(2.0 * math.pi) * self.sd)))

    @property
    def n_estimated(self) -> int:
        """The parameters the likelihood estimates: the free ones, and the sd when it is
        estimated."""
        return len(self.names) + (self.sd_source == "estimated")

    @property
    def aic(self) -> float:
        """Akaike's information criterion 2 k - 2 ln L [-] (k: :attr:`n_estimated`); lower
        is better, differences between models fitted to the same data matter."""
        return 2.0 * self.n_estimated - 2.0 * self.log_likelihood

    @property
    def bic(self) -> float:
        """The Bayesian (Schwarz) information criterion k ln n - 2 ln L [-]."""
        return self.n_estimated * math.log(self.n_data) - 2.0 * self.log_likelihood

    def goodness_text(self) -> str:
        """The goodness of fit in words: reduced chi2 and p-value, or why there is none."""
        if self.sd_source == "estimated":
            return "no goodness-of-fit test: the sd is estimated from the residuals"
        if self.dof <= 0:
            return "no goodness-of-fit test: as many free parameters as data points"
        return f"reduced chi2 = {self.reduced_chi2:.4g}, {_p_text(self.p_value)}"

    def curves(self, times: Sequence[float] | Array | None = None
               ) -> dict[str, tuple[Array, dict[str, Array]]]:
        """The model at the estimates: ``{wound: (times, {observable: values})}`` (default
        times: 0 to ``until`` every 0.1 day). Each wound's own protocol; a closed wound
        has a = 0 from its closure on."""
        from ..simulation import simulate

        t = (np.linspace(0.0, self.until, round(self.until * 10) + 1) if times is None
             else np.unique(np.asarray(times, dtype=float)))
        out: dict[str, tuple[Array, dict[str, Array]]] = {}
        keys: list[Protocol | None] = []
        for w in self.data.wounds:
            if self.protocols.get(w) not in keys:
                keys.append(self.protocols.get(w))
        radii = []
        for proto in keys:
            res = simulate(self.params, proto, until=self.until, times=t, throw=False,
                           **self.options)
            a = np.full(t.size, np.nan)
            a[np.searchsorted(t, res.times)] = res.series[_SERIES]
            if res.status.value == "closed":  # a = 0 from the closure on
                after = t > (res.times[-1] if res.times.size else 0.0)
                a[after] = 0.0
            radii.append(a)
        for w in self.data.wounds:
            a = radii[keys.index(self.protocols.get(w))]
            obs = [o for o, ww in zip(self.data.observable, self.data.wound, strict=True)
                   if ww == w]
            out[w] = (t, {o: OBSERVABLES[o].predict(a) for o in dict.fromkeys(obs)})
        return out

    def table(self) -> str:
        """A readable summary: estimates, standard errors, intervals, correlations, status."""
        pct = f"{100 * self.level:g} %"
        obs = " and ".join(self.data.observables)
        nw = len(self.data.wounds)
        sd = {"column": "sd from the data", "given": f"sd = {self.sd[0]:.4g} (given)",
              "estimated": f"sd = {self.sd[0]:.4g} (estimated from the residuals)"}
        lines = [f"fit of {', '.join(self.names)} to {self.n_data} {obs} values ({nw} wound"
                 f"{'s' if nw != 1 else ''}; {sd[self.sd_source]})", "",
                 f"{'parameter':<10}{'estimate':>12}{'std. error':>12}   {pct} interval "
                 "(profile likelihood)   unit"]

        def end(v: float | None) -> str:
            return "open" if v is None else f"{v:.6g}"

        for k in self.names:
            lo, hi = self.intervals[k]
            interval = f"[{end(lo)}, {end(hi)}]" if self.profiles else "(not profiled)"
            lines.append(f"{k:<10}{self.estimates[k]:>12.6g}{self.standard_errors[k]:>12.4g}"
                         f"   {interval:<36}{parameter_info(k).unit}")
        if len(self.names) > 1:
            lines += ["", "correlation", " " * 10 + "".join(f"{k:>9}" for k in self.names)]
            corr = np.asarray(self.correlation.values, dtype=float)
            for i, k in enumerate(self.names):
                row = "".join("      nan" if not math.isfinite(c) else f"{c:>9.3f}"
                              for c in corr[i])
                lines.append(f"{k:<10}{row}")
        lines += ["", f"cost = {self.cost:.6g} (chi2 = {self.chi2:.6g}, {self.dof} degrees of "
                      f"freedom; {self.goodness_text()}); {self.runs} runs in "
                      f"{self.seconds:.1f} s",
                  f"status: {self.status} ({self.message})"]
        return "\n".join(lines)

    def to_json(self) -> dict[str, Any]:
        """Plain JSON values; NaN and infinities become None."""
        def num(v: Any) -> float | None:
            if v is None:
                return None
            x = float(v)
            return x if math.isfinite(x) else None

        return {
            "estimates": {k: num(v) for k, v in self.estimates.items()},
            "intervals": {k: [num(lo), num(hi)] for k, (lo, hi) in self.intervals.items()},
            "cost": num(self.cost),
            "status": self.status,
            "message": self.message,
            "non_identifiable": list(self.non_identifiable),
            "profiled": bool(self.profiles),
            "standard_errors": {k: num(v) for k, v in self.standard_errors.items()},
            "correlation": {a: {b: num(self.correlation.values[i, j])
                                for j, b in enumerate(self.names)}
                            for i, a in enumerate(self.names)},
            "level": self.level,
            "threshold": self.threshold,
            "bounds": {k: [lo, hi] for k, (lo, hi) in self.bounds.items()},
            "n_data": self.n_data,
            "n_free": len(self.names),
            "wounds": list(self.data.wounds),
            "observables": list(self.data.observables),
            "sd_source": self.sd_source,
            "sd": num(self.sd[0]) if self.sd_source != "column" else None,
            "chi2": num(self.chi2),
            "dof": self.dof,
            "reduced_chi2": num(self.reduced_chi2),
            "p_value": num(self.p_value),
            "aic": num(self.aic),
            "bic": num(self.bic),
            "runs": self.runs,
            "failed_runs": self.failed_runs,
            "failures": [{"params": {k: num(v) for k, v in f["params"].items()},
                          "message": f["message"], "near": f["near"]} for f in self.failures],
            "seconds": num(self.seconds),
        }


# -- the fit -----------------------------------------------------------------------------
@dataclass
class _Context:
    model: ForwardModel
    lo: Array
    hi: Array
    scale: Array
    diff_step: float
    tol: float
    threshold: float
    cost_min: float
    n: int
    estimated: bool
    max_points: int

    def statistic(self, cost: float) -> float:
        """D = -2 ln(L/L_max): 2 delta cost (sd known), n ln(cost/cost_min) (estimated)."""
        if self.estimated:
            tiny = 1e-300
            return self.n * math.log(max(cost, tiny) / max(self.cost_min, tiny))
        return 2.0 * (cost - self.cost_min)


@dataclass
class _Chain:
    values: list[float]
    stats: list[float]
    xs: list[Array]
    end: float | None
    note: str


def _profile_chain(ctx: _Context, j: int, direction: int, xhat: Array, se: float,
                   slope: Array, workers: int) -> _Chain:
    """Walk from the estimate towards one bound until D crosses the threshold.

    Each point re-optimises the other free parameters from a warm start: the previous
    point moved along ``slope`` (d x / d x_j: the linearised conditional mean
    cov[:, j] / cov[j, j] at first, then the secant of the last two points)."""
    lo, hi = float(ctx.lo[j]), float(ctx.hi[j])
    bound = lo if direction < 0 else hi
    side = "lower" if direction < 0 else "upper"
    width = hi - lo
    others = [i for i in range(xhat.size) if i != j]
    chain = _Chain([], [], [], None, "")
    if abs(bound - xhat[j]) <= 1e-9 * width:
        chain.note = f"the estimate is at the {side} bound {bound:g}"
        return chain
    step = 0.5 * se if math.isfinite(se) and se > 0 else 0.05 * width
    step = min(max(step, 1e-3 * width), 0.25 * width)
    v_prev, d_prev, x_prev = float(xhat[j]), 0.0, xhat.copy()
    thr = ctx.threshold

    path = {"slope": np.where(np.isfinite(slope), slope, 0.0)}

    def at(v: float, start: Array) -> tuple[float, Array, bool]:
        x0 = start + path["slope"] * (v - start[j])
        x0 = np.clip(x0, ctx.lo, ctx.hi)
        x0[j] = v
        s = _solve(ctx.model, x0, others, ctx.lo, ctx.hi, ctx.scale, ctx.diff_step, workers,
                   ctx.tol)
        return ctx.statistic(s.cost), s.x, s.penalised

    for _ in range(ctx.max_points):
        v = v_prev + direction * step
        at_bound = (v <= lo) if direction < 0 else (v >= hi)
        if at_bound:
            v = bound
        d, x, penalised = at(v, x_prev)
        if penalised:
            chain.note = (f"runs failed at {v:g}: the profile stops there on the {side} "
                          "side")
            return chain
        chain.values.append(v)
        chain.stats.append(d)
        chain.xs.append(x)
        if d >= thr:
            for _ in range(4):  # narrow a wide bracket before interpolating
                if d <= 4.0 * thr:
                    break
                vm = 0.5 * (v_prev + v)
                dm, xm, pen = at(vm, x_prev)
                if pen:
                    break
                chain.values.append(vm)
                chain.stats.append(dm)
                chain.xs.append(xm)
                if dm >= thr:
                    v, d = vm, dm
                else:
                    v_prev, d_prev, x_prev = vm, dm, xm
            r0, r1 = math.sqrt(max(d_prev, 0.0)), math.sqrt(d)  # the signed root is ~linear
            chain.end = v_prev + (v - v_prev) * (math.sqrt(thr) - r0) / (r1 - r0)
            return chain
        if at_bound:
            chain.note = (f"D stays below {thr:.3g} up to the {side} bound {bound:g} "
                          f"(D = {d:.3g} there)")
            return chain
        if d - d_prev < thr / 8:
            step *= 2.0
        elif d - d_prev > thr / 2:
            step *= 0.5
        if v != v_prev:
            secant = (x - x_prev) / (v - v_prev)
            path["slope"] = np.where(np.isfinite(secant), secant, 0.0)
        v_prev, d_prev, x_prev = v, d, x
    chain.note = (f"D = {d_prev:.3g} < {thr:.3g} after {ctx.max_points} points towards the "
                  f"{side} bound")
    return chain


def _covariance(jac: Array | None, p: int, s2: float) -> tuple[Array, Array, bool]:
    """Covariance s2 (J^T J)^-1 and correlation; inf/NaN for directions the data do not
    fix (a singular J^T J)."""
    cov = np.full((p, p), np.nan)
    if jac is None or not np.all(np.isfinite(jac)):
        return cov, np.full((p, p), np.nan), True
    _, s, vt = np.linalg.svd(jac, full_matrices=False)
    smax = float(s.max()) if s.size else 0.0
    keep = s > max(smax, 1e-300) * 1e-8
    singular = not bool(np.all(keep)) or smax == 0.0
    inv = (vt[keep].T / s[keep] ** 2) @ vt[keep]
    cov = s2 * inv
    if singular:
        null = vt[~keep] if smax > 0 else np.eye(p)
        loose = np.any(np.abs(null) > 1e-6, axis=0)
        cov[loose, :] = np.nan
        cov[:, loose] = np.nan
        cov[loose, loose] = np.inf
    sd = np.sqrt(np.diag(cov))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(sd, sd)
    corr[~np.isfinite(corr)] = np.nan
    for i in range(p):
        corr[i, i] = 1.0
    return cov, corr, singular


def fit(
    data: Any,
    free: Sequence[str],
    *,
    base: Parameters | None = None,
    observable: str | None = None,
    sd: float | None = None,
    bounds: Mapping[str, Sequence[float]] | None = None,
    protocol: Protocol | Mapping[str, Protocol | None] | None = None,
    until: float | None = None,
    starts: int = 4,
    seed: int = 0,
    level: float = 0.95,
    profile: bool = True,
    workers: int | None = None,
    executor: Executor | None = None,
    diff_step: float = DIFF_STEP,
    tol: float = 1e-8,
    max_profile_points: int = 30,
    **options: Any,
) -> FitResult:
    """Fit the parameters ``free`` to measured wound radii or areas.

    Parameters
    ----------
    data : path, WoundData, DataFrame, Dataset or mapping
        A CSV file (:func:`read_wound_data`) or a table (:func:`wound_data_from_table`).
    free : sequence of str
        The parameters to estimate (symbols or names, e.g. ``["k", "f"]``); every other
        parameter keeps its value in ``base``.
    base : Parameters, optional
        The parameters and options of the model (default: the ``bowden2016`` set).
    observable : {"radius", "area"}, optional
        Which observable to fit when the data hold both (default: what the data hold).
    sd : float, optional
        One standard deviation for every row (in the observable's unit); overrides an
        ``sd`` column. Without both, the sd is estimated from the residuals
        (sqrt(2 cost / (n - p)), unweighted fit) and the profiles treat it as a nuisance
        parameter: D = n ln(RSS/RSS_min).
    bounds : mapping, optional
        ``{name: (low, high)}`` search ranges; default :func:`fit_bounds`.
    protocol : Protocol or mapping, optional
        The experiments of every wound, or ``{wound: Protocol}`` (wounds not named heal
        without experiments). Wounds share the parameters.
    until : float, optional
        End of the runs [day] (default: the last data day).
    starts : int
        Optimiser starts: the base values, then ``starts - 1`` Latin-hypercube points in
        the bounds (seeded with ``seed``). The best is kept.
    level : float
        Confidence level of the intervals (0.95: D < 3.84).
    profile : bool
        Compute the profiles and intervals (False: estimates and covariance only; the
        intervals are then None).
    workers : int, optional
        Threads (default: every core). Starts, profile directions and runs go in parallel.
    executor : concurrent.futures.Executor, optional
        Where the model runs go (a process pool, Dask's ``Client.get_executor()``), in
        batches of the samples of one Jacobian or profile step; the optimiser stays here,
        its starts and profile directions in ``workers`` threads.
    diff_step : float
        Relative step of the forward-difference Jacobian: h = diff_step * max(|x|, 1 % of
        the range). The runs are accurate to ~1e-6 mm and their output jumps by up to
        ~1e-7 mm when the step sequence changes between nearby parameters; with
        sensitivities of 0.1-1 mm per unit of a parameter of size ~0.2, the default 1e-3
        moves a by 2e-5-2e-4 mm, far above that noise, while the truncation error of a
        one-sided difference stays ~1e-3 relative. (1e-4 would bring the noise within a
        factor of a few of the signal.)
    tol : float
        ``ftol``, ``xtol`` and ``gtol`` of least_squares for the estimates (the profiles'
        re-optimisations use :data:`PROFILE_TOL`, coarser: D needs about 0.01 accuracy).
    max_profile_points : int
        Profile points per direction at most.
    **options
        Keywords of :func:`morphowound.simulate` (rtol, atol, nodes, ...).

    Returns
    -------
    FitResult

    Raises
    ------
    ParameterError
        Bad data (with the line and column), fewer data points than free parameters
        (more than them when the sd is estimated), an unknown or repeated free name, an
        option named free, bad bounds, a protocol that cannot act before ``until``.
    """
    started = _time.perf_counter()
    wd = _as_data(data, observable)
    base = base if base is not None else load_parameters()
    if not isinstance(base, Parameters):
        raise ParameterError(f"base = {base!r} is not a Parameters object")
    names = free_parameters(free)
    p, n = len(names), len(wd)
    if sd is not None:
        sd = check_positive(sd, "sd")
        sd_rows, sd_source = np.full(n, float(sd)), "given"
    elif wd.has_sd:
        sd_rows, sd_source = np.array(wd.sd, dtype=float), "column"
    else:
        sd_rows, sd_source = np.ones(n), "estimated"
    need = p + 1 if sd_source == "estimated" else p
    if n < need:
        why = " (and one more: the sd is estimated from the residuals)" if need > p else ""
        raise ParameterError(
            f"{wd.source}: {n} data point{'s' if n != 1 else ''} ({wd.span()}) for {p} free "
            f"parameter{'s' if p != 1 else ''} ({', '.join(names)}); need at least {need}"
            f"{why}")
    limits = {"starts": (1, MAX_STARTS, "MAX_STARTS"), "seed": (0, None, ""),
              "max_profile_points": (1, MAX_PROFILE_POINTS, "MAX_PROFILE_POINTS")}
    for what, value in (("starts", starts), ("seed", seed),
                        ("max_profile_points", max_profile_points)):
        low, high, name = limits[what]
        check_integer(value, what, low=low, high=high, limit=f"calibration.{name}")
    check_number(level, "level", low=0.0, high=1.0, low_open=True, high_open=True)
    check_number(diff_step, "diff_step", low=0.0, high=0.1, low_open=True)
    check_number(tol, "tol", low=0.0, high=1.0, low_open=True, high_open=True)
    if not isinstance(profile, bool):
        raise ParameterError(f"profile = {profile!r} must be true or false")
    n_workers = check_threads(workers)
    check_executor(executor)
    last = float(wd.day.max())
    if until is None:
        if not last > 0:
            raise ParameterError(f"{wd.source}: every row is at day 0; the model needs data "
                                 "after the wounding")
        until = last
    elif isinstance(until, bool) or not isinstance(until, numbers.Real) or not (
            math.isfinite(until) and until >= last):
        raise ParameterError(f"until = {until!r} day must be a finite number >= the last data "
                             f"day {last:g}")
    until = float(until)
    if until > MAX_UNTIL:
        raise ParameterError(f"until = {until!r} day is beyond the {MAX_UNTIL:g}-day limit of "
                             "a run (validation.MAX_UNTIL)")
    protocols = _protocols(protocol, wd, base, until)
    box = fit_bounds(names, base, bounds)
    lo = np.array([box[k][0] for k in names])
    hi = np.array([box[k][1] for k in names])
    x_base = np.array([float(getattr(base, k)) for k in names])
    scale = np.maximum(np.abs(np.clip(x_base, lo, hi)), 0.01 * (hi - lo))
    model = ForwardModel(wd, names, base, protocols, until, sd_rows, options, executor)

    # -- the starts
    x0s = [np.clip(x_base, lo, hi)]
    if starts > 1:
        design = Design.latin_hypercube(int(starts) - 1, box, seed=int(seed))
        x0s += [np.asarray(row, dtype=float) for row in design.rows]
    inner = max(1, n_workers // len(x0s))

    def run_start(x0: Array) -> _Solved:
        return _solve(model, x0, range(p), lo, hi, scale, float(diff_step), inner, float(tol))

    solved = _parallel(run_start, x0s, n_workers)
    ok = [s for s in solved if not s.penalised and math.isfinite(s.cost)]
    pool = ok or solved
    lowest = min(pool, key=lambda s: s.cost if math.isfinite(s.cost) else math.inf)
    # the first start within round-off of the lowest cost (the base values first: along a
    # flat direction every start is as good, and the base value is the one to report)
    best = next((s for s in pool if s.cost <= lowest.cost * (1 + 1e-9) + 1e-12), lowest)
    start_info = tuple({"x0": dict(zip(names, map(float, x0), strict=True)),
                        "x": dict(zip(names, map(float, s.x), strict=True)),
                        "cost": s.cost, "status": s.status, "penalised": s.penalised}
                       for x0, s in zip(x0s, solved, strict=True))
    xhat = best.x
    cost = best.cost
    estimated = sd_source == "estimated"
    s2 = 2.0 * cost / (n - p) if estimated else 1.0
    cov, corr, singular = _covariance(best.jac, p, s2)
    se = np.sqrt(np.diag(cov))
    if estimated:
        sd_rows = np.full(n, math.sqrt(s2))
    from scipy.stats import chi2

    threshold = float(chi2.ppf(level, 1))
    notes: list[str] = []
    profiles: dict[str, Profile] = {}
    intervals: dict[str, tuple[float | None, float | None]] = {k: (None, None) for k in names}
    lower_found: list[str] = []
    if profile:
        ctx = _Context(model, lo, hi, scale, float(diff_step), max(PROFILE_TOL, float(tol)),
                       threshold, cost, n, estimated, int(max_profile_points))
        tasks = [(j, d) for j in range(p) for d in (-1, 1)]
        inner = max(1, n_workers // len(tasks))

        def run_chain(task: tuple[int, int]) -> _Chain:
            j, d = task
            with np.errstate(invalid="ignore", divide="ignore"):
                slope = cov[:, j] / cov[j, j]
            return _profile_chain(ctx, j, d, xhat, float(se[j]), slope, inner)

        chains = dict(zip(tasks, _parallel(run_chain, tasks, n_workers), strict=True))
        for j, name in enumerate(names):
            down, up = chains[(j, -1)], chains[(j, 1)]
            vals = [*down.values, float(xhat[j]), *up.values]
            stats = [*down.stats, 0.0, *up.stats]
            xs = [*down.xs, xhat, *up.xs]
            order = np.argsort(vals, kind="stable")
            others = {k: np.array([xs[i][m] for i in order]) for m, k in enumerate(names)
                      if m != j}
            chain_notes = tuple(c.note for c in (down, up) if c.end is None and c.note)
            profiles[name] = Profile(name, np.array(vals)[order], np.array(stats)[order],
                                     others, threshold, (down.end, up.end), chain_notes)
            intervals[name] = (down.end, up.end)
            if min(stats) < -max(1e-3, 1e-6 * abs(cost)):
                lower_found.append(name)
    non_identifiable = tuple(k for k in names if profile and None in intervals[k])
    p_fit = math.nan
    if not estimated and n > p:
        p_fit = float(chi2.sf(2.0 * cost, n - p))
    if best.status <= 0:
        status = "failed"
        notes.append("the optimiser did not converge (maximum number of evaluations)")
    elif best.penalised:
        status = "failed"
        notes.append("the model failed at the best point found")
    elif p_fit < REJECT_P:
        status = "poor_fit"
        notes.append(f"the model does not fit the data: chi2 = {2.0 * cost:.4g} on {n - p} "
                     f"degrees of freedom (reduced chi2 = {2.0 * cost / (n - p):.3g}, "
                     f"{_p_text(p_fit)} < {REJECT_P:g}); the intervals assume the model is "
                     "right")
    elif non_identifiable:
        status = "non_identifiable"
    else:
        status = "success"
    for k in non_identifiable:
        why = "; ".join(profiles[k].notes) or "the profile does not cross the threshold"
        notes.append(f"{k} is not identifiable on {_sides(intervals[k])} ({why})")
    at_bound = [k for j, k in enumerate(names)
                if min(xhat[j] - lo[j], hi[j] - xhat[j]) <= 1e-6 * (hi[j] - lo[j])]
    if at_bound:
        notes.append(f"estimate at a bound: {', '.join(at_bound)}")
    if singular:
        notes.append("J^T J is singular at the estimate: some standard errors are infinite")
    if lower_found:
        notes.append(f"the profile of {', '.join(lower_found)} found a lower cost than the "
                     "fit: the estimate may be a local minimum (try more starts)")
    converged = sum(s.cost <= cost * (1 + 1e-6) + 1e-9 for s in ok)
    failed_runs = model.failed
    failures = _failures(model.failures, names, intervals, lo, hi, profile, xhat, se)
    near = [f for f in failures if f["near"]]
    if near:
        shown = "; ".join(_failure_text(f) for f in near[:3])
        more = f" and {len(near) - 3} more" if len(near) > 3 else ""
        notes.append(f"{len(near)} runs failed or were refused inside the intervals, where "
                     f"they shape the answer: {shown}{more}")
    summary = (f"{converged} of {len(x0s)} starts reached the best cost "
               f"{cost:.6g}")
    message = "; ".join([summary, *notes])
    return FitResult(
        names=names, estimates=dict(zip(names, map(float, xhat), strict=True)),
        intervals=intervals, cost=cost, status=status, message=message,
        non_identifiable=non_identifiable,
        standard_errors=dict(zip(names, map(float, se), strict=True)),
        covariance=cov, correlation=_correlation_array(corr, names), profiles=profiles,
        residuals=(best.residuals if not estimated
                   else best.residuals / (math.sqrt(s2) if s2 > 0 else 1.0)),
        fitted=best.residuals * model.sd + wd.value, data=wd, sd=sd_rows,
        sd_source=sd_source, level=float(level), threshold=threshold, bounds=box, base=base,
        protocols=protocols, until=until, starts=start_info, runs=model.runs,
        failed_runs=failed_runs, seconds=_time.perf_counter() - started,
        options=dict(options), failures=tuple(failures))


def _correlation_array(corr: Array, names: Sequence[str]) -> xr.DataArray:
    """The correlation matrix labelled by the free parameters (dims parameter, other)."""
    import xarray as xr

    return xr.DataArray(np.asarray(corr, dtype=float), dims=("parameter", "other"),
                        coords={"parameter": list(names), "other": list(names)},
                        name="correlation",
                        attrs={"units": "1", "long_name": "correlation of the estimates "
                                                          "(linearised at the estimate)"})


def _failures(found: Sequence[tuple[Array, str]], names: Sequence[str],
              intervals: Mapping[str, tuple[float | None, float | None]], lo: Array, hi: Array,
              profiled: bool, xhat: Array, se: Array) -> list[dict[str, Any]]:
    """The failed runs as data, each ``near`` when its parameters lie inside the reported
    intervals (an open end: the bound), or within 3 standard errors of the estimate
    without profiles: there a failure can change the estimates or the intervals; outside
    them the optimiser merely stepped back from a region the answer does not need."""
    out = []
    for x, message in found:
        inside = True
        for j, k in enumerate(names):
            if profiled:
                a, b = intervals[k]
                low = float(lo[j]) if a is None else a
                high = float(hi[j]) if b is None else b
            elif math.isfinite(se[j]):
                low, high = xhat[j] - 3.0 * se[j], xhat[j] + 3.0 * se[j]
            else:
                low, high = float(lo[j]), float(hi[j])
            inside = inside and low <= x[j] <= high
        out.append({"params": dict(zip(names, map(float, x), strict=True)),
                    "message": message, "near": bool(inside)})
    return out


def _p_text(p: float) -> str:
    """``p = 0.0123``, or ``p < 1e-300`` where the tail underflows to 0."""
    return "p < 1e-300" if p == 0.0 else f"p = {p:.3g}"


def _failure_text(f: Mapping[str, Any]) -> str:
    values = ", ".join(f"{k} = {v:.4g}" for k, v in f["params"].items())
    return f"at {values} ({f['message']})"


def _sides(interval: tuple[float | None, float | None]) -> str:
    lo, hi = interval
    if lo is None and hi is None:
        return "both sides"
    return "the lower side" if lo is None else "the upper side"


def _protocols(protocol: Protocol | Mapping[str, Protocol | None] | None, wd: WoundData,
               base: Parameters, until: float) -> dict[str, Protocol | None]:
    """Each wound's protocol, checked against the runs' end time."""
    wounds = wd.wounds
    if protocol is None or isinstance(protocol, Protocol):
        out: dict[str, Protocol | None] = dict.fromkeys(wounds, protocol)
    elif isinstance(protocol, Mapping):
        unknown = [str(k) for k in protocol if str(k) not in wounds]
        if unknown:
            raise ParameterError(f"protocol for wound {', '.join(map(repr, unknown))}, which "
                                 f"has no data (wounds: {', '.join(wounds)})")
        given = {str(k): v for k, v in protocol.items()}
        out = {w: given.get(w) for w in wounds}
    else:
        raise ParameterError(f"protocol = {protocol!r}: give a Protocol or a mapping "
                             "{wound: Protocol}")
    for w, proto in out.items():
        if proto is not None and not isinstance(proto, Protocol):
            raise ParameterError(f"protocol of wound {w!r} = {proto!r} is not a Protocol")
        try:
            compile_protocol(base, proto, until)
        except ParameterError as exc:
            raise ParameterError(f"protocol of wound {w!r}: {exc}") from None
    return out
