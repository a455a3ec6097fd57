"""Calibration: fits recover known parameters from synthetic data (radius and area), flat
directions come out non-identifiable, bad data files are refused with line and column.

The synthetic data are runs of the model itself with known parameters (k = 0.25,
f = 0.22) and seeded Gaussian noise, so the truth is known; each check could fail for a
real defect (a wrong threshold, weights, Jacobian or observable would move the
estimates or the intervals off the truth or off their linearised widths).
"""

from __future__ import annotations

import json
import math
import textwrap
from pathlib import Path

import numpy as np
import pytest

import morphowound as mw
from morphowound import ParameterError
from morphowound.inference.calibration import (
    CAP_FACTOR,
    ForwardModel,
    WoundData,
    fit,
    fit_bounds,
    parse_bounds,
    read_wound_data,
    wound_data_from_table,
)

TRUTH = {"k": 0.25, "f": 0.22}


def _radius(params: mw.Parameters, days: np.ndarray, protocol=None) -> np.ndarray:
    res = mw.simulate(params, protocol, until=float(days.max()), times=days)
    return res.series["wound_radius"]


@pytest.fixture(scope="module")
def truth() -> mw.Parameters:
    return mw.parameters(**TRUTH)


@pytest.fixture(scope="module")
def radius_fit(truth):
    """Daily radii on days 1-25, noise sd 0.01 mm."""
    days = np.arange(1.0, 26.0)
    rng = np.random.default_rng(20160419)
    y = _radius(truth, days) + rng.normal(0.0, 0.01, days.size)
    data = {"day": days, "radius": y, "sd": np.full(days.size, 0.01)}
    return fit(data, ["k", "f"], starts=2, seed=1)


@pytest.fixture(scope="module")
def area_fit(truth):
    """Four wounds, areas on days 7, 14, 21 and 25 with 10 % noise (sd column 10 %)."""
    days = np.array([7.0, 14.0, 21.0, 25.0])
    area = math.pi * _radius(truth, days) ** 2
    rng = np.random.default_rng(7)
    rows: dict[str, list] = {"wound": [], "day": [], "area": [], "sd": []}
    for w in ("w1", "w2", "w3", "w4"):
        rows["wound"] += [w] * days.size
        rows["day"] += days.tolist()
        rows["area"] += (area * (1.0 + 0.1 * rng.standard_normal(days.size))).tolist()
        rows["sd"] += (0.1 * area).tolist()
    return fit(rows, ["k", "f"], starts=2, seed=2)


def _check_recovers_truth(result) -> None:
    assert result.status == "success", result.message
    for name, true in TRUTH.items():
        est, se = result.estimates[name], result.standard_errors[name]
        lo, hi = result.intervals[name]
        assert lo is not None and hi is not None
        assert lo < est < hi
        assert lo < true < hi, (name, lo, true, hi)
        assert abs(est - true) < 3.0 * se
        # the profile interval of a nearly linear problem is about the Wald interval
        z = math.sqrt(result.threshold)
        assert (hi - lo) == pytest.approx(2 * z * se, rel=0.25)


def test_radius_fit_recovers_the_parameters_within_its_intervals(radius_fit):
    r = radius_fit
    _check_recovers_truth(r)
    assert r.n_data == 25 and r.sd_source == "column"
    # weighted residuals of the right size: chi2 ~ n - p
    dof = r.n_data - 2
    assert abs(r.chi2 - dof) < 4 * math.sqrt(2 * dof)
    assert r.residuals == pytest.approx((r.fitted - r.data.value) / 0.01)
    # k and f trade off (more growth or more contraction both close the wound)
    assert -0.99 < r.correlation[0, 1] < -0.5
    assert np.allclose(r.correlation, r.correlation.T) and np.allclose(np.diag(r.correlation), 1)


def test_the_profiles_have_their_minimum_at_the_estimate_and_cross_the_threshold(radius_fit):
    for name, prof in radius_fit.profiles.items():
        assert prof.statistic.min() == pytest.approx(0.0, abs=1e-6)
        assert prof.values[np.argmin(prof.statistic)] == pytest.approx(
            radius_fit.estimates[name])
        assert prof.statistic[0] >= prof.threshold and prof.statistic[-1] >= prof.threshold
        lo, hi = prof.interval
        assert prof.values[0] <= lo and hi <= prof.values[-1]
        other = next(n for n in radius_fit.names if n != name)
        assert prof.others[other].shape == prof.values.shape


