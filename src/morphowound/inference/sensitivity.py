"""Global sensitivity of the model: Sobol' indices and Morris screening, through SALib.

:func:`sensitivity` samples the parameter ranges with SALib (Saltelli's extension of a
scrambled Sobol' sequence, or Morris trajectories), runs every sample through
:func:`morphowound.sweep` (batched on every core, on any executor, into a resumable
Zarr store), and analyses each output at each output time with SALib:

* ``method="sobol"``: first-order ``S1``, total ``ST`` and second-order ``S2`` indices
  with the half-widths of their bootstrap confidence intervals (``*_conf``);
* ``method="morris"``: ``mu_star`` (the mean absolute elementary effect), its
  confidence half-width ``mu_star_conf``, ``sigma`` (their standard deviation) and the
  signed mean ``mu``, in the units of the output.

Ranges are ``{name: (low, high)}`` [units of the parameter table] or a list of names
(their physical ranges, Table 1), resolved exactly as :mod:`morphowound.designs` does.

Failed samples (a run that fails, a sample that is not a valid parameter set, a wound
that closes before an output time) have no value there, and SALib cannot take a gap.
With ``on_failure="refuse"`` (the default) the indices of every output time at which
any run has no value are NaN, and the Dataset says how many runs, which statuses and
why (``note``, ``runs_missing``, ``failure_reasons``); nothing is dropped. With
``on_failure="drop"`` the Saltelli groups (Sobol') or Morris trajectories that hold a
run without a value are left out, and ``groups_used`` says how many remain: the indices
then describe the part of the ranges where the model gives a value, not the whole.
See docs/sensitivity.md.

>>> from morphowound.inference.sensitivity import sensitivity
>>> ds = sensitivity({"f": (0.1, 0.3), "mu": (0.1, 0.3)}, n=64, times=[10, 25])  # doctest: +SKIP
>>> ds.ST.sel(output="wound_radius", time=25)                                     # doctest: +SKIP
"""

from __future__ import annotations

import json
import math
import numbers
import re
import time as _time
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._version import __version__
from ..errors import ParameterError
from ..parameters import Parameters
from ..validation import check_choice, check_integer

if TYPE_CHECKING:
    import xarray as xr

    from ..protocols import Protocol

__all__ = [
    "DEFAULT_N",
    "MAX_RESAMPLES",
    "METHODS",
    "MORRIS_INDICES",
    "ON_FAILURE",
    "SCALAR_OUTPUTS",
    "SOBOL_INDICES",
    "load_spec",
    "report",
    "sensitivity",
    "summary",
]

#: The methods of :func:`sensitivity`.
METHODS: tuple[str, ...] = ("sobol", "morris")
#: What to do with runs that give no value (see the module docstring).
ON_FAILURE: tuple[str, ...] = ("refuse", "drop")
#: Outputs of a run that are one number, not a series over time.
SCALAR_OUTPUTS: tuple[str, ...] = ("steady_state_time",)
#: Default ``n``: base samples of Saltelli's scheme, or Morris trajectories.
DEFAULT_N: dict[str, int] = {"sobol": 256, "morris": 20}
#: Bootstrap resamples at most: SALib draws (runs per index) x resamples numbers for each
#: output and time, so 1e4 already means 10**8 draws for 10**4 base samples; confidence
#: intervals do not improve visibly beyond a few thousand.
MAX_RESAMPLES = 10_000
#: The per-parameter indices of each method.
SOBOL_INDICES: tuple[str, ...] = ("S1", "S1_conf", "ST", "ST_conf")
SOBOL_PAIR_INDICES: tuple[str, ...] = ("S2", "S2_conf")
MORRIS_INDICES: tuple[str, ...] = ("mu_star", "mu_star_conf", "sigma", "mu")

#: A model for the ``model=`` seam: the sample matrix (runs, parameters) [units of the
#: parameter table] to ``{output: values}`` (shape (runs,) or (runs, times)), or an array.
Model = Callable[[np.ndarray], Any]

_LONG = {
    "S1": "first-order Sobol' index",
    "S1_conf": "half-width of the confidence interval of S1",
    "ST": "total Sobol' index",
    "ST_conf": "half-width of the confidence interval of ST",
    "S2": "second-order Sobol' index of the pair (parameter, parameter2)",
    "S2_conf": "half-width of the confidence interval of S2",
    "mu_star": "Morris mu*: mean absolute elementary effect (output change over the range)",
    "mu_star_conf": "half-width of the confidence interval of mu_star",
    "sigma": "Morris sigma: standard deviation of the elementary effects",
    "mu": "Morris mu: mean signed elementary effect",
}
_RESERVED = frozenset({"inputs", "status", "message", "note", "runs_missing", "groups_used",
                       *(_LONG), *(f"{k}_scalar" for k in _LONG)})
_SPEC_KEYS = ("method", "n", "seed", "ranges", "outputs", "times", "until", "second_order",
              "levels", "on_failure", "conf_level", "resamples", "params", "set", "protocol")
