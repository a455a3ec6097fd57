"""Many runs at once (analyses/studies.py): order, failures, executors, bookkeeping.

Every study result here is checked against runs made directly with
:func:`morphowound.simulate`, so a mix-up of runs, parameters or fractions shows up as a
wrong number. The runs are short (one output time) so the file takes a few seconds.
"""

from __future__ import annotations

import dataclasses
import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import morphowound as mw
from morphowound.analyses.studies import Run, RunSummary, one_at_a_time, simulate_each, summarise

BASE = mw.parameters()  # bowden2016: k = 0.2, f = 0.2, q = 0.002, t_c = 2, t_m = 14
T25 = [25.0]
#: a cut outside the tissue: refused when the run reaches it
CUT_OUTSIDE = Run(BASE, mw.Protocol((mw.Cut(50.0, 10.0),)))


def _a25(params: mw.Parameters, protocol: mw.Protocol | None = None, **kw) -> float:
    """a(25) [mm] of a direct run."""
    return float(mw.simulate(params, protocol, until=25.0, times=T25, **kw).wound_radius[-1])


@pytest.fixture(scope="module")
def direct() -> dict[float, float]:
    """a(25) of direct runs, keyed by k."""
    return {k: _a25(BASE.with_values(k=k)) for k in (0.1, 0.2, 0.4)}


# --------------------------------------------------------------------------- simulate_each


def test_results_come_back_in_the_order_of_the_runs(direct):
    runs = [BASE.with_values(k=0.4), Run(BASE), Run(BASE.with_values(k=0.1))]
    out = simulate_each(runs, ["wound_radius"], until=25.0, times=T25)
    assert all(isinstance(s, RunSummary) for s in out)
    got = [s.values["wound_radius"] for s in out]
    assert got == pytest.approx([direct[0.4], direct[0.2], direct[0.1]], rel=1e-12)
    assert len({round(g, 6) for g in got}) == 3  # the runs differ, so the order is tested
    assert [s.status for s in out] == ["success"] * 3
    assert all(s.message == "the run reached the end time" for s in out)


def test_a_refused_or_failed_run_gives_nan_and_says_why_and_the_others_succeed(direct):
    runs = [BASE, CUT_OUTSIDE, BASE.with_values(k=50.0), BASE.with_values(k=0.4)]
    # k = 50: gamma_r at the edge reaches 1000 (the physical domain's bound) at t = 5.3 day
    out = simulate_each(runs, ["wound_radius", "net_volume_change"], until=25.0,
                        times=[5.0, 25.0], resolution="fixed")
    assert [s.status for s in out] == ["success", "failed", "failed", "success"]
    for s in out[1:3]:
        assert set(s.values) == {"wound_radius", "net_volume_change"}
        assert all(math.isnan(v) for v in s.values.values())
    assert "Cut radius = 50 mm" in out[1].message and "outside the tissue" in out[1].message
    assert "left the model's physical domain at t = 5.3" in out[2].message
    for s, k in ((out[0], 0.2), (out[3], 0.4)):
        assert all(math.isfinite(v) for v in s.values.values())
        assert s.values["wound_radius"] == pytest.approx(direct[k], rel=1e-9)  # fixed grid


def test_a_thread_pool_gives_exactly_the_values_of_the_serial_runs():
    runs = [BASE.with_values(k=0.4), CUT_OUTSIDE, BASE, BASE.with_values(f=0.3, mu=0.25)]
    outputs = ["wound_radius", "net_volume_change", "mean_gamma_r"]
    serial = simulate_each(runs, outputs, until=25.0, times=T25)
    calls: list[tuple[int, int]] = []
    with ThreadPoolExecutor(2) as pool:
        threaded = simulate_each(runs, outputs, until=25.0, times=T25, executor=pool,
                                 chunk_size=1, progress=lambda d, n: calls.append((d, n)))
        chunked = simulate_each(runs, outputs, until=25.0, times=T25, executor=pool,
                                chunk_size=3)
    assert calls == [(1, 4), (2, 4), (3, 4), (4, 4)]
    assert chunked[0].values == serial[0].values
    assert [s.status for s in threaded] == [s.status for s in serial]
    assert [s.message for s in threaded] == [s.message for s in serial]
    values = [[s.values[o] for o in outputs] for s in serial]
    np.testing.assert_array_equal([[s.values[o] for o in outputs] for s in threaded], values)
    assert np.isnan(values[1]).all() and np.isfinite(np.delete(values, 1, axis=0)).all()


def test_progress_is_called_once_per_run_with_done_and_total():
    calls: list[tuple[int, int]] = []
    simulate_each([BASE, BASE.with_values(k=0.4), CUT_OUTSIDE], "wound_radius", until=25.0,
                  times=T25, progress=lambda d, n: calls.append((d, n)))
    assert calls == [(1, 3), (2, 3), (3, 3)]


def test_a_single_output_name_is_one_output_not_its_letters():
    (s,) = simulate_each([BASE], "wound_radius", until=25.0, times=T25)
    assert list(s.values) == ["wound_radius"]


