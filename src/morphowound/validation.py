"""The checks of arguments and options, in one place: the library, the CLI and the explorer
use these.

Each check returns the value in its checked form (a float, an int, an array of times,
a path) or raises :class:`~morphowound.ParameterError` whose message names the
argument, the value given and the valid range, and whose fields say the same for
programs: ``err.name``, ``err.value``, ``err.valid``.

``name`` is what the caller calls the argument (``until``, ``workers``, ``mu``,
``Cut.radius``); ``what``, where given, is the text the message starts with when it
should say more than the name (``sample 3: mu (shear_modulus)``).

This module imports only :mod:`morphowound.errors` (and NumPy), so that every layer
may use it: parameters, protocols, the simulation, the studies, the CLI.

>>> from morphowound.validation import check_number
>>> check_number(0.3, "mu", low=0.0, low_open=True, unit="MPa")
0.3
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .errors import ParameterError

__all__ = [
    "DEFAULT_OUTPUTS",
    "MAX_OUTPUTS",
    "MAX_UNTIL",
    "check_choice",
    "check_executor",
    "check_integer",
    "check_number",
    "check_output_path",
    "check_positive",
    "check_threads",
    "check_times",
    "check_until",
    "default_threads",
    "range_text",
    "with_context",
]

Array = npt.NDArray[np.float64]

#: The last end time of a run [day]: a century of remodelling; beyond it a run would not
#: end in time (``simulate(until=)``, sweeps, studies).
MAX_UNTIL = 36500.0
#: Output times of one run at most.
MAX_OUTPUTS = 100_000
#: The default output times: every 0.25 day, or until/400 for runs longer than 100 days.
DEFAULT_OUTPUTS = 400


def range_text(low: float = -math.inf, high: float = math.inf, *, low_open: bool = False,
               high_open: bool = False) -> str:
    """``[0, inf)``, ``(0, 1.325]``: an interval as text (an infinite end is always open)."""
    lo = "(" if low_open or math.isinf(low) else "["
    hi = ")" if high_open or math.isinf(high) else "]"
    low_s = "-inf" if math.isinf(low) else f"{low:g}"
    high_s = "inf" if math.isinf(high) else f"{high:g}"
    return f"{lo}{low_s}, {high_s}{hi}"


def with_context(exc: ParameterError, context: str) -> ParameterError:
    """The error ``exc`` with ``"<context>: "`` before its message, its fields kept (for
    re-raising with the file or the sample that it came from)."""
    return type(exc)(f"{context}: {exc}", name=exc.name, value=exc.value, valid=exc.valid)


def _unit(unit: str) -> str:
    return f" {unit}" if unit else ""


def check_number(value: Any, name: str, *, low: float = -math.inf, high: float = math.inf,
                 low_open: bool = False, high_open: bool = False, unit: str = "",
                 what: str | None = None, infinite_ok: bool = False) -> float:
    """``value`` as a float within [low, high] (``*_open``: the end excluded) [unit].

    Refuses what is not a real number (a bool, a string, None), NaN, infinities (unless
    ``infinite_ok``; then an infinite value must still lie in the range) and values
    outside the range.
    """
    what = what or name
    valid = range_text(low, high, low_open=low_open, high_open=high_open) + _unit(unit)
    bounded = math.isfinite(low) or math.isfinite(high) or bool(unit)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        kind = "a number in " + valid if bounded else "a finite number"
        raise ParameterError(f"{what} must be {kind}, got {value!r}",
                             name=name, value=value, valid=valid)
    try:
        x = float(value)
    except OverflowError:  # an int beyond a float (10**400)
        digits = len(str(abs(int(value))))  # type: ignore[call-overload]
        raise ParameterError(f"{what} = an integer of {digits} digits is "
                             f"not finite as a float; valid range {valid}",
                             name=name, value=value, valid=valid) from None
    if math.isnan(x) or (math.isinf(x) and not infinite_ok):
        raise ParameterError(f"{what} = {value!r} is not finite"
                             + (f"; valid range {valid}" if bounded else ""),
                             name=name, value=value, valid=valid)
    ok = (low < x if low_open else low <= x) and (x < high if high_open else x <= high)
    if not ok:
        if math.isinf(high) or math.isinf(low):  # one bound: say it as a comparison
            op, end = ((">" if low_open else ">=", low) if math.isinf(high)
                       else ("<" if high_open else "<=", high))
            need = f"must be {op} {end:g}{_unit(unit)}"
        else:
            need = f"is outside its valid range {valid}"
        raise ParameterError(f"{what} = {value!r}{_unit(unit)} {need}", name=name, value=value,
                             valid=valid)
    return x


def check_positive(value: Any, name: str, *, unit: str = "", what: str | None = None) -> float:
    """``value`` as a finite float > 0 [unit]."""
    return check_number(value, name, low=0.0, low_open=True, unit=unit, what=what)


def check_integer(value: Any, name: str, *, low: int | None = None, high: int | None = None,
                  what: str | None = None, limit: str = "") -> int:
    """``value`` as an int in [low, high] (a bool or a float such as 2.0 is refused).

    ``limit`` says where ``high`` comes from, in the message (``MAX_SAMPLES: each sample is
    one run of the model``).
    """
    what = what or name
    floor = "an integer" + (f" >= {low}" if low is not None else "")
    valid = floor if high is None else (f"an integer in [{low}, {high}]" if low is not None
                                        else f"an integer <= {high}")
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or (
            low is not None and int(value) < low):
        raise ParameterError(f"{what} must be {floor}, got {value!r}", name=name, value=value,
                             valid=valid)
    if high is not None and int(value) > high:
        note = f" ({limit})" if limit else ""
        raise ParameterError(f"{what} = {value!r} is beyond the limit of {high:,}{note}",
                             name=name, value=value, valid=valid)
    return int(value)


def check_choice(value: Any, name: str, choices: Sequence[str], *, what: str | None = None
                 ) -> str:
    """``value`` if it is one of ``choices``."""
    valid = ", ".join(choices)
    if not isinstance(value, str) or value not in choices:
        raise ParameterError(f"{what or name} {value!r} is unknown; choose one of {valid}",
                             name=name, value=value, valid=valid)
    return value


def check_until(until: Any, name: str = "until") -> float:
    """The end time of a run [day]: a finite number > 0, at most :data:`MAX_UNTIL`."""
    valid = f"(0, {MAX_UNTIL:g}] day"
    if isinstance(until, bool) or not isinstance(until, (int, float, np.floating, np.integer)
                                                 ) or not (math.isfinite(until) and until > 0):
        raise ParameterError(f"{name} = {until!r} must be a finite time > 0 [day]",
                             name=name, value=until, valid=valid)
    if until > MAX_UNTIL:
        raise ParameterError(f"{name} = {until!r} day is beyond the {MAX_UNTIL:g}-day limit "
                             "(a century: the tissue is at steady state long before)",
                             name=name, value=until, valid=valid)
    return float(until)


def check_times(times: Sequence[float] | Array | None, until: Any) -> Array:
    """The output times [day] of a run to ``until`` [day]: checked, or the default.

    ``until`` must pass :func:`check_until`. ``times`` must be a non-empty sequence of at
    most :data:`MAX_OUTPUTS` finite times, strictly increasing within [0, until]; ``None``
    gives every 0.25 day (at most :data:`DEFAULT_OUTPUTS` + 1 times, evenly spaced).
    The errors name ``until`` or ``times``.
    """
    check_until(until)
    if times is None:
        return np.linspace(0.0, until, min(max(round(until * 4), 1), DEFAULT_OUTPUTS) + 1)
    valid = f"a strictly increasing list of at most {MAX_OUTPUTS} times in [0, {until}] day"
    if isinstance(times, (str, bytes)):
        raise ParameterError(f"times = {times!r} must be a sequence of numbers [day]",
                             name="times", value=times, valid=valid)
    try:
        t = np.asarray(times, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"times = {times!r} must be a sequence of numbers [day]",
                             name="times", value=times, valid=valid) from None
    if t.ndim != 1 or t.size == 0 or not np.all(np.isfinite(t)):
        raise ParameterError("times must be a non-empty list of finite times [day]",
                             name="times", value=times, valid=valid)
    if t.size > MAX_OUTPUTS:
        raise ParameterError(f"times has {t.size} entries; at most {MAX_OUTPUTS} output times",
                             name="times", value=f"{t.size} times", valid=valid)
    if np.any(np.diff(t) <= 0) or t[0] < 0 or t[-1] > until:
        raise ParameterError(
            f"times must increase strictly within [0, until = {until}] day; got {t.tolist()}",
            name="times", value=t.tolist(), valid=valid)
    return t


def default_threads() -> int:
    """The cores this process may use (the default number of threads of a batch)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def check_threads(threads: Any, name: str = "workers") -> int:
    """The number of threads of a batch in this process: an integer >= 1, or every core
    (:func:`default_threads`) for None."""
    if threads is None:
        return default_threads()
    valid = "an integer >= 1 (or None: every core)"
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
        raise ParameterError(f"{name} = {threads!r} must be {valid}", name=name, value=threads,
                             valid=valid)
    return int(threads)