_LONG_DECIMAL = re.compile(r"-?\d+\.\d{4,}(?:[eE][+-]?\d+)?")
_CONSTANT_RTOL = 1e-12  # relative spread below which an output counts as constant
#: How a run without a value is named in the notes, by its status.
_STATUS_WORDS = {"success": "ran to the end without this value (stopped at steady state "
                            "before this time, or no steady state reached)"}


# -- checks ----------------------------------------------------------------------------
def _integer(value: Any, what: str, minimum: int) -> int:
    """:func:`~morphowound.validation.check_integer`; ``what``'s first word is the name."""
    return check_integer(value, what.split()[0], low=minimum, what=what)


def _check_method(method: Any) -> str:
    return check_choice(method, "method", METHODS)


def _check_n(method: str, n: Any) -> int:
    if n is None:
        return DEFAULT_N[method]
    if method == "sobol":
        n = _integer(n, "n (base samples of Saltelli's scheme)", 2)
        if n & (n - 1):
            lower = 1 << (n.bit_length() - 1)
            raise ParameterError(
                f"n = {n}: Saltelli's scheme needs a power of two of base samples (the "
                f"balance of the Sobol' sequence holds only then); use {lower} or {2 * lower}")
        return n
    return _integer(n, "n (Morris trajectories)", 2)


# -- sampling: one code path for the model and for any test function -------------------
def _problem(ranges: Mapping[str, tuple[float, float]]) -> dict[str, Any]:
    return {"num_vars": len(ranges), "names": list(ranges),
            "bounds": [[lo, hi] for lo, hi in ranges.values()]}


def _group_size(method: str, d: int, second_order: bool) -> int:
    """Rows of one Saltelli group (one base sample) or of one Morris trajectory."""
    if method == "morris":
        return d + 1
    return 2 * d + 2 if second_order else d + 2


