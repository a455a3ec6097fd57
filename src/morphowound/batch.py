"""Many runs at once, on every core: the batch layer under sweeps and parameter studies.

**The compiled batch.** Every sample runs the driver of a single run
(:func:`morphowound.simulate`: its protocol's segments, grid refinement, events, retries)
in a thread of its own, and that driver's calls of the integrator are gathered
(:func:`morphowound.kernels.gathering`): when every run of a lane waits on one, the lane
makes them all in one compiled call (:mod:`morphowound.batchkernel`), each call with its
own step size, events and status; then every run goes on with its own result. A call is
forwarded unchanged, so a sample's result is bit for bit that of the same run on its own
(tested), and no sample falls back: what the Python driver does between integrator calls
it does per sample, as for a single run. The engines (:data:`ENGINES`):

* ``"lanes"``: ``workers`` lanes, each making its calls in one compiled call on its own
  thread (:func:`morphowound.batchkernel.radau_each`, without the GIL), so that one lane's
  integration overlaps another's Python (the driver between calls, which holds the GIL):
  the fastest under heavy load from other jobs (1.45-1.87x one core), but 0.86x on an
  otherwise idle 2-core machine (docs/numerics.md, "Batches");
* ``"prange"``: one lane, its calls in one ``prange`` call over ``workers`` threads
  (:func:`morphowound.batchkernel.radau_batch`): the integration uses every core, but no
  Python runs meanwhile, and the Python is most of a run;
* ``"threads"`` (default, :data:`ENGINE`): the samples on ``workers`` threads, each
  calling the integrator itself (the batch before the compiled one): 1.09x one core for
  the 1,000-sample sweep of ``benchmarks/bench_sweep.py`` and 1.5-1.85x for 200 healing
  runs on an otherwise idle 2-core machine, where ``lanes`` gave 0.86x and 0.8-0.95x.

A sample that fails, closes or is refused never stops the others: its outcome says what
happened.

* :func:`simulate_many` returns the full :class:`~morphowound.result.Result` of each
  sample;
* :func:`run_samples` reduces each to the scalar series at the output times (what a
  sweep stores), and is what executors (a process pool, Dask) run on chunks of
  samples.
"""

from __future__ import annotations

import contextlib
import math
import multiprocessing
import os
import threading
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor, ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any, TypeVar

import numpy as np
import numpy.typing as npt

from .errors import MorphowoundError, ParameterError
from .options import expand
from .parameters import Parameters
from .protocols import Protocol
from .result import Result
from .validation import check_executor, check_integer, check_threads, check_times, default_threads

__all__ = ["ENGINE", "ENGINES", "SERIES", "STATS", "BatchAborted", "BatchStats", "Outcome",
           "ProcessPool", "Sample", "check_protocol", "check_run_options", "check_workers",
           "default_workers", "for_each_batched", "make_calls", "map_batched", "outcome_of",
           "prepared", "process_pool", "run_batch", "run_chunk", "run_sample", "run_samples",
           "simulate_many", "stream_samples"]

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

T = TypeVar("T")
R = TypeVar("R")

#: The engines of a batch of more than one thread (module docstring).
ENGINES = ("lanes", "prange", "threads")
#: The engine of a batch when none is given: ``$MORPHOWOUND_BATCH_ENGINE``, else "threads",
#: the fastest measured on an otherwise idle 2-core machine (docs/numerics.md, "Batches";
#: benchmarks/bench_sweep.py); "lanes" was faster only while other jobs loaded the machine.
ENGINE = os.environ.get("MORPHOWOUND_BATCH_ENGINE", "threads")
#: Runs in flight per lane: the calls of one compiled call (at most).
RUNS_PER_LANE = 16


@dataclass
class BatchStats:
    """What the compiled batch did in this process: compiled calls made (``rounds``), the
    integrator calls they made (``calls``), the largest round, and the integrator calls
    made on their own (``direct``: a round of one call, or a call whose argument types
    differ from its round's). Every call is one of a sample's own runs: no sample leaves
    the batch for another path."""

    rounds: int = 0
    calls: int = 0
    largest: int = 0
    direct: int = 0

    def reset(self) -> None:
        """Zero every count."""
        self.rounds = self.calls = self.largest = self.direct = 0