def check_executor(executor: Any) -> None:
    """Refuse an ``executor`` that is neither None nor a :class:`concurrent.futures.Executor`
    (anything with ``submit``: a process pool, Dask's ``Client.get_executor()``)."""
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise ParameterError(f"executor = {executor!r} is not an Executor (no submit method)",
                             name="executor", value=executor,
                             valid="a concurrent.futures.Executor or None")


def check_output_path(path: Any, name: str, *, kind: str = "file",
                      suffixes: Sequence[str] = (), parents: bool = False,
                      error: type[ParameterError] = ParameterError) -> Path:
    """Refuse an output path before any work, so that a refused command writes nothing.

    Parameters
    ----------
    path : str or os.PathLike
        The file or folder to write.
    name : str
        The argument or option that gave it (``out``, ``--plot``, ``store``).
    kind : {"file", "folder"}
        A file: not empty, not ending in a separator, not an existing folder, with one of
        ``suffixes`` (when given), in an existing writable folder. A folder: not empty,
        not an existing file, writable if it exists.
    parents : bool
        A folder only: a missing folder is fine when its nearest existing ancestor is a
        writable folder (it is created when the first file is written); without
        ``parents`` the folder that holds it must exist.
    error : type
        The error class raised for an existing path of the wrong kind (a sweep store
        that is a file raises ``SweepStoreError``).

    Returns
    -------
    pathlib.Path
    """
    if kind not in ("file", "folder"):
        raise ValueError(f"kind = {kind!r}: 'file' or 'folder'")
    given = "a file name" if kind == "file" else "a folder"
    if not isinstance(path, (str, os.PathLike)):
        raise ParameterError(f"{name} = {path!r} must be a path ({given})", name=name,
                             value=path, valid=given)
    text = os.fspath(path)
    if not str(text).strip():
        raise ParameterError(f"{name} is empty; give {given}", name=name, value=text,
                             valid=given)
    target = Path(text)
    if kind == "file":
        if str(text).endswith(("/", "\\")):
            raise ParameterError(f"{name} {text} ends with a separator; give a file name",
                                 name=name, value=text, valid=given)
        valid = ", ".join("." + s for s in suffixes)
        if suffixes and target.suffix.lower().lstrip(".") not in suffixes:
            raise ParameterError(f"{name} {text}: the file must end in {valid}", name=name,
                                 value=text, valid=f"a file ending in {valid}")
        folder = target.parent if str(target.parent) else Path(".")
        if not folder.is_dir():
            raise ParameterError(f"{name} {text}: the folder {folder} does not exist",
                                 name=name, value=text, valid="a file in an existing folder")
        if not os.access(folder, os.W_OK | os.X_OK):
            raise ParameterError(f"{name} {text}: the folder {folder} is not writable",
                                 name=name, value=text, valid="a file in a writable folder")
        if target.is_dir():
            raise error(f"{name} {text} is a folder; give a file name", name=name,
                        value=text, valid=given)
        return target
    if target.exists() and not target.is_dir():
        raise error(f"{name} {text} is a file; give a folder", name=name, value=text,
                    valid=given)
    parent = target if target.exists() else target.parent
    if parents:
        while not parent.exists() and parent.parent != parent:
            parent = parent.parent
        if not parent.is_dir():
            raise ParameterError(f"{name} {text}: {parent} is a file, not a folder",
                                 name=name, value=text, valid=given)
    elif not parent.is_dir():
        raise ParameterError(f"{name} {text}: the folder {parent} does not exist", name=name,
                             value=text, valid="a folder in an existing folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ParameterError(f"{name} {text}: the folder {parent} is not writable",
                             name=name, value=text, valid="a writable folder")
    return target