def _check_runs(method: str, n: int, d: int, second_order: bool) -> None:
    """Refuse an ``n`` whose runs (n x the group size) exceed ``designs.MAX_SAMPLES``, before
    SALib allocates the sample."""
    from ..designs import MAX_SAMPLES

    group = _group_size(method, d, second_order)
    runs = n * group
    if runs <= MAX_SAMPLES:
        return
    if method == "sobol":
        top = 1 << max((MAX_SAMPLES // group).bit_length() - 1, 0)
        scheme = (f"N (2D + 2) = {n:,} x {group}" if second_order
                  else f"N (D + 2) = {n:,} x {group}")
        hint = f"n = {top:,} at most for D = {d}{' with' if second_order else ' without'} " \
               "second order"
    else:
        top = MAX_SAMPLES // group
        scheme = f"n (D + 1) = {n:,} x {group}"
        hint = f"n = {top:,} at most for D = {d}"
    raise ParameterError(f"n = {n:,} means {scheme} = {runs:,} runs; at most {MAX_SAMPLES:,} "
                         f"(designs.MAX_SAMPLES: each is one run of the model): {hint}")


def _sample(method: str, ranges: Mapping[str, tuple[float, float]], n: int, seed: int,
            second_order: bool, levels: int) -> np.ndarray:
    """The sample matrix (runs, parameters) [units of the parameter table], in SALib's
    order, clipped to the ranges (so that rounding of ``low + u (high - low)`` cannot step
    outside)."""
    problem = _problem(ranges)
    if method == "sobol":
        from SALib.sample import sobol as sobol_sample

        x = sobol_sample.sample(problem, n, calc_second_order=second_order, scramble=True,
                                seed=seed)
    else:
        from SALib.sample import morris as morris_sample

        x = morris_sample.sample(problem, n, num_levels=levels, seed=seed)
    lo = np.array([r[0] for r in ranges.values()])
    hi = np.array([r[1] for r in ranges.values()])
    return np.clip(np.asarray(x, dtype=float), lo, hi)


# -- evaluation ------------------------------------------------------------------------
class _Evaluation:
    """The outputs of every run, with each run's status and message."""

    def __init__(self, values: dict[str, np.ndarray], status: np.ndarray, message: np.ndarray,
                 times: np.ndarray | None, attrs: dict[str, Any]) -> None:
        self.values = values  # name -> (runs,) for a scalar, (runs, times) for a series
        self.status = status
        self.message = message
        self.times = times
        self.attrs = attrs


def _evaluate_sweep(x: np.ndarray, names: Sequence[str], outputs: Sequence[str],
                    t_out: np.ndarray, until: float, protocol: Protocol | None,
                    base: Parameters | None, executor: Executor | None,
                    store: str | Path | None, chunk_size: int | None, workers: int | None,
                    progress: Callable[[int, int], None] | None,
                    simulate_options: Mapping[str, Any]) -> _Evaluation:
    from ..designs import Design
    from ..sweeps import sweep

    series = [o for o in outputs if o not in SCALAR_OUTPUTS]
    design = Design(tuple(names), x, "list")
    ds = sweep(design, protocol, base=base, until=until, times=[float(t) for t in t_out],
               outputs=series, executor=executor, store=store, chunk_size=chunk_size,
               workers=workers, progress=progress, **simulate_options)
    values = {}
    for name in outputs:
        values[name] = np.asarray(ds[name].values, dtype=float)
    attrs = {k: ds.attrs[k] for k in ("base_parameters", "protocol", "until_day",
                                      "simulate_options", "sweep_fingerprint",
                                      "samples_computed", "samples_reused")}
    attrs["evaluation"] = "morphowound.sweep"
    if store is not None:
        attrs["store"] = str(store)
    return _Evaluation(values, np.asarray(ds.status.values, dtype=object),
                       np.asarray(ds.message.values, dtype=object), t_out, attrs)


def _evaluate_model(model: Model, x: np.ndarray, outputs: Sequence[str],
                    times: np.ndarray | None) -> _Evaluation:
    runs = x.shape[0]
    raw = model(x.copy())
    if not isinstance(raw, Mapping):
        if len(outputs) != 1:
            raise ParameterError(f"the model returned one array for {len(outputs)} outputs "
                                 f"({', '.join(outputs)}); return a mapping {{output: values}}")
        raw = {outputs[0]: raw}
    if set(raw) != set(outputs):
        raise ParameterError(f"the model returned outputs {sorted(raw)}, expected "
                             f"{sorted(outputs)}")
    values: dict[str, np.ndarray] = {}
    for name in outputs:
        v = np.asarray(raw[name], dtype=float)
        n_times = None if times is None else times.size
        if not (v.shape == (runs,) or (v.ndim == 2 and v.shape == (runs, n_times))):
            want = f"({runs},)" + ("" if times is None else f" or ({runs}, {n_times})")
            raise ParameterError(f"the model's output {name!r} has shape {v.shape}; expected "
                                 f"{want} (runs{', times' if times is not None else ''})")
        values[name] = v
    ok = np.ones(runs, dtype=bool)
    for v in values.values():
        ok &= np.isfinite(v).reshape(runs, -1).all(axis=1)
    status = np.where(ok, "success", "failed").astype(object)
    message = np.where(ok, "the model gave a finite value",
                       "the model gave a non-finite value").astype(object)
    return _Evaluation(values, status, message, times, {"evaluation": "model"})


# -- analysis --------------------------------------------------------------------------
def _analyse_one(method: str, problem: dict[str, Any], x: np.ndarray, y: np.ndarray,
                 group: int, status: np.ndarray, *, second_order: bool, levels: int,
                 conf_level: float, resamples: int, seed: int, on_failure: str
                 ) -> tuple[dict[str, np.ndarray], int, int, str]:
    """The indices of one output at one time: ``(indices, groups used, runs missing,
    note)``; NaN indices (and a note saying why) when they cannot be computed."""
    d = problem["num_vars"]
    keys = MORRIS_INDICES if method == "morris" else (
        SOBOL_INDICES + (SOBOL_PAIR_INDICES if second_order else ()))
    nan = {k: np.full((d, d) if k in SOBOL_PAIR_INDICES else d, np.nan) for k in keys}
    groups = y.size // group
    missing = ~np.isfinite(y)
    n_missing = int(missing.sum())
    note = ""
    keep = np.ones(groups, dtype=bool)
    if n_missing:
        why = Counter(str(s) for s in status[missing])
        detail = ", ".join(f"{_STATUS_WORDS.get(s, s)} {c}" for s, c in sorted(why.items()))
        unit = "Saltelli groups" if method == "sobol" else "trajectories"
        if on_failure == "refuse":
            return nan, 0, n_missing, (
                f"not computed: {n_missing} of {y.size} runs have no value here ({detail}); "
                f"narrow the ranges, or use on_failure='drop' to leave out their {unit}")
        keep = ~missing.reshape(groups, group).any(axis=1)
        note = (f"{groups - int(keep.sum())} of {groups} {unit} left out: {n_missing} runs "
                f"have no value here ({detail})")
        if keep.sum() < 2:
            return nan, int(keep.sum()), n_missing, note + "; too few remain (need 2)"
    rows = np.repeat(keep, group)
    y_used, x_used = y[rows], x[rows]
    if method == "sobol":
        spread = float(np.ptp(y_used))
        if spread <= _CONSTANT_RTOL * float(np.abs(y_used).max()) or spread == 0.0:
            constant = "the output is constant over the samples: variance-based indices are " \
                       "undefined"
            return nan, int(keep.sum()), n_missing, f"{note}; {constant}" if note else constant
        from SALib.analyze import sobol as sobol_analyze

        si = sobol_analyze.analyze(problem, y_used, calc_second_order=second_order,
                                   num_resamples=resamples, conf_level=conf_level,
                                   seed=seed + 1)  # SALib takes seed 0 for "no seed"
    else:
        from SALib.analyze import morris as morris_analyze

        si = morris_analyze.analyze(problem, x_used, y_used, num_resamples=resamples,
                                    conf_level=conf_level, num_levels=levels, seed=seed + 1)
    out = {}
    for k in keys:
        v = np.array(np.ma.filled(np.ma.asarray(si[k], dtype=float), np.nan), dtype=float)
        if k in SOBOL_PAIR_INDICES:  # SALib fills j < k; the pair is symmetric
            upper = np.triu(np.ones((d, d), dtype=bool), 1)
            v = np.where(upper, v, v.T)
            np.fill_diagonal(v, np.nan)
        out[k] = v
    return out, int(keep.sum()), n_missing, note


def _failure_reasons(status: np.ndarray, message: np.ndarray, limit: int = 12
                     ) -> dict[str, int]:
    """``{"status: message": count}`` of the runs that did not succeed; long decimals (a
    sample's own values) are shown as ``…`` so that one cause is counted once (each run's
    full message is in the variable ``message``)."""
    reasons = Counter(f"{s}: {_LONG_DECIMAL.sub('…', str(m))}"
                      for s, m in zip(status, message, strict=True) if s != "success")
    common = dict(reasons.most_common(limit))
    rest = sum(reasons.values()) - sum(common.values())
    if rest:
        common[f"({len(reasons) - limit} other reasons)"] = rest
    return common


# -- the function ----------------------------------------------------------------------
def sensitivity(
    ranges: Mapping[str, Sequence[float]] | Sequence[str],
    *,
    method: str = "sobol",
    n: int | None = None,
    outputs: Sequence[str] = ("wound_radius",),
    times: Sequence[float] | None = None,
    until: float = 25.0,
    protocol: Protocol | None = None,
    base: Parameters | None = None,
    seed: int = 0,
    second_order: bool = True,
    levels: int = 4,
    conf_level: float = 0.95,
    resamples: int = 100,
    on_failure: str = "refuse",
    executor: Executor | None = None,
    store: str | Path | None = None,
    chunk_size: int | None = None,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    model: Model | None = None,
    **simulate_options: Any,
) -> xr.Dataset:
    """Global sensitivity indices of outputs of the model over parameter ranges.

    Parameters
    ----------
    ranges : mapping or sequence of str
        ``{name: (low, high)}`` [units of the parameter table], or names whose physical
        range (Table 1) is used; resolved as by :mod:`morphowound.designs`.
    method : {"sobol", "morris"}
        Sobol' indices from Saltelli's scheme, or Morris elementary effects.
    n : int, optional
        Sobol': base samples N, a power of two (default 256; ``N (2D + 2)`` runs for D
        parameters, ``N (D + 2)`` without second order). Morris: trajectories (default
        20; ``n (D + 1)`` runs).
    outputs : sequence of str
        Series of a run (:data:`morphowound.batch.AVAILABLE`, e.g. ``wound_radius``),
        analysed at each output time, and/or ``steady_state_time`` [day] (a scalar; needs a
        protocol with a :class:`~morphowound.Halt`).
    times : sequence of float, optional
        Output times [day] (default: every day from 1 to ``until``; a(0) = A is the same
        in every run).
    until : float
        End time [day].
    protocol, base
        The protocol of every run and the parameters that the samples override (default
        ``bowden2016``).
    seed : int
        Seed of the sample (SALib) and, as ``seed + 1``, of the bootstrap.
    second_order : bool
        Sobol': also the second-order indices ``S2`` (needs ``2D + 2`` instead of ``D + 2``
        runs per base sample).
    levels : int
        Morris: levels of the grid (even).
    conf_level, resamples
        Level of the bootstrap confidence intervals and number of bootstrap resamples.
    on_failure : {"refuse", "drop"}
        Runs without a value at an output time: ``refuse`` leaves that time's indices NaN
        (and says why); ``drop`` leaves out the Saltelli groups or Morris trajectories
        holding them.
    executor, store, chunk_size, workers, progress, **simulate_options
        Passed to :func:`morphowound.sweep`: where the runs go, the resumable Zarr store
        (the same call resumes), and keywords of :func:`morphowound.simulate`.
    model : callable, optional
        A test seam: ``model(X)`` maps the sample matrix (runs, parameters) [units of the
        parameter table; columns in the order of ``ranges``] to ``{output: values}`` of
        shape (runs,) (a scalar output) or (runs, len(times)), or to one array for one
        output. Used instead of the sweep; the sampling and the analysis are the same.

    Returns
    -------
    xarray.Dataset
        Dims ``parameter`` (and ``parameter2``), ``output``, ``time`` (series outputs),
        ``scalar_output`` (scalar outputs) and ``run``. Sobol': ``S1``, ``S1_conf``,
        ``ST``, ``ST_conf`` on (output, time, parameter), ``S2``, ``S2_conf`` on (output,
        time, parameter, parameter2); Morris: ``mu_star``, ``mu_star_conf``, ``sigma``,
        ``mu``. Scalar outputs: the same names with ``_scalar`` on (scalar_output,
        parameter[, parameter2]). Also ``groups_used``, ``runs_missing``, ``note`` per
        output and time; per run ``inputs``, ``status``, ``message`` and the outputs.
        Attributes: ``method``, ``n``, ``runs``, ``seed``, ``ranges``, ``failed``,
        ``invalid``, ``closed``, ``failure_reasons``, ``not_computed``, ``seconds``, ...

    Raises
    ------
    ParameterError
        Bad ranges, method, n, outputs, times or options (before any run).
    """
    import xarray as xr

    from ..batch import AVAILABLE
    from ..designs import resolve_ranges
    from ..parameters import PARAMETERS
    from ..protocols import Halt, Protocol
    from ..result import VARIABLES
    from ..validation import check_times, check_until

    start = _time.perf_counter()
    method = _check_method(method)
    checked = resolve_ranges(ranges)
    n = _check_n(method, n)
    seed = _integer(seed, "seed", 0)
    if not isinstance(second_order, bool):
        raise ParameterError(f"second_order must be true or false, got {second_order!r}")
    _check_runs(method, n, len(checked), second_order and method == "sobol")
    levels = _integer(levels, "levels (of the Morris grid)", 2)
    if levels % 2:
        raise ParameterError(f"levels = {levels}: the Morris grid needs an even number of "
                             "levels (odd ones bias the sample)")
    if isinstance(conf_level, bool) or not isinstance(conf_level, numbers.Real) or not (
            0 < conf_level < 1):
        raise ParameterError(f"conf_level must lie in (0, 1), got {conf_level!r}")
    resamples = _integer(resamples, "resamples (bootstrap)", 2)
    if resamples > MAX_RESAMPLES:
        raise ParameterError(f"resamples = {resamples:,} is beyond the limit of "
                             f"{MAX_RESAMPLES:,} bootstrap resamples (MAX_RESAMPLES)")
    if on_failure not in ON_FAILURE:
        raise ParameterError(f"on_failure = {on_failure!r}; choose one of "
                             f"{', '.join(ON_FAILURE)}")
    if isinstance(outputs, str) or not isinstance(outputs, Sequence) or not outputs:
        raise ParameterError(f"outputs must be a non-empty list of names, got {outputs!r}")
    outputs = tuple(outputs)
    if len(set(outputs)) != len(outputs):
        raise ParameterError(f"outputs {list(outputs)} repeat a name")
    if protocol is not None and not isinstance(protocol, Protocol):
        raise ParameterError(f"protocol = {protocol!r} is not a Protocol")
    if model is None:
        from ..batch import check_run_options
        from ..sweeps import check_store

        check_store(store)
        for name in outputs:
            if name not in AVAILABLE and name not in SCALAR_OUTPUTS:
                raise ParameterError(f"output {name!r} is unknown; choose from "
                                     f"{', '.join((*AVAILABLE, *SCALAR_OUTPUTS))}")
        halts = protocol is not None and any(isinstance(s, Halt) for s in protocol.steps)
        if "steady_state_time" in outputs and not halts:
            raise ParameterError("output steady_state_time needs a protocol with a halt "
                                 "(remodelling reaches a steady state only after one)")
        check_until(until)  # until first: finite, > 0, within validation.MAX_UNTIL
        if times is None:
            times = [float(t) for t in range(1, math.floor(until) + 1)] or [float(until)]
        t_out: np.ndarray | None = check_times(times, until)
        if base is not None and not isinstance(base, Parameters):
            raise ParameterError(f"base = {base!r} is not a Parameters object")
        check_run_options(simulate_options, t_out, base)
        # a protocol that no sample can take is refused by the sweep, before any run
    else:
        if not callable(model):
            raise ParameterError(f"model = {model!r} is not callable")
        if executor is not None or store is not None:
            raise ParameterError("executor and store apply to the sweep of the model; a "
                                 "model= function is called directly")
        bad = [o for o in outputs if not isinstance(o, str) or o in _RESERVED]
        if bad:
            raise ParameterError(f"outputs {bad}: names must be strings other than "
                                 f"{', '.join(sorted(_RESERVED))}")
        t_out = None if times is None else check_times(times, max(times) if times else 1.0)

    names = tuple(checked)
    x = _sample(method, checked, n, seed, second_order, levels)
    group = _group_size(method, len(names), second_order)
    if model is None:
        assert t_out is not None
        ev = _evaluate_sweep(x, names, outputs, t_out, until, protocol, base, executor, store,
                             chunk_size, workers, progress, simulate_options)
    else:
        ev = _evaluate_model(model, x, outputs, t_out)
    series = [o for o in outputs if ev.values[o].ndim == 2]
    scalars = [o for o in outputs if ev.values[o].ndim == 1]

    problem = _problem(checked)
    options = dict(second_order=second_order, levels=levels, conf_level=conf_level,
                   resamples=resamples, seed=seed, on_failure=on_failure)
    keys = MORRIS_INDICES if method == "morris" else (
        SOBOL_INDICES + (SOBOL_PAIR_INDICES if second_order else ()))
    d = len(names)

    def analyse(columns: list[np.ndarray]) -> tuple[dict[str, np.ndarray], np.ndarray,
                                                    np.ndarray, np.ndarray]:
        res = [_analyse_one(method, problem, x, y, group, ev.status, **options)
               for y in columns]
        idx = {k: np.array([r[0][k] for r in res]) for k in keys}
        return (idx, np.array([r[1] for r in res]), np.array([r[2] for r in res]),
                np.array([r[3] for r in res], dtype=object))

    units = {o: VARIABLES[o][0] if o in VARIABLES else ("day" if o in SCALAR_OUTPUTS else "1")
             for o in outputs}
    info = {p.symbol: p for p in PARAMETERS}
    coords: dict[str, Any] = {
        "parameter": ("parameter", list(names), {"long_name": "sampled parameter"}),
        "parameter_unit": ("parameter", [info[s].unit for s in names],
                           {"long_name": "unit of the parameter"}),
        "low": ("parameter", [checked[s][0] for s in names],
                {"long_name": "low end of the range", "units": "unit of the parameter"}),
        "high": ("parameter", [checked[s][1] for s in names],
                 {"long_name": "high end of the range", "units": "unit of the parameter"}),
        "run": ("run", np.arange(x.shape[0]), {"long_name": "run (row of the sample)"}),
    }
    if method == "sobol" and second_order:
        coords["parameter2"] = ("parameter2", list(names),
                                {"long_name": "second parameter of the pair"})
    out = xr.Dataset(coords=coords)
    out["inputs"] = (("run", "parameter"), x,
                     {"long_name": "sampled value", "units": "unit of the parameter"})
    out["status"] = ("run", ev.status, {"long_name": "how the run ended"})
    out["message"] = ("run", ev.message, {"long_name": "why the run ended so"})

    def index_attrs(k: str, dims: str) -> dict[str, str]:
        u = "1" if k.startswith("S") else f"unit of the output ({dims})"
        return {"long_name": _LONG[k], "units": u}

    not_computed = 0
    constant = 0
    if series:
        assert ev.times is not None
        out = out.assign_coords(
            output=("output", series, {"long_name": "output of the run"}),
            output_units=("output", [units[o] for o in series],
                          {"long_name": "unit of the output"}),
            time=("time", ev.times, {"units": "day", "long_name": "output time"}))
        nt = ev.times.size
        cols = [ev.values[o][:, j] for o in series for j in range(nt)]
        idx, used, miss, notes = analyse(cols)
        for k in keys:
            shape = (len(series), nt, d, d) if k in SOBOL_PAIR_INDICES else (len(series), nt, d)
            dims = ("output", "time", "parameter", "parameter2")[:len(shape)]
            out[k] = (dims, idx[k].reshape(shape), index_attrs(k, "output_units"))
        out["groups_used"] = (("output", "time"), used.reshape(len(series), nt),
                              {"long_name": "Saltelli groups (base samples) or Morris "
                                            "trajectories the indices use"})
        out["runs_missing"] = (("output", "time"), miss.reshape(len(series), nt),
                               {"long_name": "runs without a value at this time"})
        out["note"] = (("output", "time"), notes.reshape(len(series), nt),
                       {"long_name": "why indices are missing or what was left out"})
        for o in series:
            out[o] = (("run", "time"), ev.values[o], {"units": units[o], "long_name":
                                                      VARIABLES.get(o, ("", o))[1]})
        not_computed += int(sum(str(s).startswith("not computed") or "too few" in str(s)
                                for s in notes))
        constant += int(sum("constant" in str(s) for s in notes))
    if scalars:
        out = out.assign_coords(
            scalar_output=("scalar_output", scalars, {"long_name": "scalar output of the run"}),
            scalar_output_units=("scalar_output", [units[o] for o in scalars],
                                 {"long_name": "unit of the scalar output"}))
        idx, used, miss, notes = analyse([ev.values[o] for o in scalars])
        for k in keys:
            dims = ("scalar_output", "parameter", "parameter2")[:idx[k].ndim]
            out[f"{k}_scalar"] = (dims, idx[k], index_attrs(k, "scalar_output_units"))
        out["groups_used_scalar"] = ("scalar_output", used,
                                     {"long_name": "groups or trajectories the indices use"})
        out["runs_missing_scalar"] = ("scalar_output", miss,
                                      {"long_name": "runs without a value"})
        out["note_scalar"] = ("scalar_output", notes, {"long_name": "why indices are missing"})
        for o in scalars:
            out[o] = ("run", ev.values[o], {"units": units[o], "long_name": o})
        not_computed += int(sum(str(s).startswith("not computed") or "too few" in str(s)
                                for s in notes))
        constant += int(sum("constant" in str(s) for s in notes))

    import importlib.metadata

    status = [str(s) for s in ev.status]
    out.attrs.update(
        title=f"morphowound global sensitivity ({'Sobol' if method == 'sobol' else 'Morris'})",
        source=f"morphowound {__version__}, SALib {importlib.metadata.version('SALib')}",
        references="Bowden, Byrne, Maini & Moulton (2016), doi:10.1007/s10237-015-0716-7; "
                   "Saltelli et al. (2010), doi:10.1016/j.cpc.2009.09.018; Morris (1991), "
                   "doi:10.1080/00401706.1991.10484804; SALib (Herman & Usher 2017)",
        method=method, n=n, runs=int(x.shape[0]), group_size=group, seed=seed,
        bootstrap_seed=seed + 1, ranges=json.dumps({k: list(v) for k, v in checked.items()}),
        second_order=int(second_order and method == "sobol"), levels=levels,
        conf_level=float(conf_level), resamples=resamples, on_failure=on_failure,
        failed=sum(s in ("failed", "invalid") for s in status),
        invalid=status.count("invalid"), closed=status.count("closed"),
        failure_reasons=json.dumps(_failure_reasons(ev.status, ev.message)),
        not_computed=not_computed, constant=constant,
        **ev.attrs)
    out.attrs["seconds"] = _time.perf_counter() - start
    return out


# -- reading a specification -------------------------------------------------------------
def load_spec(path: str | Path) -> dict[str, Any]:
    """Read a sensitivity specification (TOML) into keywords of :func:`sensitivity`.

    Keys: ``method``, ``n``, ``seed``, ``ranges`` (a table ``{name = [low, high]}`` or an
    array of names), ``outputs``, ``times``, ``until``, ``second_order``, ``levels``,
    ``on_failure``, ``conf_level``, ``resamples``, ``params`` (a shipped set or a file),
    ``[set]`` (base overrides ``{name = value}``) and ``protocol`` (a file, or an inline
    ``[[protocol.step]]`` list). Relative paths are relative to the file. ``params`` and
    ``set`` come back as ``base`` (Parameters), ``protocol`` as a Protocol.

    Raises
    ------
    ParameterError
        Naming the file: not found, not TOML, unknown keys (named), no ranges, a bad value.
    """
    from .._io import read_toml
    from ..parameters import load_parameters
    from ..protocols import Protocol

    p = Path(path)
    where = f"sensitivity spec {str(p)!r}"
    data = read_toml(p, where)
    unknown = [k for k in data if k not in _SPEC_KEYS]
    if unknown:
        raise ParameterError(f"{where}: unknown keys {', '.join(map(repr, unknown))}; expected "
                             f"{', '.join(_SPEC_KEYS)}")
    if "ranges" not in data:
        raise ParameterError(f"{where}: no ranges given (a [ranges] table {{name = [low, "
                             "high]}, or ranges = [names] for their physical ranges)")
    kw: dict[str, Any] = {k: data[k] for k in ("method", "n", "seed", "ranges", "until",
                                               "second_order", "levels", "on_failure",
                                               "conf_level") if k in data}
    if "resamples" in data:
        kw["resamples"] = data["resamples"]
    for key in ("outputs", "times"):
        if key in data:
            value = data[key]
            if isinstance(value, str) or not isinstance(value, list):
                raise ParameterError(f"{where}: {key} must be an array, got {value!r}")
            kw[key] = value
    if "until" in kw and (isinstance(kw["until"], bool)
                          or not isinstance(kw["until"], numbers.Real)):
        raise ParameterError(f"{where}: until must be a number of days, got {kw['until']!r}")
    try:
        if "params" in data or "set" in data:
            source = data.get("params")
            if source is None:
                base = load_parameters()
            else:
                if not isinstance(source, str):
                    raise ParameterError(f"params must be a set name or a file, got {source!r}")
                from ..parameters import available_parameter_sets

                shipped = source in available_parameter_sets()
                base = load_parameters(source if shipped else p.parent / source)
            overrides = data.get("set", {})
            if not isinstance(overrides, Mapping):
                raise ParameterError(f"[set] must be a table {{name = value}}, got "
                                     f"{overrides!r}")
            kw["base"] = base.with_values(**overrides)
        if "protocol" in data:
            proto = data["protocol"]
            if isinstance(proto, str):
                kw["protocol"] = Protocol.load(p.parent / proto)
            elif isinstance(proto, Mapping):
                kw["protocol"] = Protocol.from_dict(proto)
            else:
                raise ParameterError(f"protocol must be a file name or a [[protocol.step]] "
                                     f"list, got {proto!r}")
    except ParameterError as exc:
        raise ParameterError(f"{where}: {exc}") from None
    except OSError as exc:
        raise ParameterError(f"{where}: {exc}") from None
    except (TypeError, ValueError, AttributeError) as exc:
        raise ParameterError(f"{where}: {exc}") from None
    return kw


# -- a report ----------------------------------------------------------------------------
def _fmt(v: float) -> str:
    return f"{'nan':>12}" if not math.isfinite(v) else f"{v:12.4g}"


def report(ds: xr.Dataset, time: float | None = None) -> str:
    """A plain-text summary: the indices of each output at ``time`` (default: the last
    output time), the runs that failed and why, and the output times not computed."""
    method = ds.attrs["method"]
    lines = [f"{ds.attrs['title']}: {ds.attrs['runs']} runs (n = {ds.attrs['n']}, seed "
             f"{ds.attrs['seed']}) over " + ", ".join(
                 f"{p} [{lo:g}, {hi:g}] {u}" for p, lo, hi, u in zip(
                     ds.parameter.values, ds.low.values, ds.high.values,
                     ds.parameter_unit.values, strict=True))]
    cols = ("S1", "S1_conf", "ST", "ST_conf") if method == "sobol" else MORRIS_INDICES
    blocks: list[tuple[str, Any, str]] = []
    if "output" in ds.dims:
        t = float(ds.time.values[-1]) if time is None else float(time)
        for o in ds.output.values:
            blocks.append((f"{o} at t = {t:g} day [{ds.output_units.sel(output=o).item()}]",
                           ds.sel(output=o).sel(time=t, method="nearest"), ""))
    if "scalar_output" in ds.dims:
        for o in ds.scalar_output.values:
            blocks.append((f"{o} [{ds.scalar_output_units.sel(scalar_output=o).item()}]",
                           ds.sel(scalar_output=o), "_scalar"))
    for title, sub, suffix in blocks:
        lines += ["", title, f"{'parameter':<10}" + "".join(f"{c:>13}" for c in cols)]
        for p in ds.parameter.values:
            lines.append(f"{p:<10}" + "".join(
                " " + _fmt(float(sub[c + suffix].sel(parameter=p))) for c in cols))
        note = str(sub["note" + suffix].item())
        if note:
            lines.append(f"note: {note}")
    if method == "morris":
        lines.append("mu_star, sigma, mu: in the unit of the output, per whole range of the "
                     "parameter (dY/delta, delta the step as a fraction of the range)")
    failed, closed = int(ds.attrs["failed"]), int(ds.attrs["closed"])
    if failed or closed:
        lines += ["", f"{failed} runs failed or were invalid, {closed} closed; reasons:"]
        lines += [f"  {c} x {r}" for r, c in json.loads(ds.attrs["failure_reasons"]).items()]
    if ds.attrs["not_computed"]:
        lines.append(f"{ds.attrs['not_computed']} of the outputs (at their times) have no "
                     f"indices (on_failure = {ds.attrs['on_failure']}); see the variable note")
    return "\n".join(lines)


def _num(v: Any) -> float | None:
    x = float(v)
    return x if math.isfinite(x) else None


def summary(ds: xr.Dataset) -> dict[str, Any]:
    """The indices and the failure bookkeeping as plain JSON values (NaN as ``None``).

    ``indices[output][index][parameter]`` is a list over ``times`` (series outputs) or a
    number (scalar outputs); ``S2`` pairs are keyed ``"p:q"``.
    """
    method = ds.attrs["method"]
    keys = MORRIS_INDICES if method == "morris" else (
        SOBOL_INDICES + (SOBOL_PAIR_INDICES if ds.attrs["second_order"] else ()))
    params = [str(p) for p in ds.parameter.values]
    indices: dict[str, Any] = {}
    notes: dict[str, Any] = {}

    def block(sub: Any, suffix: str, series: bool) -> dict[str, Any]:
        def cell(v: Any) -> Any:
            return [_num(x) for x in np.atleast_1d(v)] if series else _num(v)

        entry: dict[str, Any] = {}
        for k in keys:
            var = sub[k + suffix]
            if k in SOBOL_PAIR_INDICES:
                entry[k] = {f"{p}:{q}": cell(var.sel(parameter=p, parameter2=q).values)
                            for i, p in enumerate(params) for q in params[i + 1:]}
            else:
                entry[k] = {p: cell(var.sel(parameter=p).values) for p in params}
        entry["groups_used"] = (np.asarray(sub["groups_used" + suffix].values).tolist())
        entry["runs_missing"] = (np.asarray(sub["runs_missing" + suffix].values).tolist())
        return entry

    if "output" in ds.dims:
        for o in ds.output.values:
            sub = ds.sel(output=o)
            indices[str(o)] = {"unit": str(sub.output_units.item()), **block(sub, "", True)}
            notes[str(o)] = [str(s) for s in sub.note.values]
    if "scalar_output" in ds.dims:
        for o in ds.scalar_output.values:
            sub = ds.sel(scalar_output=o)
            indices[str(o)] = {"unit": str(sub.scalar_output_units.item()),
                               **block(sub, "_scalar", False)}
            notes[str(o)] = str(sub.note_scalar.item())
    a = ds.attrs
    return {
        "method": method, "n": int(a["n"]), "runs": int(a["runs"]), "seed": int(a["seed"]),
        "parameters": params, "ranges": json.loads(a["ranges"]),
        "times": [float(t) for t in ds.time.values] if "time" in ds.dims else [],
        "indices": indices, "notes": notes,
        "failed": int(a["failed"]), "invalid": int(a["invalid"]), "closed": int(a["closed"]),
        "failure_reasons": json.loads(a["failure_reasons"]),
        "not_computed": int(a["not_computed"]), "on_failure": a["on_failure"],
        "samples_computed": int(a.get("samples_computed", a["runs"])),
        "samples_reused": int(a.get("samples_reused", 0)), "seconds": float(a["seconds"]),
    }