#: The counts of this process (:class:`BatchStats`).
STATS = BatchStats()
_STATS_LOCK = threading.Lock()


class BatchAborted(RuntimeError):
    """A batch stopped by an error (or Ctrl-C) elsewhere: the runs still waiting end so."""


def _kind(x: Any) -> Any:
    """What decides the compiled types of a call's argument (a key to group calls by)."""
    if isinstance(x, tuple):
        return tuple(_kind(v) for v in x)
    if isinstance(x, np.ndarray):
        return (x.dtype.str, x.ndim, bool(x.flags.c_contiguous))
    return type(x).__name__


def _contiguous(kind: Any) -> bool:
    if isinstance(kind, tuple) and len(kind) == 3 and isinstance(kind[2], bool):
        return kind[2]
    return all(_contiguous(k) for k in kind) if isinstance(kind, tuple) else True


def make_calls(calls: Sequence[tuple[Any, ...]], threads: int | None = None
               ) -> list[tuple[float, Array, int, int]]:
    """Make integrator calls (each the tuple of :func:`morphowound.radau.radau`'s six
    arguments) in compiled batches: over ``threads`` numba threads (``prange``), or one
    after another on this thread without the GIL (``threads=None``). Returns radau's
    (t, y, status, iw) of each call, in order; what a call writes in place is written.

    Calls are grouped by their argument types; a group of one call, or of arguments that
    are not C-contiguous (they would compile a batch of their own), is made call by call.
    So is a group whose compiled batch is not ready yet: the first time a process meets a
    type, the batch is loaded from numba's cache, or compiled (tens of seconds, once per
    machine), on a thread of its own (:func:`prepared`) while the calls go on one by one,
    so that no run waits on a compile (its wall-clock ``time_limit`` runs meanwhile).
    """
    K = _kernel_module()
    out: list[Any] = [None] * len(calls)
    groups: dict[Any, list[int]] = {}
    for i, c in enumerate(calls):
        groups.setdefault(_kind(c), []).append(i)
    made = direct = 0
    for kind, index in groups.items():
        if (len(index) == 1 or not _contiguous(kind)
                or not _ready(K, kind, calls[index[0]], threads is None)):
            for i in index:
                out[i] = K.radau(*calls[i])
            direct += len(index)
            continue
        batch = K.batch_list(calls[index[0]])
        for i in index[1:]:
            K.batch_push(batch, calls[i])
        m = len(index)
        width = max(calls[i][1].size for i in index)
        times, states = np.empty(m), np.empty((m, width))
        status, iws = np.empty(m, dtype=np.int64), np.empty(m, dtype=np.int64)
        if threads is None:
            K.radau_each(batch, times, states, status, iws)
        else:
            import numba

            most = int(numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]
            numba.set_num_threads(max(1, min(int(threads), most)))
            K.radau_batch(batch, times, states, status, iws)
        for k, i in enumerate(index):
            out[i] = (float(times[k]), states[k, :calls[i][1].size].copy(), int(status[k]),
                      int(iws[k]))
        made += 1
        with _STATS_LOCK:
            STATS.largest = max(STATS.largest, m)
    with _STATS_LOCK:
        STATS.rounds += made
        STATS.calls += len(calls) - direct
        STATS.direct += direct
    return out


_PREPARED: dict[tuple[Any, bool], bool] = {}  # (kind, serial) -> its batch is compiled
_PREPARING: list[threading.Thread] = []
_PREPARE_LOCK = threading.Lock()


def _ready(K: Any, kind: Any, call: tuple[Any, ...], serial: bool) -> bool:
    """Whether the compiled batch for calls of ``kind`` is loaded; the first time, start
    loading (or compiling) it on a thread of its own."""
    key = (kind, serial)
    with _PREPARE_LOCK:
        if key in _PREPARED:
            return _PREPARED[key]
        _PREPARED[key] = False
        thread = threading.Thread(target=_prepare, args=(K, key, call), daemon=True,
                                  name="morphowound-batch-compile")
        _PREPARING.append(thread)
    thread.start()
    return False


