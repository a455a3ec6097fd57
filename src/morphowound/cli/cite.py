"""``morphowound cite``: how to cite the model's paper and this software."""

from __future__ import annotations

import click

from ..citation import FORMATS, cite
from .app import main
from .options import guard


@main.command("cite")
@click.option("--format", "fmt", type=click.Choice(FORMATS), default="bibtex",
              show_default=True, help="BibTeX entries, the CITATION.cff text, or plain text.")
@guard
def cite_command(fmt: str) -> None:
    """Print the citation of the model's paper (Bowden et al. 2016) and of morphowound."""
    click.echo(cite(fmt), nl=False)
