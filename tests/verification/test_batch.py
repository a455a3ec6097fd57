"""The compiled batch: samples integrated together give, bit for bit, the runs made alone.

Every engine of :mod:`morphowound.batch` (lanes of compiled calls, one ``prange`` call, and
the threads of the batch before it) against the same samples run one by one with
:func:`morphowound.simulate`: protocols of several segments (loads, a halt, cuts, a
parameter change), runs whose grid is refined, runs that close, fail or are refused, and a
Latin hypercube over eleven parameters. Equal means every series, field, time, status,
message and counter the same, NaN where NaN.
"""

from __future__ import annotations

import threading

import numpy as np
import pytest

import morphowound as mw
from morphowound import batch
from morphowound.batch import Sample, map_batched, run_samples, simulate_many
from morphowound.designs import Design

ENGINES = ("lanes", "prange", "threads")
TIMES = [0.0, 1.0, 2.5, 4.0, 5.0, 6.0]
UNTIL = 6.0
NODES = 10  # a coarse starting grid: most runs refine it (the driver repeats segments)

# (parameter overrides, protocol): every kind of step, refined grids, a failure, a refusal
CASES = [
    (dict(), None),
    (dict(axial="free"), mw.Protocol((mw.AxialCondition("load", 10.0, 3, 5),))),
    (dict(), mw.Protocol((mw.AxialCondition("stretch", 0.0, 3, 5),))),
    (dict(remodel="paper"), mw.Protocol((mw.Halt(4.0),))),
    (dict(f=0.5), mw.Protocol((mw.Cut(3.0, 5.0),))),
    (dict(f=0.5, t_c=0.5, t_m=1.0), mw.Protocol((mw.Cut(3.5, 2.0, reheal=True),))),
    (dict(), mw.Protocol((mw.ParameterChange(2.0, {"k": 0.2}),))),
    (dict(q=0.0), None),
    (dict(start="recoiled"), None),
    (dict(f=1.0, k=0.001), None),  # refines its grid three times (from NODES)
    (dict(f=1e3), None),  # leaves the physical domain on day 4.5: failed
    (dict(), mw.Protocol((mw.Cut(1.0, 1e3),))),  # a cut outside the tissue: refused
]


def _samples() -> list[Sample]:
    return [Sample(mw.parameters(**over), proto) for over, proto in CASES]


def _alone(sample: Sample, times: list[float] = TIMES) -> mw.Result | Exception:
    try:
        return mw.simulate(sample.params, sample.protocol, until=UNTIL, times=times,
                           throw=False, nodes=NODES)
    except mw.MorphowoundError as exc:
        return exc


def _equal(a: mw.Result | Exception, b: mw.Result | Exception) -> None:
    if isinstance(a, Exception) or isinstance(b, Exception):
        assert type(a) is type(b) and str(a) == str(b)
        return
    assert a.status == b.status and a.message == b.message
    np.testing.assert_array_equal(a.times, b.times)
    for name in a.series:
        np.testing.assert_array_equal(a.series[name], b.series[name], err_msg=name)
    for name in a.fields:
        np.testing.assert_array_equal(a.fields[name], b.fields[name], err_msg=name)
    assert a.end_time == b.end_time
    assert ((np.isnan(a.steady_state_time) and np.isnan(b.steady_state_time))
            or a.steady_state_time == b.steady_state_time)
    same = {k: v for k, v in a.stats.items() if k != "wall_time_s"}
    assert same == {k: v for k, v in b.stats.items() if k != "wall_time_s"}
    assert a.solver["resolution"] == b.solver["resolution"]


@pytest.fixture(scope="module")
def alone() -> list[mw.Result | Exception]:
    return [_alone(s) for s in _samples()]


def test_the_cases_cover_what_the_driver_does_per_run(alone):
    statuses = [r.status.value if isinstance(r, mw.Result) else "refused" for r in alone]
    assert {"success", "failed", "refused"} <= set(statuses)
    refined = [r for r in alone if isinstance(r, mw.Result)
               and len({h["nodes"] for h in r.solver["resolution"]}) > 1]
    assert refined, "no case refines its grid"
    assert any(isinstance(r, mw.Result) and r.stats["nsegments"] > 2 for r in alone)


@pytest.mark.parametrize("engine", ENGINES)
def test_a_batch_gives_bit_for_bit_the_runs_made_alone(engine, alone):
    samples = _samples()

    def one(s: Sample) -> mw.Result | Exception:
        return _alone(s)

    first = map_batched(one, samples, workers=2, engine=engine)  # calls one by one while
    assert batch.prepared(timeout=900)  # the compiled batch loads (or compiles) beside them
    batch.STATS.reset()
    together = map_batched(one, samples, workers=2, engine=engine)
    for a, b in zip(alone, first, strict=True):
        _equal(a, b)
    for a, b in zip(alone, together, strict=True):
        _equal(a, b)
    if engine != "threads":  # the integrator's calls were made in compiled batches
        assert batch.STATS.rounds >= 1 and batch.STATS.largest >= 2
        assert batch.STATS.calls + batch.STATS.direct >= len(samples)


