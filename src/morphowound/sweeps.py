"""Parameter sweeps: many samples, one Dataset, streamed to a Zarr store, resumable.

:func:`sweep` runs a design (:mod:`morphowound.designs`: a list, a grid, a seeded
random, Latin-hypercube or Sobol' design) or a list of parameter sets, and returns
one :class:`xarray.Dataset` with dimensions ``sample`` and ``time``:

* the scalar series of each run at the output times (wound radius [mm], outer
  radius [mm], axial stretch [-], thickness [mm], tissue volume and net volume
  change [mm3]; ``steady_state_time`` [day] when the protocol halts);
* the design's parameters as coordinates on ``sample``;
* ``status`` (``success``, ``closed``, ``failed``, ``invalid``) and ``message``.

The work is cut into chunks of samples. By default they run in this process, on
every core, as one compiled batch (:func:`morphowound.batch.stream_samples`: each chunk
is stored as soon as its last sample is done); ``executor`` sends them to any
:class:`concurrent.futures.Executor`, e.g. a Dask ``Client.get_executor()``. With a
``store`` each chunk is written to the Zarr store as soon as it is done (its data
first, then its ``done`` flags), so an interrupted sweep, even a killed process,
resumes with the same call and recomputes nothing already finished. A store made by
another sweep (other design, protocol, times or options) is refused, never mixed in.
"""

from __future__ import annotations

import contextlib
import hashlib
import itertools
import json
import math
import time as _time
import typing
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import Executor, Future
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ._version import __version__
from .batch import SERIES, Outcome, Sample, run_chunk
from .errors import ParameterError
from .options import expand
from .parameters import Parameters, load_parameters
from .protocols import Halt, Protocol
from .result import VARIABLES
from .validation import check_executor, check_integer, check_output_path, check_times, check_until

if TYPE_CHECKING:
    import xarray as xr

    from .designs import Design

__all__ = ["SweepStoreError", "check_cluster", "check_scheduler_address", "check_store",
           "dask_executor", "sweep"]

STATUS = ("success", "closed", "failed", "invalid")


class SweepStoreError(ParameterError):
    """A store that belongs to another sweep, or is not a sweep store."""


def _design_of(samples: Design | Sequence[Parameters | Mapping[str, Any]]) -> Design:
    from .designs import Design

    if isinstance(samples, Design):
        return samples
    if isinstance(samples, (str, bytes)) or not isinstance(samples, Sequence):
        raise ParameterError(f"samples = {samples!r}: give a Design, or a list of parameter "
                             "sets or of {name: value} rows")
    if all(isinstance(s, Mapping) for s in samples):
        return Design.from_list(list(samples))  # type: ignore[arg-type]
    raise ParameterError("samples: a list must hold only {name: value} rows (a Design); "
                         "for Parameters objects use the params= list of sweep()")


def _effective_options(options: Mapping[str, Any]) -> dict[str, Any]:
    """The keywords every run gets: simulate's defaults, overridden by ``options`` (so that
    a store records the tolerances, grid, method and time limit that were in force, even
    when they were left to simulate, and a changed default is not mixed in)."""
    import inspect

    from .simulation import simulate

    signature = inspect.signature(simulate).parameters
    out = {k: v.default for k, v in signature.items()
           if v.default is not inspect.Parameter.empty
           and k not in ("protocol", "until", "times", "throw", "progress", "options")}
    out.update(expand(options))  # an options= SolverOptions recorded by its fields
    return out


def _fingerprint(design_fp: str, protocol: Protocol | None, t_out: np.ndarray, until: float,
                 outputs: Sequence[str], base: Parameters, options: Mapping[str, Any]) -> str:
    data = {"design": design_fp, "protocol": (protocol or Protocol()).as_dict(),
            "times": [float(t).hex() for t in t_out], "until": float(until).hex(),
            "outputs": list(outputs), "base": base.to_dict(),
            "options": {k: repr(v) for k, v in sorted(_effective_options(options).items())},
            "version": __version__}
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def check_store(store: str | Path | None, where: str = "store") -> Path | None:
    """Refuse a store path before any work: empty, an existing file, a folder that does
    not exist or is not writable (:func:`morphowound.validation.check_output_path`). An
    existing store is opened (and matched) later."""
    if store is None:
        return None
    return check_output_path(store, where, kind="folder", error=SweepStoreError)


