"""The command line's vocabulary, read from the commands themselves: every option of
every command, its value, its default and what it does (the table of docs/options.md,
made by :func:`options_markdown` and checked against it by the tests, so the two cannot
drift apart)."""

from __future__ import annotations

import re
from dataclasses import dataclass

import click

__all__ = ["OptionRow", "option_rows", "options_markdown", "stated_default"]


@dataclass(frozen=True)
class OptionRow:
    """One option of one command: its spellings, value, default and help text."""

    command: str
    names: tuple[str, ...]
    value: str  # the metavar, or "flag"
    default: str  # as the help states it ("" when it has none)
    help: str


def _commands(group: click.Group, ctx: click.Context) -> list[tuple[str, click.Command]]:
    out = []
    for name in group.list_commands(ctx):
        cmd = group.get_command(ctx, name)
        if cmd is not None and not cmd.hidden:
            out.append((name, cmd))
    return out


def stated_default(opt: click.Option) -> str:
    """The default an option's help states: click's ``show_default``, or a
    ``[default: ...]`` / ``(default: ...)`` in its text; "" when it states none."""
    text = opt.help or ""
    found = re.search(r"[\[(]default:?\s*([^\])]*)[\])]", text)
    if found:
        return found.group(1).strip()
    if opt.show_default and opt.default is not None and not callable(opt.default):
        return str(opt.default)
    return ""


def option_rows() -> list[OptionRow]:
    """Every visible option of every command of ``morphowound`` (``--help`` aside)."""
    from . import main

    ctx = click.Context(main)
    rows = []
    for name, cmd in _commands(main, ctx):
        sub = click.Context(cmd, info_name=name, parent=ctx)
        for p in cmd.params:
            if not isinstance(p, click.Option) or p.hidden:
                continue
            value = "flag" if p.is_flag else (p.metavar or p.make_metavar(sub))
            rows.append(OptionRow(name, tuple(p.opts), value, stated_default(p),
                                  " ".join((p.help or "").split())))
    return rows


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def options_markdown() -> str:
    """The table of docs/options.md: for each command, its options with their value,
    default and meaning; then which commands share each option name."""
    rows = option_rows()
    lines = ["# Every option of every command", "",
             "Made from the commands themselves (`morphowound.cli.vocabulary`); the tests",
             "check that this page is what they say. Units: mm, MPa, day, N. The same name",
             "means the same thing in every command: `--out` the command's primary output",
             "file, `--plot` an image, `--store` a Zarr store, `--json` one JSON object on",
             "stdout, and `--rtol`, `--nodes`, `--resolution`, `--time-limit` how every run",
             "is solved. An option renamed for this keeps its old spelling for one release,",
             "with a deprecation message: `sweep --out` is now `sweep --store`. The",
             "commands that draw the paper's figures and run the identifiability study",
             "(`figure`, `figures`, `identifiability`) run at the settings their numbers",
             "are verified with, so they take no solver flags.", ""]
    for command in sorted({r.command for r in rows}):
        lines += [f"## `morphowound {command}`", "", "| option | value | default | meaning |",
                  "| --- | --- | --- | --- |"]
        for r in rows:
            if r.command == command:
                names = ", ".join(f"`{n}`" for n in r.names)
                lines.append(f"| {names} | {_cell(r.value)} | {_cell(r.default) or '-'} | "
                             f"{_cell(r.help)} |")
        lines.append("")
    shared: dict[str, list[str]] = {}
    for r in rows:
        shared.setdefault(r.names[0], []).append(r.command)
    lines += ["## Options shared by several commands", "", "| option | commands |",
              "| --- | --- |"]
    for name in sorted(shared):
        if len(shared[name]) > 1:
            lines.append(f"| `{name}` | {', '.join(sorted(shared[name]))} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":  # python -m morphowound.cli.vocabulary > docs/options.md
    print(options_markdown(), end="")
