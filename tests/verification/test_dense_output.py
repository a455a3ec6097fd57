"""The dense output (issue 18, item 1): ``Result.sol(t)`` evaluates a run at any time from
the Radau IIA steps it took (their collocation polynomials), as an output at t would be.

Independent checks: output times do not change the steps (radau never shortens a step for
an output), so the dense output at t must equal, to round-off, a run that had t among its
output times; and against a run at rtol = 1e-10 it must keep the default run's
documented accuracy at outputs (1e-6 mm in the wound radius, docs/numerics.md; measured
3.8e-7 mm over 200 random times).
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import morphowound as mw
from morphowound.result import FIELD_NAMES, SERIES_NAMES

TIMES = np.sort(np.random.default_rng(1).uniform(0.0, 25.0, 40))


@pytest.fixture(scope="module")
def run() -> mw.Result:
    return mw.simulate(mw.parameters())


@pytest.fixture(scope="module")
def protocol_run() -> mw.Result:  # a load window, a cut and a halt: pieces on two grids
    protocol = mw.Protocol((mw.AxialCondition("load", 10.0, 2.0, 5.0),
                            mw.Cut(radius=3.0, time=8.0), mw.Halt(20.0)))
    return mw.simulate(mw.parameters(k=0.3), protocol, until=25.0,
                       times=[0.0, 2.0, 5.0, 8.0, 12.0, 20.0, 25.0])


def _same_as_outputs(res: mw.Result, ds) -> None:
    """Equal to round-off: the same polynomial of the same step, evaluated by NumPy here and
    by the compiled kernel for the outputs (and an output at a step's end is its state)."""
    for name in SERIES_NAMES:
        np.testing.assert_allclose(ds[name].values, res.series[name], rtol=1e-13,
                                   atol=1e-13, err_msg=name)
    for name in FIELD_NAMES:
        np.testing.assert_allclose(ds[name].values, res.fields[name], rtol=1e-13, atol=1e-13,
                                   err_msg=name)


def test_at_the_output_times_it_is_the_outputs(run, protocol_run) -> None:
    _same_as_outputs(run, run.sol(run.times))
    _same_as_outputs(protocol_run, protocol_run.sol(protocol_run.times))


def test_between_outputs_it_is_a_run_with_that_output_time(run, protocol_run) -> None:
    with_times = mw.simulate(mw.parameters(), times=TIMES)
    _same_as_outputs(with_times, run.sol(TIMES))
    ts = np.array([1.3, 3.7, 7.99, 8.0, 9.1, 14.5, 21.0])
    again = mw.simulate(mw.parameters(k=0.3), mw.Protocol((
        mw.AxialCondition("load", 10.0, 2.0, 5.0), mw.Cut(radius=3.0, time=8.0),
        mw.Halt(20.0))), until=25.0, times=ts)
    _same_as_outputs(again, protocol_run.sol(ts))


def test_it_keeps_the_run_accuracy_against_a_tight_run(run) -> None:
    tight = mw.simulate(mw.parameters(), rtol=1e-10, times=TIMES)
    err = np.abs(run.sol(TIMES).wound_radius.values - tight.wound_radius)
    assert err.max() < 1e-6


def test_shapes_order_and_the_switch_left_limit(run, protocol_run) -> None:
    one = run.sol(7.3)
    assert one.wound_radius.ndim == 0 and one.T_rr.dims == ("node",)
    assert float(one.time) == 7.3 and one.wound_radius.attrs["units"] == "mm"
    both = run.sol([25.0, 2.0])
    assert list(both.time.values) == [25.0, 2.0]
    assert both.wound_radius.values[0] == run.wound_radius[-1]
    # at the cut (day 8) the output is the left limit: the radius before the cut
    at_cut = protocol_run.sol(8.0)
    i = int(np.flatnonzero(protocol_run.times == 8.0)[0])
    assert float(at_cut.wound_radius) == protocol_run.wound_radius[i]
    assert float(protocol_run.sol(8.0 + 1e-6).wound_radius) > 2.9  # the cut radius


def test_fields_at_any_time(run) -> None:
    with_time = mw.simulate(mw.parameters(), times=[0.0, 7.3, 25.0])
    got = run.fields_at([5.0, 10.0], [7.3, 25.0])
    want = with_time.fields_at([5.0, 10.0], [7.3, 25.0])
    for name in ("r", "T_rr", "T_tt", "gamma_theta"):
        np.testing.assert_allclose(got[name].values, want[name].values, rtol=1e-13, atol=1e-13)


def test_it_refuses_what_it_cannot_give(run) -> None:
    with pytest.raises(mw.ParameterError, match=r"t = 30.0 day lies outside the run \(from 0"):
        run.sol([1.0, 30.0])
    with pytest.raises(mw.ParameterError, match="one time or a list"):
        run.sol([])
    bdf = mw.simulate(mw.parameters(), method="bdf", until=2.0, times=[0.0, 1.0, 2.0])
    assert bdf.dense is None
    with pytest.raises(mw.ParameterError, match="no dense output"):
        bdf.sol(1.5)


def test_it_survives_pickle_and_the_file(run, protocol_run, tmp_path) -> None:
    back = pickle.loads(pickle.dumps(run))
    np.testing.assert_array_equal(back.sol(TIMES).wound_radius.values,
                                  run.sol(TIMES).wound_radius.values)
    ts = np.array([1.3, 8.0, 9.1, 21.0])
    reopened = mw.open_run(protocol_run.to_netcdf(tmp_path / "run.nc"))
    for name in ("wound_radius", "axial_load", "T_rr", "R0"):
        np.testing.assert_array_equal(reopened.sol(ts)[name].values,
                                      protocol_run.sol(ts)[name].values, err_msg=name)


def test_a_run_saved_without_it_reopens_without_it(run, tmp_path) -> None:
    path = tmp_path / "plain.nc"
    run.to_xarray().to_netcdf(path, engine="h5netcdf")  # a file without the record
    plain = mw.open_run(path)
    assert plain.dense is None
    with pytest.raises(mw.ParameterError, match="no dense output"):
        plain.sol(7.3)
    with pytest.raises(mw.ParameterError, match=r"time = 7.3 day is not an output time"):
        plain.fields_at(5.0, 7.3)


def test_fields_at_current_radii_invert_r_of_R0(run) -> None:
    a14 = float(run.sol(14.0).wound_radius)
    ds = run.fields_at(r=[a14, 6.0, 12.0, 300.0], time=[14.0, 7.3])
    assert ds.T_tt.dims == ("time", "r") and ds.R0.attrs["units"] == "mm"
    assert ds.R0.values[0, 0] == pytest.approx(run.fields["R0"][0, 0], abs=1e-10)  # the edge
    assert np.isnan(ds.R0.values[:, 3]).all()  # beyond the outer edge b
    back = run.fields_at(ds.R0.values[0, 1:3], time=14.0)  # and back: r(R0(r)) = r
    np.testing.assert_allclose(back.r.values[0], [6.0, 12.0], rtol=0, atol=1e-10)
    np.testing.assert_allclose(back.T_tt.values[0], ds.T_tt.values[0, 1:3], rtol=1e-10)
    with pytest.raises(mw.ParameterError, match="give the reference radii R0 or the current"):
        run.fields_at([5.0], time=14.0, r=[6.0])
    with pytest.raises(mw.ParameterError, match="give the reference radii R0 or the current"):
        run.fields_at(time=14.0)