def _memory_budget() -> int:
    """Bytes a sweep's Dataset may hold: simulation.MEMORY_BUDGET, that of one run."""
    from .simulation import MEMORY_BUDGET

    return int(MEMORY_BUDGET)


def _check_size(n: int, n_times: int, n_outputs: int) -> None:
    """Refuse a sweep whose Dataset (held whole in memory at the end) would exceed the
    memory budget: 8 bytes per output and time, and about 100 bytes of status, message,
    done and coordinates per sample."""
    need = n * (8 * n_times * max(n_outputs, 1) + 100)
    budget = _memory_budget()
    if need > budget:
        raise ParameterError(
            f"the sweep of {n:,} samples x {n_times} output times x {n_outputs} outputs would "
            f"need about {need / 1024**3:.1f} GB (the budget is {budget / 1024**3:g} GB); "
            "ask for fewer samples, times or outputs, or split the sweep")


def _template(n: int, t_out: np.ndarray, outputs: Sequence[str], with_steady: bool,
              coords: dict[str, tuple[str, np.ndarray, dict[str, str]]],
              attrs: dict[str, Any]) -> xr.Dataset:
    import xarray as xr

    ds = xr.Dataset(coords={"sample": ("sample", np.arange(n), {"long_name": "sample index",
                                                                "units": "1"}),
                            "time": ("time", t_out, {"units": "day", "long_name": "time"})})
    for name, (dim, values, meta) in coords.items():
        ds = ds.assign_coords({name: (dim, values, meta)})
    for name in outputs:
        units, long = VARIABLES[name]
        ds[name] = (("sample", "time"), np.full((n, t_out.size), np.nan),
                    {"units": units, "long_name": long})
    if with_steady:
        ds["steady_state_time"] = ("sample", np.full(n, np.nan),
                                   {"units": "day", "long_name": "time at which remodelling "
                                                                 "reached steady state"})
    ds["status"] = ("sample", np.array([""] * n, dtype=object),
                    {"long_name": "how the run ended: " + ", ".join(STATUS), "units": "1"})
    ds["message"] = ("sample", np.array([""] * n, dtype=object),
                     {"long_name": "why the run ended so", "units": "1"})
    ds["done"] = ("sample", np.zeros(n, dtype=bool),
                  {"long_name": "the sample has been computed", "units": "1"})
    ds.attrs.update(attrs)
    return ds


def _chunk_arrays(outcomes: list[Outcome], outputs: Sequence[str], with_steady: bool,
                  n_times: int) -> dict[str, np.ndarray]:
    """A chunk's outcomes as the store's variables over its samples."""
    part = {name: np.array([o.series[name] for o in outcomes], dtype=float)
            .reshape(len(outcomes), n_times) for name in outputs}
    if with_steady:
        part["steady_state_time"] = np.array([o.steady_state_time for o in outcomes],
                                             dtype=float)
    part["status"] = np.array([o.status for o in outcomes], dtype=object)
    part["message"] = np.array([o.message for o in outcomes], dtype=object)
    return part


