"""``morphowound sweep`` and ``sensitivity``: many runs, here or on a Dask cluster."""

from __future__ import annotations

import json
import sys
from collections.abc import Sequence
from typing import Any

import click

from .._io import atomic_write
from ..options import SolverOptions
from ..sweeps import LazyExecutor, check_cluster, check_store, dask_executor
from .app import main
from .options import (
    CLUSTER_NAMES,
    IMAGE_FORMATS,
    check_output,
    cluster_options,
    guard,
    params_of,
    params_option,
    parse_times,
    plausible,
    protocol_of,
    renamed,
    renamed_value,
    save_figure,
    set_option,
    solver_options,
    solver_options_of,
    strict_option,
)


@main.command("sweep")
@click.argument("samples", type=click.Path(dir_okay=False))
@click.option("--store", type=click.Path(), default=None, metavar="PATH.zarr",
              help="Zarr store, written as chunks finish; the same command resumes an "
                   "interrupted sweep (required; formerly --out).")
@renamed("sweep", "--out", type=click.Path())
@params_option
@set_option
@click.option("--until", type=float, default=25.0, show_default=True, help="End time [day].")
@click.option("--times", default=None, metavar="T1,T2,...",
              help="Output times [day] (default: every 0.25 day; 401 outputs past 100 "
                   "days, as heal).")
@click.option("--protocol", "protocol_file", type=click.Path(dir_okay=False), default=None,
              metavar="FILE.toml", help="The experiments of every run (docs/protocols.md).")
@click.option("--outputs", default=None, metavar="NAME,...",
              help="Series to record (default: wound_radius, outer_radius, axial_stretch, "
                   "thickness, tissue_volume, net_volume_change).")
