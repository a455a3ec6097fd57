"""A sweep streamed in bounded memory: samples made when they run, a bounded number of
chunks in flight on an executor, chunks written straight into the store's arrays."""

from __future__ import annotations

import threading
from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any

import numpy as np
import xarray as xr

import morphowound as mw
from morphowound import sweeps
from morphowound.designs import Design

TIMES = [2.0, 4.0]
DESIGN = Design.latin_hypercube(24, {"k": (0.1, 0.3), "mu": (0.15, 0.3), "a_R": (3.0, 9.0)},
                                seed=3)  # a_R below A = 5 mm: invalid samples among them


class CountingPool(ThreadPoolExecutor):
    """A pool that records the most tasks it ever held at once."""

    def __init__(self, workers: int) -> None:
        super().__init__(max_workers=workers)
        self.pending = 0
        self.most = 0
        self._lock = threading.Lock()

    def submit(self, fn: Any, /, *args: Any, **kwargs: Any) -> Future[Any]:
        with self._lock:
            self.pending += 1
            self.most = max(self.most, self.pending)
        fut = super().submit(fn, *args, **kwargs)
        fut.add_done_callback(self._finished)
        return fut

    def _finished(self, _: Future[Any]) -> None:
        with self._lock:
            self.pending -= 1


def test_an_executor_holds_a_bounded_number_of_chunks_and_gives_the_same_numbers():
    here = mw.sweep(DESIGN, until=4.0, times=TIMES, workers=1)
    with CountingPool(2) as pool:
        there = mw.sweep(DESIGN, until=4.0, times=TIMES, executor=pool, chunk_size=1)
    assert 0 < pool.most <= sweeps.IN_FLIGHT_PER_WORKER * 2 < len(DESIGN)
    assert set(here.status.values) >= {"success", "invalid"}
    np.testing.assert_array_equal(here.wound_radius.values, there.wound_radius.values)
    assert list(here.status.values) == list(there.status.values)
    assert list(here.message.values) == list(there.message.values)


def test_samples_are_made_when_they_run_not_all_first(monkeypatch):
    def refuse(self: Design, base: Any) -> None:
        raise AssertionError("the whole design was turned into parameter sets first")

    monkeypatch.setattr(Design, "to_parameters", refuse)
    ds = mw.sweep(DESIGN, until=4.0, times=TIMES)
    assert ds.sizes["sample"] == len(DESIGN) and bool(ds.done.values.all())


def test_a_store_written_chunk_by_chunk_reads_back_as_the_sweep_in_memory(tmp_path):
    here = mw.sweep(DESIGN, until=4.0, times=TIMES)
    stored = mw.sweep(DESIGN, until=4.0, times=TIMES, store=tmp_path / "s.zarr", chunk_size=5)
    with xr.open_zarr(tmp_path / "s.zarr", consolidated=False) as ds:
        opened = ds.load()
    for ds in (stored, opened):
        for name in ("wound_radius", "outer_radius", "axial_stretch"):
            np.testing.assert_array_equal(ds[name].values, here[name].values)
        assert list(ds.status.values) == list(here.status.values)
        assert list(ds.message.values) == list(here.message.values)
        assert bool(ds.done.values.all())
    again = mw.sweep(DESIGN, until=4.0, times=TIMES, store=tmp_path / "s.zarr", chunk_size=5)
    assert again.attrs["samples_reused"] == len(DESIGN) and again.attrs["samples_computed"] == 0


def test_an_executor_task_carries_the_design_rows_and_makes_the_same_samples():
    # sweeps._LazySamples.task: the rows of a design go to the task (small, picklable),
    # which makes the very samples this process would have made (invalid ones included)
    import pickle

    base = mw.parameters()
    lazy = sweeps._LazySamples(DESIGN, base, None, None)
    task = pickle.loads(pickle.dumps(lazy.task(3, 17)))
    assert isinstance(task, sweeps._SampleRows) and len(task) == 14
    made = list(task)
    here = lazy[3:17]
    assert [s.invalid for s in made] == [s.invalid for s in here]
    assert any(s.invalid for s in made) and any(s.params for s in made)
    assert [s.params for s in made] == [s.params for s in here]
    listed = sweeps._LazySamples(None, base, [base, base.with_values(k=0.3)], None)
    assert [s.params for s in listed.task(0, 2)] == [base, base.with_values(k=0.3)]
