"""``morphowound reference``, ``params``, ``heal`` and ``plot``: one run and its outputs."""

from __future__ import annotations

import contextlib
import dataclasses
import json
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import click

from ..errors import ParameterError
from ..options import SolverOptions
from ..parameters import Parameters, available_parameter_sets
from ..result import Status
from .app import command_line, main
from .options import (
    IMAGE_FORMATS,
    check_output,
    guard,
    params_of,
    params_option,
    parse_times,
    plausible,
    protocol_of,
    protocol_path,
    save_figure,
    set_option,
    solver_options,
    solver_options_of,
    strict_option,
    write_all,
)


@main.command()
@params_option
@set_option
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@strict_option
@guard
def reference(params_file: str | None, sets: Sequence[str], as_json: bool,
              strict: bool) -> None:
    """Stress-free reference state and residual tension from the recoil (Secs 2.3-2.5).

    Prints A0, B0, L0 [mm], lambda_1, lambda_2 [-], a_R, b_R [mm] and T_res [MPa].
    """
    from ..reference_state import solve_reference_state

    p = params_of(params_file, sets)
    plausible(p, strict)
    rs = solve_reference_state(p)
    if as_json:
        click.echo(json.dumps(rs.as_dict()))
    else:
        click.echo(rs.table())


@main.command()
@click.argument("name", required=False)
@set_option
@click.option("--toml", "as_toml", is_flag=True,
              help="Print the set as a parameter file (TOML) that --params reads.")
@click.option("--out", type=click.Path(dir_okay=False), default=None, metavar="FILE.toml",
              help="Write the set as a parameter file that --params reads (docs/heal.md).")
@guard
def params(name: str | None, sets: Sequence[str], as_toml: bool, out: str | None) -> None:
    """List the shipped parameter sets, or show one (NAME: a set's name or a TOML file;
    default with --set, --toml or --out: bowden2016), with --set overrides applied.

    --toml prints it as a parameter file, --out FILE.toml writes one; either reads back
    with --params FILE.toml to the same values and options.
    """
    from ..parameters import DEFAULT_SET, parameters_toml, save_parameters

    if name is None and not (sets or as_toml or out):
        for s in available_parameter_sets():
            click.echo(s)
        return
    if as_toml and out:
        raise ParameterError("--toml prints the file and --out writes it; give one",
                             name="--toml", value=True, valid="--toml or --out, not both")
    check_output(out, "--out", ("toml",))
    p = params_of(name or DEFAULT_SET, sets)
    if as_toml:
        click.echo(parameters_toml(p), nl=False)
    elif out:
        save_parameters(p, out)
        click.echo(f"wrote {out}")
    else:
        click.echo(p.table())


@main.command()
@params_option
@set_option
@click.option("--until", type=float, default=25.0, show_default=True,
              help="End time [day]; may lie far past --halt-at (e.g. 400).")
@click.option("--times", default=None, metavar="T1,T2,...",
              help="Output times [day] (default: every 0.25 day; 401 outputs past 100 days).")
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
@click.option("--stability", "with_stability", is_flag=True,
              help="Also analyse the run's stability to edge wrinkles, modes 2-120 "
                   "(morphowound stability; docs/stability.md).")
