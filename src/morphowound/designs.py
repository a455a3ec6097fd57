"""Sample designs of a parameter sweep: a list, a grid, or a seeded random design.

A :class:`Design` is an ordered table of parameter sets: one column per parameter
(named by its paper symbol), one row per sample, rows in sample order. It is built

- from a list of samples (:meth:`Design.from_list`, or a CSV file),
- as a full-factorial grid (:meth:`Design.grid`),
- as a seeded random (:meth:`Design.random`), Latin-hypercube
  (:meth:`Design.latin_hypercube`) or scrambled Sobol' (:meth:`Design.sobol`) design
  over ranges ``{name: (low, high)}``, or over the physical ranges of Table 1 of
  Bowden et al. (2016) when only the names are given,
- or read from a file by :func:`read_design` (``.csv`` or ``.toml``).

Values are in the units of the parameter table (mm, MPa, day, N; see
``morphowound.parameters.PARAMETERS``). A sampled design is reproducible from its
seed: the same method, number, ranges and seed give the same rows bit for bit (with
the same numpy and scipy versions). :meth:`Design.fingerprint` identifies a design,
so that a sweep store can refuse to resume with a changed one.

A row whose values are invalid together (``a_R <= A``, say) is not refused here:
:meth:`Design.to_parameters` returns its :class:`~morphowound.ParameterError`, for
the sweep to record the sample as ``invalid`` and go on. What is wrong with the design
itself (an unknown name, an empty cell, a range outside a parameter's valid bounds)
raises :class:`~morphowound.ParameterError` at once.

>>> from morphowound.designs import Design
>>> d = Design.latin_hypercube(8, {"mu": (0.1, 0.3), "f": (0.1, 0.4)}, seed=1)
>>> len(d), d.names
(8, ('mu', 'f'))
"""

from __future__ import annotations

import collections
import csv
import hashlib
import itertools
import json
import math
import numbers
import os
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._io import atomic_write, read_text
from .errors import ParameterError
from .parameters import (
    OPTIONS,
    Parameters,
    parameter_info,
    parameter_label,
    resolve_name,
    resolve_names,
)
from .validation import check_integer, check_number, with_context

__all__ = ["MAX_SAMPLES", "METHODS", "SAMPLED_METHODS", "Design", "free_parameters", "read_design",
           "resolve_ranges"]

#: Every design method; ``list`` covers CSV files too.
METHODS: tuple[str, ...] = ("list", "grid", "random", "latin_hypercube", "sobol")
#: The methods that draw samples from ranges with a seed.
SAMPLED_METHODS: tuple[str, ...] = ("random", "latin_hypercube", "sobol")
#: Samples of a design at most. Each sample is one run of the model (0.1 s to a few s of
#: CPU): a million runs are days of CPU time, the far end of a cluster sweep; the table
#: itself is then 8 bytes x columns per sample (112 MB for all 14 parameters), and the
#: sweep's Dataset at the default daily outputs about 1.3 GB. Beyond it a design is
#: refused before anything is allocated (a typo such as 1e12 samples would otherwise end
#: in a MemoryError of terabytes).
MAX_SAMPLES = 1_000_000

_OPTION_NAMES = frozenset(o.name for o in OPTIONS)
_TOML_KEYS = ("method", "number", "seed", "ranges")
_FINGERPRINT_FORMAT = "morphowound.design/1"

#: ``{name: (low, high)}`` [units of each parameter], or names whose physical range is used.
RangesLike = Mapping[str, Sequence[float]] | Sequence[str]


# -- helpers -------------------------------------------------------------------
def free_parameters(free: str | Sequence[str]) -> tuple[str, ...]:
    """The paper symbols of the numeric parameters ``free`` (names or symbols): at least
    one, each once, none an option (for fits and experiment designs)."""
    names = resolve_names([free] if isinstance(free, str) else list(free), "free: ")
    if not names:
        raise ParameterError("free: name at least one parameter")
    for name in names:
        if name in _OPTION_NAMES:
            raise ParameterError(f"free: {name} is a model option, not a numeric parameter")
    return names