class _Store:
    """The Zarr store of a sweep: created from the template, or reopened to resume."""

    def __init__(self, path: Path, template: xr.Dataset, chunk: int) -> None:
        import xarray as xr

        self.path = path
        self._zarr: Any = None  # the store's arrays by name, opened at the first write
        fp = template.attrs["sweep_fingerprint"]
        if path.exists():
            from .validation import sweep_store_difference

            try:
                with xr.open_zarr(path, consolidated=False, chunks=None) as old:
                    old_fp = old.attrs.get("sweep_fingerprint")
                    done = old["done"].values.astype(bool)
                    differs = None
                    if old_fp != fp:
                        with contextlib.suppress(Exception):  # the words are a courtesy
                            differs = sweep_store_difference(old, template)
            except Exception as exc:  # not a zarr store, or not ours
                raise SweepStoreError(f"store {path} exists but is not a morphowound sweep store "
                                      f"({type(exc).__name__}: {exc}); choose another path"
                                      ) from None
            if old_fp != fp:
                why = differs or ("its design, protocol, until, times, outputs, base "
                                  "parameters, simulate options or morphowound version differ")
                raise SweepStoreError(
                    f"store {path} holds another sweep ({why}); refusing to mix them: run "
                    "the sweep it holds to resume it, or choose another path or delete it")
            if done.shape != (template.sizes["sample"],):
                raise SweepStoreError(f"store {path} has {done.size} samples, the sweep "
                                      f"{template.sizes['sample']}; choose another path")
            self.done = done
        else:
            encoding = {v: {"chunks": (chunk, *template[v].shape[1:])}
                        for v in template.data_vars}
            # the numeric variables as dask arrays of their fill values: only their
            # metadata is written (an unwritten chunk reads as its fill value), so a store
            # of any size is made at once
            import dask.array as da

            lazy = template.copy()
            for v in template.data_vars:
                if template[v].dtype == object:  # strings: written (dask cannot type them)
                    continue
                lazy[v] = template[v].copy(data=da.from_array(
                    template[v].values, chunks=(chunk, *template[v].shape[1:])))
            lazy.to_zarr(path, mode="w", encoding=encoding, consolidated=False,
                         compute=False)
            self.done = np.zeros(template.sizes["sample"], dtype=bool)

    def write(self, start: int, part: dict[str, np.ndarray]) -> None:
        """Samples from ``start`` on: their data first, then their ``done`` flags (a kill
        between the two leaves them marked undone, so they are recomputed on resume).

        The variables are written at once, through Zarr's asynchronous arrays (4-5 ms a
        chunk of 64 samples, against about 100 ms through xarray's region writes)."""
        region = slice(start, start + len(part["status"]))
        arrays = self._arrays(part)
        try:
            from zarr.core.sync import sync

            async def put() -> None:
                import asyncio

                await asyncio.gather(*(arrays[name]._async_array.setitem(region, values)
                                       for name, values in part.items()))
                await arrays["done"]._async_array.setitem(
                    region, np.ones(region.stop - region.start, dtype=bool))

            sync(put())
        except (ImportError, AttributeError):  # another zarr layout: one array at a time
            for name, values in part.items():
                arrays[name][region] = values
            arrays["done"][region] = np.ones(region.stop - region.start, dtype=bool)
        self.done[region] = True

    def _arrays(self, part: dict[str, np.ndarray]) -> dict[str, Any]:
        if self._zarr is None:
            import zarr

            group = zarr.open_group(str(self.path), mode="r+")
            self._zarr = {name: group[name] for name in (*part, "done")}
        return self._zarr  # type: ignore[no-any-return]

    def load(self) -> xr.Dataset:
        import xarray as xr

        # chunks=None: NumPy arrays, no dask graph, so no scheduler is involved (a Dask
        # client left as the process's default, even a closed one, would otherwise run it)
        with xr.open_zarr(self.path, consolidated=False, chunks=None) as ds:
            return ds.load()


class _Samples(Sequence[Sample]):
    """A sequence of samples, each made when asked for (:meth:`_one`); a slice is a list."""

    def __len__(self) -> int:
        raise NotImplementedError

    def _one(self, i: int) -> Sample:
        raise NotImplementedError

    @typing.overload
    def __getitem__(self, i: int) -> Sample: ...

    @typing.overload
    def __getitem__(self, i: slice) -> list[Sample]: ...

    def __getitem__(self, i: int | slice) -> Sample | list[Sample]:
        if isinstance(i, slice):
            return [self._one(k) for k in range(*i.indices(len(self)))]
        return self._one(i)


