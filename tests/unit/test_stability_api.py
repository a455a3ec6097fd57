"""mw.stability's interface: modes, options and their errors, the Dataset's variables and
units, runs of every protocol (the numbers: tests/verification/test_stability.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import morphowound as mw
from morphowound.materials import MooneyRivlin
from morphowound.wrinkling import parse_modes, stability_summary


@pytest.fixture(scope="module")
def run() -> mw.Result:
    return mw.simulate(mw.parameters(f=0.4), until=9.0, times=np.arange(0.0, 9.01, 0.5))


@pytest.mark.parametrize(("given", "expected"), [
    (None, list(range(2, 121))), ("2:5", [2, 3, 4, 5]), ("8,2,4", [2, 4, 8]), (4, [2, 3, 4]),
    (range(3, 6), [3, 4, 5]), ([np.int64(7)], [7]),
])
def test_modes(given, expected):  # type: ignore[no-untyped-def]
    assert parse_modes(given).tolist() == expected


@pytest.mark.parametrize("bad", ["1:4", "2:3000", "a", "", [2.5], [True], 1.5, [], "0"])
def test_bad_modes_name_the_range(bad):  # type: ignore[no-untyped-def]
    with pytest.raises(mw.ParameterError, match="modes") as err:
        parse_modes(bad)
    assert err.value.name == "modes" and "2 ... 2000" in str(err.value.valid)


def test_bad_options(run):  # type: ignore[no-untyped-def]
    with pytest.raises(mw.ParameterError, match="load = 'sticky' is not one of follower, dead"):
        mw.stability(run, 4, load="sticky")
    with pytest.raises(mw.ParameterError, match=r"density = -1 .*\[0.25, 64\]") as err:
        mw.stability(run, 4, density=-1)
    assert err.value.name == "density"
    with pytest.raises(mw.ParameterError, match="result = int is not a run"):
        mw.stability(3, 4)  # type: ignore[arg-type]


def test_the_dataset(run):  # type: ignore[no-untyped-def]
    st = mw.stability(run, "2:24")
    assert st["margin"].dims == ("time", "mode") and st["margin"].shape == (19, 23)
    for name in ("margin", "critical_mode", "critical_margin", "onset_time", "onset_mode",
                 "edge_stretch_ratio", "half_space", "edge_radial", "edge_tangential"):
        assert {"units", "long_name"} <= st[name].attrs.keys(), name
    assert st["onset_time"].attrs["units"] == "day"
    # the critical margin is the least over modes
    np.testing.assert_array_equal(st["critical_margin"].values, st["margin"].min("mode").values)
    # onset between the last stable and first unstable outputs
    onset = float(st["onset_time"])
    crit = st["critical_margin"].values
    i = int(np.nonzero(crit <= 0)[0][0])
    assert st.time.values[i - 1] < onset <= st.time.values[i]
    # the edge shape of the onset mode: cos(n theta), normalised
    n = int(st["onset_mode"])
    edge = st["edge_radial"].values
    assert np.max(np.abs(np.concatenate([edge, st["edge_tangential"].values]))) == \
        pytest.approx(1.0)
    assert np.sum(np.diff(np.sign(edge[np.abs(edge) > 1e-9])) != 0) == 2 * n
    summary = stability_summary(st)
    assert summary["onset_mode"] == n and math.isclose(summary["onset_time"], onset)


def test_a_saved_run_and_the_result_agree(run, tmp_path):  # type: ignore[no-untyped-def]
    path = tmp_path / "run.nc"
    run.to_netcdf(path)
    a = mw.stability(run, [2, 9, 30])
    b = mw.stability(str(path), [2, 9, 30])
    np.testing.assert_array_equal(a["margin"].values, b["margin"].values)


def test_another_law_and_a_halted_run():  # type: ignore[no-untyped-def]
    """Mooney-Rivlin runs are analysed with their own moduli; after a halt (Eq 31) both
    edges are clamped (the outputs carry no contraction stress) and the analysis runs."""
    res = mw.simulate(mw.parameters(material="mooney_rivlin", c2=0.05), until=26.0,
                      times=[5.0, 10.0, 25.5, 26.0], protocol=mw.Protocol([mw.Halt(25.0)]))
    st = mw.stability(res, [2, 6, 30])
    assert np.all(np.isfinite(st["margin"].values))
    held = st["margin"].sel(time=26.0).values
    assert np.all(held > 0)  # clamped edges: stiffer than the loaded annulus
    other = mw.stability(res, [2, 6, 30], material=MooneyRivlin(0.2, 0.0))
    assert not np.allclose(other["margin"].values, st["margin"].values)


def test_a_cut_and_a_load_window():  # type: ignore[no-untyped-def]
    """A rewounding cut (the grid's inner edge moves; the new edge is traction free) and a
    load window (Sec 3.6) are analysed like any run."""
    cut = mw.simulate(mw.parameters(), mw.Protocol([mw.Cut(radius=1.0, time=10.0)]),
                      until=11.0, times=[9.0, 10.5, 11.0])
    st = mw.stability(cut, [2, 8, 40])
    assert np.all(np.isfinite(st["margin"].values))
    assert np.all(st["margin"].sel(time=slice(10.5, 11.0)).values > 0.5)  # stress released
    load = mw.simulate(mw.parameters(), mw.Protocol([mw.AxialCondition(
        kind="load", value=10.0, start=2.0, end=8.0)]), until=8.0, times=[4.0, 6.0, 8.0])
    assert np.all(np.isfinite(mw.stability(load, [2, 8, 40])["margin"].values))