def _finite(value: Any, name: str, what: str) -> float:
    """``value`` as a finite float (:func:`~morphowound.validation.check_number`)."""
    return check_number(value, name, what=what)


def _count(value: Any, what: str, minimum: int, maximum: int | None = None,
           name: str = "n") -> int:
    return check_integer(value, name, low=minimum, high=maximum, what=what,
                         limit="MAX_SAMPLES: each sample is one run of the model")


def _check_size(n: int, what: str) -> None:
    """Refuse a design of more than :data:`MAX_SAMPLES` samples, before building it."""
    if n > MAX_SAMPLES:
        raise ParameterError(f"{what} has {n:,} samples; at most {MAX_SAMPLES:,} (MAX_SAMPLES: "
                             "each sample is one run of the model); split the sweep")


def _check_in_bounds(symbol: str, value: float, what: str) -> None:
    """Refuse a value outside the parameter's valid (code-enforced) range."""
    try:
        parameter_info(symbol).check(value)
    except ParameterError as exc:
        raise with_context(exc, what) from None


def _physical_range(symbol: str) -> tuple[float, float]:
    info = parameter_info(symbol)
    lo, hi = info.physical_low, info.physical_high
    if lo is None or hi is None:
        given = (f"the paper gives only {info.physical_range!r}" if info.physical_range
                 else "the paper gives no physical range")
        raise ParameterError(
            f"{parameter_label(symbol)} has no default range ({given}); "
            f"give an explicit range {{{symbol!r}: (low, high)}} [{info.unit}]"
        )
    return (float(lo), float(hi))


def resolve_ranges(ranges: Any) -> dict[str, tuple[float, float]]:
    """Check ``ranges`` and return ``{symbol: (low, high)}`` [units of each parameter].

    ``ranges`` is ``{name: (low, high)}`` (symbols or descriptive names), or a list of
    names for their physical ranges (Table 1). Both ends must be finite, valid values of
    the parameter and ``low < high``; options cannot be sampled from a range. The ranges
    of sampled designs, sensitivity analyses and fit bounds are checked here.
    """
    if isinstance(ranges, str | bytes) or not isinstance(ranges, Mapping | Sequence):
        raise ParameterError(
            "ranges must be a mapping {name: (low, high)} or a list of parameter names "
            f"(for their physical ranges), got {ranges!r}"
        )
    if not ranges:
        raise ParameterError("ranges are empty: give at least one parameter to sample")
    keys = list(ranges)
    symbols = resolve_names(keys, "ranges: ")
    out: dict[str, tuple[float, float]] = {}
    for key, symbol in zip(keys, symbols, strict=True):
        if symbol in _OPTION_NAMES:
            raise ParameterError(
                f"ranges: option {symbol} cannot be sampled from a range; give option "
                "values in a list or CSV design"
            )
        info = parameter_info(symbol)
        if isinstance(ranges, Mapping):
            pair = ranges[key]
            if isinstance(pair, str | bytes) or not isinstance(pair, Sequence) or len(pair) != 2:
                raise ParameterError(
                    f"range of {parameter_label(symbol)} must be a pair (low, high) [{info.unit}], "
                    f"got {pair!r}"
                )
            lo = _finite(pair[0], symbol, f"low end of the range of {parameter_label(symbol)}")
            hi = _finite(pair[1], symbol, f"high end of the range of {parameter_label(symbol)}")
        else:
            lo, hi = _physical_range(symbol)
        if not lo < hi:
            raise ParameterError(
                f"range of {parameter_label(symbol)} = ({lo!r}, {hi!r}) {info.unit}: low must be "
                "below high"
            )
        for end, x in (("low", lo), ("high", hi)):
            _check_in_bounds(
                symbol, x, f"range of {parameter_label(symbol)} = ({lo!r}, {hi!r}) {info.unit}: "
                f"the {end} end is not a valid value"
            )
        out[symbol] = (lo, hi)
    return out


