"""The CLI's refusals of sizes and settings beyond the limits: exit 2, a message that
names the option, nothing written (the library's checks: tests/unit/test_analysis_limits.py)."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from morphowound.cli import main

HALT_LATE = "[[step]]\ntype = \"halt\"\ntime = 10.0\n"


def _files(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


def _cli(tmp_path: Path, args: list[str], files: dict[str, str] | None = None
         ) -> tuple[int, str, set[str], set[str]]:
    """Run the CLI in ``tmp_path``; (exit code, output, files before, files after)."""
    for name, text in (files or {}).items():
        (tmp_path / name).write_text(text)
    before = _files(tmp_path)
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        res = CliRunner().invoke(main, args)
    finally:
        os.chdir(cwd)
    return res.exit_code, res.output, before, _files(tmp_path)


def _refused(tmp_path: Path, args: list[str], words: list[str],
             files: dict[str, str] | None = None) -> None:
    code, out, before, after = _cli(tmp_path, args, files)
    assert code == 2, out
    assert "Traceback" not in out and "error:" in out, out
    for w in words:
        assert w in out, (w, out)
    assert after == before, f"written: {after - before}"


def test_cli_sweep_until_nan_exits_2(tmp_path):
    _refused(tmp_path, ["sweep", "s.csv", "--store", "s.zarr", "--until", "nan"], ["until"],
             {"s.csv": "k,f\n0.2,0.2\n0.3,0.25\n"})


def test_cli_sweep_toml_of_1e12_samples_exits_2(tmp_path):
    _refused(tmp_path, ["sweep", "s.toml", "--store", "s.zarr", "--until", "3"],
             ["1,000,000"],
             {"s.toml": "method = \"random\"\nnumber = 1000000000000\n[ranges]\nk = [0.1, 0.3]\n"})


def test_cli_sensitivity_huge_n_exits_2(tmp_path):
    spec = ("method = \"sobol\"\nn = 1099511627776\nseed = 1\nsecond_order = false\n"
            "outputs = [\"wound_radius\"]\ntimes = [1, 2, 3]\nuntil = 3.0\n[ranges]\n"
            "f = [0.1, 0.3]\nmu = [0.1, 0.3]\n")
    _refused(tmp_path, ["sensitivity", "spec.toml"], ["runs", "n = "], {"spec.toml": spec})


def test_cli_sweep_bogus_scheduler_exits_2(tmp_path):
    pytest.importorskip("distributed")
    _refused(tmp_path, ["sweep", "s.csv", "--store", "s.zarr", "--until", "3", "--scheduler",
                        "bogus://x"], ["scheduler"], {"s.csv": "k\n0.2\n"})


def test_cli_resume_with_another_until_exits_2(tmp_path):
    files = {"s.csv": "k\n0.2\n0.3\n"}
    code, out, _, _ = _cli(tmp_path, ["sweep", "s.csv", "--store", "s.zarr", "--until", "2"],
                           files)
    assert code == 0, out
    _refused(tmp_path, ["sweep", "s.csv", "--store", "s.zarr", "--until", "3"],
             ["another sweep"])


def test_cli_sweep_protocol_after_until_exits_2(tmp_path):
    _refused(tmp_path, ["sweep", "s.csv", "--store", "s.zarr", "--until", "3", "--protocol",
                        "p.toml"], ["Halt", "until"],
             {"s.csv": "k\n0.2\n", "p.toml": HALT_LATE})


def test_cli_sensitivity_store_in_a_missing_folder_exits_2(tmp_path):
    spec = ("method = \"sobol\"\nn = 4\nseed = 1\nsecond_order = false\n"
            "outputs = [\"wound_radius\"]\ntimes = [1, 2, 3]\nuntil = 3.0\n[ranges]\n"
            "f = [0.1, 0.3]\nmu = [0.1, 0.3]\n")
    _refused(tmp_path, ["sensitivity", "spec.toml", "--store", "nodir/st.zarr"],
             ["nodir", "does not exist"], {"spec.toml": spec})


def test_cli_design_until_1e300_exits_2(tmp_path):
    _refused(tmp_path, ["design", "--until", "1e300", "--cut-days", "10", "--cut-radii", "1"],
             ["until"])


def test_cli_identifiability_grid_1e6_exits_2_at_once(tmp_path):
    start = time.perf_counter()
    _refused(tmp_path, ["identifiability", "--out", "o", "--grid", "1000000"], ["grid"])
    assert time.perf_counter() - start < 5.0
