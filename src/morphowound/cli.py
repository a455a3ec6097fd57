"""Command-line interface: ``morphowound COMMAND --help``.

A thin layer over the library: it parses options, calls one library
function, and prints or writes the result. Bad input exits with status 2 and
a one-line message; a solver failure exits with status 1.
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from ._io import all_or_none, atomic_write, check_output_folder
from ._version import __version__
from .errors import MorphowoundError, ParameterError, SolverError
from .parameters import Parameters, available_parameter_sets, load_parameters, parse_assignment
from .result import Status
from .simulation import DEFAULT_TIME_LIMIT

if TYPE_CHECKING:
    from .protocols import Protocol

__all__ = ["main"]


def _overrides(sets: Sequence[str]) -> dict[str, Any]:
    """--set NAME=VALUE pairs; a parameter set twice (by any of its names) is refused."""
    from .parameters import resolve_name

    out: dict[str, Any] = {}
    seen: dict[str, str] = {}
    for text in sets:
        key, value = parse_assignment(text)
        field = resolve_name(key)
        if field in seen:
            raise ParameterError(f"--set gives {field} twice ({seen[field]} and {text}); give "
                                 "it once")
        seen[field] = text
        out[key] = value
    return out


def _params(params_file: str | None, sets: Sequence[str]) -> Parameters:
    if params_file is not None and not params_file.strip():
        raise ParameterError("--params is empty; give a shipped set's name or a TOML file")
    base = load_parameters(params_file) if params_file else load_parameters()
    return base.with_values(**_overrides(sets))


def _guard(fn: Callable[..., None]) -> Callable[..., None]:
    """Turn library errors into clean messages and exit codes (no tracebacks)."""
    import functools

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> None:
        import numpy as np

        try:
            # floating-point warnings of extreme inputs are noise here: every result is
            # checked (non-finite states end a run as failed, with a message)
            with np.errstate(all="ignore"):
                fn(*args, **kwargs)
        except KeyboardInterrupt:
            click.echo("interrupted: nothing half-written was left (outputs are written "
                       "atomically)", err=True)
            sys.exit(130)
        except SystemError as exc:  # Ctrl-C that arrived inside compiled code
            if isinstance(exc.__context__ or exc.__cause__, KeyboardInterrupt):
                click.echo("interrupted: nothing half-written was left", err=True)
                sys.exit(130)
            raise
        except (MorphowoundError, OSError) as exc:
            bad_input = isinstance(exc, (ParameterError, OSError))  # I/O errors: exit 2 too
            prefix = "solver error" if isinstance(exc, SolverError) else "error"
            click.echo(f"{prefix}: {exc}", err=True)
            sys.exit(2 if bad_input else 1)

    return wrapper


params_option = click.option(
    "--params", "params_file", metavar="FILE|NAME", default=None,
    help=f"Parameter set: a TOML file or a shipped set ({', '.join(available_parameter_sets())}).",
)
time_limit_option = click.option(
    "--time-limit", type=float, default=DEFAULT_TIME_LIMIT, show_default=True,
    metavar="SECONDS", help="Wall-clock limit of a run [s]: a longer run ends as failed and "
                            "says how far it got (inf: no limit).")


def _time_limit(seconds: float) -> float | None:
    return None if seconds == math.inf else seconds


set_option = click.option(
    "--set", "sets", multiple=True, metavar="NAME=VALUE",
    help="Override a parameter or option by paper symbol or name, e.g. --set mu=0.3 "
         "--set shear_modulus=0.3 --set axial=free. Repeatable.",
)


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="morphowound")
def main() -> None:
    """Morphoelastic model of dermal wound closure (Bowden et al. 2016).

    Units: mm, MPa, day, N.
    """


@main.command()
@params_option
@set_option
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@_guard
def reference(params_file: str | None, sets: Sequence[str], as_json: bool) -> None:
    """Stress-free reference state and residual tension from the recoil (Secs 2.3-2.5).

    Prints A0, B0, L0 [mm], lambda_1, lambda_2 [-], a_R, b_R [mm] and T_res [MPa].
    """
    from .reference_state import solve_reference_state

    rs = solve_reference_state(_params(params_file, sets))
    if as_json:
        click.echo(json.dumps(rs.as_dict()))
    else:
        click.echo(rs.table())


@main.command()
@click.argument("name", required=False)
@_guard
def params(name: str | None) -> None:
    """List the shipped parameter sets, or show one (NAME or a TOML file)."""
    if name is None:
        for s in available_parameter_sets():
            click.echo(s)
        return
    click.echo(load_parameters(name).table())


def _parse_times(text: str | None) -> list[float] | None:
    if text is None:
        return None
    try:
        return [float(t) for t in text.split(",") if t.strip()]
    except ValueError:
        raise ParameterError(f"--times expects comma-separated days, got {text!r}") from None


def _protocol(protocol_file: str | None, loads: Sequence[str], cuts: Sequence[str],
              halt_at: float | None, reheal: bool, changes: Sequence[str] = ()) -> Protocol:
    """The protocol of a file (if any) with the steps of the CLI options appended."""
    from .protocols import Protocol, protocol_from_options

    base = None
    if protocol_file is not None:
        try:
            base = Protocol.load(protocol_file)
        except ParameterError as exc:
            if str(exc).startswith("protocol file"):
                raise
            raise ParameterError(f"protocol file {protocol_file}: {exc}") from None
        except OSError as exc:
            raise ParameterError(
                f"--protocol {protocol_file}: cannot read it ({exc.strerror or exc})") from None
        except (TypeError, ValueError, AttributeError) as exc:  # e.g. step = 3, not a table
            raise ParameterError(
                f"protocol file {protocol_file}: not a protocol ({exc}); expected [[step]] "
                "tables, see docs/protocols.md") from None
    return protocol_from_options(loads=loads, cuts=cuts, halt_at=halt_at,
                                 reheal=True if reheal else None, base=base, changes=changes)


IMAGE_FORMATS = ("png", "pdf", "svg")


def _check_output(path: str | None, option: str, suffixes: Sequence[str]) -> None:
    """Refuse an output path before any work: empty, unsupported suffix, missing or
    unwritable folder (so that a refused or failed command writes nothing)."""
    import os

    if path is None:
        return
    if not path.strip():
        raise ParameterError(f"{option} is empty; give a file name")
    if path.endswith(("/", "\\")):
        raise ParameterError(f"{option} {path} ends with a separator; give a file name")
    target = Path(path)
    if target.suffix.lower().lstrip(".") not in suffixes:
        raise ParameterError(f"{option} {path}: the file must end in "
                             f"{', '.join('.' + s for s in suffixes)}")
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise ParameterError(f"{option} {path}: the folder {folder} does not exist")
    if not os.access(folder, os.W_OK):
        raise ParameterError(f"{option} {path}: the folder {folder} is not writable")
    if target.is_dir():
        raise ParameterError(f"{option} {path} is a folder; give a file name")


def _dask_executor(stack: Any, workers: int | None, scheduler: str | None) -> Any:
    """A Dask executor: a local cluster of ``workers`` processes, or the running scheduler
    at ``scheduler``; closed with ``stack``."""
    from distributed import Client, LocalCluster

    if workers is not None and scheduler is not None:
        raise ParameterError("give --workers (a local cluster) or --scheduler (a running one), "
                             "not both")
    if scheduler is not None:
        try:
            client = stack.enter_context(Client(scheduler, timeout="20s"))
        except (ValueError, OSError, TimeoutError) as exc:  # a bad address, or none there
            raise ParameterError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
    else:
        if workers is None or workers < 1:
            raise ParameterError(f"--workers = {workers} must be >= 1")
        cluster = stack.enter_context(LocalCluster(n_workers=workers, threads_per_worker=1,
                                                   dashboard_address=None))
        client = stack.enter_context(Client(cluster))
    return client.get_executor()


def _protocol_path(out: str) -> Path:
    """``run.nc`` -> ``run.protocol.toml`` (the resolved protocol beside the NetCDF file)."""
    return Path(out).with_suffix(".protocol.toml")


@main.command()
@params_option
@set_option
@click.option("--until", type=float, default=25.0, show_default=True,
              help="End time [day]; may lie far past --halt-at (e.g. 400).")
@click.option("--times", default=None, metavar="T1,T2,...",
              help="Output times [day] (default: every 0.25 day).")
@click.option("--halt-at", "halt_at", type=float, default=None, metavar="T",
              help="Halt the wound edge, outer edge and lambda from day T and let the tissue "
                   "remodel (Eq 31, Sec 3.5); the mode comes from --set remodel=paper|"
                   "equilibrium, steady state from --set steady_state_threshold [day-1].")
@click.option("--load", "loads", multiple=True, metavar="N@T1:T2",
              help="Prescribe the axial load N_z = N [N] on days [T1, T2) (pressure therapy, "
                   "Sec 3.6.2; +10 negative pressure, -10 a bandage). Repeatable.")
@click.option("--cut", "cuts", multiple=True, metavar="R@T",
              help="Rewound: at day T cut away the tissue of current radius below R [mm]; the "
                   "new edge is traction free (Sec 3.6.1). Repeatable.")
@click.option("--reheal", is_flag=True,
              help="After a --cut, contraction restarts as f a H(t - T) (default: the option "
                   "rewound, remove = contraction stays off).")
@click.option("--change", "changes", multiple=True, metavar="NAME=VALUE@T",
              help="From day T on, parameter NAME (k, m, n, f, mu, eta, c2) takes VALUE; the "
                   "reference state and T_res stay those of the start (Fig 14: e.g. "
                   "--halt-at 25 --change mu=0.22@25). Repeatable.")
@click.option("--protocol", "protocol_file", type=click.Path(dir_okay=False), default=None,
              metavar="FILE.toml",
              help="Steps from a protocol file (docs/protocols.md); --load, --cut and "
                   "--halt-at, --change steps are appended to it.")
@click.option("--out", type=click.Path(dir_okay=False), default=None,
              help="Write the result to this NetCDF file, and the protocol that ran beside it "
                   "(run.nc -> run.protocol.toml).")
@click.option("--plot", type=click.Path(dir_okay=False), default=None,
              help="Draw the healing curve (Fig 9) to this PNG file.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object instead of a table.")
@click.option("--rtol", type=float, default=None,
              help="Relative tolerance of the integrator (default 1e-6; atol = rtol/100).")
@click.option("--nodes", type=int, default=None,
              help="Chebyshev nodes in R0 (the starting grid when the resolution is adaptive).")
@click.option("--resolution", type=click.Choice(["adaptive", "fixed"]), default="adaptive",
              show_default=True, help="Refine the grid until the solution is resolved, or not.")
@time_limit_option
@_guard
def heal(params_file: str | None, sets: Sequence[str], until: float, times: str | None,
         halt_at: float | None, loads: Sequence[str], cuts: Sequence[str], reheal: bool,
         changes: Sequence[str], protocol_file: str | None, out: str | None,
         plot: str | None, as_json: bool,
         rtol: float | None, nodes: int | None, resolution: str, time_limit: float) -> None:
    """Simulate healing: recoil, contraction and growth (Eqs 24-30), with the
    experiments of a protocol: load windows, rewounding cuts, a halt (Secs 3.5-3.6).

    Units: mm, MPa, day, N. Bad input (including a step at or after --until, or a cut
    outside the tissue) exits with status 2. A run that fails writes no output file and
    says how far it got (exit status 1).
    """
    from .simulation import simulate

    _check_output(out, "--out", ("nc",))
    _check_output(plot, "--plot", IMAGE_FORMATS)
    p = _params(params_file, sets)
    t_out = _parse_times(times)
    protocol = _protocol(protocol_file, loads, cuts, halt_at, reheal, changes)
    kwargs: dict[str, Any] = {"resolution": resolution, "time_limit": _time_limit(time_limit)}
    if rtol is not None:
        kwargs.update(rtol=rtol, atol=rtol * 1e-2)
    if nodes is not None:
        kwargs["nodes"] = nodes
    show_bar = sys.stderr.isatty() and not as_json
    if show_bar:
        with click.progressbar(length=1000, label="healing", file=sys.stderr) as bar:
            state = {"done": 0}

            def progress(t: float, end: float) -> None:
                new = int(1000 * t / end)
                if new > state["done"]:  # a re-run on a finer grid does not move the bar back
                    bar.update(new - state["done"])
                    state["done"] = new

            result = simulate(p, protocol, until=until, times=t_out, progress=progress,
                              throw=False, **kwargs)
    else:  # a callback all the same: the run returns to Python often, so Ctrl-C acts at once
        result = simulate(p, protocol, until=until, times=t_out, throw=False,
                          progress=lambda t, end: None, **kwargs)
    if result.status is Status.FAILED:
        reached = float(result.times[-1]) if result.times.size else 0.0
        click.echo(f"run failed: {result.message}; last output at t = {reached:g} day; "
                   "no output file written", err=True)
        sys.exit(1)
    jobs: list[tuple[str, Callable[[], object]]] = []
    if out:
        proto_path = str(_protocol_path(out))
        jobs += [(out, lambda: result.to_netcdf(out)),
                 (proto_path, lambda: result.protocol.save(proto_path))]
    if plot:
        from .figures.healing import plot_healing_curve

        jobs.append((plot, lambda: _save(plot_healing_curve(result.to_xarray()), plot)))
    written = _write_all(jobs)  # all the outputs or none
    if as_json:
        click.echo(json.dumps(_summary_json(result), allow_nan=False))
    else:
        click.echo(_summary_table(result, until))
        for path in written:
            click.echo(f"wrote {path}")
    for text in result.warnings:
        click.echo(f"warning: {text}", err=True)
    if not result.success:
        click.echo(f"run ended early: {result.message}", err=True)
        sys.exit(1)


def _write_all(jobs: Sequence[tuple[str, Callable[[], object]]]) -> list[str]:
    """Write the outputs of a command in order, all or none: each job writes its path
    (atomically); if one fails, the ones written before it are removed."""
    with all_or_none() as written:
        for path, write in jobs:
            write()
            written.append(Path(path))
    return [str(p) for p in written]


def _save(fig: Any, path: str) -> None:
    atomic_write(path, lambda tmp: fig.savefig(tmp, format=Path(path).suffix[1:] or "png",
                                               dpi=200))


def _num(v: Any) -> float | None:
    """A float, or None (JSON null) for NaN and infinities, which JSON cannot hold."""
    x = float(v)
    return x if math.isfinite(x) else None


def _summary_json(result: Any) -> dict[str, Any]:
    """The run as plain JSON values (from the Result itself: no xarray import needed)."""
    def col(name: str) -> list[float | None]:
        values = result.times if name == "time" else result.series[name]
        return [_num(v) for v in values]

    def edge(name: str) -> list[float | None]:
        return [_num(v) for v in result.fields[name][:, 0]]  # node 0 is the wound edge

    return {
        "times": col("time"),
        "wound_radius": col("wound_radius"),
        "outer_radius": col("outer_radius"),
        "axial_stretch": col("axial_stretch"),
        "thickness": col("thickness"),
        "tissue_volume": col("tissue_volume"),
        "net_volume_change": col("net_volume_change"),
        "contraction_stress": col("contraction_stress"),
        "inner_traction": col("inner_traction"),
        "outer_traction": col("outer_traction"),
        "axial_load": col("axial_load"),
        "edge_T_rr": edge("T_rr"),
        "edge_T_tt": edge("T_tt"),
        "edge_T_zz": edge("T_zz"),
        "T_res": _num(result.reference.T_res),
        "steady_state_time": _num(result.steady_state_time),
        "end_time": _num(result.end_time),
        "protocol": result.protocol.as_dict(),
        "status": result.status.value,
        "message": result.message,
        "warnings": list(result.warnings),
    }


def _summary_table(result: Any, until: float | None = None) -> str:
    a = result.series["wound_radius"]
    t = result.times
    lines = [f"residual tension T_res = {result.reference.T_res:.6g} MPa", "",
             f"{'time [day]':>10} {'a [mm]':>10} {'closed [%]':>11} {'dV [mm3]':>10} "
             f"{'l [mm]':>9}"]
    a0 = result.reference.A  # the wound as cut [mm]
    marks = {0.0, 1.0, 2.0, 5.0, 10.0, 14.0, 20.0, float(t[-1]) if t.size else 0.0}
    for step in result.protocol.steps:  # the output times at the switches, too
        marks |= set(step.times())
    shown: set[int] = set()
    for m in sorted(marks):
        if not t.size or m < t[0] or m > t[-1]:
            continue
        i = int(abs(t - m).argmin())
        if i in shown:
            continue
        shown.add(i)
        closed = 100.0 * (1.0 - (a[i] / a0) ** 2)
        lines.append(f"{t[i]:>10.3g} {a[i]:>10.5f} {closed:>11.2f} "
                     f"{result.series['net_volume_change'][i]:>10.4f} "
                     f"{result.series['thickness'][i]:>9.5f}")
    lines.append("")
    lines.append("closed [%]: wound area closed relative to the cut (1 - (a/A)^2)")
    steps = result.protocol.steps
    if steps:
        lines.append("protocol: " + "; ".join(_describe_step(s) for s in steps))
    halts = [s for s in steps if s.type == "halt"]
    if halts:
        end = float(until) if until is not None and result.success else (
            float(t[-1]) if t.size else 0.0)
        tss = float(result.steady_state_time)
        threshold = result.params.steady_state_threshold
        if math.isfinite(tss):
            lines.append(f"steady state at t = {tss:.6g} day (every |d gamma/dt| < "
                         f"{threshold:g} day-1; remodelling from day {halts[0].time:g})")
        else:
            lines.append(f"steady state not reached by day {end:g} (threshold {threshold:g} "
                         f"day-1; remodelling from day {halts[0].time:g})")
    stats = result.stats
    lines.append(f"status: {result.status.value} ({result.message}); "
                 f"{int(stats.get('nfev', 0))} evaluations in {stats.get('wall_time_s', 0):.3f} s")
    return "\n".join(lines)


def _describe_step(step: Any) -> str:
    if step.type == "halt":
        return f"halt at day {step.time:g} ({step.mode or 'option remodel'})"
    if step.type == "cut":
        after = {True: "reheal", False: "no contraction", None: "option rewound"}[step.reheal]
        return f"cut to r = {step.radius:g} mm at day {step.time:g} ({after})"
    if step.type == "change":
        values = ", ".join(f"{k} = {v:g}" for k, v in step.values.items())
        return f"from day {step.time:g}: {values}"
    window = f"[{step.start:g}, {step.end:g}) day"
    if step.kind == "load":
        return f"N_z = {step.value:g} N on {window}"
    return f"axial {step.kind} on {window}"


@main.command()
@click.argument("path", type=click.Path(exists=True, dir_okay=False))
@click.option("--out", default=None, metavar="PREFIX",
              help="Output prefix (default: PATH without .nc); writes PREFIX_fig9.png, "
                   "PREFIX_fig10.png.")
@click.option("--times", default=None, metavar="T1,T2,...",
              help="Times [day] of the field profiles (default: days 2, 14 and 25 where the "
                   "run has them, else its first, middle and last output).")
@_guard
def plot(path: str, out: str | None, times: str | None) -> None:
    """Draw Fig 9- and Fig 10-style figures from a saved result (NetCDF)."""
    from .figures.healing import plot_fields, plot_healing_curve
    from .result import read_result_dataset

    if out is not None and not out.strip():
        raise ParameterError("--out is empty; give a prefix (PREFIX_fig9.png is written)")
    prefix = out or str(Path(path).with_suffix(""))
    names = (f"{prefix}_fig9.png", f"{prefix}_fig10.png")
    for name in names:
        _check_output(name, "--out", ("png",))
    ds = read_result_dataset(path)
    ts = _parse_times(times) if times is not None else None
    if ts == []:
        raise ParameterError(f"--times {times!r} gives no time; give days like 2,14,25")
    figures = (plot_healing_curve(ds), plot_fields(ds, ts))  # both drawn before any file
    _write_all([(names[0], lambda: _save(figures[0], names[0])),
                (names[1], lambda: _save(figures[1], names[1]))])
    click.echo(f"wrote {prefix}_fig9.png and {prefix}_fig10.png")


@main.command()
@click.argument("number", type=int)
@click.option("--out", required=True, type=click.Path(dir_okay=False),
              help="Image file to write (.png, .pdf or .svg).")
@click.option("--data", type=click.Path(dir_okay=False), default=None,
              help="Also write the figure's data to this NetCDF file.")
@params_option
@set_option
@_guard
def figure(number: int, out: str, data: str | None, params_file: str | None,
           sets: Sequence[str]) -> None:
    """Reproduce figure NUMBER of the paper (3-16).

    Each figure starts from the paper's parameters for it (bowden2016_equal_rates for
    Figs 9-12, bowden2016 otherwise; Fig 16 heals load free); --set overrides them and
    --params replaces them.
    """
    from .figures.catalog import FIGURES, FORMATS, figure_data, paper_parameters

    _check_output(out, "--out", FORMATS)
    _check_output(data, "--data", ("nc",))
    if data is not None and Path(data).resolve() == Path(out).resolve():
        raise ParameterError(f"--data {data} is the --out image; give another file")
    if number not in FIGURES:
        raise ParameterError(f"figure {number} is not available; valid: "
                             f"{', '.join(map(str, FIGURES))}")
    p = None
    if params_file or sets:
        base = load_parameters(params_file) if params_file else paper_parameters(number)
        p = base.with_values(**_overrides(sets))
    ds = figure_data(number, p)
    fig = FIGURES[number].plot(ds)
    jobs: list[tuple[str, Callable[[], object]]] = [(out, lambda: _save(fig, out))]
    if data:
        jobs.append((data, lambda: atomic_write(
            data, lambda tmp: ds.to_netcdf(tmp, engine="h5netcdf"))))
    for path in _write_all(jobs):
        click.echo(f"wrote {path}")


@main.command()
@click.option("--out", required=True, type=click.Path(file_okay=False),
              help="Directory to write figNN.<format>, figNN.nc and index.md to.")
@click.option("--format", "fmt", type=click.Choice(["png", "pdf", "svg"]), default="png",
              show_default=True, help="Image format.")
@click.option("--only", default=None, metavar="N1,N2,...",
              help="Only these figures (default: 3-16).")
@click.option("--quick", is_flag=True,
              help="Low-resolution versions (fewer points and parameters): a smoke test.")
@click.option("--dpi", type=float, default=200.0, show_default=True,
              help="Resolution of PNG images [dots per inch].")
@_guard
def figures(out: str, fmt: str, only: str | None, quick: bool, dpi: float) -> None:
    """Regenerate the paper's Figs 3-16 with their data and an index (index.md).

    Each figure uses the paper's parameter set for it; `morphowound figure N` makes
    one alone. Takes about 10 s on two cores.
    """
    import time

    from .figures.catalog import FIGURES, make_all

    check_output_folder(out, "--out")
    numbers = None
    if only is not None:
        try:
            numbers = [int(x) for x in only.split(",") if x.strip()]
        except ValueError:
            numbers = []
        if not numbers:
            raise ParameterError(f"--only expects figure numbers like 9,10,11, got {only!r}")
    total = len(numbers) if numbers is not None else len(FIGURES)
    start = time.perf_counter()
    bar: Any
    with click.progressbar(length=total, label="figures", file=sys.stderr,
                           item_show_func=lambda n: f"Fig {n}" if n else "") as bar:
        paths = make_all(out, fmt=fmt, numbers=numbers, quick=quick, dpi=dpi,
                         progress=lambda done, _total, n: bar.update(1, n))
    click.echo(f"wrote {len(paths)} files to {out} in {time.perf_counter() - start:.1f} s "
               f"(index: {Path(out) / 'index.md'})")


@main.command("sweep")
@click.argument("samples", type=click.Path(dir_okay=False))
@click.option("--out", required=True, type=click.Path(), metavar="PATH.zarr",
              help="Zarr store, written as chunks finish; the same command resumes an "
                   "interrupted sweep.")
@params_option
@set_option
@click.option("--until", type=float, default=25.0, show_default=True, help="End time [day].")
@click.option("--times", default=None, metavar="T1,T2,...",
              help="Output times [day] (default: every day).")
@click.option("--protocol", "protocol_file", type=click.Path(dir_okay=False), default=None,
              metavar="FILE.toml", help="The experiments of every run (docs/protocols.md).")
@click.option("--outputs", default=None, metavar="NAME,...",
              help="Series to record (default: wound_radius, outer_radius, axial_stretch, "
                   "thickness, tissue_volume, net_volume_change).")
@click.option("--workers", type=int, default=None, metavar="N",
              help="Start a local Dask cluster of N worker processes (default: this process, "
                   "on every core).")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Join a running Dask scheduler, e.g. tcp://10.0.0.1:8786 (docs/sweeps.md).")
@click.option("--chunk-size", type=int, default=None, help="Samples per task.")
@click.option("--export", type=click.Path(dir_okay=False), default=None, metavar="FILE.nc",
              help="Also write the finished sweep to a NetCDF file.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@time_limit_option
@_guard
def sweep_command(samples: str, out: str, params_file: str | None, sets: Sequence[str],
                  until: float, times: str | None, protocol_file: str | None,
                  outputs: str | None, workers: int | None, scheduler: str | None,
                  chunk_size: int | None, export: str | None, as_json: bool,
                  time_limit: float) -> None:
    """Run every sample of SAMPLES (a CSV of parameter values, one row per sample, or a
    TOML design: method, number, seed, ranges) and store the series per sample and time.

    Exit status 0 when the sweep completed, whatever single samples did (their status
    and message are in the store); 2 for bad input.
    """
    import contextlib
    import time as _time

    from .batch import SERIES
    from .designs import read_design
    from .sweeps import sweep

    _check_output(export, "--export", ("nc",))
    _check_output(str(Path(out) / "x.zarr") if Path(out).is_dir() else out, "--out", ("zarr",))
    start = _time.perf_counter()
    if workers is not None and scheduler is not None:
        raise ParameterError("give --workers (a local cluster) or --scheduler (a running one), "
                             "not both")
    if workers is not None and workers < 1:
        raise ParameterError(f"--workers = {workers} must be >= 1")
    design = read_design(samples)
    base = _params(params_file, sets)
    protocol = _protocol(protocol_file, (), (), None, False) if protocol_file else None
    names = tuple(x.strip() for x in outputs.split(",") if x.strip()) if outputs else SERIES
    kwargs: dict[str, Any] = dict(base=base, until=until, times=_parse_times(times),
                                  outputs=names, store=out, chunk_size=chunk_size,
                                  time_limit=_time_limit(time_limit))
    with contextlib.ExitStack() as stack:
        if workers is not None or scheduler is not None:
            kwargs["executor"] = _dask_executor(stack, workers, scheduler)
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
@click.option("--workers", type=int, default=None, metavar="N",
              help="Start a local Dask cluster of N worker processes (default: this process, "
                   "on every core).")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Join a running Dask scheduler, e.g. tcp://10.0.0.1:8786.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@time_limit_option
@_guard
def sensitivity_command(spec: str, method: str | None, out: str | None, plot: str | None,
                        store: str | None, params_file: str | None, sets: Sequence[str],
                        workers: int | None, scheduler: str | None, as_json: bool,
                        time_limit: float) -> None:
    """Global sensitivity of a(t) (or other outputs) over parameter ranges: Sobol'
    indices S1, ST, S2 or Morris mu*, sigma, through SALib (docs/sensitivity.md).

    SPEC is a TOML file: method, n, seed, [ranges] (a table name = [low, high], or
    ranges = [names] for their physical ranges), outputs, times, until, [set], ...
    Exit status 2 for bad input; 1 when failed runs left some indices uncomputed (the
    files are written, the reasons printed).
    """
    import contextlib

    from .inference.sensitivity import load_spec, report, sensitivity, summary

    if workers is not None and scheduler is not None:
        raise ParameterError("give --workers (a local cluster) or --scheduler (a running one), "
                             "not both")
    if workers is not None and workers < 1:
        raise ParameterError(f"--workers = {workers} must be >= 1")
    _check_output(out, "--out", ("nc",))
    _check_output(plot, "--plot", IMAGE_FORMATS)
    kwargs = load_spec(spec)
    if method is not None:
        kwargs["method"] = method
    if params_file is not None or sets:
        base = load_parameters(params_file) if params_file else kwargs.get(
            "base", load_parameters())
        kwargs["base"] = base.with_values(**_overrides(sets))
    if store is not None:
        kwargs["store"] = store
    kwargs["time_limit"] = _time_limit(time_limit)
    with contextlib.ExitStack() as stack:
        if workers is not None or scheduler is not None:
            kwargs["executor"] = _dask_executor(stack, workers, scheduler)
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
        from .figures.sensitivity import plot_sensitivity

        _save(plot_sensitivity(ds), plot)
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


@main.command()
@click.argument("data", type=click.Path(dir_okay=False))
@click.argument("more_free", nargs=-1, metavar="")
@click.option("--free", "free", multiple=True, required=True, metavar="NAME [NAME ...]",
              help="The parameters to fit, e.g. --free k f (or --free k --free f, --free k,f).")
@params_option
@set_option
@click.option("--observable", type=click.Choice(["radius", "area"]), default=None,
              help="Fit the radius [mm] or the area [mm2] column (default: the one the file "
                   "has).")
@click.option("--sd", type=float, default=None,
              help="One sd for every row [unit of the observable]; overrides an sd column. "
                   "Without both the sd is estimated from the residuals.")
@click.option("--bounds", "bounds", multiple=True, metavar="NAME=LOW,HIGH",
              help="Search range of a free parameter (default: its physical range, an open "
                   "upper end capped at 10x the base value). Repeatable.")
@click.option("--protocol", "protocol_file", type=click.Path(dir_okay=False), default=None,
              metavar="FILE.toml", help="The experiments of every wound (docs/protocols.md).")
@click.option("--until", type=float, default=None,
              help="End of the runs [day] (default: the last data day).")
@click.option("--starts", type=int, default=4, show_default=True,
              help="Optimiser starts: the base values and Latin-hypercube points.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the starts.")
@click.option("--level", type=float, default=0.95, show_default=True,
              help="Confidence level of the profile-likelihood intervals.")
@click.option("--no-profile", "no_profile", is_flag=True,
              help="Estimates and covariance only (no profiles, no intervals).")
@click.option("--plot", type=click.Path(dir_okay=False), default=None, metavar="FILE.png",
              help="Draw the fit with its residuals to FILE, and the profiles to "
                   "FILE.profiles.png (same suffix).")
@click.option("--json", "as_json", is_flag=True,
              help='Print {"estimates", "intervals", "cost", "status", ...} as JSON.')
@_guard
def fit(data: str, more_free: Sequence[str], free: Sequence[str], params_file: str | None,
        sets: Sequence[str], observable: str | None, sd: float | None, bounds: Sequence[str],
        protocol_file: str | None, until: float | None, starts: int, seed: int, level: float,
        no_profile: bool, plot: str | None, as_json: bool) -> None:
    """Fit parameters to measured wound radii or areas (DATA.csv: day, radius [mm] or
    area [mm2], optional sd and wound columns), by weighted least squares from several
    starts, with profile-likelihood intervals (docs/calibration.md).

    An interval end that the profile does not reach within the bounds is open (null in
    the JSON): the parameter is not identifiable there. Exit status 0 for a fit (also
    with open ends), 1 when the fit failed, 2 for bad input (the data's line and column
    named).
    """
    from .inference.calibration import fit as fit_parameters
    from .inference.calibration import parse_bounds

    names = [n.strip() for text in (*free, *more_free) for n in text.split(",") if n.strip()]
    _check_output(plot, "--plot", IMAGE_FORMATS)
    protocol = _protocol(protocol_file, (), (), None, False) if protocol_file else None
    result = fit_parameters(data, names, base=_params(params_file, sets),
                            observable=observable, sd=sd, bounds=parse_bounds(bounds) or None,
                            protocol=protocol, until=until, starts=starts, seed=seed,
                            level=level, profile=not no_profile)
    written: list[str] = []
    if plot:
        from .figures.calibration import plot_fit, plot_profiles

        _save(plot_fit(result), plot)
        written.append(plot)
        if result.profiles:
            second = str(Path(plot).with_suffix(".profiles" + Path(plot).suffix))
            _save(plot_profiles(result), second)
            written.append(second)
    if as_json:
        click.echo(json.dumps(result.to_json(), allow_nan=False))
    else:
        click.echo(result.table())
        for path in written:
            click.echo(f"wrote {path}")
    if result.status == "failed":
        click.echo(f"fit failed: {result.message}", err=True)
        sys.exit(1)


@main.command("explore")
@click.option("--port", type=int, default=5006, show_default=True,
              help="Port of the app on 127.0.0.1 (0: any free port).")
@click.option("--no-browser", "no_browser", is_flag=True,
              help="Do not open a browser; print the address only.")
@_guard
def explore_command(port: int, no_browser: bool) -> None:
    """Explore parameters and experiments in the browser: a local app (Bokeh server) on
    http://127.0.0.1:PORT/ that needs no internet (docs/explorer.md). Ctrl-C stops it.

    Every control comes from the parameter metadata; the plots redraw on each change;
    pinned runs overlay; the run exports as NetCDF, PNG and the `morphowound heal`
    command and protocol TOML that reproduce it.
    """
    if not 0 <= port <= 65535:
        raise ParameterError(f"--port {port} must lie in 0-65535 (0: any free port)")
    try:
        from .explorer.app import serve
    except ModuleNotFoundError as exc:
        click.echo(f"error: morphowound explore needs the package {exc.name} "
                   "(pip install bokeh)", err=True)
        sys.exit(1)
    serve(port, show=not no_browser, echo=click.echo)


@main.command("report")
@click.argument("run", type=click.Path(exists=True, dir_okay=False), metavar="RUN.nc")
@click.option("--out", default=None, metavar="FILE.html",
              help="The HTML file to write (default: RUN with .html).")
@_guard
def report_command(run: str, out: str | None) -> None:
    """Write one self-contained HTML report of a saved run (morphowound heal --out RUN.nc):
    its interactive plots, parameters, protocol, solver statistics, provenance and
    citation. It loads nothing from anywhere: it reads offline and can be sent by e-mail.
    """
    if out is not None and not out.strip():
        raise ParameterError("--out is empty; give an .html file")
    out = out or str(Path(run).with_suffix(".html"))
    _check_output(out, "--out", ("html", "htm"))
    try:
        from .explorer.report import write_report
    except ModuleNotFoundError as exc:
        click.echo(f"error: morphowound report needs the package {exc.name} "
                   "(pip install bokeh)", err=True)
        sys.exit(1)
    write_report(run, out)
    click.echo(f"wrote {out}")


def _float_list(text: str | None, option: str, unit: str) -> list[float] | None:
    """``10,15,20`` -> [10.0, 15.0, 20.0] (None for None); a bad entry is refused."""
    if text is None:
        return None
    out = []
    for part in text.split(","):
        if not part.strip():
            continue
        try:
            out.append(float(part))
        except ValueError:
            raise ParameterError(f"{option} expects comma-separated numbers [{unit}], got "
                                 f"{part.strip()!r} in {text!r}") from None
    if not out:
        raise ParameterError(f"{option} is empty; give comma-separated numbers [{unit}]")
    return out


@main.command("design")
@click.argument("more_free", nargs=-1, metavar="")
@click.option("--free", "free", multiple=True, metavar="NAME [NAME ...]",
              help="The parameters to learn (default k f): --free k f, --free k,f.")
@params_option
@set_option
@click.option("--cut-days", "cut_days", default="10,15,20,25", show_default=True,
              metavar="T1,T2,...", help="Candidate rewounding days [day].")
@click.option("--cut-radii", "cut_radii", default="0.5,1,2", show_default=True,
              metavar="R1,R2,...", help="Candidate cut radii [mm].")
@click.option("--sd", type=float, default=0.01, show_default=True,
              help="sd of the healing radii [mm].")
@click.option("--cut-sd", "cut_sd", type=float, default=None,
              help="sd of the post-cut radii [mm] (default: --sd).")
@click.option("--healing-days", "healing_days", default=None, metavar="D1,D2,...",
              help="Days of the healing radii [day] (default 1,2,...,25).")
@click.option("--after", default="0.1,0.25,0.5,1,2,3,5", show_default=True,
              metavar="DT1,DT2,...", help="Post-cut samples: the radii at the cut day + "
                                          "these [day].")
@click.option("--until", type=float, default=30.0, show_default=True,
              help="Last observation day [day]; a cut must come before it.")
@click.option("--partner", "partner", multiple=True, metavar="NAME=VALUE",
              help="The ridge partner's value of a free parameter (the others are fitted "
                   "to the healing curve); default: the first free parameter 1.96 "
                   "healing-only standard errors lower. Repeatable.")
@click.option("--reheal", is_flag=True,
              help="After the cut contraction restarts (default: the option rewound).")
@click.option("--plot", type=click.Path(dir_okay=False), default=None, metavar="FILE.png",
              help="Draw the information and separation of each candidate and the best "
                   "cut's recoil.")
@click.option("--json", "as_json", is_flag=True,
              help='Print {"best": {...}, "candidates": [...], ...} as JSON.')
@_guard
def design_command(more_free: Sequence[str], free: Sequence[str], params_file: str | None,
                   sets: Sequence[str], cut_days: str, cut_radii: str, sd: float,
                   cut_sd: float | None, healing_days: str | None, after: str, until: float,
                   partner: Sequence[str], reheal: bool, plot: str | None,
                   as_json: bool) -> None:
    """Rate candidate rewounding cuts (day, radius) by what their recoil adds to healing
    data: the Fisher information of the free parameters (ln det gain over healing only,
    from finite-difference sensitivities) and the separation of the recoils of two
    parameter sets with the same healing curve; name the best (docs/identifiability.md).

    A candidate that cannot run (a cut outside the tissue, a day not before --until) is
    listed as infeasible. Exit status 0 with a best candidate, 2 for bad input or when
    no candidate is feasible.
    """
    from .inference.experiment_design import DEFAULT_HEALING_DAYS, design_experiment

    names = [n.strip() for text in (*free, *more_free) for n in text.split(",") if n.strip()]
    names = names or ["k", "f"]
    _check_output(plot, "--plot", IMAGE_FORMATS)
    fixed: dict[str, float] = {}
    for text in partner:
        key, eq, value = text.partition("=")
        try:
            fixed[key.strip()] = float(value)
        except ValueError:
            raise ParameterError(f"--partner expects NAME=VALUE, got {text!r}") from None
        if not eq or not key.strip():
            raise ParameterError(f"--partner expects NAME=VALUE, got {text!r}")
    result = design_experiment(
        names, base=_params(params_file, sets),
        cut_days=_float_list(cut_days, "--cut-days", "day") or [],
        cut_radii=_float_list(cut_radii, "--cut-radii", "mm") or [],
        sd=sd, cut_sd=cut_sd,
        healing_days=_float_list(healing_days, "--healing-days", "day") or DEFAULT_HEALING_DAYS,
        after=_float_list(after, "--after", "day") or [], until=until,
        partner=fixed or None, reheal=True if reheal else None)
    written: list[str] = []
    if plot and result.best is not None:
        from .figures.identifiability import plot_design

        _save(plot_design(result), plot)
        written.append(plot)
    if as_json:
        click.echo(json.dumps(dict(result.to_json(), plot=plot if written else None),
                              allow_nan=False))
    else:
        click.echo(result.table())
        for path in written:
            click.echo(f"wrote {path}")
    if result.best is None:
        reasons = "; ".join(f"{c.label}: {c.message}" for c in result.infeasible)
        click.echo(f"error: no feasible candidate ({reasons})", err=True)
        sys.exit(2)


@main.command("identifiability")
@click.option("--out", required=True, type=click.Path(file_okay=False), metavar="DIR",
              help="Folder to write data/ (the synthetic datasets, README, cut.toml), "
                   "results.json, results.md and the plots to.")
@click.option("--seed", type=int, default=2016, show_default=True, help="Noise seed.")
@click.option("--grid", type=int, default=25, show_default=True,
              help="Points per axis of the joint profiles (0: none).")
@click.option("--starts", type=int, default=4, show_default=True,
              help="Optimiser starts of each fit.")
@click.option("--quick", is_flag=True,
              help="A smoke test: grid 5, 2 starts (the numbers are not those of the docs).")
@click.option("--json", "as_json", is_flag=True, help="Print the numbers as JSON.")
@_guard
def identifiability_command(out: str, seed: int, grid: int, starts: int, quick: bool,
                            as_json: bool) -> None:
    """Reproduce the identifiability study of k and f on SYNTHETIC data: fits with
    profile likelihoods to healing data alone and with the radii after a rewounding cut
    (Fig 15's cut), joint profiles, and Fig 15's "same healing curve, different recoil"
    (docs/identifiability.md). Takes about a minute on two cores.
    """
    from .figures.identifiability import write_study
    from .inference.identifiability import identifiability_study

    check_output_folder(out, "--out")
    if quick:
        grid, starts = min(grid, 5), min(starts, 2)

    def progress(message: str) -> None:
        if not as_json:
            click.echo(message, err=True)

    study = identifiability_study(seed=seed, grid=grid, starts=starts, progress=progress)
    paths = write_study(study, out)
    if as_json:
        click.echo(json.dumps(study.to_json(), allow_nan=False))
    else:
        click.echo(study.table())
        click.echo(f"wrote {len(paths)} files to {out}")


if __name__ == "__main__":  # pragma: no cover
    main()
