"""The suite markers come from the test's folder (tests/conftest.py)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

TESTS = Path(__file__).parents[1]


def test_a_marker_selects_exactly_its_folder():
    out = subprocess.run(
        [sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider",
         "-m", "cli", str(TESTS / "cli" / "test_cite_cli.py"), str(Path(__file__))],
        capture_output=True, text=True, check=True).stdout
    ids = [line for line in out.splitlines() if "::" in line]
    assert ids and all(line.startswith("tests/cli/") for line in ids), out