def _prepare(K: Any, key: tuple[Any, bool], call: tuple[Any, ...]) -> None:
    import numba

    try:
        calls = K.batch_list(call)  # (a list of the call's type; nothing is run)
        arrays = (np.empty(1), np.empty((1, 1)), np.empty(1, dtype=np.int64),
                  np.empty(1, dtype=np.int64))
        K.batch_push.compile((numba.typeof(calls), numba.typeof(call)))
        run = K.radau_each if key[1] else K.radau_batch
        run.compile((numba.typeof(calls), *(numba.typeof(a) for a in arrays)))
        ok = True
    except Exception:  # a type the batch cannot take: its calls are made one by one
        ok = False
    with _PREPARE_LOCK:
        _PREPARED[key] = ok


def prepared(timeout: float | None = None) -> bool:
    """Wait until every compiled batch being loaded or compiled is ready (at most
    ``timeout`` [s]); whether all are."""
    with _PREPARE_LOCK:
        threads = list(_PREPARING)
    for t in threads:
        t.join(timeout)
    with _PREPARE_LOCK:
        return not any(t.is_alive() for t in threads) and all(_PREPARED.values())


def _kernel_module() -> Any:
    from . import kernels

    return kernels.module()


class _Lane:
    """Runs in flight whose integrator calls are made together: when every thread of the
    lane with a run in flight waits on a call, :meth:`serve` makes them all in one
    compiled call (:func:`make_calls`)."""

    def __init__(self, threads: int | None) -> None:
        self._cv = threading.Condition()
        self._pending: list[tuple[tuple[Any, ...], list[Any]]] = []
        self._running = 0  # threads of the lane that have not finished
        self._threads = threads  # numba threads of its compiled call (None: one, no GIL)
        self._aborted = False

    def call(self, *args: Any) -> Any:
        """radau's stand-in in the lane's threads: wait for the round that makes the call."""
        box: list[Any] = []
        with self._cv:
            if self._aborted:
                raise BatchAborted("the batch was stopped")
            self._pending.append((args, box))
            self._cv.notify_all()
            while not box:
                self._cv.wait()
        if isinstance(box[0], BaseException):
            raise box[0]
        return box[0]

    def join(self) -> None:
        with self._cv:
            self._running += 1

    def leave(self) -> None:
        with self._cv:
            self._running -= 1
            self._cv.notify_all()

    def abort(self) -> None:
        """End every run waiting on a call (with :class:`BatchAborted`), and the serving."""
        with self._cv:
            self._aborted = True
            for _, box in self._pending:
                box.append(BatchAborted("the batch was stopped"))
            self._pending = []
            self._cv.notify_all()

    def serve(self) -> None:
        """Make the lane's calls round by round until its threads have finished."""
        while True:
            with self._cv:
                self._cv.wait_for(lambda: self._aborted or len(self._pending) >= self._running)
                if self._aborted or not self._pending:
                    return
                batch, self._pending = self._pending, []
            try:
                results: list[Any] = make_calls([a for a, _ in batch], self._threads)
            except BaseException as exc:  # a bug or an interrupt: every run of the round
                results = [exc] * len(batch)
            with self._cv:
                for (_, box), r in zip(batch, results, strict=True):
                    box.append(r)
                self._cv.notify_all()


def map_batched(fn: Callable[[T], R], items: Sequence[T], *, workers: int | None = None,
                engine: str | None = None, progress: Progress = None) -> list[R]:
    """``[fn(x) for x in items]``, each ``fn(x)`` a driver of runs (e.g. a call of
    :func:`morphowound.simulate`) whose integrator calls are made in compiled batches
    (module docstring), on ``workers`` cores (default: every core of this process).

    ``engine`` (:data:`ENGINES`, default :data:`ENGINE`) says how. ``progress(done,
    total)`` is called from this thread as items finish. An exception of ``fn`` stops the
    batch and is raised here (``fn`` should turn a refused sample into a value).
    """
    items = list(items)
    results: list[Any] = [None] * len(items)
    done = [0]

    def keep(i: int, r: R) -> None:
        results[i] = r
        done[0] += 1
        if progress is not None:
            progress(done[0], len(items))

    for_each_batched(fn, items, keep, workers=workers, engine=engine)
    return results