class _LazySamples(_Samples):
    """The samples of a sweep, each made when asked for (a design of any size in bounded
    memory: a Parameters object is about 4 kB)."""

    def __init__(self, design: Design | None, base: Parameters,
                 params: Sequence[Parameters] | None, protocol: Protocol | None) -> None:
        self._design, self._base, self._params, self._protocol = design, base, params, protocol

    def __len__(self) -> int:
        return len(self._params) if self._params is not None else len(self._design or ())

    def _one(self, i: int) -> Sample:
        if self._params is not None:
            return Sample(self._params[i], self._protocol)
        assert self._design is not None
        return _sample_of(self._base, self._design.sample(i), self._protocol)

    def task(self, start: int, stop: int) -> Sequence[Sample]:
        """The samples [start, stop) as an executor's task takes them: for a design, its
        rows (:class:`_SampleRows`: made into parameter sets where the task runs, so that
        this process neither builds nor sends about 4 kB of Parameters per sample)."""
        if self._params is not None or self._design is None:
            return self[start:stop]
        return _SampleRows(self._base, [self._design.sample(i) for i in range(start, stop)],
                           self._protocol)


def _sample_of(base: Parameters, row: dict[str, Any], protocol: Protocol | None) -> Sample:
    """The sample of a design's row: base with the row's values, or why it is invalid."""
    try:
        return Sample(base.with_values(**row), protocol)
    except ParameterError as exc:
        return Sample(None, invalid=str(exc))


class _SampleRows(_Samples):
    """Rows of a design as samples, each made when asked for (:meth:`_LazySamples.task`)."""

    def __init__(self, base: Parameters, rows: list[dict[str, Any]],
                 protocol: Protocol | None) -> None:
        self._base, self._rows, self._protocol = base, rows, protocol

    def __len__(self) -> int:
        return len(self._rows)

    def _one(self, i: int) -> Sample:
        return _sample_of(self._base, self._rows[i], self._protocol)


class _Span(_Samples):
    """The samples of some chunks (start, stop) of a sweep, in order, made when asked for."""

    def __init__(self, chunks: Sequence[tuple[int, int]], samples: _LazySamples) -> None:
        self.positions = [i for a, b in chunks for i in range(a, b)]
        self._samples = samples

    def __len__(self) -> int:
        return len(self.positions)

    def _one(self, k: int) -> Sample:
        return self._samples[self.positions[k]]


def _run_here(chunks: list[tuple[int, int]], samples: _LazySamples,
              record: Callable[[int, list[Outcome]], None], options: dict[str, Any],
              workers: int, engine: str | None) -> None:
    """Every sample of ``chunks`` in one compiled batch of this process; each chunk
    recorded as soon as its last sample is done."""
    from .batch import for_each_batched, run_sample

    span = _Span(chunks, samples)
    start_of = {i: a for a, b in chunks for i in range(a, b)}
    parts: dict[int, list[Any]] = {a: [None] * (b - a) for a, b in chunks}
    left = {a: b - a for a, b in chunks}
    opts = dict(options)
    until, t_out, outputs = opts.pop("until"), opts.pop("times"), opts.pop("outputs")

    def one(sample: Sample) -> Outcome:
        return run_sample(sample, t_out, until, outputs, opts)

    def collect(k: int, outcome: Outcome) -> None:
        i = span.positions[k]
        start = start_of[i]
        parts[start][i - start] = outcome
        left[start] -= 1
        if not left[start]:
            del left[start]
            record(start, parts.pop(start))

    for_each_batched(one, span, collect, workers=workers, engine=engine)


#: The largest default chunk [samples]: each chunk is one store write (zarr's codecs and
#: files, 6-60 ms beside the runs) and one executor task (about 20 ms of this process's
#: scheduling and results), so larger chunks cost less; a killed sweep loses at most its
#: chunks in flight. 256 against 64: a stored 1,000-sample sweep 1.70-1.80 s against
#: 2.01-2.40 s on 2 idle cores (no store: 1.48-1.68 s).
MAX_CHUNK = 256

#: Chunks in flight on an executor per worker it has (more wait in this process, unmade:
#: a sweep of any size holds a bounded number of tasks).
IN_FLIGHT_PER_WORKER = 3


