"""With --workers, the sweep command starts its Dask cluster at the first run: a store of
another sweep is refused before any cluster starts, and a finished store starts none."""

from __future__ import annotations

import contextlib
from concurrent.futures import ThreadPoolExecutor

from click.testing import CliRunner

import morphowound.sweeps as S
from morphowound.cli import main


def _spy(monkeypatch):
    started = []

    @contextlib.contextmanager
    def fake(workers, scheduler, names):  # a thread pool in place of a LocalCluster
        started.append((workers, scheduler))
        with ThreadPoolExecutor(2) as pool:
            yield pool

    monkeypatch.setattr(S, "dask_executor", fake)
    import morphowound.cli.sweeps as C

    monkeypatch.setattr(C, "dask_executor", fake)
    return started


def test_a_clashing_store_is_refused_before_a_cluster_starts(tmp_path, monkeypatch):
    started = _spy(monkeypatch)
    csv = tmp_path / "d.csv"
    csv.write_text("k\n0.2\n0.3\n", encoding="utf-8")
    store = str(tmp_path / "s.zarr")
    run = CliRunner().invoke(main, ["sweep", str(csv), "--store", store, "--times", "25",
                                    "--workers", "2", "--json"])
    assert run.exit_code == 0, run.output
    assert started == [(2, None)]  # the first sweep ran on the (stand-in) cluster
    again = CliRunner().invoke(main, ["sweep", str(csv), "--store", store, "--times", "5,25",
                                      "--workers", "2"])
    assert again.exit_code == 2, again.output
    assert "output times differ" in again.output
    assert started == [(2, None)]  # refused before a second cluster started
    done = CliRunner().invoke(main, ["sweep", str(csv), "--store", store, "--times", "25",
                                     "--workers", "2", "--json"])
    assert done.exit_code == 0, done.output
    assert started == [(2, None)]  # every sample was done: nothing to start a cluster for


def test_lazy_executor_starts_on_the_first_task_and_shuts_down():
    opened = []

    @contextlib.contextmanager
    def start():
        opened.append("open")
        with ThreadPoolExecutor(1) as pool:
            yield pool
        opened.append("closed")

    with S.LazyExecutor(start) as ex:
        assert not ex.started and opened == []
        assert ex.submit(lambda x: 2 * x, 21).result() == 42
        assert ex.started and opened == ["open"]
    assert opened == ["open", "closed"]
