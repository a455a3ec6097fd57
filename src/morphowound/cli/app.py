"""The command group ``morphowound``; the commands live in the modules beside this one."""

from __future__ import annotations

import click

from .._version import __version__

__all__ = ["main"]


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="morphowound")
def main() -> None:
    """Morphoelastic model of dermal wound closure (Bowden et al. 2016).

    Units: mm, MPa, day, N.
    """