def for_each_batched(fn: Callable[[T], R], items: Sequence[T],
                     consume: Callable[[int, R], None], *, workers: int | None = None,
                     engine: str | None = None) -> None:
    """As :func:`map_batched`, but each result is handed to ``consume(index, result)`` on
    this thread as it comes (in the order the items finish) and not kept: a stream of any
    length in bounded memory (a sweep writes its chunks to its store so). An exception of
    ``consume`` stops the batch and is raised here."""
    import queue

    from . import kernels

    n_workers = check_workers(workers)
    engine = ENGINE if engine is None else engine
    if engine not in ENGINES:
        raise ParameterError(f"engine = {engine!r} is not a batch engine; choose from "
                             f"{', '.join(ENGINES)}", name="engine", value=engine,
                             valid=", ".join(ENGINES))
    n = len(items)
    if n_workers == 1 or n <= 1:
        for i, x in enumerate(items):
            consume(i, fn(x))
        return
    if engine == "threads":
        with ThreadPoolExecutor(n_workers) as pool:
            for i, r in enumerate(pool.map(fn, items)):
                consume(i, r)
        return
    lanes = [_Lane(n_workers)] if engine == "prange" else [_Lane(None) for _ in
                                                          range(n_workers)]
    per_lane = max(1, min(RUNS_PER_LANE, math.ceil(n / len(lanes))))
    order = iter(range(n))
    take = threading.Lock()
    finished: queue.SimpleQueue[tuple[int, Any] | None] = queue.SimpleQueue()
    errors: list[BaseException] = []

    def run(lane: _Lane) -> None:
        try:
            with kernels.gathering(lane.call):
                while True:
                    with take:
                        k = next(order, None)
                    if k is None or errors:
                        return
                    finished.put((k, fn(items[k])))
        except BaseException as exc:
            errors.append(exc)
            for other in lanes:
                other.abort()
        finally:
            lane.leave()
            finished.put(None)

    threads = []
    for lane in lanes:
        for _ in range(per_lane):
            lane.join()
            threads.append(threading.Thread(target=run, args=(lane,), daemon=True,
                                            name="morphowound-batch-run"))
        threads.append(threading.Thread(target=lane.serve, daemon=True,
                                        name="morphowound-batch-lane"))
    for t in threads:
        t.start()
    runners = len(lanes) * per_lane
    try:
        while runners:
            got = finished.get()
            if got is None:
                runners -= 1
            elif not errors:
                consume(*got)
    except BaseException as exc:  # Ctrl-C, or consume raising: stop every lane
        errors.append(exc)
        for lane in lanes:
            lane.abort()
        raise
    finally:
        for t in threads:
            t.join()
    if errors:
        raise next((e for e in errors if not isinstance(e, BatchAborted)), errors[0])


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
    return _at_times(result.status.value, result.message, result.times, result.series,
                     float(result.steady_state_time), t_out, outputs)


def _at_times(status: str, message: str, times: Array, run_series: Mapping[str, Array],
              steady_state_time: float, t_out: Array, outputs: Sequence[str]) -> Outcome:
    """An outcome of the series of a run at its output ``times`` [day], placed at ``t_out``."""
    t_out = np.asarray(t_out, dtype=float)
    hit = np.isin(times, t_out)
    index = np.searchsorted(t_out, times[hit])
    series = {}
    for name in outputs:
        values = np.full(t_out.size, np.nan)
        values[index] = run_series[name][hit]
        series[name] = values
    return Outcome(status, message, series, steady_state_time)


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


def run_sample(sample: Sample, t_out: Array, until: float, outputs: Sequence[str],
               options: dict[str, Any]) -> Outcome:
    """One sample's run to ``until`` [day] reduced to ``outputs`` at ``t_out`` [day] (what
    :func:`run_samples` does per sample; ``options``: keywords of simulate, checked before
    by :func:`check_run_options`). A sample refused when it runs is a ``failed`` outcome.
    The run's warnings are not issued through Python's :mod:`warnings` (``warn=False``,
    unless ``options`` says otherwise): a batch of thousands would print thousands."""
    from .simulation import simulate, simulate_series

    if sample.params is None:
        return _nan_outcome("invalid", str(sample.invalid), outputs, t_out.size)
    options = dict(options)
    warn = bool(options.pop("warn", False))
    try:
        if warn:  # the full Result, whose warnings simulate issues
            res = simulate(sample.params, sample.protocol, until=until, times=t_out,
                           throw=False, warn=True, **options)
            return outcome_of(res, t_out, outputs)
        # the same run without the Result a batch would drop (simulation.simulate_series)
        run = simulate_series(sample.params, sample.protocol, until=until, times=t_out,
                              outputs=outputs, **options)
    except MorphowoundError as exc:  # refused when it ran (e.g. a cut outside the tissue)
        return _nan_outcome("failed", str(exc), outputs, t_out.size)
    return _at_times(run.status, run.message, run.times, run.series, run.steady_state_time,
                     t_out, outputs)


