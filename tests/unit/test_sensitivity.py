"""Global sensitivity (Sobol' and Morris through SALib): known indices through the same
sample -> evaluate -> analyse path as the model, a small real-model run, failed samples
reported (never dropped silently), resume from a store, the spec file and the plots."""

from __future__ import annotations

import json
import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
import xarray as xr

import morphowound as mw
from morphowound.inference import sensitivity as sens
from morphowound.inference.sensitivity import load_spec, report, sensitivity, summary

# Three parameters used only as inputs of test functions: the path (range resolution,
# SALib sample, analysis) is the one of the model; the functions rescale to their domain.
RANGES = {"k": (0.1, 0.3), "m": (0.05, 0.15), "n": (0.05, 0.15)}


def _unit(x: np.ndarray, ranges) -> np.ndarray:
    lo = np.array([r[0] for r in ranges.values()])
    hi = np.array([r[1] for r in ranges.values()])
    return (x - lo) / (hi - lo)


def ishigami(x: np.ndarray, a: float = 7.0, b: float = 0.1) -> np.ndarray:
    z = -np.pi + 2.0 * np.pi * _unit(x, RANGES)
    return np.sin(z[:, 0]) + a * np.sin(z[:, 1]) ** 2 + b * z[:, 2] ** 4 * np.sin(z[:, 0])


def ishigami_exact(a: float = 7.0, b: float = 0.1) -> dict[str, np.ndarray]:
    """Analytic indices (Sobol' & Levitan 1999): S1 = (0.3139, 0.4424, 0),
    ST = (0.5576, 0.4424, 0.2437), S13 = 0.2437, S12 = S23 = 0."""
    v1 = 0.5 * (1.0 + b * np.pi**4 / 5.0) ** 2
    v2 = a**2 / 8.0
    v13 = 8.0 * b**2 * np.pi**8 / 225.0
    v = v1 + v2 + v13
    return {"S1": np.array([v1, v2, 0.0]) / v, "ST": np.array([v1 + v13, v2, v13]) / v,
            "S13": np.array(v13 / v)}


def test_ishigami_exact_values_are_the_published_ones():
    ex = ishigami_exact()
    assert ex["S1"] == pytest.approx([0.3139, 0.4424, 0.0], abs=1e-4)
    assert ex["ST"] == pytest.approx([0.5576, 0.4424, 0.2437], abs=1e-4)


@pytest.fixture(scope="module")
def ishigami_ds() -> xr.Dataset:
    return sensitivity(RANGES, n=1024, outputs=["y"], seed=3,
                       model=lambda x: {"y": ishigami(x)})


@pytest.mark.parametrize("index", ["S1", "ST"])
def test_sobol_recovers_ishigami_within_its_confidence_intervals(ishigami_ds, index):
    got = ishigami_ds[f"{index}_scalar"].sel(scalar_output="y").values
    conf = ishigami_ds[f"{index}_conf_scalar"].sel(scalar_output="y").values
    exact = ishigami_exact()[index]
    assert np.all(conf > 0) and np.all(conf < 0.1)  # informative intervals
    assert np.all(np.abs(got - exact) <= conf), (got, conf, exact)


def test_sobol_second_order_of_ishigami(ishigami_ds):
    s2 = ishigami_ds.S2_scalar.sel(scalar_output="y")
    c2 = ishigami_ds.S2_conf_scalar.sel(scalar_output="y")
    s13 = float(s2.sel(parameter="k", parameter2="n"))
    assert abs(s13 - float(ishigami_exact()["S13"])) <= float(
        c2.sel(parameter="k", parameter2="n"))
    for p, q in (("k", "m"), ("m", "n")):
        assert abs(float(s2.sel(parameter=p, parameter2=q))) <= float(
            c2.sel(parameter=p, parameter2=q))
    assert float(s2.sel(parameter="n", parameter2="k")) == s13  # symmetric
    assert np.isnan(s2.sel(parameter="k", parameter2="k"))


def test_the_model_seam_gets_the_samples_the_sweep_runs():
    """Same sampling for a test function and the model: the matrix handed to ``model`` is
    the one the sweep ran (``inputs``), in SALib's order (Saltelli groups of 2D + 2)."""
    ranges = {"f": (0.15, 0.25), "mu": (0.15, 0.25)}
    seen: list[np.ndarray] = []

    def record(x: np.ndarray) -> np.ndarray:
        seen.append(x)
        return x[:, 0] * x[:, 1]

    sensitivity(ranges, n=2, outputs=["p"], seed=5, model=record)
    real = sensitivity(ranges, n=2, times=[5.0], seed=5)
    assert seen[0].shape == (2 * (2 * 2 + 2), 2)
    np.testing.assert_array_equal(seen[0], real.inputs.values)
    # in a Saltelli group, row 1 is A with column 0 taken from B (the last row)
    g = seen[0][:6]
    assert g[1, 0] == g[5, 0] and g[1, 1] == g[0, 1]