def _times_text(t: Array) -> str:
    """``5 (5, 10, 15, 20, 25 day)`` or ``26 (0 to 25 day, 1 day apart)``."""
    t = np.asarray(t, dtype=float)
    if t.size <= 6:
        return f"{t.size} ({', '.join(f'{v:g}' for v in t)} day)"
    steps = np.diff(t)
    apart = (f", {steps[0]:g} day apart" if np.allclose(steps, steps[0], rtol=1e-9, atol=0)
             else "")
    return f"{t.size} ({t[0]:g} to {t[-1]:g} day{apart})"


def _json_or_text(text: Any) -> Any:
    import json

    try:
        return json.loads(text) if isinstance(text, str) else text
    except ValueError:
        return text


def _mapping_difference(what: str, old: Any, new: Any) -> str:
    """Which keys of two JSON objects differ, with both values."""
    if not (isinstance(old, dict) and isinstance(new, dict)):
        return f"{what} differs: the store has {old!r}, this sweep {new!r}"
    flat_old = {**old.get("values", {}), **old.get("options", {})} if "values" in old else old
    flat_new = {**new.get("values", {}), **new.get("options", {})} if "values" in new else new
    keys = [k for k in dict.fromkeys([*flat_old, *flat_new]) if flat_old.get(k) != flat_new.get(k)]
    if not keys:
        return f"{what} differs"
    shown = "; ".join(f"{k}: the store has {flat_old.get(k, 'none')!r}, this sweep "
                      f"{flat_new.get(k, 'none')!r}" for k in keys[:3])
    more = f" (and {len(keys) - 3} more)" if len(keys) > 3 else ""
    return f"{what} differs in {shown}{more}"