def _run_on(executor: Executor, chunks: list[tuple[int, int]], samples: _LazySamples,
            record: Callable[[int, list[Outcome]], None], options: dict[str, Any]) -> None:
    """The chunks as tasks of ``executor`` (:func:`morphowound.batch.run_chunk`), a
    bounded number in flight, each recorded as it finishes."""
    from concurrent.futures import FIRST_COMPLETED, wait

    workers = _executor_workers(executor)
    todo = iter(chunks)
    futures: dict[Future[list[Outcome]], int] = {}

    def submit() -> bool:
        chunk = next(todo, None)
        if chunk is None:
            return False
        a, b = chunk
        futures[executor.submit(run_chunk, samples.task(a, b), options)] = a
        return True

    try:
        while len(futures) < IN_FLIGHT_PER_WORKER * workers and submit():
            pass
        while futures:
            finished, _ = wait(list(futures), return_when=FIRST_COMPLETED)
            for fut in finished:
                start = futures.pop(fut)
                record(start, fut.result())
                submit()
    finally:
        for fut in futures:
            fut.cancel()


def _executor_workers(executor: Executor) -> int:
    """How many tasks ``executor`` runs at once, as far as it says (Dask's executor: its
    cluster's threads; a pool: its max_workers), else 8."""
    client = getattr(executor, "_client", None)
    if client is not None:
        with contextlib.suppress(Exception):
            return max(1, sum(client.nthreads().values()))
    for attr in ("_max_workers", "max_workers"):
        value = getattr(executor, attr, None)
        if isinstance(value, int) and value > 0:
            return value
    return 8


def _coords(design: Design | None, params: Sequence[Parameters] | None
            ) -> dict[str, tuple[str, np.ndarray, dict[str, str]]]:
    from .parameters import is_parameter, parameter_info

    out: dict[str, tuple[str, np.ndarray, dict[str, str]]] = {}
    if design is not None:
        for name in design.names:
            column = [design.sample(i)[name] for i in range(len(design))]
            if is_parameter(name):
                info = parameter_info(name)
                out[name] = ("sample", np.asarray(column, dtype=float),
                             {"units": info.unit, "long_name": info.description})
            else:
                out[name] = ("sample", np.asarray([str(c) for c in column], dtype=object),
                             {"units": "1", "long_name": f"option {name}"})
        return out
    assert params is not None
    values = [p.values() for p in params]
    for name in values[0] if values else ():
        varied = np.array([v[name] for v in values], dtype=float)
        if np.unique(varied).size > 1:
            info = parameter_info(name)
            out[name] = ("sample", varied, {"units": info.unit, "long_name": info.description})
    return out


