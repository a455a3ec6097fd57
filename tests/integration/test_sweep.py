"""Sweeps: batched runs equal single runs, failures isolated, stores resume (also after a
kill), other sweeps' stores refused, Dask clusters give the same numbers, the CLI."""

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
from morphowound.batch import simulate_many
from morphowound.cli import main
from morphowound.designs import Design
from morphowound.sweeps import SweepStoreError, sweep

TIMES = [5.0, 10.0, 15.0, 20.0, 25.0]


@pytest.fixture(scope="module")
def design() -> Design:
    return Design.latin_hypercube(8, {"k": (0.1, 0.3), "mu": (0.15, 0.3), "f": (0.15, 0.25)},
                                  seed=3)


@pytest.fixture(scope="module")
def clean(design) -> xr.Dataset:
    return sweep(design, times=TIMES)


def test_each_sample_equals_its_single_run_bitwise(design, clean):
    """The batch runs the same code per sample in threads: no arithmetic is shared, so the
    numbers are bitwise those of mw.simulate (round-off would show as a mismatch)."""
    assert (clean.status.values == "success").all()
    for i in range(len(design)):
        row = design.sample(i)
        assert float(clean.k[i]) == row["k"] and float(clean.mu[i]) == row["mu"]
        single = mw.simulate(mw.parameters(**row), times=TIMES)
        for name in ("wound_radius", "tissue_volume", "thickness", "axial_stretch"):
            np.testing.assert_array_equal(clean[name].values[i], single.series[name])
    assert clean.wound_radius.attrs["units"] == "mm" and clean.time.attrs["units"] == "day"


def test_simulate_many_matches_simulate_and_returns_refusals():
    ps = [mw.parameters(), mw.parameters(k=0.3)]
    proto = mw.Protocol((mw.Cut(3.0, 20.0),))  # a(20) ~ 1.6 mm < 3: cuts the tissue
    out = simulate_many(ps, proto, until=22.0, times=[20.0, 22.0], workers=2)
    for p, r in zip(ps, out, strict=True):
        np.testing.assert_array_equal(r.wound_radius, mw.simulate(
            p, proto, until=22.0, times=[20.0, 22.0]).wound_radius)
    assert mw.simulate_many is simulate_many
    refused = simulate_many([mw.parameters(), mw.parameters(k=0.3)],
                            mw.Protocol((mw.Cut(50.0, 10.0),)), until=12.0, times=[12.0])
    assert all(isinstance(r, mw.ParameterError) and "outside the tissue" in str(r)
               for r in refused)


def test_invalid_and_refused_samples_are_recorded_and_the_sweep_goes_on():
    d = Design.from_list([{"k": 0.2, "mu": 0.2}, {"k": 0.2, "mu": -1.0}, {"k": 0.25, "mu": 0.2}])
    ds = sweep(d, times=[5.0, 25.0])
    assert list(ds.status.values) == ["success", "invalid", "success"]
    assert "mu" in str(ds.message.values[1]) and "valid range" in str(ds.message.values[1])
    assert np.isnan(ds.wound_radius.values[1]).all()
    assert np.isfinite(ds.wound_radius.values[[0, 2]]).all()
    # a run refused when it runs (the cut lies outside the tissue) is "failed", with why
    cut = sweep(Design.from_list([{"k": 0.2, "mu": 0.2}, {"k": 0.2, "mu": -1.0}]),
                mw.Protocol((mw.Cut(50.0, 10.0),)), until=12.0, times=[12.0])
    assert list(cut.status.values) == ["failed", "invalid"]
    assert "outside the tissue" in str(cut.message.values[0])


def test_a_halting_protocol_records_the_steady_state_time():
    ds = sweep(Design.from_list([{"mu": 0.2}, {"mu": 0.22}]),
               mw.Protocol((mw.Halt(25.0, "paper", stop_at_steady_state=True),)), until=300.0,
               times=[25.0])
    # docs/validation.md (Fig 14, whole-run change of mu): 134.98 and 125.73 days
    np.testing.assert_allclose(ds.steady_state_time.values, [134.98, 125.73], atol=0.01)
    assert ds.steady_state_time.attrs["units"] == "day"