@pytest.mark.parametrize("engine", ("lanes", "prange"))
def test_simulate_many_and_run_samples_use_the_batch_and_equal_single_runs(engine):
    base = mw.parameters()
    names = ("k", "m", "n", "f", "mu", "t_c", "t_m", "q", "A", "a_R", "B")
    design = Design.latin_hypercube(24, {k: (0.5 * base[k], 1.5 * base[k]) for k in names},
                                    seed=19)
    sets = [p for p in design.to_parameters(base) if isinstance(p, mw.Parameters)]
    assert len(sets) >= 8
    simulate_many(sets[:4], until=UNTIL, times=TIMES, workers=2, engine=engine, nodes=NODES)
    assert batch.prepared(timeout=900)
    batch.STATS.reset()
    many = simulate_many(sets, until=UNTIL, times=TIMES, workers=2, engine=engine,
                         nodes=NODES)
    assert batch.STATS.calls >= len(sets) // 2
    for p, r in zip(sets, many, strict=True):
        _equal(_alone(Sample(p)), r)
    outs = run_samples([Sample(p) for p in sets], until=UNTIL, times=TIMES[1:], workers=2,
                       engine=engine, nodes=NODES)
    for p, o in zip(sets, outs, strict=True):
        one = _alone(Sample(p), TIMES[1:])
        if isinstance(one, Exception):  # refused when it ran (no recoiled equilibrium)
            assert o.status == "failed" and o.message == str(one)
            continue
        ref = batch.outcome_of(one, np.array(TIMES[1:]), batch.SERIES)
        assert o.status == ref.status and o.message == ref.message
        for name in batch.SERIES:
            np.testing.assert_array_equal(o.series[name], ref.series[name])


def test_an_error_of_one_item_stops_the_batch_and_is_raised_without_a_hang():
    samples = _samples()[:6]

    def one(s: Sample) -> mw.Result | Exception:
        if s is samples[3]:
            raise KeyError("a bug in the driver")
        return _alone(s)

    before = threading.active_count()
    with pytest.raises(KeyError, match="a bug in the driver"):
        map_batched(one, samples, workers=2, engine="lanes")
    assert threading.active_count() == before  # every thread of the batch ended


def test_progress_is_called_from_the_callers_thread_for_every_sample():
    seen: list[tuple[int, int, bool]] = []
    main = threading.current_thread()
    samples = _samples()[:4]
    map_batched(_alone, samples, workers=2, engine="lanes",
                progress=lambda d, n: seen.append((d, n, threading.current_thread() is main)))
    assert [d for d, _, _ in seen] == [1, 2, 3, 4]
    assert all(n == 4 and here for _, n, here in seen)


def test_no_run_waits_on_the_batch_compile(monkeypatch):
    """Until its compiled batch is ready, a lane makes its calls one by one: a batch whose
    compile never finishes still runs every sample, bit for bit."""
    monkeypatch.setattr(batch, "_PREPARED", {})
    monkeypatch.setattr(batch, "_prepare", lambda K, key, call: None)  # never ready
    batch.STATS.reset()
    samples = _samples()[:5]
    together = map_batched(_alone, samples, workers=2, engine="lanes")
    assert batch.STATS.rounds == 0 and batch.STATS.direct >= len(samples)
    for s, r in zip(samples, together, strict=True):
        _equal(_alone(s), r)


def test_an_unknown_engine_is_refused_with_its_name_and_the_choices():
    with pytest.raises(mw.ParameterError, match=r"engine = 'gpu'.*lanes, prange, threads") as e:
        map_batched(_alone, _samples()[:2], workers=2, engine="gpu")
    assert e.value.name == "engine" and e.value.value == "gpu"


def test_a_samples_outcome_is_that_of_its_full_run(alone):
    # run_sample reduces a run through simulation.simulate_series (no Result built): the
    # same status, message and series, bit for bit, as outcome_of(simulate(...)), for every
    # kind of run of CASES (refined, closed, failed, refused, with cuts and a halt)
    t_out = np.array(TIMES)
    for sample, full in zip(_samples(), alone, strict=True):
        for warn in (False, True):
            o = batch.run_sample(sample, t_out, UNTIL, batch.AVAILABLE,
                                 {"nodes": NODES, "warn": warn})
            if isinstance(full, Exception):
                assert o.status == "failed" and o.message == str(full)
                continue
            ref = batch.outcome_of(full, t_out, batch.AVAILABLE)
            assert (o.status, o.message) == (ref.status, ref.message)
            assert o.steady_state_time == ref.steady_state_time or (
                np.isnan(o.steady_state_time) and np.isnan(ref.steady_state_time))
            for name in batch.AVAILABLE:
                np.testing.assert_array_equal(o.series[name], ref.series[name], err_msg=name)


def test_simulate_series_refuses_what_it_cannot_honour():
    from morphowound.simulation import simulate_series

    p = mw.parameters()
    for bad in ({"throw": True}, {"warn": True}):
        with pytest.raises(mw.ParameterError, match=next(iter(bad))):
            simulate_series(p, outputs=["wound_radius"], **bad)
    with pytest.raises(mw.ParameterError, match="outputs"):
        simulate_series(p, outputs=["wound_area"])
    with pytest.raises(mw.ParameterError, match="outputs"):
        simulate_series(p, outputs="wound_radius")