_run_one = run_sample  # (the name before run_sample was public)


def run_samples(samples: Sequence[Sample], *, until: float = 25.0,
                times: Sequence[float] | Array | None = None,
                outputs: Sequence[str] = SERIES, workers: int | None = None,
                progress: Progress = None, engine: str | None = None,
                **options: Any) -> list[Outcome]:
    """Run each sample to ``until`` [day] and keep ``outputs`` at ``times`` [day].

    The samples run in a compiled batch (module docstring; ``engine``: one of
    :data:`ENGINES`, default :data:`ENGINE`) on ``workers`` cores (default: every core
    of this process); ``progress(done, total)`` is called as samples finish (from this
    thread). ``options`` are keywords of :func:`morphowound.simulate` (rtol, nodes, ...).
    The outcomes come back in the order of ``samples``, each bit for bit that of the
    sample run on its own.
    """
    if isinstance(samples, (str, bytes)) or not isinstance(samples, Iterable):
        raise ParameterError(f"samples = {samples!r} must be a list of Sample objects")
    samples = list(samples)
    out: list[Any] = [None] * len(samples)
    done = [0]

    def keep(i: int, o: Outcome) -> None:
        out[i] = o
        done[0] += 1
        if progress is not None:
            progress(done[0], len(samples))

    stream_samples(samples, keep, until=until, times=times, outputs=outputs, workers=workers,
                   engine=engine, **options)
    return out


def stream_samples(samples: Sequence[Sample], consume: Callable[[int, Outcome], None], *,
                   until: float = 25.0, times: Sequence[float] | Array | None = None,
                   outputs: Sequence[str] = SERIES, workers: int | None = None,
                   engine: str | None = None, **options: Any) -> None:
    """As :func:`run_samples`, each outcome handed to ``consume(index, outcome)`` on this
    thread as its sample finishes, and not kept (:func:`for_each_batched`)."""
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
        return run_sample(s, t_out, until, outputs, options)

    for_each_batched(one, samples, consume, workers=n_workers, engine=engine)


def run_chunk(chunk: Sequence[Sample], options: dict[str, Any]) -> list[Outcome]:
    """One executor task: a chunk of samples on one thread of a worker process (module
    level, so that process pools and Dask can pickle it; a worker's own cores are used by
    running several such tasks)."""
    return run_samples(chunk, workers=1, **options)


def _chunks(items: Sequence[Any], chunk_size: int | None, executor: Executor | None = None
            ) -> list[Sequence[Any]]:
    """The tasks of a batch on an executor: ``chunk_size`` samples each, by default at most 8
    and about 16 tasks, or on a :class:`ProcessPool` (whose processes are known) as few
    as one task per process, since each task costs its caller 0.2-0.4 ms (a posterior's
    batch of 8 on 2 processes: 2 tasks of 4, 0.8 ms of the caller against 2-4 ms as 8)."""
    if chunk_size is None:
        per = 16 if not isinstance(executor, ProcessPool) else executor.processes
        chunk_size = max(1, min(8, math.ceil(len(items) / per)))
    check_integer(chunk_size, "chunk_size", low=1)
    return [items[i:i + chunk_size] for i in range(0, len(items), chunk_size)]


