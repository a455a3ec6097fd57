"""Sweeps: batched runs equal single runs, failures isolated, stores resume (also after a
kill), other sweeps' stores refused, Dask clusters give the same numbers, the CLI."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

import morphowound as mw
from morphowound.batch import simulate_many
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


def test_a_dask_cluster_gives_the_same_numbers(design, clean):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        ds = sweep(design, times=TIMES, executor=client.get_executor(), chunk_size=3)
    xr.testing.assert_equal(ds.wound_radius, clean.wound_radius)
    xr.testing.assert_equal(ds.status, clean.status)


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