def test_morris_gives_the_known_elementary_effects():
    """y = 4 z1 + 2 z2^2 + z3 z4 (z in [0, 1] over each range, z5 unused): the elementary
    effect of z1 is 4 exactly, whatever the width of its range (mu* is the output change
    over the whole range); z2 > z3, z4 (interacting: sigma > 0) > z5 = 0."""
    ranges = {"k": (0.1, 0.9), "m": (0.05, 0.06), "n": (1.0, 3.0), "f": (0.1, 0.2),
              "mu": (0.1, 0.4)}

    def g(x: np.ndarray) -> np.ndarray:
        z = _unit(x, ranges)
        return -(4 * z[:, 0] + 2 * z[:, 1] ** 2 + z[:, 2] * z[:, 3])

    ds = sensitivity(ranges, method="morris", n=40, outputs=["g"], seed=1, model=g)
    m = ds.sel(scalar_output="g")
    mu_star = m.mu_star_scalar.to_series()
    assert mu_star["k"] == pytest.approx(4.0, rel=1e-9)
    assert m.sigma_scalar.sel(parameter="k") == pytest.approx(0.0, abs=1e-9)
    assert m.mu_scalar.sel(parameter="k") == pytest.approx(-4.0, rel=1e-9)  # decreasing
    # z2: effects 2 (2 z + delta), delta = 2/3 on the 4-level grid: between 4/3 and 8/3
    assert 4 / 3 - 1e-9 <= mu_star["m"] <= 8 / 3 + 1e-9
    assert mu_star["mu"] == 0.0
    assert list(mu_star.sort_values(ascending=False).index[:2]) == ["k", "m"]
    assert mu_star["n"] < mu_star["m"] and mu_star["f"] < mu_star["m"]
    assert mu_star["n"] > 0 and m.sigma_scalar.sel(parameter="n") > 0.1  # interaction


# -- the model -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def small() -> xr.Dataset:
    return sensitivity({"n": (0.05, 0.15), "f": (0.1, 0.3)}, n=8, times=[0.0, 10.0, 25.0],
                       seed=1)


def test_small_model_run_shapes_units_and_provenance(small):
    ds = small
    assert ds.attrs["runs"] == 8 * (2 * 2 + 2) == ds.sizes["run"]
    assert ds.S1.dims == ("output", "time", "parameter")
    assert ds.S2.dims == ("output", "time", "parameter", "parameter2")
    assert ds.S1.shape == (1, 3, 2)
    assert list(ds.parameter.values) == ["n", "f"]
    assert list(ds.parameter_unit.values) == ["MPa-1 day-1", "MPa mm-1"]
    assert ds.time.attrs["units"] == "day" and ds.S1.attrs["units"] == "1"
    assert ds.output_units.sel(output="wound_radius") == "mm"
    assert ds.wound_radius.dims == ("run", "time") and ds.wound_radius.attrs["units"] == "mm"
    assert ds.attrs["failed"] == 0 and ds.attrs["not_computed"] == 0
    assert ds.attrs["samples_computed"] == ds.attrs["runs"]
    assert json.loads(ds.attrs["ranges"]) == {"n": [0.05, 0.15], "f": [0.1, 0.3]}
    assert np.all((ds.inputs >= ds.low) & (ds.inputs <= ds.high))


def test_indices_respond_n_does_not_move_a25_and_f_does(small):
    """docs/validation.md: n moves a(25) by ~2e-4 mm under +-10 %, f by ~0.1 mm."""
    at25 = small.sel(output="wound_radius", time=25.0)
    assert at25.ST.sel(parameter="n") < 1e-3
    assert abs(float(at25.S1.sel(parameter="n"))) < 0.02
    assert at25.ST.sel(parameter="f") > 0.5
    assert at25.ST.sel(parameter="f") > 100 * at25.ST.sel(parameter="n")
    # a(10) and a(25) differ per run, and so do their indices
    assert not np.allclose(small.ST.sel(time=10.0).values, at25.ST.values)


