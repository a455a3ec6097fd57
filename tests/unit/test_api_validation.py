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


@pytest.mark.parametrize("backend", ["compiled", "interpreted"])
@pytest.mark.parametrize("values", [{"k": 1e300}, {"m": 1e300}, {"q": 1e-300}, {"q": 1e300}])
def test_overflowing_parameters_fail_as_a_status_without_warnings(values, backend, recwarn):
    """The campaign against main found ZeroDivisionError from compiled code for these: the
    kernels now use NumPy's error model (inf/NaN fail a step) and the interpreted backend
    runs under errstate, so each ends as failed with a message, and nothing is printed."""
    res = mw.simulate(mw.parameters(**values), until=5.0, throw=False, backend=backend)
    assert res.status is mw.Status.FAILED and "t = " in res.message
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]


def test_a_run_to_a_sliver_of_time_keeps_its_start_state():
    """until = 1e-300 once looped for ever (a rejected step was snapped back to the end
    of the segment). Segments up to MIN_SPAN = 1e-9 day keep their state."""
    res = mw.simulate(P, until=1e-300)
    assert res.success and res.wound_radius[-1] == P.A  # the intact edge at t = 0


@pytest.mark.parametrize("step", [lambda t: mw.Halt(t),
                                  lambda t: mw.ParameterChange(t, {"mu": 0.3}),
                                  lambda t: mw.Cut(1.0, t)])
def test_a_step_a_sliver_after_the_start_is_the_step_just_after_it(step):
    """A step at 1e-300 day (a sliver segment before it, skipped) gives the run of the
    same step at 1e-7 day (a segment integrated by Radau): within 1e-6 mm."""
    sliver = mw.simulate(P, mw.Protocol((step(1e-300),)), until=5.0)
    short = mw.simulate(P, mw.Protocol((step(1e-7),)), until=5.0)
    assert sliver.success and short.success
    assert sliver.wound_radius[-1] == pytest.approx(short.wound_radius[-1], abs=1e-6)


def _refused(call, *words):
    with pytest.raises(mw.ParameterError) as info:
        call()
    assert all(w in str(info.value) for w in words), str(info.value)


def test_the_python_api_refuses_wrong_types_naming_the_argument(tmp_path):
    """Cases of the campaign against main that raised AttributeError, TypeError (not
    naming the argument), OverflowError or UnicodeDecodeError."""
    _refused(lambda: mw.solve_reference_state(None), "params", "Parameters")
    _refused(lambda: mw.solve_reference_state({}), "params")
    _refused(lambda: mw.solve_reference_state("bowden2016"), "mw.parameters('bowden2016')")
    _refused(lambda: mw.solve_reference_state(P, material=42), "material", "StrainEnergy")
    _refused(lambda: mw.parameters(None), "parameter set = None")
    _refused(lambda: mw.parameters(42), "parameter set = 42")
    _refused(lambda: mw.parameters(k=10**400), "k", "not finite")
    _refused(lambda: mw.save_parameters(None, tmp_path / "p.toml"), "params = None")
    _refused(lambda: mw.simulate(P, progress=42), "progress = 42")
    _refused(lambda: mw.simulate(P, progress=lambda: None), "progress", "two floats")
    _refused(lambda: mw.Protocol(None), "Protocol steps = None")
    _refused(lambda: mw.Protocol(42), "Protocol steps = 42")
    _refused(lambda: mw.Protocol.from_dict(None), "protocol = None")
    _refused(lambda: mw.Protocol.from_dict({"step": 3}), "must be a list of tables")
    _refused(lambda: mw.Protocol.from_dict({"step": [3]}), "must be a table")
    bad = tmp_path / "p.toml"
    bad.write_bytes(b"\xff\xfe")
    _refused(lambda: mw.Protocol.load(bad), "p.toml", "not UTF-8")
    _refused(lambda: mw.Protocol.load(tmp_path / "none.toml"), "none.toml", "does not exist")
    res = mw.simulate(P, until=1.0)
    for path in ("", str(tmp_path) + "/"):
        _refused(lambda path=path: res.to_netcdf(path), "not a file name")
    assert list(tmp_path.iterdir()) == [bad]


def test_a_huge_geometry_is_refused_without_numpy_warnings(recwarn):
    with pytest.raises(mw.MorphowoundError):
        mw.solve_reference_state(mw.parameters(B=1e300))
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]