def sweep(
    samples: Design | Sequence[Mapping[str, Any]] | None = None,
    protocol: Protocol | None = None,
    *,
    params: Sequence[Parameters] | None = None,
    base: Parameters | None = None,
    until: float = 25.0,
    times: Sequence[float] | None = None,
    outputs: Sequence[str] = SERIES,
    executor: Executor | None = None,
    store: str | Path | None = None,
    chunk_size: int | None = None,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    engine: str | None = None,
    **simulate_options: Any,
) -> xr.Dataset:
    """Run every sample of a design and collect the series in one Dataset.

    Parameters
    ----------
    samples : Design or list of {name: value}
        The samples (:mod:`morphowound.designs`), applied to ``base``.
    protocol : Protocol, optional
        The experiments of every run (with a :class:`Halt`, ``steady_state_time`` [day] is
        recorded).
    params : list of Parameters, optional
        Instead of ``samples``: the parameter sets themselves.
    base : Parameters, optional
        What the design's values override (default: the ``bowden2016`` set).
    until, times
        End time [day] and output times [day] (default: as a single run's, every 0.25
        day; 401 outputs past 100 days).
    outputs : sequence of str
        Series to record (default: :data:`morphowound.batch.SERIES`).
    executor : concurrent.futures.Executor, optional
        Where chunks of samples run (e.g. ``distributed.Client(...).get_executor(pure=False)``:
        ``pure=False`` spares Dask hashing every sample);
        default this process, on ``workers`` threads (every core).
    store : path, optional
        A Zarr directory written as chunks finish; rerunning the same sweep resumes.
    chunk_size : int, optional
        Samples per chunk (default: about 4 chunks per worker, at most
        ``MAX_CHUNK`` = 256 samples).
    progress : callable(done, total), optional
        Called as chunks finish, with the samples done (reused ones included).
    engine : str, optional
        How this process's compiled batch makes its integrator calls
        (:data:`morphowound.batch.ENGINES`; default :data:`morphowound.batch.ENGINE`).
    **simulate_options
        Further keywords of :func:`morphowound.simulate` (rtol, nodes, ...), checked before
        any run. ``time_limit`` [s] is the wall-clock limit of each run (default: that of
        simulate); a run that exceeds it is recorded as ``failed``, and the sweep goes on.

    Returns
    -------
    xarray.Dataset
        Dims ``sample``, ``time``; attributes ``samples_computed``, ``samples_reused``,
        ``seconds`` [s] and the sweep's provenance.

    Raises
    ------
    ParameterError
        Before any run: a bad until (finite, > 0, at most ``validation.MAX_UNTIL``), times,
        outputs, workers, chunk size or simulate option; a design beyond
        ``designs.MAX_SAMPLES`` samples or a Dataset beyond ``simulation.MEMORY_BUDGET``;
        a protocol that no sample can take (a step at or after until, ...); a store in a
        missing or unwritable folder. :class:`SweepStoreError`: a store of another sweep.
    """
    from .batch import AVAILABLE, check_protocol, check_run_options, check_workers
    from .designs import MAX_SAMPLES

    start_clock = _time.perf_counter()
    store_path = check_store(store)
    check_until(until)  # until first: finite, > 0, within validation.MAX_UNTIL
    t_out = check_times(times, until)  # (the default of every run: every 0.25 day)
    if isinstance(outputs, (str, bytes)) or not isinstance(outputs, Sequence):
        raise ParameterError(f"outputs = {outputs!r} must be a list of series names; choose "
                             f"from {', '.join(AVAILABLE)}")
    outputs = tuple(outputs)
    for name in outputs:
        if name not in AVAILABLE:
            raise ParameterError(f"output {name!r} is not a series of a run; choose from "
                                 f"{', '.join(AVAILABLE)}")
    if len(set(outputs)) != len(outputs):
        raise ParameterError(f"outputs {list(outputs)} repeat a name")
    n_workers = check_workers(workers)
    if chunk_size is not None and (isinstance(chunk_size, bool) or not isinstance(
            chunk_size, (int, np.integer)) or chunk_size < 1):
        raise ParameterError(f"chunk_size = {chunk_size!r} must be an integer >= 1")
    check_executor(executor)
    if progress is not None and not callable(progress):
        raise ParameterError(f"progress = {progress!r} is not callable")
    if (samples is None) == (params is None):
        raise ParameterError("give either samples (a Design or rows) or params (a list of "
                             "Parameters), not both")
    design = _design_of(samples) if samples is not None else None
    if params is not None:
        if isinstance(params, (str, bytes, Parameters)) or not isinstance(params, Sequence):
            raise ParameterError(f"params = {params!r} must be a list of Parameters objects")
        if len(params) > MAX_SAMPLES:
            raise ParameterError(f"params holds {len(params):,} parameter sets; at most "
                                 f"{MAX_SAMPLES:,} (designs.MAX_SAMPLES: each is one run)")
        params = list(params)
        for i, p in enumerate(params):
            if not isinstance(p, Parameters):
                raise ParameterError(f"params[{i}] = {p!r} is not a Parameters object")
    base = base if base is not None else load_parameters()
    if not isinstance(base, Parameters):
        raise ParameterError(f"base = {base!r} is not a Parameters object")
    if protocol is not None and not isinstance(protocol, Protocol):
        raise ParameterError(f"protocol = {protocol!r} is not a Protocol")
    n = len(design) if design is not None else len(params or [])
    if n == 0:
        raise ParameterError("the sweep has no samples")
    _check_size(n, t_out.size, len(outputs))
    check_run_options(simulate_options, t_out, base)
    lazy = _LazySamples(design, base, params, protocol)
    if protocol is not None:
        valid = (s.params for s in lazy if s.params is not None)
        check_protocol(protocol, itertools.chain(valid, [base]), until, "sample of the sweep")
    if chunk_size is None:
        chunk_size = max(1, min(MAX_CHUNK, math.ceil(n / (4 * n_workers))))
    chunk_size = int(chunk_size)
    with_steady = protocol is not None and any(isinstance(s, Halt) for s in protocol.steps)
    design_fp = design.fingerprint() if design is not None else hashlib.sha256(
        json.dumps([p.to_dict() for p in params or []], sort_keys=True).encode()).hexdigest()
    fp = _fingerprint(design_fp, protocol, t_out, until, outputs, base, simulate_options)
    attrs = {
        "title": "morphowound parameter sweep",
        "source": f"morphowound {__version__}",
        "references": "Bowden, Byrne, Maini & Moulton (2016), Biomech Model Mechanobiol "
                      "15:663-681, doi:10.1007/s10237-015-0716-7",
        "sweep_fingerprint": fp,
        "design_method": design.method if design is not None else "list",
        "design_seed": -1 if design is None or design.seed is None else int(design.seed),
        "base_parameters": json.dumps(base.to_dict()),
        "protocol": json.dumps((protocol or Protocol()).as_dict()),
        "until_day": float(until),
        "simulate_options": json.dumps({k: repr(v) for k, v in
                                        expand(simulate_options).items()}),
    }
    template = _template(n, t_out, outputs, with_steady, _coords(design, params), attrs)
    zstore = _Store(store_path, template, chunk_size) if store_path is not None else None
    done = zstore.done.copy() if zstore is not None else np.zeros(n, dtype=bool)
    reused = int(done.sum())
    chunks = [(i, min(n, i + chunk_size)) for i in range(0, n, chunk_size)
              if not done[i:i + chunk_size].all()]
    options: dict[str, Any] = dict(simulate_options, until=until, times=t_out, outputs=outputs)
    result = template.copy(deep=True) if zstore is None else None
    finished = reused

    def record(start: int, outcomes: list[Outcome]) -> None:
        nonlocal finished
        part = _chunk_arrays(outcomes, outputs, with_steady, t_out.size)
        if zstore is not None:
            zstore.write(start, part)
        else:
            assert result is not None
            sl = slice(start, start + len(outcomes))
            for name, values in part.items():
                result[name].values[sl] = values
            result["done"].values[sl] = True
        finished += len(outcomes)
        if progress is not None:
            progress(finished, n)

    if executor is None:  # one compiled batch over every sample left, chunks stored
        _run_here(chunks, lazy, record, options, n_workers, engine)
    else:
        _run_on(executor, chunks, lazy, record, options)
    out = zstore.load() if zstore is not None else result
    assert out is not None
    out.attrs.update(samples_computed=n - reused, samples_reused=reused,
                     seconds=_time.perf_counter() - start_clock)
    return out