def test_a_constant_output_gets_no_sobol_index_and_says_why(small):
    """a(0) = A in every run (the wound as cut): its variance is zero, S is 0/0."""
    assert np.ptp(small.wound_radius.sel(time=0.0).values) == 0.0
    assert np.all(np.isnan(small.S1.sel(time=0.0).values))
    assert "constant" in str(small.note.sel(output="wound_radius", time=0.0).item())
    assert small.attrs["constant"] == 1


def test_store_resumes_and_executor_gives_the_same_indices(tmp_path, small):
    kw = dict(n=8, times=[0.0, 10.0, 25.0], seed=1)
    ranges = {"n": (0.05, 0.15), "f": (0.1, 0.3)}
    store = tmp_path / "runs.zarr"
    with ThreadPoolExecutor(2) as pool:
        first = sensitivity(ranges, store=store, executor=pool, chunk_size=12, **kw)
    again = sensitivity(ranges, store=store, **kw)
    assert first.attrs["samples_computed"] == 48 and again.attrs["samples_reused"] == 48
    assert again.attrs["samples_computed"] == 0
    for ds in (first, again):
        xr.testing.assert_identical(ds.S1, small.S1)
        xr.testing.assert_identical(ds.ST, small.ST)


def test_morris_on_the_model_ranks_f_above_n():
    ds = sensitivity({"n": (0.05, 0.15), "f": (0.1, 0.3)}, method="morris", n=4,
                     times=[25.0], seed=2)
    m = ds.sel(output="wound_radius", time=25.0)
    assert ds.mu_star.attrs["units"].startswith("unit of the output")
    assert m.mu_star.sel(parameter="f") > 0.3  # a(25) falls by ~0.8 mm over f in [0.1, 0.3]
    assert m.mu.sel(parameter="f") < 0  # more contraction, smaller wound
    assert m.mu_star.sel(parameter="n") < 0.05 * m.mu_star.sel(parameter="f")
    assert ds.sizes["run"] == 4 * 3


def test_steady_state_time_is_a_scalar_output():
    base = mw.load_parameters().with_values(steady_state_threshold=0.02)
    protocol = mw.Protocol((mw.Halt(time=10.0),))
    ds = sensitivity({"k": (0.15, 0.25), "mu": (0.15, 0.25)}, n=2, protocol=protocol,
                     outputs=["wound_radius", "steady_state_time"], times=[10.0],
                     until=40.0, base=base, second_order=False)
    assert ds.S1_scalar.dims == ("scalar_output", "parameter")
    assert ds.scalar_output_units.sel(scalar_output="steady_state_time") == "day"
    assert "S2" not in ds and ds.sizes["run"] == 2 * (2 + 2)
    one = mw.simulate(base.with_values(**dict(zip(("k", "mu"), ds.inputs.values[0],
                                                 strict=True))),
                      protocol, until=40.0, times=[10.0])
    assert ds.steady_state_time.values[0] == one.steady_state_time
    assert np.all(np.isfinite(ds.ST_scalar.values))


# -- failed samples ----------------------------------------------------------------------
FAILING = {"A": (4.0, 4.45), "f": (0.1, 0.3)}  # A >= a_R = 4.4 mm is not a valid set


@pytest.fixture(scope="module")
def refused() -> xr.Dataset:
    return sensitivity(FAILING, n=8, times=[10.0, 25.0], seed=0)


def test_failed_samples_are_counted_with_their_reason_and_refused(refused):
    bad = refused.inputs.sel(parameter="A").values >= 4.4  # computed independently
    assert bad.sum() > 0
    assert refused.attrs["failed"] == refused.attrs["invalid"] == int(bad.sum())
    np.testing.assert_array_equal(refused.status.values == "invalid", bad)
    reasons = json.loads(refused.attrs["failure_reasons"])
    assert sum(reasons.values()) == int(bad.sum())
    assert all("a_R" in r and r.startswith("invalid") for r in reasons)
    assert np.all(np.isnan(refused.S1.values)) and np.all(np.isnan(refused.ST.values))
    assert refused.attrs["not_computed"] == 2
    note = str(refused.note.sel(output="wound_radius", time=25.0).item())
    assert f"{int(bad.sum())} of 48 runs" in note and "narrow the ranges" in note
    assert int(refused.runs_missing.sel(output="wound_radius", time=25.0)) == int(bad.sum())
    text = report(refused)
    assert f"{int(bad.sum())} runs failed or were invalid" in text


