"""The sweep command: JSON summary and export, bad input, a local Dask cluster of
--workers processes, a killed sweep that resumes (the library: tests/integration/test_sweep.py)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

import morphowound as mw
from morphowound.cli import main
from morphowound.designs import Design
from morphowound.sweeps import sweep


def _done_count(store) -> int:
    try:
        with xr.open_zarr(store, consolidated=False) as ds:
            return int(ds.done.values.sum())
    except Exception:  # not written yet
        return 0



def test_a_killed_sweep_resumes_without_recomputing_finished_chunks(tmp_path):
    design = Design.latin_hypercube(60, {"k": (0.1, 0.3), "mu": (0.15, 0.3)}, seed=11)
    csv = design.to_csv(tmp_path / "d.csv")
    store = tmp_path / "k.zarr"
    cmd = [sys.executable, "-m", "morphowound", "sweep", str(csv), "--store", str(store),
           "--times", "5,25", "--chunk-size", "4", "--json"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while _done_count(store) < 8 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    if proc.poll() is not None:
        pytest.skip("the sweep finished before it could be killed (machine too fast)")
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    finished = _done_count(store)
    assert 0 < finished < 60
    out = subprocess.run(cmd, capture_output=True, text=True, check=True)
    summary = json.loads(out.stdout)
    assert summary["reused"] == finished and summary["computed"] == 60 - finished
    resumed = xr.open_zarr(store, consolidated=False).load()
    fresh = sweep(design, times=[5.0, 25.0])
    np.testing.assert_array_equal(resumed.wound_radius.values, fresh.wound_radius.values)



def test_cli_sweep_json_and_bad_input(tmp_path):
    runner = CliRunner()
    csv = tmp_path / "d.csv"
    csv.write_text("k,shear_modulus\n0.2,0.2\n0.25,0.3\n")
    out = runner.invoke(main, ["sweep", str(csv), "--store", str(tmp_path / "s.zarr"),
                               "--times", "5,25", "--json", "--export", str(tmp_path / "s.nc")])
    assert out.exit_code == 0, out.output
    data = json.loads(out.output)
    assert {k: data[k] for k in ("samples", "computed", "reused", "failed")} == {
        "samples": 2, "computed": 2, "reused": 0, "failed": 0}
    with xr.open_dataset(tmp_path / "s.nc", engine="h5netcdf") as ds:
        expected = mw.simulate(mw.parameters(k=0.25, mu=0.3), times=[5.0, 25.0])
        np.testing.assert_array_equal(ds.wound_radius.values[1], expected.wound_radius)
    bad_col = tmp_path / "bad.csv"
    bad_col.write_text("k,nonsense\n0.2,1\n")
    for args, word in ((["sweep", str(tmp_path / "none.csv"), "--store", "x.zarr"], "none.csv"),
                       (["sweep", str(bad_col), "--store", "x.zarr"], "nonsense"),
                       (["sweep", str(csv), "--store", "x.zarr", "--workers", "2", "--scheduler",
                         "tcp://x:1"], "not both"),
                       (["sweep", str(csv), "--store", "x.zarr", "--outputs", "colour"], "colour")):
        bad = runner.invoke(main, args)
        assert bad.exit_code == 2, (args, bad.output)
        assert word in bad.output and "Traceback" not in bad.output



def test_cli_workers_runs_on_a_local_dask_cluster_with_the_same_numbers(tmp_path):
    pytest.importorskip("distributed")
    csv = tmp_path / "d.csv"
    csv.write_text("k,mu\n0.2,0.2\n0.3,0.25\n0.15,0.3\n")
    out = subprocess.run([sys.executable, "-m", "morphowound", "sweep", str(csv), "--store",
                          str(tmp_path / "w.zarr"), "--times", "5,25", "--workers", "2",
                          "--chunk-size", "1", "--json"], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["computed"] == 3
    ds = xr.open_zarr(tmp_path / "w.zarr", consolidated=False).load()
    for i, (k, mu) in enumerate(((0.2, 0.2), (0.3, 0.25), (0.15, 0.3))):
        expected = mw.simulate(mw.parameters(k=k, mu=mu), times=[5.0, 25.0])
        np.testing.assert_array_equal(ds.wound_radius.values[i], expected.wound_radius)


def test_workers_and_scheduler_are_checked_once_with_the_option_names(tmp_path):
    """--workers is a number of Dask worker processes (the library's processes): 0 and
    --workers with --scheduler are refused before any work by sweeps.check_cluster."""
    csv = tmp_path / "d.csv"
    csv.write_text("k\n0.2\n")
    for command in (["sweep", str(csv), "--store", str(tmp_path / "s.zarr")],
                    ["sensitivity", str(tmp_path / "none.toml")]):
        out = CliRunner().invoke(main, [*command, "--workers", "0"])
        assert out.exit_code == 2 and "--workers must be an integer >= 1, got 0" in out.output
        out = CliRunner().invoke(main, [*command, "--workers", "1", "--scheduler",
                                        "tcp://127.0.0.1:1"])
        assert out.exit_code == 2 and "give --workers" in out.output and "not both" in out.output
    assert not (tmp_path / "s.zarr").exists()