def test_store_resumes_after_an_exception_and_refuses_another_sweep(design, clean, tmp_path):
    store = tmp_path / "s.zarr"

    def stop_after_first(done: int, total: int) -> None:
        if done < total:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sweep(design, times=TIMES, store=store, chunk_size=3, progress=stop_after_first)
    resumed = sweep(design, times=TIMES, store=store, chunk_size=3)
    assert resumed.attrs["samples_reused"] == 3 and resumed.attrs["samples_computed"] == 5
    xr.testing.assert_equal(resumed.wound_radius, clean.wound_radius)
    again = sweep(design, times=TIMES, store=store)
    assert again.attrs["samples_computed"] == 0
    other = Design.latin_hypercube(8, {"k": (0.1, 0.3), "mu": (0.15, 0.3), "f": (0.15, 0.25)},
                                   seed=4)
    for kwargs in ({"samples": other, "times": TIMES}, {"samples": design, "times": TIMES[:-1]},
                   {"samples": design, "times": TIMES, "rtol": 1e-7}):
        with pytest.raises(SweepStoreError, match="another sweep"):
            sweep(store=store, **kwargs)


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
    cmd = [sys.executable, "-m", "morphowound", "sweep", str(csv), "--out", str(store),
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


def test_a_dask_cluster_gives_the_same_numbers(design, clean):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        ds = sweep(design, times=TIMES, executor=client.get_executor(), chunk_size=3)
    xr.testing.assert_equal(ds.wound_radius, clean.wound_radius)
    xr.testing.assert_equal(ds.status, clean.status)


def test_cli_sweep_json_and_bad_input(tmp_path):
    runner = CliRunner()
    csv = tmp_path / "d.csv"
    csv.write_text("k,shear_modulus\n0.2,0.2\n0.25,0.3\n")
    out = runner.invoke(main, ["sweep", str(csv), "--out", str(tmp_path / "s.zarr"),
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
    for args, word in ((["sweep", str(tmp_path / "none.csv"), "--out", "x.zarr"], "none.csv"),
                       (["sweep", str(bad_col), "--out", "x.zarr"], "nonsense"),
                       (["sweep", str(csv), "--out", "x.zarr", "--workers", "2", "--scheduler",
                         "tcp://x:1"], "not both"),
                       (["sweep", str(csv), "--out", "x.zarr", "--outputs", "colour"], "colour")):
        bad = runner.invoke(main, args)
        assert bad.exit_code == 2, (args, bad.output)
        assert word in bad.output and "Traceback" not in bad.output


def test_cli_workers_runs_on_a_local_dask_cluster_with_the_same_numbers(tmp_path):
    pytest.importorskip("distributed")
    csv = tmp_path / "d.csv"
    csv.write_text("k,mu\n0.2,0.2\n0.3,0.25\n0.15,0.3\n")
    out = subprocess.run([sys.executable, "-m", "morphowound", "sweep", str(csv), "--out",
                          str(tmp_path / "w.zarr"), "--times", "5,25", "--workers", "2",
                          "--chunk-size", "1", "--json"], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["computed"] == 3
    ds = xr.open_zarr(tmp_path / "w.zarr", consolidated=False).load()
    for i, (k, mu) in enumerate(((0.2, 0.2), (0.3, 0.25), (0.15, 0.3))):
        expected = mw.simulate(mw.parameters(k=k, mu=mu), times=[5.0, 25.0])
        np.testing.assert_array_equal(ds.wound_radius.values[i], expected.wound_radius)


def test_a_store_is_read_without_any_dask_scheduler(tmp_path):
    """A fresh-clone CI run once hung for ever in a store's load: the zarr arrays were
    dask-backed, and dask ran them on a Dask client an earlier test had left as the
    process's default. The store is read as NumPy arrays: a scheduler that refuses every
    graph changes nothing."""
    import dask

    from morphowound.designs import Design

    def refuse(*args, **kwargs):
        raise AssertionError("a dask graph was computed")

    with dask.config.set(scheduler=refuse):
        ds = mw.sweep(Design.from_list([{"k": 0.2}, {"k": 0.3}]), until=2.0,
                      store=tmp_path / "s.zarr")
        again = mw.sweep(Design.from_list([{"k": 0.2}, {"k": 0.3}]), until=2.0,
                         store=tmp_path / "s.zarr")
    assert ds.attrs["samples_computed"] == 2 and again.attrs["samples_reused"] == 2