def test_drop_leaves_out_whole_groups_and_says_how_many(refused):
    dropped = sensitivity(FAILING, n=8, times=[10.0, 25.0], seed=0, on_failure="drop")
    bad = dropped.inputs.sel(parameter="A").values >= 4.4
    groups_ok = ~bad.reshape(8, 6).any(axis=1)
    assert 2 <= groups_ok.sum() < 8
    assert np.all(dropped.groups_used.values == groups_ok.sum())
    assert np.all(np.isfinite(dropped.ST.values))
    note = str(dropped.note.sel(output="wound_radius", time=25.0).item())
    assert f"{8 - groups_ok.sum()} of 8 Saltelli groups left out" in note
    # the same as analysing the complete groups alone (nothing else was changed)
    from SALib.analyze import sobol

    y = dropped.wound_radius.sel(time=25.0).values[np.repeat(groups_ok, 6)]
    si = sobol.analyze(sens._problem({"A": (4.0, 4.45), "f": (0.1, 0.3)}), y, seed=1)
    np.testing.assert_allclose(dropped.ST.sel(time=25.0).values[0], si["ST"])


def test_model_gaps_drop_morris_trajectories():
    def g(x: np.ndarray) -> np.ndarray:
        z = _unit(x, RANGES)
        y = 3 * z[:, 0] + z[:, 1]
        return np.where(z[:, 2] > 0.9, np.nan, y)  # the model fails at the top of n

    refused = sensitivity(RANGES, method="morris", n=10, outputs=["g"], seed=4, model=g)
    assert refused.attrs["failed"] > 0
    assert np.all(np.isnan(refused.mu_star_scalar.values))
    dropped = sensitivity(RANGES, method="morris", n=10, outputs=["g"], seed=4, model=g,
                          on_failure="drop")
    bad = dropped.status.values == "failed"
    kept = ~bad.reshape(10, 4).any(axis=1)
    assert int(dropped.groups_used_scalar.item()) == kept.sum() < 10
    assert dropped.mu_star_scalar.sel(parameter="k").item() == pytest.approx(3.0)
    assert dropped.mu_star_scalar.sel(parameter="n").item() == pytest.approx(0.0)


# -- refusals --------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        (dict(method="fast"), ["fast", "sobol", "morris"]),
        (dict(n=6), ["power of two", "4", "8"]),
        (dict(n=1), ["n", ">= 2"]),
        (dict(method="morris", levels=5), ["levels", "even"]),
        (dict(outputs=["radius"]), ["radius", "wound_radius"]),
        (dict(outputs=["steady_state_time"]), ["steady_state_time", "halt"]),
        (dict(on_failure="ignore"), ["ignore", "refuse", "drop"]),
        (dict(times=[30.0]), ["times", "until"]),
        (dict(conf_level=1.5), ["conf_level"]),
        (dict(model=lambda x: x[:, 0], store="x.zarr"), ["store", "model"]),
    ],
)
def test_bad_arguments_are_refused_before_any_run(kwargs, words):
    with pytest.raises(mw.ParameterError) as err:
        sensitivity({"f": (0.1, 0.3)}, **kwargs)
    for w in words:
        assert w in str(err.value)


@pytest.mark.parametrize(
    ("ranges", "words"),
    [
        (["k"], ["k", "no default range", "(low, high)"]),
        ({"nonsense": (0, 1)}, ["nonsense"]),
        ({"mu": (0.3, 0.1)}, ["low must be below high"]),
        ({"mu": (-1.0, 0.3)}, ["mu", "not a valid value"]),
    ],
)
def test_ranges_are_resolved_as_designs_resolve_them(ranges, words):
    with pytest.raises(mw.ParameterError) as err:
        sensitivity(ranges)
    for w in words:
        assert w in str(err.value)


def test_physical_ranges_by_name():
    seen = []
    sensitivity(["f", "mu"], n=16, outputs=["y"], model=lambda x: seen.append(x) or x[:, 0])
    x = seen[0]  # Table 1: 0 < f < 1.325 MPa mm-1, 0.02 < mu < 0.52 MPa, spanned
    assert 0.0 <= x[:, 0].min() < 0.3 and 1.0 < x[:, 0].max() <= 1.325
    assert 0.02 <= x[:, 1].min() < 0.15 and 0.4 < x[:, 1].max() <= 0.52


def test_a_model_returning_the_wrong_shape_is_refused():
    with pytest.raises(mw.ParameterError, match="shape"):
        sensitivity(RANGES, n=2, outputs=["y"], model=lambda x: x)


