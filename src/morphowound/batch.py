"""Many runs at once, on every core: the batch layer under sweeps and parameter studies.

Each sample is integrated by the compiled kernels of :mod:`morphowound.kernels`,
which release the GIL, so the samples of a batch run in threads in parallel on all
cores; each has its own step control, grid refinement and events. A sample that
fails, closes or is refused never stops the others: its outcome says what happened.

* :func:`simulate_many` returns the full :class:`~morphowound.result.Result` of each
  sample;
* :func:`run_samples` reduces each to the scalar series at the output times (what a
  sweep stores), and is what executors (a process pool, Dask) run on chunks of
  samples.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import Executor, ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from .errors import MorphowoundError, ParameterError
from .options import expand
from .parameters import Parameters
from .protocols import Protocol
from .result import Result
from .validation import check_executor, check_integer, check_threads, check_times, default_threads

__all__ = ["SERIES", "Outcome", "Sample", "check_protocol", "check_run_options",
           "check_workers", "default_workers", "outcome_of", "run_batch", "run_chunk",
           "run_samples", "simulate_many"]

Array = npt.NDArray[np.float64]

#: The scalar series a sweep records by default (those of :class:`Result`) [mm, -, mm3].
SERIES = ("wound_radius", "outer_radius", "axial_stretch", "thickness", "tissue_volume",
          "net_volume_change")
#: Series a sample may be reduced to (every scalar series of a run).
AVAILABLE = (*SERIES, "contraction_stress", "inner_traction", "outer_traction", "axial_load",
             "mean_gamma_r", "mean_gamma_theta", "mean_gamma_z")

Progress = Callable[[int, int], None] | None


#: Threads per process: the cores this process may use (``workers`` of a batch, when None).
#: In the library ``workers`` is always a number of threads in this process; the worker
#: processes of a Dask cluster are ``processes`` (:func:`morphowound.sweeps.dask_executor`,
#: the CLI's ``--workers``).
default_workers = default_threads


@dataclass(frozen=True)
class Sample:
    """One sample: valid parameters with their protocol, or the reason it is invalid."""

    params: Parameters | None
    protocol: Protocol | None = None
    invalid: str | None = None

    def __post_init__(self) -> None:
        if (self.params is None) == (self.invalid is None):
            raise ParameterError("a Sample has either params or an invalid message, not both")
        if self.params is not None and not isinstance(self.params, Parameters):
            raise ParameterError(f"Sample params = {self.params!r} is not a Parameters object")


@dataclass(frozen=True)
class Outcome:
    """How one sample ended and its series at the requested output times.

    ``status``: ``success``, ``closed`` (the wound closed: the series are NaN after it),
    ``failed`` (the solver failed, or the run was refused, e.g. a cut outside the
    tissue) or ``invalid`` (the sample's parameters are not valid). ``series`` maps a
    name to an array over the output times, NaN where the run did not get.
    """

    status: str
    message: str
    series: dict[str, Array] = field(default_factory=dict)
    steady_state_time: float = math.nan

    def scalar(self, name: str) -> float:
        """``steady_state_time`` [day], or series ``name`` at the last output time (NaN
        unless the run succeeded and got there)."""
        if name == "steady_state_time":
            return self.steady_state_time
        if self.status != "success":
            return math.nan
        return float(self.series[name][-1])


def outcome_of(result: Result, t_out: Array, outputs: Sequence[str]) -> Outcome:
    """The outcome of a run: ``outputs`` at the times ``t_out`` [day], NaN where it did not
    get (it closed, failed or stopped at steady state before)."""
    t_out = np.asarray(t_out, dtype=float)
    hit = np.isin(result.times, t_out)
    index = np.searchsorted(t_out, result.times[hit])
    series = {}
    for name in outputs:
        values = np.full(t_out.size, np.nan)
        values[index] = result.series[name][hit]
        series[name] = values
    return Outcome(result.status.value, result.message, series,
                   float(result.steady_state_time))


def _check(outputs: Sequence[str], times: Sequence[float] | Array | None, until: float
           ) -> Array:
    if isinstance(outputs, (str, bytes)) or not isinstance(outputs, Sequence):
        raise ParameterError(f"outputs = {outputs!r} must be a list of series names; choose "
                             f"from {', '.join(AVAILABLE)}")
    for name in outputs:
        if name not in AVAILABLE:
            raise ParameterError(f"output {name!r} is not a series of a run; choose from "
                                 f"{', '.join(AVAILABLE)}")
    return check_times(times, until)


#: The number of threads of a batch: ``workers`` (an integer >= 1), or every core for None
#: (:func:`morphowound.validation.check_threads`).
check_workers = check_threads


#: Keywords of :func:`morphowound.simulate` that a batch sets itself, per run.
_PER_BATCH = ("params", "protocol", "until", "times", "throw", "progress")


def check_run_options(options: Mapping[str, Any], t_out: Array,
                      params: Parameters | None = None) -> None:
    """Refuse, before any run, keywords of :func:`morphowound.simulate` that would refuse
    every run of a batch: an unknown name, or a value simulate refuses (rtol, atol, nodes,
    cluster, growth, material, method, backend, resolution, time_limit, and the memory of
    ``t_out`` output times). What depends on one sample's parameters is left to its run.
    """
    import inspect

    from . import simulation as S

    signature = inspect.signature(S.simulate).parameters
    allowed = [k for k in signature if k not in _PER_BATCH]
    options = expand(options)  # an options= SolverOptions as its fields (each given once)
    for key in options:
        if key in ("throw", "progress"):
            raise ParameterError(f"{key}: a batch runs every sample to its end; throw and "
                                 "progress are not per-run options here")
        if key not in allowed:
            raise ParameterError(f"{key} = {options[key]!r} is not a keyword of simulate; "
                                 f"choose from {', '.join(allowed)}")
    kw = {k: signature[k].default for k in allowed if k != "options"}
    kw.update(options)
    if params is None:
        from .parameters import load_parameters

        params = load_parameters()
    S.check_options(params, n_times=int(t_out.size), **kw)


def check_protocol(protocol: Protocol | None, candidates: Iterable[Parameters],
                   until: float, what: str = "run") -> None:
    """Refuse a protocol that no run could take (a step at or after ``until``, a cut after
    the halt, ...: :func:`morphowound.protocols.compile_protocol`, as simulate does): it
    is compiled for the candidates in turn until one takes it; when none does, the first
    refusal is raised, for every ``what``."""
    if protocol is None:
        return
    if not isinstance(protocol, Protocol):
        raise ParameterError(f"protocol = {protocol!r} is not a Protocol")
    from .protocols import compile_protocol

    first: ParameterError | None = None
    for params in candidates:
        try:
            compile_protocol(params, protocol, until)
            return
        except ParameterError as exc:
            first = first or exc
    if first is not None:
        raise ParameterError(f"protocol: {first} (for every {what}; nothing was run)")


def _nan_outcome(status: str, message: str, outputs: Sequence[str], n: int) -> Outcome:
    return Outcome(status, message, {k: np.full(n, np.nan) for k in outputs})


def _run_one(sample: Sample, t_out: Array, until: float, outputs: Sequence[str],
             options: dict[str, Any]) -> Outcome:
    from .simulation import simulate

    if sample.params is None:
        return _nan_outcome("invalid", str(sample.invalid), outputs, t_out.size)
    try:
        res = simulate(sample.params, sample.protocol, until=until, times=t_out, throw=False,
                       **options)
    except MorphowoundError as exc:  # refused when it ran (e.g. a cut outside the tissue)
        return _nan_outcome("failed", str(exc), outputs, t_out.size)
    return outcome_of(res, t_out, outputs)


def run_samples(samples: Sequence[Sample], *, until: float = 25.0,
                times: Sequence[float] | Array | None = None,
                outputs: Sequence[str] = SERIES, workers: int | None = None,
                progress: Progress = None, **options: Any) -> list[Outcome]:
    """Run each sample to ``until`` [day] and keep ``outputs`` at ``times`` [day].

    ``workers`` threads (default: every core of this process) integrate the samples
    in parallel; ``progress(done, total)`` is called as samples finish (from this
    thread). ``options`` are keywords of :func:`morphowound.simulate` (rtol, nodes, ...).
    The outcomes come back in the order of ``samples``.
    """
    if "throw" in options or "progress" in options:
        raise ParameterError("a batch runs every sample to its end: throw and progress "
                             "are not per-run options here")
    t_out = _check(outputs, times, until)
    if isinstance(samples, (str, bytes)) or not isinstance(samples, Iterable):
        raise ParameterError(f"samples = {samples!r} must be a list of Sample objects")
    samples = list(samples)
    for i, s in enumerate(samples):
        if not isinstance(s, Sample):
            raise ParameterError(f"samples[{i}] = {s!r} is not a Sample")
    n_workers = check_workers(workers)
    check_run_options(options, t_out, next((s.params for s in samples if s.params is not None),
                                           None))
    outputs = tuple(outputs)

    def one(s: Sample) -> Outcome:
        return _run_one(s, t_out, until, outputs, options)

    done: list[Outcome] = []
    if n_workers == 1 or len(samples) <= 1:
        mapped: Any = map(one, samples)
        for o in mapped:
            done.append(o)
            if progress is not None:
                progress(len(done), len(samples))
        return done
    with ThreadPoolExecutor(n_workers) as pool:
        for o in pool.map(one, samples):
            done.append(o)
            if progress is not None:
                progress(len(done), len(samples))
    return done


def run_chunk(chunk: Sequence[Sample], options: dict[str, Any]) -> list[Outcome]:
    """One executor task: a chunk of samples on one thread of a worker process (module
    level, so that process pools and Dask can pickle it; a worker's own cores are used by
    running several such tasks)."""
    return run_samples(chunk, workers=1, **options)


def _chunks(items: Sequence[Any], chunk_size: int | None) -> list[Sequence[Any]]:
    if chunk_size is None:
        chunk_size = max(1, min(8, math.ceil(len(items) / 16)))
    check_integer(chunk_size, "chunk_size", low=1)
    return [items[i:i + chunk_size] for i in range(0, len(items), chunk_size)]


def run_batch(samples: Sequence[Sample], *, executor: Executor | None = None,
              workers: int | None = None, chunk_size: int | None = None,
              progress: Progress = None, **options: Any) -> list[Outcome]:
    """:func:`run_samples` here, or on ``executor`` in chunks of ``chunk_size`` samples.

    ``executor`` is any :class:`concurrent.futures.Executor` (a process pool, Dask's
    ``Client.get_executor()``); each chunk is one task (:func:`run_chunk`). Without one,
    ``workers`` threads of this process run the samples. ``options`` are those of
    :func:`run_samples` (until, times, outputs and keywords of simulate). The outcomes
    come back in the order of ``samples``.
    """
    check_executor(executor)
    if executor is None:
        return run_samples(samples, workers=workers, progress=progress, **options)
    samples = list(samples)
    chunks = _chunks(samples, chunk_size)
    outcomes: list[Outcome] = []
    for part in executor.map(run_chunk, chunks, [options] * len(chunks)):
        outcomes += part
        if progress is not None:
            progress(len(outcomes), len(samples))
    return outcomes


def _simulate_chunk(chunk: Sequence[Parameters], protocol: Protocol | None, until: float,
                    t_out: Array, options: dict[str, Any]) -> list[Result | MorphowoundError]:
    """One executor task of :func:`simulate_many` (module level: picklable)."""
    return simulate_many(chunk, protocol, until=until, times=t_out, workers=1, **options)


def simulate_many(samples: Sequence[Parameters], protocol: Protocol | None = None, *,
                  until: float = 25.0, times: Sequence[float] | Array | None = None,
                  workers: int | None = None, executor: Executor | None = None,
                  chunk_size: int | None = None, **options: Any
                  ) -> list[Result | MorphowoundError]:
    """:func:`morphowound.simulate` for each parameter set, in parallel on all cores.

    Parameters
    ----------
    samples : sequence of Parameters
        The parameter sets.
    protocol : Protocol, optional
        The experiments of every run.
    until, times
        End time [day] and output times [day], as in :func:`morphowound.simulate`.
    workers : int, optional
        Threads (default: every core of this process).
    executor : concurrent.futures.Executor, optional
        Run the samples there instead (a process pool, Dask's ``Client.get_executor()``),
        ``chunk_size`` per task (default: at most 8, about 16 tasks); the results come
        back to this process.
    **options
        Further keywords of :func:`morphowound.simulate` (rtol, nodes, method, ...).

    Returns
    -------
    list
        In the order of ``samples``: the :class:`Result` of each run (its ``status``
        says whether it closed or failed), or the :class:`MorphowoundError` that refused
        it (e.g. a cut outside the tissue). One sample never stops the others.
    """
    from .simulation import simulate

    if "throw" in options:
        raise ParameterError("simulate_many never raises for one sample: no throw option")
    if isinstance(samples, (str, bytes, Parameters)) or not isinstance(samples, Iterable):
        raise ParameterError(f"samples = {samples!r} must be a list of Parameters objects")
    samples = list(samples)
    for i, p in enumerate(samples):
        if not isinstance(p, Parameters):
            raise ParameterError(f"samples[{i}] = {p!r} is not a Parameters object")
    t_out = _check((), times, until)
    n_workers = check_workers(workers)
    check_executor(executor)
    check_run_options(options, t_out, samples[0] if samples else None)
    check_protocol(protocol, samples, until, "sample")
    if executor is not None:
        futures = [executor.submit(_simulate_chunk, chunk, protocol, until, t_out, options)
                   for chunk in _chunks(samples, chunk_size)]
        return [r for fut in futures for r in fut.result()]

    def one(p: Parameters) -> Result | MorphowoundError:
        try:
            return simulate(p, protocol, until=until, times=t_out, throw=False, **options)
        except MorphowoundError as exc:
            return exc

    if n_workers == 1:
        return [one(p) for p in samples]
    with ThreadPoolExecutor(n_workers) as pool:
        return list(pool.map(one, samples))
