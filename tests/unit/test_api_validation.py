"""simulate refuses bad arguments before any work, naming the argument (issue 10)."""

from __future__ import annotations

import numpy as np
import pytest

import morphowound as mw

P = mw.parameters()


@pytest.mark.parametrize(("args", "kwargs", "words"), [
    (("bowden2016",), {}, ["params", "mw.parameters('bowden2016')"]),
    ((None,), {}, ["params", "Parameters"]),
    ((P, "x"), {}, ["protocol", "'x'"]),
    ((P,), {"growth": "x"}, ["growth", "GrowthLaw"]),
    ((P,), {"material": "x"}, ["material", "StrainEnergy"]),
    ((P,), {"until": "abc"}, ["until", "'abc'"]),
    ((P,), {"until": 1e300}, ["until", "limit"]),
    ((P,), {"until": float("nan")}, ["until"]),
    ((P,), {"rtol": None}, ["rtol", "None"]),
    ((P,), {"rtol": 0.5}, ["rtol", "1e-2"]),
    ((P,), {"atol": float("inf")}, ["atol", "inf"]),
    ((P,), {"nodes": 10**6}, ["nodes", "160"]),
    ((P,), {"nodes": 3.5}, ["nodes"]),
    ((P,), {"cluster": -1.0}, ["cluster"]),
    ((P,), {"times": "1,2"}, ["times"]),
    ((P,), {"times": [1.0, "a"]}, ["times"]),
    ((P,), {"times": np.linspace(0, 25, 200_001)}, ["times", "100000"]),
    ((P,), {"until": 30000.0, "times": np.linspace(0, 30000, 99_000)}, ["GB", "budget"]),
])
def test_bad_arguments_are_refused_naming_them(args, kwargs, words):
    with pytest.raises(mw.ParameterError) as info:
        mw.simulate(*args, **kwargs)
    assert all(w in str(info.value) for w in words), str(info.value)


def test_long_runs_get_a_bounded_default_output_spacing():
    res = mw.simulate(P, mw.Protocol((mw.Halt(25.0),)), until=1000.0)
    assert res.times.size == 401 and res.times[-1] == 1000.0  # until/400, not 0.25 day
    short = mw.simulate(P, until=10.0)
    assert np.allclose(np.diff(short.times), 0.25)


def test_a_stiff_extreme_fails_cleanly_within_its_time_limit():
    """Issue 10: q = 1e3 once ran for ever (it refines to 160 nodes); the wall-clock limit
    ends it, with status failed and a message saying how far it got, and no exception.
    (k = 1e6, the other one, now leaves the physical domain at once:
    tests/verification/test_physical_domain.py.)"""
    import time

    start = time.perf_counter()
    res = mw.simulate(mw.parameters(q=1e3), throw=False, time_limit=1.0)
    assert time.perf_counter() - start < 10.0  # the deadline's chunks shrink with the grid
    assert res.status is mw.Status.FAILED and "time limit" in res.message
    assert "t = " in res.message and np.all(np.isfinite(res.wound_radius))
    with pytest.raises(mw.ParameterError, match="time_limit"):
        mw.simulate(P, time_limit=0)
    # the limit's chunks resume exactly: the default run is bitwise the same without one
    np.testing.assert_array_equal(mw.simulate(P).wound_radius,
                                  mw.simulate(P, time_limit=None).wound_radius)


@pytest.mark.parametrize(("values", "resolution", "status", "words"), [
    ({"k": 1e3}, "fixed", mw.Status.FAILED, ["physical domain", "gamma_r = 1e+03"]),
    ({"k": 1e6}, "fixed", mw.Status.FAILED, ["physical domain", "gamma_r = 0.001"]),
    ({"mu": 1e10}, "fixed", mw.Status.FAILED, ["wound opened to 1000 times"]),
    ({"eta": 1e300}, "fixed", mw.Status.FAILED, ["step size underflow", "t = 0 day"]),
    ({"f": 1e10}, "adaptive", mw.Status.CLOSED, ["the wound closed", "t = 2.00"]),
])
def test_the_issues_extremes_end_with_a_status_never_a_foreign_exception(
        values, resolution, status, words):
    """Issue 10 found LinAlgError and ZeroDivisionError from the compiled path for these
    (even with throw=False). Each now ends with its own status and reason (on a fixed grid:
    adaptive refinement of such extremes runs into the time limit, whose outcome depends on
    the machine); throw=True raises morphowound's SolverError with the same message."""
    res = mw.simulate(mw.parameters(**values), throw=False, resolution=resolution)
    assert res.status is status
    assert all(w in res.message for w in words), res.message
    assert np.all(np.isfinite(res.wound_radius))
    if status is mw.Status.FAILED:
        with pytest.raises(mw.SolverError, match="t = "):
            mw.simulate(mw.parameters(**values), resolution=resolution)