def check_scheduler_address(address: Any, where: str = "scheduler") -> str:
    """Refuse a Dask scheduler address that names no transport Dask knows (``bogus://x``),
    or no host, before connecting (a Client would raise a bare ValueError); an address
    that is well formed but unreachable is left to the connection."""
    if not isinstance(address, str) or not address.strip():
        raise ParameterError(f"{where} = {address!r}: give a Dask scheduler address, e.g. "
                             "tcp://10.0.0.1:8786", name=where, value=address,
                             valid="a Dask scheduler address")
    try:
        from distributed.comm import parse_address
        from distributed.comm.registry import get_backend
    except ImportError:
        raise ParameterError(f"{where} {address}: joining a Dask scheduler needs the "
                             "distributed package (pip install distributed)", name=where,
                             value=address, valid="a Dask scheduler address") from None
    try:
        scheme, location = parse_address(address.strip())
        get_backend(scheme)
    except (ValueError, TypeError, ImportError) as exc:
        raise ParameterError(f"{where} = {address!r} is not a Dask scheduler address ({exc}); "
                             "e.g. tcp://10.0.0.1:8786", name=where, value=address,
                             valid="a Dask scheduler address") from None
    if not location.strip() or any(c.isspace() for c in location):
        raise ParameterError(f"{where} = {address!r} names no host; e.g. tcp://10.0.0.1:8786",
                             name=where, value=address, valid="a Dask scheduler address")
    return address.strip()


