"""``morphowound explore`` (the browser app) and ``report`` (one run as HTML)."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from ..errors import ParameterError
from ..validation import check_integer
from .app import main
from .options import check_output, guard


@main.command("explore")
@click.option("--port", type=int, default=5006, show_default=True,
              help="Port of the app on 127.0.0.1 (0: any free port).")
@click.option("--no-browser", "no_browser", is_flag=True,
              help="Do not open a browser; print the address only.")
@guard
def explore_command(port: int, no_browser: bool) -> None:
    """Explore parameters and experiments in the browser: a local app (Bokeh server) on
    http://127.0.0.1:PORT/ that needs no internet (docs/explorer.md). Ctrl-C stops it.

    Every control comes from the parameter metadata; the plots redraw on each change;
    pinned runs overlay; the run exports as NetCDF, PNG and the `morphowound heal`
    command and protocol TOML that reproduce it.
    """
    check_integer(port, "--port", low=0, high=65535, limit="0: any free port")
    try:
        from ..explorer.app import serve
    except ModuleNotFoundError as exc:
        click.echo(f"error: morphowound explore needs the package {exc.name} "
                   "(pip install bokeh)", err=True)
        sys.exit(1)
    serve(port, show=not no_browser, echo=click.echo)


@main.command("report")
@click.argument("run", type=click.Path(exists=True, dir_okay=False), metavar="RUN.nc")
@click.option("--out", default=None, metavar="FILE.html",
              help="The HTML file to write (default: RUN with .html).")
@guard
def report_command(run: str, out: str | None) -> None:
    """Write one self-contained HTML report of a saved run (morphowound heal --out RUN.nc):
    its interactive plots, parameters, protocol, solver statistics, provenance and
    citation. It loads nothing from anywhere: it reads offline and can be sent by e-mail.
    """
    if out is not None and not out.strip():
        raise ParameterError("--out is empty; give an .html file", name="--out", value=out,
                             valid="an .html file")
    out = out or str(Path(run).with_suffix(".html"))
    check_output(out, "--out", ("html", "htm"))
    try:
        from ..explorer.report import write_report
    except ModuleNotFoundError as exc:
        click.echo(f"error: morphowound report needs the package {exc.name} "
                   "(pip install bokeh)", err=True)
        sys.exit(1)
    write_report(run, out)
    click.echo(f"wrote {out}")
