"""Every study takes an executor, and uses it: fits, experiment designs, the
identifiability study and simulate_many send their runs to it (a counting executor
sees them), with the same numbers as without one. And the inference does not import
the figures (data flow one way)."""

from __future__ import annotations

import ast
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import morphowound as mw
from morphowound.batch import simulate_many
from morphowound.errors import ParameterError
from morphowound.inference.calibration import fit
from morphowound.inference.experiment_design import design_experiment
from morphowound.inference.identifiability import Sampling, identifiability_study

SRC = Path(mw.__file__).parent


class CountingExecutor(ThreadPoolExecutor):
    """A thread pool that counts the tasks submitted to it (map submits too)."""

    def __init__(self) -> None:
        super().__init__(2)
        self.tasks = 0
        self._count_lock = threading.Lock()

    def submit(self, fn, /, *args, **kwargs):  # type: ignore[no-untyped-def, override]
        with self._count_lock:
            self.tasks += 1
        return super().submit(fn, *args, **kwargs)


DAYS = np.array([2.0, 5.0, 10.0, 15.0])


@pytest.fixture(scope="module")
def radii():
    run = mw.simulate(mw.parameters(k=0.25), until=15.0, times=DAYS)
    return {"day": DAYS, "radius": run.series["wound_radius"], "sd": [0.01] * DAYS.size}


def test_simulate_many_runs_on_the_executor():
    samples = [mw.parameters(k=k) for k in (0.1, 0.2, 0.3)]
    with CountingExecutor() as ex:
        there = simulate_many(samples, until=5.0, times=[5.0], executor=ex, chunk_size=1)
    assert ex.tasks == 3
    here = simulate_many(samples, until=5.0, times=[5.0], workers=1)
    for a, b in zip(there, here, strict=True):
        assert float(a.series["wound_radius"][-1]) == float(b.series["wound_radius"][-1])
    with pytest.raises(ParameterError, match="not an Executor") as info:
        simulate_many(samples, until=5.0, executor=object())
    assert info.value.name == "executor"


def test_fit_runs_on_the_executor(radii):
    with CountingExecutor() as ex:
        there = fit(radii, ["k"], starts=1, profile=False, executor=ex)
    assert ex.tasks > 0
    here = fit(radii, ["k"], starts=1, profile=False)
    assert there.estimates["k"] == pytest.approx(here.estimates["k"], rel=1e-12)
    assert there.estimates["k"] == pytest.approx(0.25, rel=1e-3)
    with pytest.raises(ParameterError, match="not an Executor"):
        fit(radii, ["k"], starts=1, profile=False, executor="dask")


def test_design_experiment_runs_on_the_executor():
    kw = dict(cut_days=(10.0,), cut_radii=(1.0,), healing_days=(5.0, 10.0), after=(0.5, 1.0),
              until=12.0, curves=False, partner={"k": 0.15})
    with CountingExecutor() as ex:
        there = design_experiment(("k", "f"), executor=ex, **kw)
    assert ex.tasks > 0
    here = design_experiment(("k", "f"), **kw)
    assert there.best is not None and here.best is not None
    assert there.best.label == here.best.label
    assert there.best.log_det_gain == pytest.approx(here.best.log_det_gain, rel=1e-9)


def test_identifiability_study_runs_on_the_executor():
    tiny = Sampling("tiny", "radius", (5.0, 10.0, 15.0, 20.0, 25.0), (25.1, 26.0), sd=0.01)
    kw = dict(samplings=(tiny,), grid=0, starts=1, profile=False, pairs=False, curves=False)
    with CountingExecutor() as ex:
        there = identifiability_study(executor=ex, **kw)
    assert ex.tasks > 0
    here = identifiability_study(**kw)
    for case in ("healing", "rewound"):
        assert there.fits["tiny"][case].estimates == pytest.approx(
            here.fits["tiny"][case].estimates, rel=1e-9)