def test_the_fit_at_the_estimates_is_the_model(radius_fit):
    """fitted equals a fresh run at the estimates (the data days, the base set)."""
    days = radius_fit.data.day
    a = _radius(radius_fit.params, days)
    assert radius_fit.fitted == pytest.approx(a, abs=1e-9)


def test_area_fit_of_several_wounds_recovers_the_parameters(area_fit):
    r = area_fit
    _check_recovers_truth(r)
    assert r.data.wounds == ("w1", "w2", "w3", "w4") and r.data.observables == ("area",)
    # the area is pi a^2 of the run
    days = np.unique(r.data.day)
    area = math.pi * _radius(r.params, days) ** 2
    assert r.fitted[:4] == pytest.approx(area, rel=1e-9)
    curves = r.curves(days)
    assert curves["w2"][1]["area"] == pytest.approx(area, rel=1e-9)


def test_a_parameter_that_does_not_act_before_the_last_day_is_not_identifiable(truth):
    """Contraction starts at t_c = 2 day: data up to day 2 cannot tell f. The recoil fixes
    the drag q, which is identifiable from the same data."""
    days = np.array([0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 1.5, 2.0])
    rng = np.random.default_rng(3)
    y = _radius(truth, days) + rng.normal(0.0, 0.01, days.size)
    r = fit({"day": days, "radius": y, "sd": [0.01] * days.size}, ["q", "f"], starts=1)
    assert r.status == "non_identifiable"
    assert r.non_identifiable == ("f",)
    assert r.intervals["f"] == (None, None)
    assert math.isinf(r.standard_errors["f"]) and math.isnan(r.correlation[0, 1])
    assert "f is not identifiable on both sides" in r.message
    lo, hi = r.intervals["q"]
    assert lo is not None and hi is not None and lo < truth.q < hi
    assert np.all(np.abs(r.profiles["f"].statistic) < 1e-9)  # flat, to the bounds
    assert r.profiles["f"].values[[0, -1]] == pytest.approx(list(r.bounds["f"]))
    out = r.to_json()
    assert out["intervals"]["f"] == [None, None] and out["non_identifiable"] == ["f"]
    json.dumps(out, allow_nan=False)


def test_an_estimated_sd_uses_the_residuals(truth):
    """No sd: the unweighted fit, sd = sqrt(RSS/(n - p)), profiles with sd a nuisance."""
    days = np.arange(3.0, 26.0, 2.0)
    rng = np.random.default_rng(11)
    y = _radius(truth, days) + rng.normal(0.0, 0.02, days.size)
    r = fit({"day": days, "radius": y}, ["f"], base=truth, starts=1)
    assert r.sd_source == "estimated"
    rss = float(np.sum((r.fitted - y) ** 2))
    assert r.sd[0] == pytest.approx(math.sqrt(rss / (days.size - 1)), rel=1e-9)
    assert 0.01 < r.sd[0] < 0.04
    lo, hi = r.intervals["f"]
    assert lo < truth.f < hi
    # D = n ln(RSS/RSS_min) = n ln(1 + z^2/(n - p)) crosses 3.84 near z = 2.04 here
    assert (hi - lo) == pytest.approx(2 * 2.04 * r.standard_errors["f"], rel=0.2)
    assert r.status == "success"


# -- the model evaluations -----------------------------------------------------------------
def test_each_wound_runs_its_own_protocol(truth):
    """A rewounded wound and a healing one share the parameters, not the run."""
    cut = mw.Protocol((mw.Cut(radius=2.5, time=10.0),))
    days = np.array([5.0, 10.0, 12.0, 15.0])
    data = WoundData(np.concatenate([days, days]), np.ones(8), np.full(8, 0.1),
                     ("radius",) * 8, ("plain",) * 4 + ("cut",) * 4,
                     tuple(f"row {i}" for i in range(8)))
    model = ForwardModel(data, ("k",), truth, {"plain": None, "cut": cut}, 15.0, data.sd, {})
    (values,) = model.predict_many([np.array([truth.k])], workers=2)
    assert values[:4] == pytest.approx(_radius(truth, days), abs=1e-12)
    assert values[4:] == pytest.approx(_radius(truth, days, cut), abs=1e-12)
    assert values[6] > values[2]  # the cut reopened the wound
    assert len(model.groups) == 2 and model.runs == 2


