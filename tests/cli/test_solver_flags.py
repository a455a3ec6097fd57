"""The solver flags --rtol, --nodes, --resolution and --time-limit: the same names on every
command that runs simulations, each a field of SolverOptions that reaches every run."""

from __future__ import annotations

import json

import pytest
import xarray as xr
from click.testing import CliRunner

import morphowound as mw
from morphowound.cli import main

COMMANDS = ["heal", "sweep", "sensitivity", "fit", "design"]
FLAGS = ["--rtol", "--nodes", "--resolution", "--time-limit"]


@pytest.mark.parametrize("command", COMMANDS)
def test_every_simulating_command_has_the_solver_flags_with_their_defaults(command):
    out = CliRunner().invoke(main, [command, "--help"])
    assert out.exit_code == 0, out.output
    for flag in FLAGS:
        assert flag in out.output, (command, flag)
    assert "[default: 1e-6]" in out.output and "[default: adaptive]" in out.output


def test_heal_runs_with_the_flags(tmp_path):
    path = tmp_path / "run.nc"
    out = CliRunner().invoke(main, ["heal", "--times", "5,25", "--nodes", "24",
                                    "--resolution", "fixed", "--rtol", "1e-7",
                                    "--out", str(path)])
    assert out.exit_code == 0, out.output
    solver = mw.open_run(path).solver
    assert solver["nodes"] == 24 and solver["rtol"] == 1e-7 and solver["atol"] == 1e-9
    want = mw.simulate(mw.parameters(), times=[5.0, 25.0], nodes=24, resolution="fixed",
                       rtol=1e-7, atol=1e-9)
    assert mw.open_run(path).wound_radius[-1] == pytest.approx(want.wound_radius[-1],
                                                                abs=1e-12)


def test_a_sweep_passes_the_flags_to_every_run_and_records_them(tmp_path):
    csv = tmp_path / "d.csv"
    csv.write_text("k\n0.2\n0.3\n", encoding="utf-8")
    store = tmp_path / "s.zarr"
    out = CliRunner().invoke(main, ["sweep", str(csv), "--store", str(store), "--times", "25",
                                    "--rtol", "1e-7", "--nodes", "24", "--json"])
    assert out.exit_code == 0, out.output
    with xr.open_zarr(store, consolidated=False) as ds:
        recorded = json.loads(ds.attrs["simulate_options"])
        got = ds.wound_radius.values[:, -1].copy()
    assert recorded["rtol"] == "1e-07" and recorded["nodes"] == "24"
    want = [mw.simulate(mw.parameters(k=k), times=[25.0], rtol=1e-7, atol=1e-9, nodes=24)
            .wound_radius[-1] for k in (0.2, 0.3)]
    assert got == pytest.approx(want, abs=1e-12)


@pytest.mark.parametrize("command", ["heal", "sweep"])
def test_a_bad_solver_flag_is_refused_naming_it(command, tmp_path):
    csv = tmp_path / "d.csv"
    csv.write_text("k\n0.2\n", encoding="utf-8")
    args = {"heal": ["heal"], "sweep": ["sweep", str(csv), "--store", str(tmp_path / "s.zarr")]}
    out = CliRunner().invoke(main, [*args[command], "--rtol", "1"])
    assert out.exit_code == 2, out.output
    assert "rtol = 1.0 must lie in [1e-13, 1e-2]" in out.output