def _rng_keyword() -> str:
    """scipy >= 1.15 takes ``rng=`` in ``scipy.stats.qmc``; older versions ``seed=``."""
    import inspect

    from scipy.stats import qmc

    return "rng" if "rng" in inspect.signature(qmc.Sobol.__init__).parameters else "seed"


def _scaled(unit: np.ndarray, ranges: dict[str, tuple[float, float]]) -> np.ndarray:
    """Map samples in [0, 1) to the ranges (clipped, so that rounding stays inside)."""
    lo = np.array([r[0] for r in ranges.values()])
    hi = np.array([r[1] for r in ranges.values()])
    return np.clip(lo + unit * (hi - lo), lo, hi)


# -- the design ----------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Design:
    """An ordered table of parameter sets: one row per sample, one column per name.

    Parameters
    ----------
    names : tuple of str
        The columns: paper symbols of numeric parameters (``mu``, ``a_R``; descriptive
        names such as ``shear_modulus`` are resolved to symbols) and, in ``list``
        designs only, model options (``axial``).
    rows : numpy.ndarray, shape (n_samples, len(names))
        The values [units of the parameter table], rows in sample order. A float64
        array when every column is a numeric parameter; with option columns an object
        array holding floats in the parameter columns and the option values as
        strings (validated by :meth:`to_parameters`). Stored read-only.
    method : str
        ``list`` (also CSV files), ``grid``, ``random``, ``latin_hypercube`` or ``sobol``.
    seed : int or None
        Seed of a sampled design (``random``, ``latin_hypercube``, ``sobol``); ``None``
        for ``list`` and ``grid``.
    ranges : dict of str to (float, float)
        Sampled designs: the range (low, high) of each column [its unit]. Grids: the
        span (min, max) of each axis. Empty for ``list``.

    Notes
    -----
    Build designs with the constructors (:meth:`from_list`, :meth:`grid`,
    :meth:`random`, :meth:`latin_hypercube`, :meth:`sobol`) or :func:`read_design`.
    Two designs are equal when their :meth:`fingerprint` is.
    """

    names: tuple[str, ...]
    rows: np.ndarray
    method: str = "list"
    seed: int | None = None
    ranges: dict[str, tuple[float, float]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ParameterError(
                f"design method {self.method!r} is unknown; choose one of {', '.join(METHODS)}"
            )
        names = resolve_names(list(self.names), "design columns: ")
        if not names:
            raise ParameterError("a design needs at least one parameter column")
        options = [n for n in names if n in _OPTION_NAMES]
        if options and self.method != "list":
            raise ParameterError(
                f"options ({', '.join(options)}) can only be columns of a list or CSV design, "
                f"not of a {self.method} design"
            )
        if self.method in SAMPLED_METHODS:
            seed: int | None = _count(self.seed, f"seed of a {self.method} design", 0,
                                      name="seed")
        elif self.seed is not None:
            raise ParameterError(f"a {self.method} design has no seed, got seed={self.seed!r}")
        else:
            seed = None
        rows = self._checked_rows(names)
        ranges = {resolve_name(k): (float(v[0]), float(v[1])) for k, v in self.ranges.items()}
        if self.method in SAMPLED_METHODS and set(ranges) != set(names):
            raise ParameterError(
                f"a {self.method} design needs one range per column: columns "
                f"{', '.join(names)}, ranges for {', '.join(ranges) or 'none'}"
            )
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "rows", rows)
        object.__setattr__(self, "seed", seed)
        object.__setattr__(self, "ranges", ranges)

    def _checked_rows(self, names: tuple[str, ...]) -> np.ndarray:
        raw = self.rows
        try:
            size = len(raw)
        except TypeError:
            raise ParameterError(f"design rows must be a table (n_samples, {len(names)}), got "
                                 f"{type(raw).__name__}") from None
        _check_size(size, "a design")
        options = [n in _OPTION_NAMES for n in names]
        if not any(options):
            try:
                rows = np.array(raw, dtype=float)
            except (TypeError, ValueError):
                raise ParameterError(
                    "design rows must be numbers in every parameter column"
                ) from None
        else:
            table = [list(r) for r in raw]
            rows = np.empty((len(table), len(names)), dtype=object)
            for i, row in enumerate(table):
                if len(row) != len(names):
                    raise ParameterError(
                        f"sample {i} has {len(row)} values for {len(names)} columns"
                    )
                for j, (name, is_option) in enumerate(zip(names, options, strict=True)):
                    value = row[j]
                    if is_option:
                        if not isinstance(value, str):
                            raise ParameterError(
                                f"sample {i}: option {name} must be a string, got {value!r}"
                            )
                        rows[i, j] = value
                    else:
                        rows[i, j] = _finite(value, name, f"sample {i}: {parameter_label(name)}")
        if rows.ndim != 2 or rows.shape[1] != len(names):
            raise ParameterError(
                f"design rows must have shape (n_samples, {len(names)}) for columns "
                f"{', '.join(names)}, got shape {rows.shape}"
            )
        if rows.shape[0] == 0:
            raise ParameterError("a design needs at least one sample (row)")
        if rows.dtype != object:
            bad = np.argwhere(~np.isfinite(rows))
            if bad.size:
                i, j = (int(x) for x in bad[0])
                raise ParameterError(
                    f"sample {i}: {parameter_label(names[j])} = {rows[i, j]!r} is not finite"
                )
        rows.setflags(write=False)
        return rows

    # -- constructors ------------------------------------------------------------
    @classmethod
    def from_list(cls, rows: Sequence[Mapping[str, Any]]) -> Design:
        """A design of the given samples, in order (method ``list``).

        Parameters
        ----------
        rows : sequence of mapping
            One mapping ``{name: value}`` per sample; names are paper symbols or
            descriptive names, the same set in every sample (the columns follow the
            first sample's order). Numeric parameters take finite numbers [units of
            the parameter table]; options take strings (``{"axial": "free"}``; a
            number for an option that allows one is stored as its ``repr``).

        Raises
        ------
        ParameterError
            No samples, an unknown name, two names for one parameter, a sample with
            other names than the first, or a value that is not a finite number.
        """
        if isinstance(rows, Mapping) or not isinstance(rows, Sequence) or not rows:
            raise ParameterError(
                "a list design needs a non-empty sequence of samples {name: value}"
            )
        _check_size(len(rows), "a list design")
        names: tuple[str, ...] | None = None
        table: list[list[Any]] = []
        for i, row in enumerate(rows):
            if not isinstance(row, Mapping):
                raise ParameterError(f"sample {i} must be a mapping {{name: value}}, got {row!r}")
            symbols = resolve_names(list(row), f"sample {i}: ")
            values = dict(zip(symbols, row.values(), strict=True))
            if names is None:
                names = symbols
            elif set(symbols) != set(names):
                missing = [n for n in names if n not in values]
                extra = [n for n in symbols if n not in names]
                raise ParameterError(
                    f"sample {i} names other parameters than sample 0: missing "
                    f"{', '.join(missing) or 'none'}, extra {', '.join(extra) or 'none'}"
                )
            cells = []
            for name in names:
                value = values[name]
                if name in _OPTION_NAMES and isinstance(value, numbers.Real) and not isinstance(
                    value, bool
                ):
                    value = repr(float(value))
                cells.append(value)
            table.append(cells)
        assert names is not None
        return cls(names, _object_or_float(names, table), "list", None, {})

    @classmethod
    def grid(cls, axes: Mapping[str, Sequence[float]]) -> Design:
        """The full-factorial grid of the given values (method ``grid``).

        Parameters
        ----------
        axes : mapping of str to sequence of float
            ``{name: [v1, v2, ...]}`` [units of each parameter]: distinct, finite
            values that each lie in the parameter's valid range.

        Returns
        -------
        Design
            ``prod(len(values))`` samples in row-major order: the **last** name
            varies fastest (as ``itertools.product``), the first slowest. ``ranges``
            holds the span (min, max) of each axis.

        Raises
        ------
        ParameterError
            No axes, an empty axis, an option, a repeated value, a non-finite value or
            one outside the parameter's valid range.
        """
        if not isinstance(axes, Mapping) or not axes:
            raise ParameterError("a grid needs a non-empty mapping {name: [values]}")
        keys = list(axes)
        names = resolve_names(keys, "grid: ")
        columns: list[list[float]] = []
        for key, name in zip(keys, names, strict=True):
            if name in _OPTION_NAMES:
                raise ParameterError(
                    f"grid: option {name} cannot be a grid axis; give option values in a "
                    "list or CSV design"
                )
            values = axes[key]
            if isinstance(values, str | bytes) or not isinstance(values, Sequence) or not values:
                raise ParameterError(
                    f"grid: {parameter_label(name)} needs a non-empty list of values, got "
                    f"{values!r}"
                )
            _check_size(len(values), f"grid axis {parameter_label(name)}")
            column = [_finite(v, name, f"grid: value of {parameter_label(name)}") for v in values]
            for x in column:
                _check_in_bounds(name, x, "grid")
            if len(set(column)) != len(column):
                dup = next(x for x, c in collections.Counter(column).items() if c > 1)
                raise ParameterError(f"grid: {parameter_label(name)} repeats the value {dup!r}")
            columns.append(column)
        _check_size(math.prod(len(c) for c in columns), "grid " + " x ".join(
            f"{len(c)} ({parameter_label(n)})" for n, c in zip(names, columns, strict=True)))
        rows = np.array(list(itertools.product(*columns)), dtype=float)
        spans = {n: (min(c), max(c)) for n, c in zip(names, columns, strict=True)}
        return cls(names, rows, "grid", None, spans)

    @classmethod
    def random(cls, n: int, ranges: RangesLike, seed: int = 0) -> Design:
        """``n`` independent uniform samples in the ranges (method ``random``).

        Parameters
        ----------
        n : int
            Number of samples (>= 1).
        ranges : mapping or sequence of str
            ``{name: (low, high)}`` [units of each parameter], or a list of names
            whose physical range (Table 1) is used. Both ends must be valid values of
            the parameter, ``low < high``.
        seed : int
            Seed of ``numpy.random.default_rng`` (>= 0); the same seed gives the same rows.

        Raises
        ------
        ParameterError
            A bad ``n`` or seed, an unknown name, an option, an unordered, non-finite
            or out-of-bounds range, or a name without a physical range.
        """
        n, seed, checked = cls._sampled_args("random", n, ranges, seed)
        unit = np.random.default_rng(seed).random((n, len(checked)))
        return cls(tuple(checked), _scaled(unit, checked), "random", seed, checked)

    @classmethod
    def latin_hypercube(cls, n: int, ranges: RangesLike, seed: int = 0) -> Design:
        """A Latin-hypercube design of ``n`` samples (method ``latin_hypercube``).

        Each range is cut into ``n`` equal bins and each bin holds exactly one sample,
        placed at random within it (``scipy.stats.qmc.LatinHypercube``, scrambled,
        seeded with ``numpy.random.default_rng(seed)``).

        Parameters
        ----------
        n : int
            Number of samples (>= 1).
        ranges : mapping or sequence of str
            As for :meth:`random`.
        seed : int
            Seed (>= 0); the same seed gives the same rows.

        Raises
        ------
        ParameterError
            As for :meth:`random`.
        """
        from scipy.stats import qmc

        n, seed, checked = cls._sampled_args("latin_hypercube", n, ranges, seed)
        engine = qmc.LatinHypercube(
            len(checked), scramble=True, **{_rng_keyword(): np.random.default_rng(seed)}
        )
        unit = engine.random(n)
        return cls(tuple(checked), _scaled(unit, checked), "latin_hypercube", seed, checked)

    @classmethod
    def sobol(cls, n: int, ranges: RangesLike, seed: int = 0) -> Design:
        """The first ``n`` points of a scrambled Sobol' sequence (method ``sobol``).

        ``n`` must be a power of two: only then are the points balanced (each of the
        ``n`` equal bins of every range holds one point), and scipy warns otherwise;
        the design refuses other ``n`` rather than silence that warning. The sequence
        is ``scipy.stats.qmc.Sobol`` with Owen scrambling seeded with
        ``numpy.random.default_rng(seed)``, drawn with ``random_base2``.

        Parameters
        ----------
        n : int
            Number of samples, a power of two (1, 2, 4, ...).
        ranges : mapping or sequence of str
            As for :meth:`random`.
        seed : int
            Seed of the scrambling (>= 0); the same seed gives the same rows.

        Raises
        ------
        ParameterError
            As for :meth:`random`, and when ``n`` is not a power of two.
        """
        from scipy.stats import qmc

        n, seed, checked = cls._sampled_args("sobol", n, ranges, seed)
        if n & (n - 1):
            lower = 1 << (n.bit_length() - 1)
            raise ParameterError(
                f"a Sobol' design needs a number of samples that is a power of two (its "
                f"balance properties hold only then), got {n}; use {lower} or {2 * lower}, "
                "or method latin_hypercube"
            )
        engine = qmc.Sobol(
            len(checked), scramble=True, **{_rng_keyword(): np.random.default_rng(seed)}
        )
        unit = engine.random_base2(n.bit_length() - 1)
        return cls(tuple(checked), _scaled(unit, checked), "sobol", seed, checked)

    @staticmethod
    def _sampled_args(
        method: str, n: Any, ranges: Any, seed: Any
    ) -> tuple[int, int, dict[str, tuple[float, float]]]:
        return (
            _count(n, f"number of samples of a {method} design", 1, MAX_SAMPLES),
            _count(seed, f"seed of a {method} design", 0, name="seed"),
            resolve_ranges(ranges),
        )

    # -- use -----------------------------------------------------------------------
    def __len__(self) -> int:
        return int(self.rows.shape[0])

    def sample(self, i: int) -> dict[str, Any]:
        """Sample ``i`` as ``{symbol: value}``: floats [table units], option strings.

        Raises
        ------
        IndexError
            If ``i`` is not a sample index.
        """
        if not -len(self) <= i < len(self):
            raise IndexError(f"sample {i} is out of range for a design of {len(self)} samples")
        return {
            name: value if name in _OPTION_NAMES else float(value)
            for name, value in zip(self.names, self.rows[i], strict=True)
        }

    def to_parameters(self, base: Parameters) -> list[Parameters | ParameterError]:
        """Every sample applied to ``base``, in order.

        Parameters
        ----------
        base : Parameters
            The parameter set that the samples override.

        Returns
        -------
        list of Parameters or ParameterError
            ``base.with_values(**sample(i))`` for each sample, or, for a sample whose
            values are invalid (``mu = -1``, ``a_R <= A``), the
            :class:`~morphowound.ParameterError` that validation raised, so that a
            sweep can record the sample as invalid and go on.
        """
        out: list[Parameters | ParameterError] = []
        for i in range(len(self)):
            try:
                out.append(base.with_values(**self.sample(i)))
            except ParameterError as exc:
                out.append(exc)
        return out

    def fingerprint(self) -> str:
        """A stable SHA-256 hex digest of the names, values, method, seed and ranges.

        Values enter as their exact ``repr`` (shortest round-trip form of the float),
        so any change of a value, a name, the order, the method, the seed or a range
        changes the fingerprint; it does not depend on the process, the platform's
        hash seed or the numpy version.
        """
        rows = [
            [value if name in _OPTION_NAMES else repr(float(value))
             for name, value in zip(self.names, row, strict=True)]
            for row in self.rows
        ]
        payload = {
            "format": _FINGERPRINT_FORMAT,
            "method": self.method,
            "seed": self.seed,
            "names": list(self.names),
            "rows": rows,
            "ranges": [[k, repr(lo), repr(hi)] for k, (lo, hi) in sorted(self.ranges.items())],
        }
        text = json.dumps(payload, sort_keys=True, separators=(",", ":"), ensure_ascii=True)
        return hashlib.sha256(text.encode("ascii")).hexdigest()

    def to_csv(self, path: str | os.PathLike[str]) -> Path:
        """Write the samples to a CSV file (atomically) that :func:`read_design` reads back.

        The header holds the symbols, each row one sample with exact float ``repr``
        values, so the values round-trip bit for bit. The method, seed and ranges are
        not kept: the file reads back as a ``list`` design.

        Returns
        -------
        pathlib.Path
            The file written.
        """
        def write(tmp: str) -> None:
            with open(tmp, "w", newline="", encoding="utf-8") as fh:
                writer = csv.writer(fh, lineterminator="\n")
                writer.writerow(self.names)
                for i in range(len(self)):
                    writer.writerow(
                        v if isinstance(v, str) else repr(v) for v in self.sample(i).values()
                    )

        return atomic_write(path, write)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Design):
            return NotImplemented
        return self.fingerprint() == other.fingerprint()

    def __hash__(self) -> int:
        return hash(self.fingerprint())

    def __repr__(self) -> str:
        seed = f", seed={self.seed}" if self.seed is not None else ""
        return f"Design({self.method}, {len(self)} samples of {', '.join(self.names)}{seed})"


