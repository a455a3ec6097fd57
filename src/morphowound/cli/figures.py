"""``morphowound figure N`` and ``figures``: the paper's figures."""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import click

from .._io import atomic_write, check_output_folder
from ..errors import ParameterError
from .app import main
from .options import (
    check_output,
    guard,
    params_of,
    params_option,
    save_figure,
    set_option,
    write_all,
)


@main.command()
@click.argument("number", type=int)
@click.option("--out", required=True, type=click.Path(dir_okay=False),
              help="Image file to write (.png, .pdf or .svg).")
@click.option("--data", type=click.Path(dir_okay=False), default=None,
              help="Also write the figure's data to this NetCDF file.")
@params_option
@set_option
@guard
def figure(number: int, out: str, data: str | None, params_file: str | None,
           sets: Sequence[str]) -> None:
    """Reproduce figure NUMBER of the paper (3-16).

    Each figure starts from the paper's parameters for it (bowden2016_equal_rates for
    Figs 9-12, bowden2016 otherwise; Fig 16 heals load free); --set overrides them and
    --params replaces them.
    """
    from ..figures.catalog import FIGURES, FORMATS, figure_data, paper_parameters

    check_output(out, "--out", FORMATS)
    check_output(data, "--data", ("nc",))
    if data is not None and Path(data).resolve() == Path(out).resolve():
        raise ParameterError(f"--data {data} is the --out image; give another file",
                             name="--data", value=data, valid="a file other than --out")
    if number not in FIGURES:
        raise ParameterError(f"figure {number} is not available; valid: "
                             f"{', '.join(map(str, FIGURES))}", name="NUMBER", value=number,
                             valid=", ".join(map(str, FIGURES)))
    p = None
    if params_file or sets:
        p = params_of(params_file, sets, default=paper_parameters(number))
    ds = figure_data(number, p)
    fig = FIGURES[number].plot(ds)
    jobs: list[tuple[str, Callable[[], object]]] = [(out, lambda: save_figure(fig, out))]
    if data:
        jobs.append((data, lambda: atomic_write(
            data, lambda tmp: ds.to_netcdf(tmp, engine="h5netcdf"))))
    for path in write_all(jobs):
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
@guard
def figures(out: str, fmt: str, only: str | None, quick: bool, dpi: float) -> None:
    """Regenerate the paper's Figs 3-16 with their data and an index (index.md).

    Each figure uses the paper's parameter set for it; `morphowound figure N` makes
    one alone. Takes about 10 s on two cores.
    """
    import time

    from ..figures.catalog import FIGURES, make_all

    check_output_folder(out, "--out")
    numbers = None
    if only is not None:
        try:
            numbers = [int(x) for x in only.split(",") if x.strip()]
        except ValueError:
            numbers = []
        if not numbers:
            raise ParameterError(f"--only expects figure numbers like 9,10,11, got {only!r}",
                                 name="--only", value=only, valid="figure numbers like 9,10,11")
    total = len(numbers) if numbers is not None else len(FIGURES)
    start = time.perf_counter()
    bar: Any
    with click.progressbar(length=total, label="figures", file=sys.stderr,
                           item_show_func=lambda n: f"Fig {n}" if n else "") as bar:
        paths = make_all(out, fmt=fmt, numbers=numbers, quick=quick, dpi=dpi,
                         progress=lambda done, _total, n: bar.update(1, n))
    click.echo(f"wrote {len(paths)} files to {out} in {time.perf_counter() - start:.1f} s "
               f"(index: {Path(out) / 'index.md'})")