# -- spec files ------------------------------------------------------------------------
def test_load_spec_reads_every_key(tmp_path):
    (tmp_path / "proto.toml").write_text('[[step]]\ntype = "halt"\ntime = 10.0\n')
    spec = tmp_path / "s.toml"
    spec.write_text(
        'method = "morris"\nn = 6\nseed = 3\noutputs = ["wound_radius", "steady_state_time"]\n'
        'times = [5, 10]\nuntil = 30\nlevels = 6\non_failure = "drop"\nconf_level = 0.9\n'
        'resamples = 50\nsecond_order = false\nprotocol = "proto.toml"\n'
        '[ranges]\nf = [0.1, 0.3]\nshear_modulus = [0.1, 0.3]\n[set]\nmu = 0.25\nk = 0.3\n')
    kw = load_spec(spec)
    assert kw["method"] == "morris" and kw["n"] == 6 and kw["levels"] == 6
    assert kw["ranges"] == {"f": [0.1, 0.3], "shear_modulus": [0.1, 0.3]}
    assert kw["base"].k == 0.3 and kw["base"].mu == 0.25
    assert kw["protocol"].steps[0].type == "halt"
    assert kw["times"] == [5, 10] and kw["resamples"] == 50


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ('method = "sobol"\nsamples = 4\nnumber = 2\n[ranges]\nf = [0.1, 0.3]\n',
         ["unknown keys", "'samples'", "'number'"]),
        ('method = "sobol"\n', ["no ranges"]),
        ('n = 4\nranges = ["f"]\n[set]\nnonsense = 1\n', ["nonsense"]),
        ('times = 5\nranges = ["f"]\n', ["times", "array"]),
        ("ranges = [\n", ["not valid TOML"]),
    ],
)
def test_bad_specs_are_refused_naming_the_file(tmp_path, text, words):
    spec = tmp_path / "bad.toml"
    spec.write_text(text)
    with pytest.raises(mw.ParameterError) as err:
        load_spec(spec)
    assert "bad.toml" in str(err.value)
    for w in words:
        assert w in str(err.value)


# -- output ----------------------------------------------------------------------------
def test_summary_is_plain_json_with_nan_as_null(small, refused):
    for ds in (small, refused):
        text = json.dumps(summary(ds), allow_nan=False)
        data = json.loads(text)
        assert data["times"] == [float(t) for t in ds.time.values]
    s = summary(small)["indices"]["wound_radius"]
    assert s["unit"] == "mm" and set(s["S2"]) == {"n:f"}
    st = small.ST.sel(output="wound_radius", time=25.0, parameter="f")
    assert s["ST"]["f"][2] == pytest.approx(float(st))
    assert s["S1"]["f"][0] is None  # a(0) is constant
    assert summary(refused)["failed"] == refused.attrs["failed"] > 0


def test_netcdf_round_trip(tmp_path, small):
    path = tmp_path / "s.nc"
    small.to_netcdf(path, engine="h5netcdf")
    with xr.open_dataset(path, engine="h5netcdf") as back:
        xr.testing.assert_allclose(back.ST.load(), small.ST)
        assert back.attrs["method"] == "sobol"


def test_plots_label_their_axes_with_units(small, ishigami_ds):
    from morphowound.figures.sensitivity import (
        plot_index_bars,
        plot_indices_over_time,
        plot_sensitivity,
    )

    fig = plot_sensitivity(small)
    bars, curves = fig.axes[:2]
    assert bars.get_ylabel() == "Sobol' index [-]"
    assert "[mm]" in bars.get_title() and "25 day" in bars.get_title()
    assert curves.get_xlabel() == "time $t$ [day]"
    assert len(bars.patches) == 4  # S1, ST for n and f
    fig = plot_index_bars(ishigami_ds)  # a scalar output
    assert [t.get_text() for t in fig.axes[0].get_xticklabels()] == ["$k$", "$m$", "$n$"]
    morris = sensitivity(RANGES, method="morris", n=4, outputs=["y"], times=[1.0, 2.0],
                         model=lambda x: {"y": np.stack([x[:, 0], 2 * x[:, 0]], axis=1)})
    fig = plot_indices_over_time(morris)
    assert fig.axes[0].get_ylabel() == r"$\mu^*$ [1]"
    assert math.isclose(morris.mu_star.sel(time=2.0, parameter="k").item(), 0.4)