def check_cluster(processes: Any = None, scheduler: Any = None, *,
                  names: tuple[str, str] = ("processes", "scheduler")) -> None:
    """Refuse, before any work, a Dask cluster that :func:`dask_executor` could not start:
    both a number of processes and a scheduler, a number that is not an integer >= 1, or
    a scheduler address that names no transport or host. ``names`` are what the caller
    calls the two (the CLI: ``--workers``, ``--scheduler``).

    In the library ``workers`` is always a number of threads in this process (batches,
    sweeps, fits); the worker processes of a Dask cluster are ``processes`` here.
    """
    if processes is not None and scheduler is not None:
        raise ParameterError(f"give {names[0]} (a local cluster) or {names[1]} (a running "
                             "one), not both", name=names[0], value=processes,
                             valid=f"not with {names[1]}")
    if processes is not None:
        check_integer(processes, names[0], low=1)
    if scheduler is not None:
        check_scheduler_address(scheduler, names[1])


class LazyExecutor(Executor):
    """An executor started on its first task: ``start()`` gives a context manager of the
    real one (e.g. ``lambda: dask_executor(2)``), entered at the first :meth:`submit` and
    closed by :meth:`shutdown`. A Dask cluster takes seconds to start; a study refused
    before its first run (a clashing store, a bad option) or with nothing left to run
    (a finished store) then never starts one."""

    def __init__(self, start: Callable[[], contextlib.AbstractContextManager[Executor]]
                 ) -> None:
        self._start = start
        self._stack = contextlib.ExitStack()
        self._executor: Executor | None = None

    @property
    def started(self) -> bool:
        """Whether the real executor was started."""
        return self._executor is not None

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        """Schedule ``fn`` with its arguments on the real executor, started first if this
        is the first task; the future of its result."""
        if self._executor is None:
            self._executor = self._stack.enter_context(self._start())
        return self._executor.submit(fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Close the real executor if it was started (its context manager's exit)."""
        self._stack.close()


@contextlib.contextmanager
def dask_executor(processes: int | None = None, scheduler: str | None = None, *,
                  names: tuple[str, str] = ("processes", "scheduler")) -> Iterator[Executor]:
    """A :class:`concurrent.futures.Executor` on Dask, closed at the end of the block.

    Parameters
    ----------
    processes : int, optional
        Start a local cluster of this many single-threaded worker processes.
    scheduler : str, optional
        Or join the running scheduler at this address (``tcp://10.0.0.1:8786``).
    names : (str, str)
        What the caller calls ``processes`` and ``scheduler``, in the messages.

    Exactly one of the two; :func:`check_cluster` checks them first. Pass the executor
    as ``executor=`` to :func:`sweep`, :func:`morphowound.inference.sensitivity.sensitivity`,
    :func:`morphowound.inference.calibration.fit` and the other studies.

    Raises
    ------
    ParameterError
        What :func:`check_cluster` refuses, neither given, or a scheduler that cannot be
        reached.
    """
    from distributed import Client, LocalCluster

    check_cluster(processes, scheduler, names=names)
    if processes is None and scheduler is None:
        raise ParameterError(f"give {names[0]} or {names[1]}", name=names[0], value=None,
                             valid="an integer >= 1")
    with contextlib.ExitStack() as stack:
        if scheduler is not None:
            try:
                client = stack.enter_context(Client(scheduler, timeout="20s"))
            except (ValueError, OSError, TimeoutError) as exc:  # nobody there
                raise ParameterError(f"{names[1]} {scheduler}: cannot connect ({exc})",
                                     name=names[1], value=scheduler,
                                     valid="the address of a running Dask scheduler"
                                     ) from None
        else:
            cluster = stack.enter_context(LocalCluster(
                n_workers=processes, threads_per_worker=1, dashboard_address=None))
            client = stack.enter_context(Client(cluster))
        # pure=False: a task's key is not a hash of its arguments (Dask would tokenize
        # every Sample of every chunk in this process: 3.6 s of 10,000 samples)
        yield client.get_executor(pure=False)
