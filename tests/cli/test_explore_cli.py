"""The explore command: its options (the app itself: tests/unit/test_explorer_logic.py,
tests/browser)."""

from __future__ import annotations

from click.testing import CliRunner

from morphowound.cli import main


def test_the_explore_command_checks_its_port():
    out = CliRunner().invoke(main, ["explore", "--port", "70000", "--no-browser"])
    assert out.exit_code == 2 and "--port = 70000" in out.output and "65,535" in out.output
    out = CliRunner().invoke(main, ["explore", "--help"])
    assert out.exit_code == 0 and "--no-browser" in out.output and "127.0.0.1" in out.output
