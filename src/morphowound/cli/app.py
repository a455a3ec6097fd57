"""The command group ``morphowound``; the commands live in the modules beside this one."""

from __future__ import annotations

import sys
import warnings
from typing import TextIO

import click

from .._version import __version__

__all__ = ["command_line", "main", "run"]

_ARGV = "morphowound.argv"


class _Group(click.Group):
    """The command group; it keeps the command line it parsed (:func:`command_line`)."""

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        ctx.meta[_ARGV] = list(args)
        return super().parse_args(ctx, args)

    def invoke(self, ctx: click.Context) -> object:
        try:
            with warnings.catch_warnings():
                warnings.showwarning = _show_warning  # ours as the commands' own lines
                return super().invoke(ctx)
        except click.UsageError as exc:
            hint = _list_hint(exc.message, ctx.meta.get(_ARGV, []))
            if not hint:
                raise
            raise click.UsageError(f"{exc.message}. {hint}", ctx=exc.ctx) from None


def _show_warning(message: Warning | str, category: type[Warning], filename: str,
                  lineno: int, file: TextIO | None = None, line: str | None = None) -> None:
    """A morphowound warning on stderr as ``warning: ...`` (the commands' own form, without
    Python's source line); any other warning as Python shows it."""
    from ..errors import MorphowoundWarning

    if issubclass(category, MorphowoundWarning):
        click.echo(f"warning: {message}", err=True)
    else:
        sys.stderr.write(warnings.formatwarning(message, category, filename, lineno, line))


def _list_hint(message: str, argv: list[str]) -> str:
    """For "unexpected extra arguments" right after an option's value (``--times 2 14
    25``): the list written as the option takes it, with commas. Empty otherwise."""
    import re

    found = re.search(r"unexpected extra arguments? \((.*)\)", message)
    if not found:
        return ""
    extra = found.group(1).split()
    for i in range(len(argv) - len(extra) - 1, 0, -1):
        if argv[i].startswith("--") and argv[i + 2:i + 2 + len(extra)] == extra:
            values = [argv[i + 1], *extra]
            return (f"{argv[i]} takes one value: give the list with commas, "
                    f"{argv[i]} {','.join(values)}")
    return ""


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


#: What :func:`run` sets for its process (:data:`morphowound.kernels.PRELOAD_BLAS_ENV`,
#: named here so that the command line starts without importing numba).
_PRELOAD_BLAS_ENV = "MORPHOWOUND_PRELOAD_BLAS"


def run() -> None:
    """The ``morphowound`` program (and ``python -m morphowound``): :data:`main` in a
    process of its own, which loads SciPy's BLAS for the kernel without ``scipy.linalg``
    (:func:`morphowound.kernels._preload_blas`: 0.15-0.27 s of each command's start-up),
    unless ``$MORPHOWOUND_PRELOAD_BLAS`` says otherwise."""
    import os

    os.environ.setdefault(_PRELOAD_BLAS_ENV, "1")
    main(prog_name="morphowound")
