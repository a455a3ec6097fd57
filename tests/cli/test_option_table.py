"""One vocabulary of options (issue 18, item 2): the docs' table of every option of every
command is the commands' own (one source), every default is stated in --help, and a name
shared by several commands means the same thing in each."""

from __future__ import annotations

from pathlib import Path

import click

from morphowound.cli import main
from morphowound.cli.vocabulary import option_rows, options_markdown, stated_default

DOCS = Path(__file__).parents[2] / "docs" / "options.md"
SOLVER_FLAGS = ("--rtol", "--nodes", "--resolution", "--time-limit")
SIMULATING = ("heal", "sweep", "sensitivity", "fit", "design")


def test_the_docs_table_is_the_commands_own() -> None:
    assert DOCS.read_text(encoding="utf-8") == options_markdown(), (
        "docs/options.md is out of date: python -m morphowound.cli.vocabulary > "
        "docs/options.md")


def test_every_default_is_stated_in_help() -> None:
    ctx = click.Context(main)
    missing = []
    for name in main.list_commands(ctx):
        for p in main.get_command(ctx, name).params:
            # (click 8.3 marks a multiple or required option's absent default as UNSET)
            real = p.default not in (None, (), [], False) and "UNSET" not in repr(p.default)
            if isinstance(p, click.Option) and not p.hidden and not p.is_flag and real \
                    and not stated_default(p):
                missing.append(f"{name} {p.opts[0]} (default {p.default!r})")
    assert missing == []
    assert all(r.default == "bowden2016" for r in option_rows() if r.names[0] == "--params")


def test_a_shared_name_means_one_thing() -> None:
    rows = option_rows()
    by_name: dict[str, list] = {}
    for r in rows:
        by_name.setdefault(r.names[0], []).append(r)
    assert all(r.value == "flag" for r in by_name["--json"])
    for flag in SOLVER_FLAGS:  # the same text, so the same meaning and default
        assert {r.command for r in by_name[flag]} >= set(SIMULATING)
        assert len({(r.help, r.default) for r in by_name[flag]}) == 1, flag
    assert {r.command for r in by_name["--store"]} == {"sweep", "sensitivity"}
    assert all("Zarr" in r.help for r in by_name["--store"])
    assert all(not r.value.endswith(".zarr") for r in by_name.get("--out", []))