def test_a_refused_parameter_set_gives_a_large_residual_not_a_crash(truth):
    data = WoundData(np.array([5.0, 10.0]), np.array([3.0, 2.0]), np.array([0.1, 0.1]),
                     ("radius", "radius"), ("1", "1"), ("row 1", "row 2"))
    model = ForwardModel(data, ("f",), truth, {}, 10.0, data.sd, {})
    (r, failed), (r_ok, ok_failed) = model.residuals_many([np.array([-1.0]),
                                                            np.array([0.2])], workers=1)
    assert failed and not ok_failed
    assert np.all(r > 10 * np.abs(r_ok).max())
    assert model.failed == 1


def test_bounds_come_from_the_physical_ranges(truth):
    b = fit_bounds(["k", "f", "mu", "t_m"], truth)
    assert b["k"] == (0.0, CAP_FACTOR * 0.25)  # k > 0: capped at 10x the base value
    assert b["f"] == (0.0, 1.325) and b["mu"] == (0.02, 0.52) and b["t_m"] == (5.0, 14.0)
    assert fit_bounds(["k"], truth, {"k": (0.1, 0.5)}) == {"k": (0.1, 0.5)}
    with pytest.raises(ParameterError, match="not free"):
        fit_bounds(["k"], truth, {"f": (0.1, 0.5)})
    with pytest.raises(ParameterError, match="low must be below high"):
        fit_bounds(["k"], truth, {"k": (0.5, 0.1)})
    with pytest.raises(ParameterError, match="give bounds"):
        fit_bounds(["c2"], truth)  # c2 = 0 gives no cap
    assert parse_bounds(["k=0.1,0.4"]) == {"k": (0.1, 0.4)}
    with pytest.raises(ParameterError, match="NAME=LOW,HIGH"):
        parse_bounds(["k=0.1"])


def test_bad_fit_arguments_are_refused(truth):
    data = {"day": [5.0, 10.0, 15.0], "radius": [3.0, 2.0, 1.5], "sd": [0.1] * 3}
    for kwargs, words in [
        (dict(free=["k", "k"]), "repeats"),
        (dict(free=["axial"]), "option"),
        (dict(free=["nonsense"]), "unknown parameter"),
        (dict(free=["k"], level=1.5), "level"),
        (dict(free=["k"], sd=-1.0), "sd"),
        (dict(free=["k"], until=10.0), "until"),
        (dict(free=["k"], protocol={"2": None}), "wound '2'"),
        (dict(free=["k"], protocol=mw.Protocol((mw.Cut(radius=2.0, time=20.0),))),
         "would not act"),
        (dict(free=["k", "f", "mu", "q"]), "3 data points"),
    ]:
        with pytest.raises(ParameterError, match=words):
            fit(data, base=truth, **kwargs)


# -- data files ----------------------------------------------------------------------------
def _file(tmp_path: Path, text: str, name: str = "data.csv") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text).lstrip("\n"))
    return path


def test_a_data_file_reads_with_wounds_comments_and_the_long_format(tmp_path):
    path = _file(tmp_path, """
        # synthetic example
        wound,day,radius,sd
        A,5,3.1,0.05

        A,10,2.2,0.05
        B,5,3.0,0.04
    """)
    d = read_wound_data(path)
    assert d.wounds == ("A", "B") and d.day.tolist() == [5.0, 10.0, 5.0]
    assert d.where == ("line 3", "line 5", "line 6") and d.has_sd
    long = _file(tmp_path, """
        day,observable,value
        5,radius,3.1
        7,area,20
    """, "long.csv")
    d = read_wound_data(long)
    assert d.observable == ("radius", "area") and not d.has_sd
    assert read_wound_data(long, observable="area").day.tolist() == [7.0]
    both = _file(tmp_path, "day,radius,area\n5,3.1,30\n", "both.csv")
    assert read_wound_data(both, observable="area").value.tolist() == [30.0]


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("radius,sd\n3.1,0.1\n", ["line 1", "missing column 'day'"]),
        ("day,sd\n5,0.1\n", ["line 1", "missing column 'radius' [mm] or 'area'"]),
        ("day,radius\n5,3.1\n10,abc\n", ["line 3, column 2 (radius)", "'abc' is not a number"]),
        ("day,radius\n5,3.1\n10,-0.5\n", ["line 3, column 2 (radius)", "negative"]),
        ("day,area\n5,3.1\nx,2\n", ["line 3, column 1 (day)", "not a number"]),
        ("day,radius\n-1,3.1\n", ["line 2, column 1 (day)", "negative"]),
        ("day,radius,sd\n5,3.1,0\n", ["line 2, column 3 (sd)", "must be > 0"]),
        ("day,radius,sd\n5,3.1,\n", ["line 2, column 3 (sd)", "empty cell"]),
        ("day,radius\n5,3.1,7\n", ["line 2", "3 cells, the header has 2"]),
        ("day,radius,colour\n5,3.1,red\n", ["line 1, column 3", "unknown column 'colour'"]),
        ("day,radius,day\n5,3.1,5\n", ["line 1, column 3", "repeats column 1"]),
        ("day,radius,area\n5,3.1,30\n", ["line 1", "both a radius and an area"]),
        ("day,radius\n5,inf\n", ["line 2, column 2 (radius)", "not a finite number"]),
        ("day,observable,value\n5,volume,3\n", ["line 2, column 2 (observable)", "volume"]),
        ("# only a comment\n", ["is empty"]),
        ("day,radius\n", ["no data rows"]),
    ],
)
def test_bad_data_files_are_refused_with_line_and_column(tmp_path, text, words):
    path = _file(tmp_path, text)
    with pytest.raises(ParameterError) as info:
        read_wound_data(path)
    for w in [str(path), *words]:
        assert w in str(info.value)


