"""``morphowound stability``: does the wound edge wrinkle? (linear stability, cos n theta)."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import click

from .._io import atomic_write
from .app import main
from .options import IMAGE_FORMATS, check_output, guard, save_figure, write_all

if TYPE_CHECKING:
    import xarray as xr

MODES_HELP = ("Modes n: LO:HI or a list (default 2:120; n = 1 is a rigid translation).")
LOAD_HELP = ("How the edge loads act on a wrinkled edge: follower (the radial pressure of "
             "Eq 27 and T_res follow the edge; default) or dead (nominal traction fixed).")


def stability_text(st: xr.Dataset) -> str:
    """The table of ``morphowound stability``: the verdict, then the least margin, its mode
    and the edge's stretch ratio at (up to) 26 output times."""
    onset = float(st["onset_time"].values)
    lines = []
    if math.isfinite(onset):
        n = int(st["onset_mode"].values)
        cap = " (the largest mode analysed: the short-wave limit)" if st.attrs.get(
            "critical_mode_at_cap") else ""
        lines.append(f"unstable: onset at t = {onset:.4g} day in mode n = {n}{cap}, wound "
                     f"radius {st.attrs['wound_radius_at_onset_mm']:.4g} mm")
    else:
        lines.append("stable at every output for modes "
                     f"{st.attrs['modes']} ({st.attrs['load']} edge loads)")
    lines.append(f"{'t [day]':>8} {'margin':>9} {'mode':>5} {'a_t/a_r edge':>13} "
                 f"{'half-space':>11}")
    times = st.time.values
    step = max(1, math.ceil(times.size / 26))
    for i in range(0, times.size, step):
        m = float(st["critical_margin"].values[i])
        mode = st["critical_mode"].values[i]
        lines.append(f"{times[i]:8.3f} {m:9.4f} {'-' if not math.isfinite(mode) else int(mode):>5}"
                     f" {float(st['edge_stretch_ratio'].values[i]):13.4f}"
                     f" {float(st['half_space'].values[i]):11.4f}")
    return "\n".join(lines)


@main.command("stability")
@click.argument("run", type=click.Path(exists=True, dir_okay=False), metavar="RUN.nc")
@click.option("--modes", default="2:120", show_default=True, metavar="LO:HI|N1,N2,...",
              help=MODES_HELP)
@click.option("--load", type=click.Choice(["follower", "dead"]), default="follower",
              show_default=True, help=LOAD_HELP)
@click.option("--density", type=float, default=1.0, show_default=True,
              help="Mesh density of the incremental problem (2: twice the elements).")
@click.option("--json", "as_json", is_flag=True,
              help="Print one JSON object: times, critical_mode, margin, onset_time, "
                   "onset_mode (null when stable throughout), ...")
@click.option("--plot", type=click.Path(dir_okay=False), default=None, metavar="F.png",
              help="Draw the margin of a few modes against time and the wrinkled edge at "
                   "onset.")
@click.option("--out", type=click.Path(dir_okay=False), default=None, metavar="ST.nc",
              help="Write the analysis (margin(time, mode), ...) to this NetCDF file.")
@click.option("--every", type=float, default=None, metavar="DAYS",
              help="Analyse the run every DAYS from its dense output (it was saved with the "
                   "run), not only at its outputs: a short unstable window between outputs "
                   "is then found (default: the output times).")
@guard
def stability_command(run: str, modes: str, load: str, density: float, as_json: bool,
                      plot: str | None, out: str | None, every: float | None) -> None:
    """Linear stability of a saved run (morphowound heal --out RUN.nc) to wrinkles of the
    wound edge, cos(n theta): plane perturbations, axial stretch held, growth frozen
    (docs/stability.md). The margin is the lowest eigenvalue of the incremental energy
    against the stress-free one (> 0 stable); the onset is its first zero.
    """
    from ..wrinkling import plot_stability, stability, stability_summary

    check_output(plot, "--plot", IMAGE_FORMATS)
    check_output(out, "--out", ("nc",))
    st = stability(run, modes, every=every, load=load, density=density)
    jobs: list[tuple[str, Callable[[], object]]] = []
    if plot:
        fig = plot_stability(st)
        jobs.append((plot, lambda: save_figure(fig, plot)))
    if out:
        jobs.append((out, lambda: atomic_write(
            out, lambda tmp: st.to_netcdf(tmp, engine="h5netcdf"))))
    written = write_all(jobs)
    if as_json:
        click.echo(json.dumps(stability_summary(st), allow_nan=False))
    else:
        click.echo(stability_text(st))
        for path in written:
            click.echo(f"wrote {path}")
