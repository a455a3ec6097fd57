"""``morphowound planar``: heal a circle, an ellipse or a slash on the planar FE model."""

from __future__ import annotations

import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import click

from ..errors import ParameterError
from ..result import Status
from .app import main
from .options import (
    IMAGE_FORMATS,
    check_output,
    guard,
    params_of,
    params_option,
    parse_times,
    plausible,
    protocol_of,
    save_figure,
    set_option,
    strict_option,
    write_all,
)


@main.command()
@click.option("--wound", default="circle:4", show_default=True,
              metavar="circle:R|ellipse:A,B|slash:L,W",
              help="Wound shape in the intact skin [mm]: a circle of radius R, an ellipse of "
                   "semi-axes A (x) and B (y), a slash of length L (x) and width W with "
                   "rounded ends.")
@params_option
@set_option
@click.option("--mesh-size", "mesh_size", type=float, default=None, metavar="H",
              help="Element edge along the wound edge [mm] (default 0.5).")
@click.option("--until", type=float, default=25.0, show_default=True, help="End time [day].")
@click.option("--times", default=None, metavar="T1,T2,...",
              help="Output times [day] (default: 0, 0.5 and every day).")
@click.option("--load", "loads", multiple=True, metavar="N@T1:T2",
              help="Axial load window: N_z = N [N] on days [T1, T2). Repeatable.")
@click.option("--protocol", "protocol_file", type=click.Path(dir_okay=False), default=None,
              metavar="FILE.toml", help="Load windows from a protocol file (other steps are "
                                        "refused by the planar model).")
@click.option("--full", is_flag=True,
              help="Solve on the whole disc instead of one quadrant with symmetry conditions.")
@click.option("--wedge", type=int, default=None, metavar="N",
              help="A circle only: solve on the wedge of 1/N of the disc (N >= 8) with symmetry "
                   "conditions on both edges, which keeps the wound circular (docs/planar.md).")
@click.option("--tol", type=float, default=None,
              help="Local error tolerance of the time steps at the wound edge [mm] "
                   "(default 1e-4).")
@click.option("--closure", type=click.Choice(["join", "stop"]), default="join",
              show_default=True,
              help="Where the sides of the wound meet on a mirror axis: join there (the joined "
                   "line grows; status closed once the whole edge lies on the axis), or stop "
                   "the run when they first touch (docs/planar.md, the closure rule).")
@click.option("--tip-size", "tip_size", type=float, default=None, metavar="H",
              help="An ellipse or a slash: the element edge at the ends of the major axis "
                   "[mm], the spacing growing from it to --mesh-size (default: the edge "
                   "equally spaced).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@click.option("--out", type=click.Path(dir_okay=False), default=None,
              help="Write the series, the mesh and the fields to this NetCDF file.")
@click.option("--vtk", "vtk_dir", type=click.Path(file_okay=False), default=None,
              metavar="DIR", help="Write one VTU file per output time to DIR (ParaView).")
@click.option("--xdmf", "xdmf", type=click.Path(dir_okay=False), default=None,
              metavar="FILE.xdmf", help="Write every output to one XDMF time series (with its "
                                        "HDF5 file beside it) for ParaView.")
@click.option("--plot", type=click.Path(dir_okay=False), default=None,
              help="Draw the wound outline at the outputs and the hoop stress at the end.")
@strict_option
@guard
def planar(wound: str, params_file: str | None, sets: Sequence[str], mesh_size: float | None,
           until: float, times: str | None, loads: Sequence[str], protocol_file: str | None,
           full: bool, wedge: int | None, tol: float | None, closure: str,
           tip_size: float | None, as_json: bool, out: str | None,
           vtk_dir: str | None, xdmf: str | None, plot: str | None, strict: bool) -> None:
    """Heal a wound of any of three shapes on the planar finite-element model
    (generalized plane strain, mixed P2/P1 elements; docs/planar.md).

    Prints the wound's area [mm^2], equivalent radius sqrt(area/pi) [mm] and half-extents
    along x and y [mm] at the output times. Units: mm, MPa, day, N. Bad input exits with
    status 2. A run that stops early (status failed: e.g. the ends of an elongated wound
    fold, docs/planar.md) prints and writes the outputs it reached and exits with status 1.
    """
    from ..planar.model import DEFAULT_MESH_SIZE, DEFAULT_TOL, simulate_planar

    check_output(out, "--out", ("nc",))
    check_output(plot, "--plot", IMAGE_FORMATS)
    check_output(xdmf, "--xdmf", ("xdmf",))
    p = params_of(params_file, sets)
    plausible(p, strict)
    protocol = protocol_of(protocol_file, loads)
    kwargs: dict[str, Any] = {}
    if times is not None:
        kwargs["times"] = parse_times(times)
    res = simulate_planar(p, wound, protocol if protocol.steps else None, until=until,
                          mesh_size=DEFAULT_MESH_SIZE if mesh_size is None else mesh_size,
                          quarter=not full, tol=DEFAULT_TOL if tol is None else tol,
                          wedge=wedge, closure=closure, tip_size=tip_size, **kwargs)
    if res.status is Status.FAILED and not res.states:
        click.echo(f"run failed: {res.message}; no output file written", err=True)
        sys.exit(1)
    jobs: list[tuple[str, Callable[[], object]]] = []
    if out:
        jobs.append((out, lambda: res.to_netcdf(out)))
    if xdmf:
        jobs.append((xdmf, lambda: res.to_xdmf(xdmf)))
    if plot:
        from ..planar.figures import plot_planar

        jobs.append((plot, lambda: save_figure(plot_planar(res), plot)))
    written = write_all(jobs)
    if vtk_dir:
        if Path(vtk_dir).exists() and not Path(vtk_dir).is_dir():
            raise ParameterError(f"--vtk {vtk_dir} is not a folder", name="--vtk",
                                 value=vtk_dir, valid="a folder")
        written += [str(x) for x in res.to_vtk(vtk_dir)]
    if as_json:
        click.echo(json.dumps(res.as_json(), allow_nan=False))
    else:
        click.echo(f"{res.wound.spec()}: {res.elements} elements, {res.seconds:.1f} s, "
                   f"{res.status.value}")
        click.echo(f"{'t [day]':>8}{'area [mm2]':>13}{'a_eq [mm]':>11}{'x [mm]':>9}"
                   f"{'y [mm]':>9}{'lambda':>9}")
        for t, ar, a, (x, y), lam in zip(res.times, res.area, res.equivalent_radius,
                                         res.semi_axes, res.axial_stretch, strict=True):
            click.echo(f"{t:8.2f}{ar:13.5f}{a:11.5f}{x:9.4f}{y:9.4f}{lam:9.5f}")
        for path in written:
            click.echo(f"wrote {path}")
    if res.status is not Status.SUCCESS:
        click.echo(f"run ended early: {res.message}", err=True)
        from ..planar.geometry import Circle

        if isinstance(res.wound, Circle) and wedge is None:
            # the model's own wrinkles outgrow the mesh near day 19 (docs/planar.md); the
            # circular answer, the axisymmetric model's, is the wedge's
            click.echo("a circle stays round on a wedge of the disc, where no edge wrinkle "
                       "can form: --wedge 64 gives its axisymmetric a(t) to day 25", err=True)
        sys.exit(1)