def sweep_store_difference(old: Any, new: Any) -> str | None:
    """What differs between the sweep a Zarr store holds (``old``, its Dataset) and the
    sweep about to run (``new``, its template Dataset), in words: the first of the
    output times [day], the outputs, the end time [day], the protocol, the base
    parameters, the simulate options, the design (method, seed, samples, columns and
    their values) and the morphowound version that differs, with both values; None when
    none of these does (then something the store's fingerprint alone records differs)."""
    if old.sizes.get("time") != new.sizes.get("time") or not np.array_equal(
            np.asarray(old["time"].values, dtype=float), np.asarray(new["time"].values,
                                                                    dtype=float)):
        return (f"the output times differ: the store has {_times_text(old['time'].values)}, "
                f"this sweep {_times_text(new['time'].values)}")
    series = {"status", "message", "done", "steady_state_time"}
    old_out = [v for v in old.data_vars if v not in series]
    new_out = [v for v in new.data_vars if v not in series]
    if sorted(old_out) != sorted(new_out):
        return (f"the outputs differ: the store has {', '.join(map(str, old_out))}; this "
                f"sweep {', '.join(map(str, new_out))}")
    a, b = old.attrs, new.attrs
    if a.get("until_day") != b.get("until_day"):
        return (f"the end time differs: the store's runs end at day {a.get('until_day')}, "
                f"this sweep's at day {b.get('until_day')}")
    for key, what in (("protocol", "the protocol"), ("base_parameters", "the base parameter set"),
                      ("simulate_options", "the simulate options (tolerances, grid, time "
                                           "limit)")):
        if a.get(key) != b.get(key):
            return _mapping_difference(what, _json_or_text(a.get(key)), _json_or_text(b.get(key)))
    for key, what in (("design_method", "the design method"), ("design_seed", "the design seed")):
        if a.get(key) != b.get(key):
            return f"{what} differs: the store has {a.get(key)!r}, this sweep {b.get(key)!r}"
    if old.sizes.get("sample") != new.sizes.get("sample"):
        return (f"the number of samples differs: the store has {old.sizes.get('sample')}, "
                f"this sweep {new.sizes.get('sample')}")
    columns = [c for c in new.coords if c not in ("sample", "time")]
    old_columns = [c for c in old.coords if c not in ("sample", "time")]
    if sorted(map(str, columns)) != sorted(map(str, old_columns)):
        return (f"the design's columns differ: the store has {', '.join(map(str, old_columns))}"
                f"; this sweep {', '.join(map(str, columns))}")
    for c in columns:
        x, y = old[c].values, new[c].values
        if x.shape != y.shape or not all(str(u) == str(v) for u, v in zip(x, y, strict=True)):
            i = next((k for k, (u, v) in enumerate(zip(x, y, strict=True)) if str(u) != str(v)),
                     0)
            return (f"the design's values of {c} differ (sample {i}: the store has {x[i]}, "
                    f"this sweep {y[i]})")
    if a.get("source") != b.get("source"):
        return (f"the morphowound version differs: the store was made by {a.get('source')}, "
                f"this is {b.get('source')}")
    return None