def run_batch(samples: Sequence[Sample], *, executor: Executor | None = None,
              workers: int | None = None, chunk_size: int | None = None,
              progress: Progress = None, **options: Any) -> list[Outcome]:
    """:func:`run_samples` here, or on ``executor`` in chunks of ``chunk_size`` samples.

    ``executor`` is any :class:`concurrent.futures.Executor` (a process pool, Dask's
    ``Client.get_executor()``, a :class:`ProcessPool`); each chunk is one task
    (:func:`run_chunk`); by default at most 8 samples and about 16 tasks, or about one
    task per process of a :class:`ProcessPool`. Without one, ``workers`` threads of this
    process run the samples. ``options`` are those of :func:`run_samples` (until, times,
    outputs and keywords of simulate). The outcomes come back in the order of ``samples``.
    """
    check_executor(executor)
    if executor is None:
        return run_samples(samples, workers=workers, progress=progress, **options)
    samples = list(samples)
    chunks = _chunks(samples, chunk_size, executor)
    outcomes: list[Outcome] = []
    for part in executor.map(run_chunk, chunks, [options] * len(chunks)):
        outcomes += part
        if progress is not None:
            progress(len(outcomes), len(samples))
    return outcomes


@contextlib.contextmanager
def process_pool(processes: int, *, name: str = "processes") -> Iterator[Executor]:
    """``processes`` worker processes of this machine, as an executor for ``executor=``
    (:func:`run_batch`, :func:`morphowound.inference.bayes.posterior`, the fits and
    studies), shut down at the end of the block.

    Each worker runs its tasks on one thread, so the runs of two workers never wait for
    each other's Python (the GIL): for a posterior's small batches (8 runs a call with 16
    walkers) this is faster than threads, and much faster than a Dask cluster, whose
    round trip per task costs more than a run (docs/bayes.md, "Speed"). The workers are
    started with ``spawn`` (a fresh interpreter, as Dask does: forking a process that
    runs threads is unsafe), so a script that uses it needs the usual
    ``if __name__ == "__main__":`` guard; each loads the kernels on its first task. The
    executor is a :class:`ProcessPool`, which knows its size, so a batch on it goes out as
    about one task per process (:func:`run_batch`'s default ``chunk_size``).

    Raises
    ------
    ParameterError
        ``processes`` not an integer >= 1 (``name``: what the caller calls it).
    """
    with ProcessPool(processes, name=name) as pool:
        yield pool


class ProcessPool(ProcessPoolExecutor):
    """A pool of ``processes`` spawned worker processes (:func:`process_pool`), which knows
    its size: a batch on it is cut into about one task per process. A ``processes`` that
    is not an integer >= 1 is refused by ``name`` (ParameterError)."""

    def __init__(self, processes: int, *, name: str = "processes") -> None:
        self.processes = check_integer(processes, name, low=1)
        super().__init__(self.processes, mp_context=multiprocessing.get_context("spawn"),
                         initializer=_leave_interrupts_to_the_caller)


def _leave_interrupts_to_the_caller() -> None:
    """A worker ignores Ctrl-C (SIGINT goes to the whole process group): the caller stops
    the batch and shuts the pool down, and no worker prints a traceback of its own."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _simulate_chunk(chunk: Sequence[Parameters], protocol: Protocol | None, until: float,
                    t_out: Array, options: dict[str, Any]) -> list[Result | MorphowoundError]:
    """One executor task of :func:`simulate_many` (module level: picklable)."""
    return simulate_many(chunk, protocol, until=until, times=t_out, workers=1, **options)


def simulate_many(samples: Sequence[Parameters], protocol: Protocol | None = None, *,
                  until: float = 25.0, times: Sequence[float] | Array | None = None,
                  workers: int | None = None, executor: Executor | None = None,
                  chunk_size: int | None = None, engine: str | None = None, **options: Any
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
        Cores (default: every core of this process): the samples run in a compiled batch
        (module docstring), each result bit for bit that of the sample run on its own.
    executor : concurrent.futures.Executor, optional
        Run the samples there instead (a process pool, Dask's ``Client.get_executor()``),
        ``chunk_size`` per task (default: at most 8, about 16 tasks); the results come
        back to this process.
    engine : str, optional
        How the batch makes its integrator calls (:data:`ENGINES`; default :data:`ENGINE`).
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
                   for chunk in _chunks(samples, chunk_size, executor)]
        return [r for fut in futures for r in fut.result()]

    def one(p: Parameters) -> Result | MorphowoundError:
        try:  # (each result holds its warnings; warn=True issues them as well)
            return simulate(p, protocol, until=until, times=t_out, throw=False,
                            **{"warn": False, **options})
        except MorphowoundError as exc:
            return exc

    return map_batched(one, samples, workers=n_workers, engine=engine)