def _imports(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            out.add(("." * node.level) + node.module)
    return out


def test_inference_and_studies_do_not_import_the_figures_or_the_cli():
    for package in ("inference",):
        for path in (SRC / package).glob("*.py"):
            bad = [m for m in _imports(path) if m.lstrip(".").startswith(("figures", "cli"))]
            assert bad == [], f"{path.name} imports {bad}"
    for name in ("static.py", "healing.py", "studies.py"):
        bad = [m for m in _imports(SRC / "analyses" / name)
               if m.lstrip(".").startswith(("figures", "cli", "inference"))]
        assert bad == [], f"analyses/{name} imports {bad}"


def test_a_process_pool_gives_the_numbers_of_this_process():
    """batch.process_pool: spawned worker processes run the batch's chunks with the
    numbers of the same batch on threads here, bit for bit (a run does not depend on
    where it runs), and the outcomes come back in the order of the samples."""
    from morphowound.batch import Sample, process_pool, run_batch

    samples = [Sample(mw.parameters(k=k)) for k in (0.1, 0.25, 0.4)]
    samples.append(Sample(None, invalid="refused before any run"))
    here = run_batch(samples, until=10.0, times=[5.0, 10.0], outputs=("wound_radius",))
    with process_pool(2) as pool:
        there = run_batch(samples, until=10.0, times=[5.0, 10.0], outputs=("wound_radius",),
                          executor=pool, chunk_size=1)
    assert [o.status for o in there] == [o.status for o in here] == ["success"] * 3 + ["invalid"]
    for a, b in zip(here[:3], there[:3], strict=True):
        assert np.array_equal(a.series["wound_radius"], b.series["wound_radius"])
    # the three healing radii differ: the order of the samples was kept
    assert len({float(o.series["wound_radius"][-1]) for o in there[:3]}) == 3


@pytest.mark.parametrize("bad", [0, -1, 1.5, True])
def test_a_process_pool_of_no_processes_is_refused_by_name(bad):
    from morphowound.batch import process_pool

    with pytest.raises(ParameterError, match="processes must be an integer >= 1"), \
            process_pool(bad):
        pass


def test_a_batch_on_a_process_pool_is_cut_into_a_task_per_process():
    """Each task costs the caller 0.2-0.4 ms, so a batch on a ProcessPool of known size is
    cut into about one task per process (at most 8 samples a task); other executors
    get about 16 tasks."""
    from morphowound.batch import ProcessPool, _chunks

    pool = ProcessPool(2)
    try:
        assert [len(c) for c in _chunks(list(range(8)), None, pool)] == [4, 4]
        assert [len(c) for c in _chunks(list(range(5)), None, pool)] == [3, 2]
        assert {len(c) for c in _chunks(list(range(100)), None, pool)} == {8, 4}
        assert [len(c) for c in _chunks(list(range(8)), 3, pool)] == [3, 3, 2]
    finally:
        pool.shutdown()
    assert [len(c) for c in _chunks(list(range(8)), None, None)] == [1] * 8


def test_a_posterior_drawn_on_a_process_pool_predicts_after_the_pool_is_closed():
    """The posterior on a pool draws the chain it draws here; its predictive band, asked
    for after the pool was shut down, runs here instead, with the same curves."""
    import warnings

    from morphowound.batch import process_pool
    from morphowound.inference.bayes import posterior

    data = str(SRC.parents[1] / "examples/data/identifiability/daily_radii_healing.csv")
    kw = dict(draws=96, tune=4, walkers=8, profile=False, starts=1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # 12 steps cannot converge: the checks say so
        here = posterior(data, ["k", "f"], **kw)
        with process_pool(2) as pool:
            there = posterior(data, ["k", "f"], executor=pool, **kw)
    assert np.array_equal(here.draws(), there.draws())
    a, b = here.predictive(draws=6), there.predictive(draws=6)
    assert np.array_equal(a.curves, b.curves) and np.all(np.isfinite(b.curves))
