"""Results as objects (issue 18, item 1, without dense output in time): a saved run reopens
as the Result that was saved; series and fields are attributes dir() lists, a typo gets a
"did you mean"; the Dataset has a node coordinate, R0 one-dimensional on request for a run
with one grid, parameters one attribute each, Conventions and history; fields at any R0 of
an output time by the grid's Chebyshev interpolation."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

import morphowound as mw
from morphowound.cli import main
from morphowound.parameters import PARAMETERS
from morphowound.result import CONVENTIONS, FIELD_NAMES, SERIES_NAMES
from morphowound.simulation import tail_tolerance

TIMES = [0.0, 5.0, 10.0, 25.0]


@pytest.fixture(scope="module")
def run() -> mw.Result:
    protocol = mw.Protocol((mw.AxialCondition("load", 10.0, 2.0, 5.0), mw.Halt(20.0)))
    return mw.simulate(mw.parameters(k=0.3), protocol, until=25.0, times=TIMES)


@pytest.fixture(scope="module")
def cut_run() -> mw.Result:  # the cut moves the inner edge: the grid changes at day 10
    return mw.simulate(mw.parameters(), mw.Protocol((mw.Cut(radius=3.0, time=10.0),)),
                       until=15.0, times=[0.0, 5.0, 10.0, 12.0, 15.0])


def _same_arrays(a: dict, b: dict) -> None:
    assert set(a) == set(b)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


@pytest.mark.parametrize("which", ["run", "cut_run"])
def test_a_saved_run_reopens_as_the_result_that_was_saved(which, request, tmp_path) -> None:
    res: mw.Result = request.getfixturevalue(which)
    path = res.to_netcdf(tmp_path / "run.nc")
    back = mw.open_run(path)
    assert isinstance(back, mw.Result)
    np.testing.assert_array_equal(back.times, res.times)
    _same_arrays(back.series, res.series)
    _same_arrays(back.fields, res.fields)
    assert (back.status, back.message) == (res.status, res.message)
    assert back.params == res.params and back.params.name == res.params.name
    assert back.reference == res.reference and back.protocol == res.protocol
    assert back.stats == res.stats and back.solver == res.solver
    assert back.segments == res.segments and back.warnings == res.warnings
    np.testing.assert_array_equal([back.steady_state_time, back.end_time],
                                  [res.steady_state_time, res.end_time])
    # what it writes again is what was written (the time stamp of the history aside)
    a, b = res.to_xarray(), back.to_xarray()
    a.attrs.pop("history")
    b.attrs.pop("history")
    xr.testing.assert_identical(a, b)
    assert back.table(25.0).split("status:")[0] == res.table(25.0).split("status:")[0]


def test_open_run_refuses_a_file_that_is_not_a_run(tmp_path) -> None:
    bad = tmp_path / "bad.nc"
    bad.write_text("not netcdf")
    with pytest.raises(mw.ParameterError, match=r"bad\.nc"):
        mw.open_run(bad)


def test_series_and_fields_are_attributes_dir_lists(run) -> None:
    names = dir(run)
    assert set(SERIES_NAMES) <= set(names) and set(FIELD_NAMES) <= set(names)
    assert "table" in names and "fields_at" in names  # the methods stay listed
    assert run.wound_radius is run.series["wound_radius"] and run.T_rr is run.fields["T_rr"]
    with pytest.raises(AttributeError, match=r"did you mean 'wound_radius'"):
        run.wound_radus  # noqa: B018
    with pytest.raises(AttributeError, match=r"its series: wound_radius"):
        run.zzz  # noqa: B018
    assert not hasattr(run, "__array_interface__")  # dunders stay plain AttributeErrors


def test_the_dataset_has_a_node_coordinate_attributes_and_conventions(run) -> None:
    ds = run.to_xarray()
    n = run.fields["R0"].shape[1]
    np.testing.assert_array_equal(ds["node"].values, np.arange(n))
    assert ds.attrs["Conventions"] == CONVENTIONS
    assert "morphowound.simulate (Python API)" in ds.attrs["history"]
    values = json.loads(ds.attrs["parameters"])  # the JSON stays, for provenance
    units = {p.symbol: p.unit for p in PARAMETERS}
    for symbol, value in values.items():
        assert ds.attrs[f"parameter_{symbol}"] == value
        assert ds.attrs[f"parameter_{symbol}_units"] == units[symbol]
    assert ds.attrs["parameter_k"] == 0.3 and ds.attrs["parameter_mu_units"] == "MPa"
    assert ds.attrs["option_axial"] == run.params.axial


def test_heal_writes_its_command_as_history(tmp_path) -> None:
    out = tmp_path / "h.nc"
    args = ["heal", "--until", "10", "--times", "0,5,10", "--out", str(out)]
    got = CliRunner().invoke(main, args)
    assert got.exit_code == 0, got.output
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        history = ds.attrs["history"]
    assert f"morphowound heal --until 10 --times 0,5,10 --out {out}" in history
    assert mw.open_run(out).history == f"morphowound heal --until 10 --times 0,5,10 --out {out}"


def test_one_grid_gives_a_one_dimensional_r0(run) -> None:
    ds = run.to_xarray(by_radius=True)
    assert ds["R0"].dims == ("R0",) and ds["T_rr"].dims == ("time", "R0")
    np.testing.assert_array_equal(ds["R0"].values, run.fields["R0"][0])
    edge = ds["T_rr"].sel(R0=float(run.fields["R0"][0, 3]), time=10.0)
    assert float(edge) == run.fields["T_rr"][2, 3]
    assert ds["R0"].attrs["units"] == "mm"


def test_a_grid_that_changes_is_not_one_axis(cut_run) -> None:
    with pytest.raises(mw.ParameterError, match=r"grid changes at t = 12 day.*fields_at"):
        cut_run.to_xarray(by_radius=True)


def test_fields_at_the_nodes_are_the_stored_values(run) -> None:
    i = 2
    got = run.fields_at(run.fields["R0"][i], time=TIMES[i])
    assert got["T_tt"].attrs["units"] == "MPa" and got["r"].attrs["units"] == "mm"
    for name in FIELD_NAMES[1:]:
        np.testing.assert_allclose(got[name].values[0], run.fields[name][i], rtol=1e-12,
                                   atol=1e-15, err_msg=name)


def test_fields_between_the_nodes_match_a_finer_run() -> None:
    """The adaptive run keeps each grid's Chebyshev tail below tail_tolerance(rtol) (relative
    to max(1, |values|)); an interpolant's error is of the size of its tail, so between the
    nodes it matches a 48-node run (resolved far beyond) within that tolerance, while
    linear interpolation of the same nodes misses by far more."""
    p = mw.parameters()
    coarse = mw.simulate(p, times=TIMES)
    fine = mw.simulate(p, resolution="fixed", nodes=48, times=TIMES)
    tol = tail_tolerance(1e-6)
    for i, t in enumerate(TIMES[1:], start=1):
        at = fine.fields["R0"][i]
        got = coarse.fields_at(at, time=t)
        for name in FIELD_NAMES[1:]:
            want = fine.fields[name][i]
            scale = max(1.0, float(np.abs(want).max()))
            spectral = float(np.abs(got[name].values[0] - want).max()) / scale
            linear = float(np.abs(np.interp(at, coarse.fields["R0"][i], coarse.fields[name][i])
                                  - want).max()) / scale
            assert spectral < tol, (t, name, spectral)
            assert spectral < 0.1 * linear, (t, name, spectral, linear)


def test_fields_at_every_output_and_radii_cut_away(cut_run) -> None:
    edge_after = float(cut_run.fields["R0"][-1, 0])  # the new inner edge after the cut
    ds = cut_run.fields_at([4.0, 10.0], time=None)
    assert ds.sizes == {"time": 5, "R0": 2}
    r = ds["r"].values
    before = cut_run.times <= 10.0
    assert edge_after > 4.0
    assert np.all(np.isfinite(r[before])) and np.all(np.isnan(r[~before, 0]))
    assert np.all(np.isfinite(r[:, 1]))


def test_fields_at_refuses_what_it_cannot_give(run) -> None:
    with pytest.raises(mw.ParameterError, match=r"t = 30.0 day lies outside the run"):
        run.fields_at(5.0, time=30.0)
    with pytest.raises(mw.ParameterError, match=r"R0 = 30.0 mm lies outside the tissue"):
        run.fields_at([5.0, 30.0], time=5.0)
    with pytest.raises(mw.ParameterError, match="R0"):
        run.fields_at([np.nan], time=5.0)


def test_open_run_is_exported() -> None:
    assert "open_run" in mw.__all__ and callable(mw.open_run)
    assert Path(mw.__file__).exists()