def _object_or_float(names: tuple[str, ...], table: list[list[Any]]) -> Any:
    """Rows as given for option columns; a float array when there are none."""
    if any(n in _OPTION_NAMES for n in names):
        return table
    for i, row in enumerate(table):
        for name, value in zip(names, row, strict=True):
            _finite(value, name, f"sample {i}: {parameter_label(name)}")
    return np.array(table, dtype=float)


# -- files -----------------------------------------------------------------------
def read_design(path: str | os.PathLike[str]) -> Design:
    """Read a design from a ``.csv`` or a ``.toml`` file.

    CSV: a header of parameter symbols or descriptive names (and options), one row
    per sample in sample order, values in the units of the parameter table. Every
    cell must be filled; parameter cells must be finite numbers, option cells are
    kept as strings. Gives a ``list`` design.

    TOML: ``method`` (``random``, ``latin_hypercube``, ``sobol`` or ``grid``),
    ``number`` (samples; not for ``grid``), ``seed`` (default 0; not for ``grid``) and
    ``ranges``: a table ``{name = [low, high]}``, or an array of names for their
    physical ranges; for ``grid`` a table ``{name = [v1, v2, ...]}``.

    Raises
    ------
    ParameterError
        Naming the file (and, for CSV, the line and column): a missing file, another
        suffix, an unknown or repeated column, an empty or non-numeric cell, no
        samples, unknown TOML keys, or anything the constructors refuse.
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in (".csv", ".toml"):
        raise ParameterError(f"design file {str(p)!r}: expected a .csv or .toml file")
    text = read_text(p, f"design file {str(p)!r}")
    return _read_csv(p, text) if suffix == ".csv" else _read_toml(p, text)


def _read_csv(path: Path, text: str) -> Design:
    where = f"design file {str(path)!r}"
    reader = csv.reader(text.splitlines())
    header: list[str] | None = None
    names: tuple[str, ...] = ()
    table: list[list[Any]] = []
    try:
        for cells in reader:
            line = reader.line_num
            if not cells or (len(cells) == 1 and not cells[0].strip()):
                continue  # a blank line
            cells = [c.strip() for c in cells]
            if header is None:
                header = cells
                names = _csv_header(where, line, header)
                continue
            if len(cells) != len(header):
                raise ParameterError(
                    f"{where}, line {line}: {len(cells)} cells, the header has {len(header)}"
                )
            row: list[Any] = []
            for j, (name, cell) in enumerate(zip(names, cells, strict=True), start=1):
                at = f"{where}, line {line}, column {j} ({header[j - 1]})"
                if not cell:
                    raise ParameterError(f"{at}: empty cell; every sample needs every value")
                if name in _OPTION_NAMES:
                    row.append(cell)
                    continue
                try:
                    x = float(cell)
                except ValueError:
                    raise ParameterError(f"{at}: {cell!r} is not a number") from None
                if not math.isfinite(x):
                    raise ParameterError(f"{at}: {cell!r} is not a finite number")
                row.append(x)
            table.append(row)
            if len(table) > MAX_SAMPLES:
                raise ParameterError(
                    f"{where}: more than {MAX_SAMPLES:,} samples (MAX_SAMPLES: each sample is "
                    "one run of the model); split the sweep"
                )
    except csv.Error as exc:
        raise ParameterError(f"{where}, line {reader.line_num}: {exc}") from None
    if header is None:
        raise ParameterError(f"{where} is empty: expected a header of parameter names")
    if not table:
        raise ParameterError(f"{where} has a header but no samples (rows)")
    return Design(names, _object_or_float(names, table), "list", None, {})


def _csv_header(where: str, line: int, header: list[str]) -> tuple[str, ...]:
    seen: dict[str, int] = {}
    names = []
    for j, raw in enumerate(header, start=1):
        at = f"{where}, line {line}, column {j}"
        if not raw:
            raise ParameterError(f"{at}: empty column name in the header")
        try:
            symbol = resolve_name(raw)
        except ParameterError as exc:
            raise ParameterError(f"{at}: {exc}") from None
        if symbol in seen:
            k = seen[symbol]
            raise ParameterError(
                f"{at}: column {raw!r} repeats column {k} ({header[k - 1]!r}): both name "
                f"{parameter_label(symbol)}"
            )
        seen[symbol] = j
        names.append(symbol)
    return tuple(names)


def _read_toml(path: Path, text: str) -> Design:
    where = f"design file {str(path)!r}"
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{where} is not valid TOML: {exc}") from None
    unknown = [k for k in data if k not in _TOML_KEYS]
    if unknown:
        raise ParameterError(
            f"{where}: unknown keys {', '.join(map(repr, unknown))}; expected "
            f"{', '.join(_TOML_KEYS)}"
        )
    choices = ("random", "latin_hypercube", "sobol", "grid")
    method = data.get("method")
    if method not in choices:
        got = "none" if method is None else repr(method)
        raise ParameterError(
            f"{where}: method must be one of {', '.join(choices)}, got {got} "
            "(a list of samples is a CSV file)"
        )
    if "ranges" not in data:
        raise ParameterError(f"{where}: no ranges given")
    ranges = data["ranges"]
    try:
        if method == "grid":
            for key in ("number", "seed"):
                if key in data:
                    raise ParameterError(
                        f"{key} is not used by a grid (its size is the product of the axes)"
                    )
            if not isinstance(ranges, Mapping):
                raise ParameterError(
                    f"a grid needs a [ranges] table {{name = [v1, v2, ...]}}, got {ranges!r}"
                )
            return Design.grid(ranges)
        if "number" not in data:
            raise ParameterError(f"number (of samples) is required by method {method}")
        constructor = {
            "random": Design.random,
            "latin_hypercube": Design.latin_hypercube,
            "sobol": Design.sobol,
        }[method]
        return constructor(data["number"], ranges, data.get("seed", 0))
    except ParameterError as exc:
        raise ParameterError(f"{where}: {exc}") from None