@strict_option
@solver_options
@guard
def heal(params_file: str | None, sets: Sequence[str], until: float, times: str | None,
         halt_at: float | None, loads: Sequence[str], cuts: Sequence[str], reheal: bool,
         changes: Sequence[str], protocol_file: str | None, out: str | None,
         plot: str | None, as_json: bool,
         with_stability: bool, strict: bool, rtol: float | None, nodes: int | None,
         resolution: str | None, time_limit: float) -> None:
    """Simulate healing: recoil, contraction and growth (Eqs 24-30), with the
    experiments of a protocol: load windows, rewounding cuts, a halt (Secs 3.5-3.6).

    Units: mm, MPa, day, N. Bad input (including a step at or after --until, or a cut
    outside the tissue) exits with status 2. A run that fails writes no output file and
    says how far it got (exit status 1). A parameter outside the physical range the paper
    supports is named, with its range and the likely unit slip, before the run (a
    warning; with --strict, refused with status 2).
    """
    from ..simulation import simulate

    check_output(out, "--out", ("nc",))
    check_output(plot, "--plot", IMAGE_FORMATS)
    p = params_of(params_file, sets)
    t_out = parse_times(times)
    protocol = protocol_of(protocol_file, loads, cuts, halt_at, reheal, changes)
    told = plausible(p, strict)
    options = solver_options_of(rtol, nodes, resolution, time_limit)
    kwargs: dict[str, Any] = {"options": options}
    startup = _load_kernels(p, options)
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
                              throw=False, warn=False, **kwargs)
    else:  # a callback all the same: the run returns to Python often, so Ctrl-C acts at once
        result = simulate(p, protocol, until=until, times=t_out, throw=False, warn=False,
                          progress=lambda t, end: None, **kwargs)
    result.stats["startup_s"] = startup
    result = dataclasses.replace(result, history=command_line())
    if result.status is Status.FAILED:
        reached = float(result.times[-1]) if result.times.size else 0.0
        click.echo(f"run failed: {result.message}; last output at t = {reached:g} day; "
                   "no output file written", err=True)
        sys.exit(1)
    jobs: list[tuple[str, Callable[[], object]]] = []
    if out:
        proto_path = str(protocol_path(out))
        jobs += [(out, lambda: result.to_netcdf(out)),
                 (proto_path, lambda: result.protocol.save(proto_path))]
    if plot:
        from ..figures.healing import plot_healing_curve

        jobs.append((plot, lambda: save_figure(plot_healing_curve(result.to_xarray()), plot)))
    if with_stability:
        from ..wrinkling import stability, stability_summary
        from .stability import stability_text

        st = stability(result)
    written = write_all(jobs)  # all the outputs or none
    if as_json:
        summary = result.summary()
        if with_stability:
            summary["stability"] = stability_summary(st)
        click.echo(json.dumps(summary, allow_nan=False))
    else:
        click.echo(result.table(until))
        if with_stability:
            click.echo(stability_text(st))
        for path in written:
            click.echo(f"wrote {path}")
    for text in result.warnings:
        if text not in told:
            click.echo(f"warning: {text}", err=True)
    if not result.success:
        click.echo(f"run ended early: {result.message}", err=True)
        sys.exit(1)


def _load_kernels(p: Parameters, options: SolverOptions) -> float:
    """Load the compiled kernels of this run's laws (from numba's cache, or compiling them
    the first time) with a run of a hundredth of a day, so that the run's own wall time
    (``stats["wall_time_s"]``) is the run alone; the seconds [s] it took (the start-up).

    Any problem of the parameters is left to the run itself, which reports it."""
    import warnings

    from ..errors import MorphowoundError
    from ..simulation import simulate

    started = time.perf_counter()
    short = options.replace(resolution="fixed", time_limit=None)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with contextlib.suppress(MorphowoundError):
            simulate(p, until=0.01, times=[0.0, 0.01], throw=False, options=short,
                     progress=lambda t, end: None, warn=False)
    return time.perf_counter() - started


@main.command()
@click.argument("path", type=click.Path(exists=True, dir_okay=False))
@click.option("--out", default=None, metavar="PREFIX",
              help="Output prefix (default: PATH without .nc); writes PREFIX_fig9.png, "
                   "PREFIX_fig10.png.")
@click.option("--times", default=None, metavar="T1,T2,...",
              help="Times [day] of the field profiles (default: days 2, 14 and 25 where the "
                   "run has them, else its first, middle and last output).")
@guard
def plot(path: str, out: str | None, times: str | None) -> None:
    """Draw Fig 9- and Fig 10-style figures from a saved result (NetCDF)."""
    from ..figures.healing import plot_fields, plot_healing_curve
    from ..result import read_result_dataset

    if out is not None and not out.strip():
        raise ParameterError("--out is empty; give a prefix (PREFIX_fig9.png is written)",
                             name="--out", value=out, valid="a prefix")
    prefix = out or str(Path(path).with_suffix(""))
    names = (f"{prefix}_fig9.png", f"{prefix}_fig10.png")
    for name in names:
        check_output(name, "--out", ("png",))
    ds = read_result_dataset(path)
    ts = parse_times(times) if times is not None else None
    if ts == []:
        raise ParameterError(f"--times {times!r} gives no time; give days like 2,14,25",
                             name="--times", value=times, valid="days like 2,14,25")
    figures = (plot_healing_curve(ds), plot_fields(ds, ts))  # both drawn before any file
    write_all([(names[0], lambda: save_figure(figures[0], names[0])),
                (names[1], lambda: save_figure(figures[1], names[1]))])
    click.echo(f"wrote {prefix}_fig9.png and {prefix}_fig10.png")
