"""Every command of the README runs, as a user types it after a fresh clone.

The command blocks are read from README.md itself, so a command added there is run here.
The README leaves two input files to the reader (`schedule.toml`, `design.toml`); this test
writes the ones the docs show (docs/protocols.md, docs/sweeps.md). The commands that
take a minute or start a cluster (sensitivity, identifiability, a sweep on 4 Dask workers,
a posterior, a model comparison) run in the slow suite; `make demo`/`make test` are this
suite itself, and `explore` (a server) answers `--help`.
"""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest
from click.testing import CliRunner

from morphowound.cli import main

ROOT = Path(__file__).parents[2]
README = (ROOT / "README.md").read_text(encoding="utf-8")
SLOW = ("morphowound sensitivity", "morphowound identifiability", "--workers 4", "--posterior",
        "morphowound compare")

SCHEDULE = """[[step]]
type = "load"
value = 10.0
start = 5.0
end = 20.0
"""
DESIGN = """method = "latin_hypercube"
number = 1000
seed = 2026

[ranges]
k = [0.1, 0.3]
m = [0.05, 0.15]
n = [0.05, 0.15]
f = [0.1, 0.3]
mu = [0.1, 0.3]
"""


def _blocks(lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", README, flags=re.S)


def _commands() -> list[str]:
    lines = []
    for block in _blocks(""):
        for line in block.splitlines():
            line = re.sub(r"\s+#.*$", "", line).strip()
            if line.startswith("morphowound"):
                lines.append(line)
    return lines


COMMANDS = _commands()


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    (tmp_path / "schedule.toml").write_text(SCHEDULE)
    (tmp_path / "design.toml").write_text(DESIGN)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _run(command: str) -> None:
    args = shlex.split(command)[1:]
    if args and args[0] == "explore":
        args.append("--help")
    out = CliRunner().invoke(main, args, catch_exceptions=False)
    assert out.exit_code == 0, f"{command}\n{out.output}"


def test_the_readme_has_its_command_blocks():
    assert len(COMMANDS) >= 15 and any("heal" in c for c in COMMANDS)
    assert len(_blocks("python")) == 1


def test_every_fast_command_of_the_readme_runs(workdir):
    """In the README's order: `plot run.nc` reads what `heal --out run.nc` wrote."""
    for command in COMMANDS:
        if not any(s in command for s in SLOW):
            _run(command)
    assert (workdir / "run.nc").exists() and (workdir / "figs" / "index.md").exists()


@pytest.mark.slow
@pytest.mark.parametrize("command", [c for c in COMMANDS if any(s in c for s in SLOW)])
def test_every_slow_command_of_the_readme_runs(workdir, command):
    _run(command)


def test_the_python_block_of_the_readme_runs(workdir):
    (code,) = _blocks("python")
    exec(compile(code, "README.md", "exec"), {"__name__": "readme"})
    assert (workdir / "run.nc").exists() and (workdir / "fig15.png").exists()