@pytest.mark.parametrize(("outputs", "match"), [
    (["wound_radius", "radius"], r"output 'radius' is not a scalar output.*wound_radius"),
    (["T_rr"], r"output 'T_rr'"),  # a field, not a series
    (["R0"], r"output 'R0'"),
    ([], "at least one output"),
])
def test_bad_outputs_are_refused_before_any_run(outputs, match):
    calls: list[tuple[int, int]] = []
    with pytest.raises(mw.ParameterError, match=match):
        simulate_each([BASE], outputs, progress=lambda d, n: calls.append((d, n)))
    assert calls == []


@pytest.mark.parametrize(("runs", "match"), [
    ([BASE, {"k": 0.2}], r"runs\[1\] = \{'k': 0.2\} is not a Parameters object"),
    ([Run("bowden2016")], r"runs\[0\] = 'bowden2016' is not a Parameters object"),
])
def test_runs_that_are_not_parameters_are_refused_before_any_run(runs, match):
    calls: list[tuple[int, int]] = []
    with pytest.raises(mw.ParameterError, match=match):
        simulate_each(runs, ["wound_radius"], progress=lambda d, n: calls.append((d, n)))
    assert calls == []


# --------------------------------------------------------------------------- summarise


def test_summarise_gives_nan_for_series_of_a_run_that_ended_early(direct):
    res = mw.simulate(BASE.with_values(k=50.0), until=25.0, times=[5.0, 10.0, 25.0],
                      resolution="fixed", throw=False)
    # the run failed after day 5: it has an output there, but not at the end time
    assert res.status is mw.Status.FAILED and res.times.tolist() == [5.0]
    assert np.isfinite(res.wound_radius).all()
    out = summarise(res, ["wound_radius", "tissue_volume", "steady_state_time"])
    assert all(math.isnan(v) for v in out.values()), out
    # a closed wound ends early too: its series outputs are NaN
    ok = mw.simulate(BASE, until=25.0, times=T25)
    closed = dataclasses.replace(ok, status=mw.Status.CLOSED)
    assert math.isnan(summarise(closed, ["wound_radius"])["wound_radius"])
    assert summarise(ok, ["wound_radius"])["wound_radius"] == pytest.approx(direct[0.2],
                                                                           rel=1e-12)


def test_summarise_of_a_remodelling_run_gives_its_steady_state_time(direct):
    proto = mw.Protocol((mw.Halt(25.0, "paper", stop_at_steady_state=True),))
    (s,) = simulate_each([Run(BASE, proto)], ["wound_radius", "steady_state_time"],
                         until=400.0, times=T25)
    assert s.status == "success" and "steady state" in s.message
    # the output at the halt is the healing run's a(25) (the left limit at the switch)
    assert s.values["wound_radius"] == pytest.approx(direct[0.2], rel=1e-9)
    assert 25.0 < s.values["steady_state_time"] < 400.0
    # a healing run never reaches steady state
    (h,) = simulate_each([BASE], ["steady_state_time"], until=25.0, times=T25)
    assert math.isnan(h.values["steady_state_time"])


# --------------------------------------------------------------------------- one_at_a_time


@pytest.fixture(scope="module")
def whole_run():
    """k and q (by its name, the drag) changed by -50 % and +25 % for the whole run."""
    return one_at_a_time(BASE, ["k", "drag_coefficient"], (-0.5, 0.25),
                         outputs=["wound_radius", "net_volume_change"], times=T25)


def test_one_at_a_time_values_are_base_times_one_plus_fraction(whole_run):
    ds = whole_run
    assert ds.parameter.values.tolist() == ["k", "q"]
    assert ds.fraction.values.tolist() == [-0.5, 0.25]
    np.testing.assert_allclose(ds.value.values, [[0.1, 0.25], [0.001, 0.0025]], rtol=1e-15)
    np.testing.assert_array_equal(ds.base_value.values, [0.2, 0.002])
    assert (ds.status.values == "success").all()
    assert ds.attrs["failed_runs"] == "none" and ds.attrs["base_status"] == "success"
    assert math.isnan(ds.attrs["change_at_day"]) and ds.attrs["until_day"] == 25.0
    for name in ("wound_radius", "net_volume_change", "value", "status", "base_value",
                 "parameter", "fraction", "wound_radius_base"):
        assert ds[name].attrs["units"] and ds[name].attrs["long_name"], name
    assert ds.wound_radius.attrs["units"] == "mm"


