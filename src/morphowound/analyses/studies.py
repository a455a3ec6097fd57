"""Many runs at once: the one function every parameter study goes through.

:func:`simulate_each` runs a list of parameter sets (each with its own protocol if
need be) and reduces each run to a few named scalars. It is the seam where a
sweep hands the work to an executor: with ``executor=None`` the runs go one after
another in this process; any :class:`concurrent.futures.Executor` (a process pool,
a Dask ``Client.get_executor()``) maps them instead. A run that fails or whose
wound closes never stops the others: its outputs are NaN and its status and
message say why.

:func:`one_at_a_time` builds the paper's one-at-a-time studies on it (Figs 11, 12
and 14): each named parameter scaled by each fraction, the others at the base.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any

import numpy as np
import xarray as xr

from ..batch import AVAILABLE, Sample, outcome_of, run_batch
from ..errors import ParameterError
from ..parameters import Parameters, is_parameter, parameter_info, resolve_name
from ..protocols import ParameterChange, Protocol
from ..result import VARIABLES, Result

__all__ = ["Run", "RunSummary", "one_at_a_time", "simulate_each", "summarise"]

#: Scalar outputs a run can be reduced to, besides the value of any series at the end
#: time (e.g. ``"wound_radius"`` is a(until) [mm]).
SCALARS = {"steady_state_time": ("day", "time at which remodelling reached steady state")}


@dataclass(frozen=True)
class Run:
    """One run of a study: parameters and the protocol to run them with."""

    params: Parameters
    protocol: Protocol | None = None


@dataclass(frozen=True)
class RunSummary:
    """The named scalar outputs of one run, with how it ended."""

    values: dict[str, float]
    status: str
    message: str


def summarise(result: Result, outputs: Sequence[str], at: float | None = None
              ) -> dict[str, float]:
    """Reduce a run to scalars: a series name gives its value at the output time ``at``
    [day] (default: the run's last output), NaN if the run did not succeed and reach it
    (it failed, closed or stopped at steady state before); ``steady_state_time`` gives
    that time [day] (NaN if not reached)."""
    outputs = _check_outputs(outputs)
    if at is None:
        at = float(result.times[-1]) if result.times.size else math.nan
    outcome = outcome_of(result, np.array([at]), [n for n in outputs if n not in SCALARS])
    return {n: outcome.scalar(n) for n in outputs}


def _check_outputs(outputs: Sequence[str]) -> tuple[str, ...]:
    if isinstance(outputs, str):
        outputs = (outputs,)
    outputs = tuple(outputs)
    if not outputs:
        raise ParameterError("outputs must name at least one output")
    for name in outputs:
        if name not in SCALARS and name not in AVAILABLE:
            raise ParameterError(
                f"output {name!r} is not a scalar output; choose from "
                f"{', '.join([*AVAILABLE, *SCALARS])}")
    return outputs


def simulate_each(
    runs: Sequence[Run | Parameters],
    outputs: Sequence[str],
    *,
    until: float = 25.0,
    times: Sequence[float] | None = None,
    executor: Executor | None = None,
    workers: int | None = None,
    chunk_size: int = 8,
    progress: Callable[[int, int], None] | None = None,
    **simulate_options: Any,
) -> list[RunSummary]:
    """Run each parameter set (or :class:`Run`) and reduce it to ``outputs``.

    Parameters
    ----------
    runs : sequence of Run or Parameters
        The runs; a bare ``Parameters`` runs without a protocol.
    outputs : sequence of str
        Scalar outputs (see :func:`summarise`), e.g. ``["wound_radius"]`` for a(until) [mm].
    until, times
        End time [day] and output times [day], as in :func:`morphowound.simulate`.
    executor : concurrent.futures.Executor, optional
        Where the runs go, ``chunk_size`` samples per task (``executor.map``); default:
        this process, in ``workers`` threads (every core), through
        :func:`morphowound.batch.run_samples`.
    progress : callable(done, total), optional
        Called as runs finish.
    **simulate_options
        Further keywords of :func:`morphowound.simulate` (rtol, nodes, ...).

    Returns
    -------
    list of RunSummary
        In the order of ``runs``; a failed run has NaN values and its message.
    """
    outputs = _check_outputs(outputs)
    if "throw" in simulate_options or "progress" in simulate_options:
        raise ParameterError("simulate_each runs every sample to its end: throw and a per-run "
                             "progress are not options here (a failed run gives NaN outputs)")
    samples = []
    for i, r in enumerate(runs):
        run = r if isinstance(r, Run) else Run(r)
        if not isinstance(run.params, Parameters):
            raise ParameterError(f"runs[{i}] = {run.params!r} is not a Parameters object")
        samples.append(Sample(run.params, run.protocol))
    series = [n for n in outputs if n not in SCALARS]
    options: dict[str, Any] = dict(simulate_options, until=until, times=times, outputs=series)
    outcomes = run_batch(samples, executor=executor, workers=workers, chunk_size=chunk_size,
                         progress=progress, **options)
    return [RunSummary({n: o.scalar(n) for n in outputs}, o.status, o.message)
            for o in outcomes]


def one_at_a_time(
    base: Parameters,
    names: Sequence[str],
    fractions: Sequence[float] = (-0.1, 0.1),
    *,
    outputs: Sequence[str] = ("wound_radius",),
    protocol: Protocol | None = None,
    change_at: float | None = None,
    until: float = 25.0,
    times: Sequence[float] | None = None,
    executor: Executor | None = None,
    progress: Callable[[int, int], None] | None = None,
    **simulate_options: Any,
) -> xr.Dataset:
    """Vary each parameter of ``names`` by each of ``fractions``, one at a time.

    Parameters
    ----------
    base : Parameters
        The parameter set around which to vary.
    names : sequence of str
        Paper symbols or names, e.g. ``["k", "m", "n", "f", "mu"]``.
    fractions : sequence of float
        Relative changes, e.g. ``(-0.1, 0.1)`` for +-10 % [-].
    outputs : sequence of str
        Scalar outputs (see :func:`summarise`).
    protocol : Protocol, optional
        The experiments of every run.
    change_at : float, optional
        If given [day], the varied value holds from this time on only (a
        :class:`~morphowound.protocols.ParameterChange` step; the paper's Fig 14 from
        day 25); by default it holds for the whole run (and its reference state).

    Returns
    -------
    xarray.Dataset
        Each output on dims (``parameter``, ``fraction``), with ``<output>_base`` the
        base run's value, ``value`` the varied parameter value and ``status`` each run's
        end ("success", "closed", "failed"); a failed run's output is NaN.
    """
    symbols = [resolve_name(n) for n in names]
    if len(set(symbols)) != len(symbols):
        raise ParameterError(f"names = {list(names)} name a parameter twice")
    for s in symbols:
        if not is_parameter(s):
            raise ParameterError(f"{s!r} is an option, not a parameter; vary parameters only")
    fr = np.asarray(fractions, dtype=float)
    if fr.ndim != 1 or fr.size == 0 or not np.all(np.isfinite(fr)) or np.any(fr <= -1):
        raise ParameterError(f"fractions = {list(fractions)} must be finite numbers > -1")
    steps = protocol.steps if protocol is not None else ()
    runs: list[Run] = [Run(base, protocol)]
    values = np.empty((len(symbols), fr.size))
    for i, s in enumerate(symbols):
        for j, x in enumerate(fr):
            v = float(base[s]) * (1.0 + x)
            values[i, j] = v
            if change_at is None:
                runs.append(Run(base.with_values(**{s: v}), protocol))
            else:
                runs.append(Run(base, Protocol((*steps, ParameterChange(change_at, {s: v})))))
    summaries = simulate_each(runs, outputs, until=until, times=times, executor=executor,
                              progress=progress, **simulate_options)
    outputs = _check_outputs(outputs)
    coords = {"parameter": ("parameter", symbols, {"long_name": "varied parameter",
                                                   "units": "1"}),
              "fraction": ("fraction", fr, {"long_name": "relative change of the parameter",
                                            "units": "1"})}
    ds = xr.Dataset(coords=coords)
    shape = (len(symbols), fr.size)
    for name in outputs:
        units, long = SCALARS.get(name) or VARIABLES[name]
        grid = np.array([s.values[name] for s in summaries[1:]]).reshape(shape)
        ds[name] = (("parameter", "fraction"), grid, {"units": units, "long_name": long})
        ds[f"{name}_base"] = ((), summaries[0].values[name],
                              {"units": units, "long_name": f"{long}, base parameters"})
    ds = ds.assign_coords(parameter_unit=("parameter", [parameter_info(s).unit for s in symbols],
                                          {"units": "1", "long_name": "unit of the parameter"}))
    ds["value"] = (("parameter", "fraction"), values,
                   {"units": "that of each parameter (parameter_unit)",
                    "long_name": "varied parameter value"})
    ds["status"] = (("parameter", "fraction"),
                    np.array([s.status for s in summaries[1:]]).reshape(shape),
                    {"long_name": "how each run ended", "units": "1"})
    ds["base_value"] = ("parameter", [float(base[s]) for s in symbols],
                        {"units": "that of each parameter (parameter_unit)",
                         "long_name": "base parameter value"})
    failed = [(symbols[k // fr.size], float(fr[k % fr.size]), s.message)
              for k, s in enumerate(summaries[1:]) if s.status == "failed"]
    ds.attrs.update(base_status=summaries[0].status, base_message=summaries[0].message,
                    change_at_day=math.nan if change_at is None else float(change_at),
                    failed_runs=str(failed) if failed else "none",
                    until_day=float(until))
    return ds