@cluster_options
@click.option("--chunk-size", type=int, default=None, help="Samples per task.")
@click.option("--export", type=click.Path(dir_okay=False), default=None, metavar="FILE.nc",
              help="Also write the finished sweep to a NetCDF file.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@strict_option
@solver_options
@guard
def sweep_command(samples: str, store: str | None, deprecated_out: str | None,
                  params_file: str | None, sets: Sequence[str],
                  until: float, times: str | None, protocol_file: str | None,
                  outputs: str | None, workers: int | None, scheduler: str | None,
                  chunk_size: int | None, export: str | None, as_json: bool, strict: bool,
                  rtol: float | None, nodes: int | None, resolution: str | None,
                  time_limit: float) -> None:
    """Run every sample of SAMPLES (a CSV of parameter values, one row per sample, or a
    TOML design: method, number, seed, ranges) and store the series per sample and time.

    Exit status 0 when the sweep completed, whatever single samples did (their status
    and message are in the store); 2 for bad input.
    """
    import contextlib
    import time as _time

    from ..batch import SERIES
    from ..designs import read_design
    from ..sweeps import sweep

    out = renamed_value("sweep", "--out", deprecated_out, store)
    if out is None:
        raise click.UsageError("Missing option '--store' (the Zarr store of the sweep).")
    check_output(export, "--export", ("nc",))
    check_store(out, "--store")
    start = _time.perf_counter()
    check_cluster(workers, scheduler, names=CLUSTER_NAMES)
    design = read_design(samples)
    base = params_of(params_file, sets)
    plausible(base, strict)  # (of the base set: a sample's own values are its run's)
    protocol = protocol_of(protocol_file, (), (), None, False) if protocol_file else None
    names = tuple(x.strip() for x in outputs.split(",") if x.strip()) if outputs else SERIES
    kwargs: dict[str, Any] = dict(base=base, until=until, times=parse_times(times),
                                  outputs=names, store=out, chunk_size=chunk_size,
                                  options=solver_options_of(rtol, nodes, resolution,
                                                            time_limit))
    with contextlib.ExitStack() as stack:
        if workers is not None or scheduler is not None:
            # started at the first run: a sweep refused before it (a store of another
            # sweep, ...) or with nothing left to run starts no cluster
            kwargs["executor"] = stack.enter_context(LazyExecutor(
                lambda: dask_executor(workers, scheduler, names=CLUSTER_NAMES)))
        show_bar = sys.stderr.isatty() and not as_json
        if show_bar:
            bar: Any = stack.enter_context(click.progressbar(length=len(design), label="sweep",
                                                             file=sys.stderr))
            state = {"done": 0}

            def progress(done: int, total: int) -> None:
                bar.update(done - state["done"])
                state["done"] = done

            kwargs["progress"] = progress
        ds = sweep(design, protocol, **kwargs)
    if export:
        atomic_write(export, lambda tmp: ds.drop_vars("done").to_netcdf(tmp, engine="h5netcdf"))
    status = [str(s) for s in ds.status.values]
    summary = {"samples": len(status), "computed": int(ds.attrs["samples_computed"]),
               "reused": int(ds.attrs["samples_reused"]),
               "failed": sum(s in ("failed", "invalid") for s in status),
               "closed": status.count("closed"), "invalid": status.count("invalid"),
               "seconds": _time.perf_counter() - start, "out": out}
    if as_json:
        click.echo(json.dumps(summary))
    else:
        click.echo(f"{summary['samples']} samples: {summary['computed']} computed, "
                   f"{summary['reused']} reused from {out}; {summary['failed']} failed or "
                   f"invalid, {summary['closed']} closed; {summary['seconds']:.1f} s")
        if export:
            click.echo(f"wrote {export}")


@main.command("sensitivity")
@click.argument("spec", type=click.Path(dir_okay=False))
@click.option("--method", type=click.Choice(["sobol", "morris"]), default=None,
              help="Sobol' indices (Saltelli sampling) or Morris screening (default: the "
                   "spec's method, else sobol).")
@click.option("--out", type=click.Path(dir_okay=False), default=None, metavar="PATH.nc",
              help="Write the indices, the samples and every run's output to NetCDF.")
@click.option("--plot", type=click.Path(dir_okay=False), default=None, metavar="PATH.png",
              help="Draw the index bars (last output time) and the indices against time.")
@click.option("--store", type=click.Path(), default=None, metavar="PATH.zarr",
              help="Zarr store of the runs, written as they finish; the same command "
                   "resumes an interrupted analysis.")
@params_option
@set_option
@cluster_options
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@strict_option
@solver_options
@guard
def sensitivity_command(spec: str, method: str | None, out: str | None, plot: str | None,
                        store: str | None, params_file: str | None, sets: Sequence[str],
                        workers: int | None, scheduler: str | None, as_json: bool,
                        strict: bool, rtol: float | None, nodes: int | None, resolution: str | None,
                        time_limit: float) -> None:
    """Global sensitivity of a(t) (or other outputs) over parameter ranges: Sobol'
    indices S1, ST, S2 or Morris mu*, sigma, through SALib (docs/sensitivity.md).

    SPEC is a TOML file: method, n, seed, [ranges] (a table name = [low, high], or
    ranges = [names] for their physical ranges), outputs, times, until, [set], ...
    Exit status 2 for bad input; 1 when failed runs left some indices uncomputed (the
    files are written, the reasons printed).
    """
    import contextlib

    from ..inference.sensitivity import load_spec, report, sensitivity, summary

    check_cluster(workers, scheduler, names=CLUSTER_NAMES)
    check_output(out, "--out", ("nc",))
    check_output(plot, "--plot", IMAGE_FORMATS)
    kwargs = load_spec(spec)
    if method is not None:
        kwargs["method"] = method
    if params_file is not None or sets:
        kwargs["base"] = params_of(params_file, sets, default=kwargs.get("base"))
    if kwargs.get("base") is not None:
        plausible(kwargs["base"], strict)  # (of the base set: the samples' are their runs')
    if store is not None:
        kwargs["store"] = store
    # the spec's own solver options, then the flags given (one SolverOptions for every run;
    # the spec's "method" is the analysis's, Sobol' or Morris, not the integrator's)
    spec_options = SolverOptions(**{k: kwargs.pop(k) for k in SolverOptions.names()
                                    if k in kwargs and k != "method"})
    kwargs["options"] = solver_options_of(rtol, nodes, resolution, time_limit, spec_options)
    with contextlib.ExitStack() as stack:
        if workers is not None or scheduler is not None:
            # started at the first run: a sweep refused before it (a store of another
            # sweep, ...) or with nothing left to run starts no cluster
            kwargs["executor"] = stack.enter_context(LazyExecutor(
                lambda: dask_executor(workers, scheduler, names=CLUSTER_NAMES)))
        if sys.stderr.isatty() and not as_json:
            bar: Any = stack.enter_context(click.progressbar(length=1, label="sensitivity",
                                                             file=sys.stderr))
            state = {"done": 0}

            def progress(done: int, total: int) -> None:
                bar.length = total
                bar.update(done - state["done"])
                state["done"] = done

            kwargs["progress"] = progress
        ds = sensitivity(**kwargs)
    written: list[str] = []
    if out:
        atomic_write(out, lambda tmp: ds.to_netcdf(tmp, engine="h5netcdf"))
        written.append(out)
    if plot:
        from ..figures.sensitivity import plot_sensitivity

        save_figure(plot_sensitivity(ds), plot)
        written.append(plot)
    if as_json:
        click.echo(json.dumps(dict(summary(ds), out=out, plot=plot), allow_nan=False))
    else:
        click.echo(report(ds))
        for path in written:
            click.echo(f"wrote {path}")
    if ds.attrs["not_computed"]:
        click.echo(f"{ds.attrs['not_computed']} of the outputs (at their times) have no "
                   f"indices: {ds.attrs['failed']} runs failed or were invalid, "
                   f"{ds.attrs['closed']} closed (reasons above and in the variables status, "
                   "message, note); "
                   "narrow the ranges, or set on_failure = \"drop\"", err=True)
        sys.exit(1)
