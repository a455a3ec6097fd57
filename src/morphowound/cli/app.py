"""The command group ``morphowound``; the commands live in the modules beside this one."""

from __future__ import annotations

import click

from .._version import __version__

__all__ = ["command_line", "main"]

_ARGV = "morphowound.argv"


class _Group(click.Group):
    """The command group; it keeps the command line it parsed (:func:`command_line`)."""

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        ctx.meta[_ARGV] = list(args)
        return super().parse_args(ctx, args)


def command_line() -> str:
    """The command being run, as a shell would read it (``morphowound heal --until 30``):
    the ``history`` of what it writes. Empty outside a command."""
    import shlex

    ctx = click.get_current_context(silent=True)
    if ctx is None or _ARGV not in ctx.meta:
        return ""
    return shlex.join(["morphowound", *ctx.meta[_ARGV]])


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="morphowound")
def main() -> None:
    """Morphoelastic model of dermal wound closure (Bowden et al. 2016).

    Units: mm, MPa, day, N.
    """