def test_a_missing_observable_column_is_named(tmp_path):
    path = _file(tmp_path, "day,radius\n5,3.1\n")
    with pytest.raises(ParameterError, match=r"line 1: missing column 'area'"):
        read_wound_data(path, observable="area")
    with pytest.raises(ParameterError, match="does not exist"):
        read_wound_data(tmp_path / "nothing.csv")


def test_fewer_points_than_free_parameters_are_refused(tmp_path):
    path = _file(tmp_path, "day,radius,sd\n5,3.1,0.1\n")
    with pytest.raises(ParameterError, match=r"1 data point \(line 2\) for 2 free parameters"):
        fit(path, ["k", "f"])
    path = _file(tmp_path, "day,radius\n5,3.1\n10,2.2\n", "nosd.csv")
    with pytest.raises(ParameterError, match=r"lines 2-3\) for 2 free .* sd is estimated"):
        fit(path, ["k", "f"])


def test_tables_are_read_and_refused_like_files():
    pd = pytest.importorskip("pandas")
    frame = pd.DataFrame({"day": [5.0, 10.0], "radius": [3.1, 2.2], "wound": [1, 2]})
    d = wound_data_from_table(frame)
    assert d.wounds == ("1", "2") and d.where == ("row 1", "row 2")
    ds = frame.set_index("day").to_xarray()
    assert wound_data_from_table(ds).day.tolist() == [5.0, 10.0]
    with pytest.raises(ParameterError, match=r"row 2, column 'radius': 'x' is not a number"):
        wound_data_from_table({"day": [5, 10], "radius": [3.1, "x"]})
    with pytest.raises(ParameterError, match="different lengths"):
        wound_data_from_table({"day": [5, 10], "radius": [3.1]})
    with pytest.raises(ParameterError, match="CSV path"):
        fit(42, ["k"])


# -- output --------------------------------------------------------------------------------
def test_json_and_table(radius_fit):
    out = radius_fit.to_json()
    for key in ("estimates", "intervals", "cost", "status"):
        assert key in out
    assert set(out["intervals"]) == {"k", "f"} and all(
        len(v) == 2 and None not in v for v in out["intervals"].values())
    assert out["cost"] == pytest.approx(radius_fit.cost)
    json.dumps(out, allow_nan=False)
    text = radius_fit.table()
    assert "95 % interval" in text and "correlation" in text and "status: success" in text


def test_plots_of_the_fit_and_the_profiles(radius_fit, area_fit):
    from morphowound.figures.calibration import plot_fit, plot_profiles

    fig = plot_fit(radius_fit)
    top, bottom = fig.axes[:2]
    assert "[mm]" in top.get_ylabel() and "[day]" in bottom.get_xlabel()
    assert "sd" in bottom.get_ylabel()
    fig = plot_fit(area_fit)
    assert "mm$^2$" in fig.axes[0].get_ylabel()
    assert len(fig.axes[0].get_legend().get_texts()) == 5  # the model and four wounds
    fig = plot_profiles(radius_fit)
    assert len(fig.axes) == 2
    for ax, name in zip(fig.axes, ("k", "f"), strict=True):
        lines = [ln for ln in ax.get_lines() if len(ln.get_ydata()) == 2]
        assert any(np.allclose(ln.get_ydata(), radius_fit.threshold) for ln in lines)
        assert name in ax.get_title() and "[" in ax.get_xlabel()