def test_one_at_a_time_each_cell_is_its_own_whole_run_change(whole_run):
    ds = whole_run
    cells = {("k", -0.5): {"k": 0.1}, ("k", 0.25): {"k": 0.25},
             ("q", -0.5): {"q": 0.001}, ("q", 0.25): {"q": 0.0025}}
    got = []
    for (name, fr), change in cells.items():
        res = mw.simulate(BASE.with_values(**change), until=25.0, times=T25)
        cell = ds.sel(parameter=name, fraction=fr)
        assert float(cell.wound_radius) == pytest.approx(res.wound_radius[-1], rel=1e-12)
        assert float(cell.net_volume_change) == pytest.approx(res.net_volume_change[-1],
                                                              rel=1e-12)
        got.append(float(cell.wound_radius))
    assert len({round(g, 6) for g in got}) == 4  # every cell differs: a mix-up would show
    base = mw.simulate(BASE, until=25.0, times=T25)
    assert float(ds.wound_radius_base) == pytest.approx(base.wound_radius[-1], rel=1e-12)
    assert float(ds.net_volume_change_base) == pytest.approx(base.net_volume_change[-1],
                                                             rel=1e-12)


def test_a_change_from_t_c_equals_the_whole_run_change_and_a_later_one_does_not():
    fractions = (-0.5, 0.5)
    whole = one_at_a_time(BASE, ["k"], fractions, times=T25)
    # growth and contraction start at t_c = 2 day: k acts from then on only
    from_t_c = one_at_a_time(BASE, ["k"], fractions, change_at=2.0, times=T25)
    later = one_at_a_time(BASE, ["k"], fractions, change_at=10.0, times=T25)
    assert from_t_c.attrs["change_at_day"] == 2.0
    np.testing.assert_array_equal(from_t_c.value.values, whole.value.values)
    np.testing.assert_allclose(from_t_c.wound_radius.values, whole.wound_radius.values,
                               rtol=1e-10, atol=0)
    assert np.all(np.abs(later.wound_radius.values - whole.wound_radius.values) > 1e-4)
    # the change did act: every varied run differs from the base run
    base = float(whole.wound_radius_base)
    assert float(later.wound_radius_base) == base == float(from_t_c.wound_radius_base)
    assert np.all(np.abs(later.wound_radius.values - base) > 1e-4)


def test_a_failed_run_of_a_study_is_nan_and_named():
    # k = 0.2 * 250 = 50: gamma_r leaves the physical domain (1000) on day 5.3
    ds = one_at_a_time(BASE, ["k"], (0.5, 249.0), times=[5.0, 25.0], resolution="fixed")
    assert ds.status.values.tolist() == [["success", "failed"]]
    assert np.isfinite(float(ds.wound_radius.sel(parameter="k", fraction=0.5)))
    assert np.isnan(float(ds.wound_radius.sel(parameter="k", fraction=249.0)))
    assert ds.attrs["base_status"] == "success" and np.isfinite(float(ds.wound_radius_base))
    assert "'k'" in ds.attrs["failed_runs"] and "physical domain at t = 5.3" in ds.attrs[
        "failed_runs"]


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"names": ["mu", "shear_modulus"]}, r"\['mu', 'shear_modulus'\] name a parameter twice"),
    ({"names": ["axial"]}, r"'axial' is an option, not a parameter"),
    ({"names": ["k", "no_such_rate"]}, r"unknown parameter 'no_such_rate'"),
    ({"names": ["k"], "fractions": (-1.0,)}, r"fractions = \[-1.0\] must be finite numbers > -1"),
    ({"names": ["k"], "fractions": (0.1, -1.5)}, r"fractions = \[0.1, -1.5\]"),
    ({"names": ["k"], "fractions": (0.1, np.nan)}, r"fractions = \[0.1, nan\]"),
    ({"names": ["k"], "fractions": ()}, r"fractions = \[\]"),
    ({"names": ["k"], "outputs": ["speed"]}, r"output 'speed'"),
])
def test_one_at_a_time_refuses_bad_studies_before_any_run(kwargs, match):
    calls: list[tuple[int, int]] = []
    with pytest.raises(mw.ParameterError, match=match):
        one_at_a_time(BASE, progress=lambda d, n: calls.append((d, n)), times=T25, **kwargs)
    assert calls == []


def test_summarise_gives_nan_when_the_run_stopped_before_the_requested_time():
    """A remodelling run that stops at steady state (day 135) before the last output time
    asked for (day 300) must not report its day-100 value as the day-300 one."""
    from morphowound.analyses.studies import summarise

    r = mw.simulate(mw.parameters(), mw.Protocol((mw.Halt(25.0, "paper",
                                                          stop_at_steady_state=True),)),
                    until=400.0, times=[25.0, 100.0, 200.0, 300.0], throw=False)
    assert r.times[-1] == 100.0
    out = summarise(r, ["mean_gamma_theta", "steady_state_time"], at=300.0)
    assert np.isnan(out["mean_gamma_theta"]) and 130.0 < out["steady_state_time"] < 140.0
    assert summarise(r, ["mean_gamma_theta"], at=100.0)["mean_gamma_theta"] == r.series[
        "mean_gamma_theta"][-1]


def test_simulate_each_refuses_options_it_cannot_honour():
    from morphowound.analyses.studies import simulate_each

    with pytest.raises(mw.ParameterError, match="throw"):
        simulate_each([mw.parameters()], ["wound_radius"], throw=True)
