"""The command line as a user types it (click's runner, plus real subprocesses)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from click.testing import CliRunner

import morphowound as mw
from morphowound.cli import main


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


def test_reference_json_matches_the_library(runner):
    out = runner.invoke(main, ["reference", "--json", "--set", "shear_modulus=0.3"])
    assert out.exit_code == 0, out.output
    data = json.loads(out.output)
    ref = mw.solve_reference_state(mw.parameters(mu=0.3))
    for key in ("A0", "B0", "L0", "lambda_1", "lambda_2", "b_R", "T_res"):
        assert data[key] == pytest.approx(getattr(ref, key), rel=1e-14)


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["reference", "--set", "a_R=3.9"], ["a_R", "3.9", "a_R > A"]),
        (["reference", "--set", "mu=0"], ["mu", "0.0", "(0, inf)"]),
        (["reference", "--set", "B=nan"], ["B", "nan", "finite"]),
        (["heal", "--set", "nonsense=1"], ["nonsense", "shear_modulus"]),
        (["heal", "--set", "axial=sideways"], ["axial", "spring", "free"]),
        (["heal", "--times", "5,2"], ["times", "increase"]),
        (["heal", "--until", "-1"], ["until", "-1"]),
    ],
)
def test_bad_input_is_refused_with_a_clear_message(runner, args, words):
    out = runner.invoke(main, args)
    assert out.exit_code == 2
    assert "Traceback" not in out.output
    for w in words:
        assert w in out.output


def test_heal_json_keys_and_files(runner, tmp_path):
    nc, png = tmp_path / "run.nc", tmp_path / "run.png"
    out = runner.invoke(main, ["heal", "--times", "0,2,14,25", "--json", "--out", str(nc),
                               "--plot", str(png), "--set", "growth_onset=contraction"])
    assert out.exit_code == 0, out.output
    data = json.loads(out.output)
    for key in ("times", "wound_radius", "outer_radius", "axial_stretch", "thickness",
                "tissue_volume", "net_volume_change", "edge_T_rr", "edge_T_tt", "edge_T_zz"):
        assert len(data[key]) == 4
    assert data["status"] == "success" and data["T_res"] > 0
    assert nc.stat().st_size > 0 and png.stat().st_size > 0
    assert not list(tmp_path.glob(".*.tmp"))  # atomic writes leave no temporary files
    plot = runner.invoke(main, ["plot", str(nc), "--out", str(tmp_path / "p")])
    assert plot.exit_code == 0, plot.output
    assert (tmp_path / "p_fig9.png").exists() and (tmp_path / "p_fig10.png").exists()


def test_heal_table_summary(runner):
    out = runner.invoke(main, ["heal", "--until", "3", "--set", "start=recoiled"])
    assert out.exit_code == 0, out.output
    assert "T_res" in out.output and "closed [%]" in out.output


def test_every_command_has_help(runner):
    for cmd in ([], ["reference"], ["heal"], ["plot"], ["figure"], ["params"]):
        out = runner.invoke(main, [*cmd, "--help"])
        assert out.exit_code == 0 and "Usage" in out.output


def test_console_script_and_module_entry_points():
    ver = subprocess.run([sys.executable, "-m", "morphowound", "--version"],
                         capture_output=True, text=True, check=True)
    assert mw.__version__ in ver.stdout
    bad = subprocess.run([sys.executable, "-m", "morphowound", "reference", "--set", "B=1"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "B (domain_radius)" in bad.stderr
    assert "Traceback" not in bad.stderr


def test_a_failed_run_writes_nothing_and_says_how_far_it_got(runner, tmp_path):
    nc = tmp_path / "fail.nc"
    out = runner.invoke(main, ["heal", "--set", "f=1.3", "--set", "k=2", "--set", "m=0.5",
                               "--nodes", "16", "--resolution", "fixed", "--out", str(nc)])
    assert out.exit_code == 1
    assert "run failed" in out.output and "last output at t =" in out.output
    assert not nc.exists() and not list(tmp_path.iterdir())


def test_atomic_write_leaves_nothing_on_error(tmp_path):
    from morphowound._io import atomic_write

    target = tmp_path / "x.nc"

    def broken(tmp: str) -> None:
        with open(tmp, "w") as fh:
            fh.write("half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        atomic_write(target, broken)
    assert not list(tmp_path.iterdir())
