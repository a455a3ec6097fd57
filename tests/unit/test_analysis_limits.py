"""Limits and checks at the library boundary of the sweep and the analyses: each bad
argument is refused before any work with a ParameterError naming it (the CLI: exit 2,
``error: ...``, no traceback, nothing written); sizes beyond the stated limits are refused
before anything is allocated; a resumed store refuses changed run settings."""

from __future__ import annotations

import functools
import time

import numpy as np
import pytest
import xarray as xr

import morphowound as mw
from morphowound import batch, designs, simulation, validation
from morphowound.designs import MAX_SAMPLES, Design, read_design
from morphowound.inference import calibration, experiment_design, identifiability, sensitivity
from morphowound.inference.calibration import fit, wound_data_from_table
from morphowound.inference.experiment_design import design_experiment
from morphowound.inference.identifiability import identifiability_study, joint_profile
from morphowound.inference.sensitivity import sensitivity as run_sensitivity
from morphowound.sweeps import SweepStoreError, check_scheduler_address, check_store, sweep

TWO = [{"k": 0.2}, {"k": 0.3}]
HALT_LATE = "[[step]]\ntype = \"halt\"\ntime = 10.0\n"


@pytest.fixture
def no_runs(monkeypatch):
    """Fail the test if any run starts (the refusals must come before any work)."""
    @functools.wraps(simulation.simulate)  # keeps simulate's signature for the checks
    def boom(*args, **kwargs):
        raise AssertionError("a run was started before the arguments were checked")

    monkeypatch.setattr(simulation, "simulate", boom)
    monkeypatch.setattr(simulation, "simulate_series", boom)  # (a batch sample's run)
    monkeypatch.setattr(batch, "_run_one", boom)


# -- 1. until is checked first ------------------------------------------------------------
@pytest.mark.parametrize("until", [float("nan"), float("inf"), 0.0, -1.0, "3", True,
                                   validation.MAX_UNTIL * 1.01])
def test_sweep_refuses_a_bad_until_before_any_work(tmp_path, no_runs, until):
    with pytest.raises(mw.ParameterError, match="until"):
        sweep(Design.from_list(TWO), until=until, store=tmp_path / "s.zarr")
    assert not (tmp_path / "s.zarr").exists()


def test_sensitivity_refuses_a_bad_until_before_any_work(no_runs):
    with pytest.raises(mw.ParameterError, match="until"):
        run_sensitivity({"f": (0.1, 0.3)}, n=4, until=float("nan"))


# -- 2. design sizes ------------------------------------------------------------------------
@pytest.mark.parametrize("make", [
    lambda: Design.random(10**12, {"k": (0.1, 0.3)}),
    lambda: Design.latin_hypercube(10**12, {"k": (0.1, 0.3)}),
    lambda: Design.sobol(2**40, {"k": (0.1, 0.3)}),
    lambda: Design.grid({"k": list(np.linspace(0.1, 0.3, 1001)),
                         "f": list(np.linspace(0.1, 0.3, 1000))}),
])
def test_designs_beyond_max_samples_are_refused_before_allocating(make):
    start = time.perf_counter()
    with pytest.raises(mw.ParameterError, match="1,000,000"):
        make()
    assert time.perf_counter() - start < 2.0


def test_list_csv_and_direct_designs_respect_the_limit(tmp_path, monkeypatch):
    monkeypatch.setattr(designs, "MAX_SAMPLES", 3)
    rows = [{"k": 0.1 + 0.01 * i} for i in range(4)]
    with pytest.raises(mw.ParameterError, match="at most 3"):
        Design.from_list(rows)
    with pytest.raises(mw.ParameterError, match="at most 3"):
        Design(("k",), np.full((4, 1), 0.2))
    csv = tmp_path / "d.csv"
    csv.write_text("k\n" + "".join(f"{0.1 + 0.01 * i}\n" for i in range(4)))
    with pytest.raises(mw.ParameterError, match="more than 3"):
        read_design(csv)
    assert len(Design.from_list(rows[:3])) == 3  # at the limit: accepted


def test_a_toml_design_of_1e12_samples_is_refused(tmp_path):
    toml = tmp_path / "s.toml"
    toml.write_text("method = \"random\"\nnumber = 1000000000000\n[ranges]\nk = [0.1, 0.3]\n")
    with pytest.raises(mw.ParameterError, match="number of samples"):
        read_design(toml)


def test_a_sweep_beyond_the_memory_budget_is_refused(tmp_path, monkeypatch, no_runs):
    monkeypatch.setattr(simulation, "MEMORY_BUDGET", 1000)
    with pytest.raises(mw.ParameterError, match="budget"):
        sweep(Design.from_list(TWO), until=3, store=tmp_path / "s.zarr")
    assert not (tmp_path / "s.zarr").exists()


def test_a_params_list_beyond_max_samples_is_refused(monkeypatch, no_runs):
    monkeypatch.setattr(designs, "MAX_SAMPLES", 1)
    p = mw.parameters()
    with pytest.raises(mw.ParameterError, match="params"):
        sweep(params=[p, p], until=3)


# -- 3. sensitivity sizes -------------------------------------------------------------------
@pytest.mark.parametrize("method, n", [("sobol", 2**40), ("morris", 10**9)])
def test_sensitivity_refuses_n_beyond_the_run_limit(method, n, no_runs):
    start = time.perf_counter()
    with pytest.raises(mw.ParameterError, match="runs") as err:
        run_sensitivity({"f": (0.1, 0.3), "mu": (0.1, 0.3)}, method=method, n=n, until=3)
    assert f"{MAX_SAMPLES:,}" in str(err.value) and "n = " in str(err.value)
    assert time.perf_counter() - start < 2.0
    # the model seam is held to the same limit (SALib would allocate first)
    with pytest.raises(mw.ParameterError, match="runs"):
        run_sensitivity({"f": (0.1, 0.3), "mu": (0.1, 0.3)}, method=method, n=n,
                        model=lambda x: x[:, 0], outputs=["y"])


def test_sensitivity_at_the_limit_names_the_largest_n():
    # D = 2 with second order: 6 runs per base sample, so 2**17 = 131072 -> 786432 runs
    sensitivity._check_runs("sobol", 2**17, 2, True)
    with pytest.raises(mw.ParameterError, match="131,072 at most"):
        sensitivity._check_runs("sobol", 2**18, 2, True)


def test_sensitivity_refuses_huge_resamples():
    with pytest.raises(mw.ParameterError, match="resamples"):
        run_sensitivity({"f": (0.1, 0.3)}, n=4, resamples=sensitivity.MAX_RESAMPLES + 1,
                        model=lambda x: x[:, 0], outputs=["y"])


# -- 4. the scheduler address ---------------------------------------------------------------
def test_scheduler_addresses_are_checked_before_connecting():
    pytest.importorskip("distributed")
    for bad in ("bogus://x", "", "tcp://", 42):
        with pytest.raises(mw.ParameterError, match="scheduler"):
            check_scheduler_address(bad)
    assert check_scheduler_address("tcp://127.0.0.1:8786") == "tcp://127.0.0.1:8786"


# -- 5. a resumed store refuses changed settings ------------------------------------------
def test_resume_refuses_another_until_and_other_run_settings(tmp_path, monkeypatch):
    store = tmp_path / "s.zarr"
    d = Design.from_list(TWO)
    first = sweep(d, until=2, store=store, time_limit=100.0)
    assert first.attrs["samples_computed"] == 2
    for kwargs in ({"until": 3}, {"until": 2, "time_limit": 200.0},
                   {"until": 2, "time_limit": 100.0, "rtol": 1e-7},
                   {"until": 2, "time_limit": 100.0, "times": [0.0, 1.0]},
                   {"until": 2, "time_limit": 100.0, "outputs": ["wound_radius"]}):
        with pytest.raises(SweepStoreError, match="another sweep"):
            sweep(d, store=store, **kwargs)
    # the same settings, with simulate's defaults spelt out, resume without recomputing
    again = sweep(d, until=2, store=store, time_limit=100.0, rtol=1e-6, method="radau")
    assert again.attrs["samples_reused"] == 2 and again.attrs["samples_computed"] == 0
    # another version of morphowound may compute otherwise: not mixed in
    from morphowound import sweeps

    monkeypatch.setattr(sweeps, "__version__", "99.0")
    with pytest.raises(SweepStoreError, match="version"):
        sweep(d, until=2, store=store, time_limit=100.0)


# -- 6. a protocol that no run can take ---------------------------------------------------
def test_sweep_refuses_a_protocol_no_sample_can_take(tmp_path, no_runs):
    late = mw.Protocol((mw.Halt(10.0),))
    with pytest.raises(mw.ParameterError, match=r"Halt at t = 10.*every sample"):
        sweep(Design.from_list(TWO), late, until=3, store=tmp_path / "s.zarr")
    assert not (tmp_path / "s.zarr").exists()
    with pytest.raises(mw.ParameterError, match="Halt at t = 10"):
        batch.simulate_many([mw.parameters()], late, until=3)


def test_a_protocol_that_some_samples_take_runs_and_records_the_others():
    # a change of eta acts only where an axial spring acts
    change = mw.Protocol((mw.ParameterChange(time=1.0, values={"eta": 0.2}),))
    ds = sweep(Design.from_list([{"axial": "free"}, {"axial": "spring"}]), change, until=2,
               times=[2.0])
    assert list(ds.status.values) == ["failed", "success"]
    assert "would not act" in str(ds.message.values[0])


# -- 7. output paths before any work ------------------------------------------------------
def test_store_paths_are_checked_before_any_work(tmp_path, no_runs):
    d = Design.from_list(TWO)
    with pytest.raises(mw.ParameterError, match="does not exist"):
        sweep(d, until=3, store=tmp_path / "nodir" / "s.zarr")
    assert not (tmp_path / "nodir").exists()
    (tmp_path / "f.zarr").write_text("x")
    with pytest.raises(SweepStoreError, match="is a file"):
        sweep(d, until=3, store=tmp_path / "f.zarr")
    with pytest.raises(mw.ParameterError, match="empty"):
        sweep(d, until=3, store="  ")
    with pytest.raises(mw.ParameterError, match="store"):
        check_store(42)  # type: ignore[arg-type]
    with pytest.raises(mw.ParameterError, match="does not exist"):
        run_sensitivity({"f": (0.1, 0.3)}, n=4, until=3, store=tmp_path / "nodir" / "st.zarr")
    assert not (tmp_path / "nodir").exists()


# -- 8. design's until ----------------------------------------------------------------------
def test_design_experiment_refuses_until_beyond_the_limit(no_runs):
    for until in (1e300, validation.MAX_UNTIL * 1.01):
        with pytest.raises(mw.ParameterError, match="until"):
            design_experiment(until=until, cut_days=[10.0], cut_radii=[1.0])


def test_design_experiment_refuses_too_many_candidates_and_bad_lists(no_runs):
    days = list(np.linspace(1.0, 20.0, experiment_design.MAX_CANDIDATES + 1))
    with pytest.raises(mw.ParameterError, match="candidates"):
        design_experiment(cut_days=days, cut_radii=[1.0])
    for bad in (None, "10", {"a": 1}):
        with pytest.raises(mw.ParameterError, match="cut_days"):
            design_experiment(cut_days=bad, cut_radii=[1.0])  # type: ignore[arg-type]


# -- 9. identifiability's grid and starts ---------------------------------------------------
@pytest.mark.parametrize("kwargs, word", [
    ({"grid": 10**6}, "grid"), ({"grid": identifiability.MAX_GRID + 1}, "grid"),
    ({"starts": calibration.MAX_STARTS + 1}, "starts"), ({"starts": 0}, "starts"),
    ({"seed": -1}, "seed"), ({"level": float("nan")}, "level"), ({"cut": 3}, "cut"),
])
def test_identifiability_refuses_sizes_before_any_work(kwargs, word, no_runs):
    start = time.perf_counter()
    with pytest.raises(mw.ParameterError, match=word):
        identifiability_study(**kwargs)
    assert time.perf_counter() - start < 2.0


def test_joint_profile_refuses_a_huge_or_bad_grid(no_runs):
    data = wound_data_from_table({"day": [1.0, 2.0], "radius": [4.3, 4.2],
                                  "sd": [0.01, 0.01]})
    base = mw.parameters()
    big = np.linspace(0.1, 0.3, identifiability.MAX_GRID + 1)
    for x, y, word in ((big, [0.2], "MAX_GRID"), ([0.2, float("nan")], [0.2], "finite"),
                       ([], [0.2], "non-empty"), ("abc", [0.2], "numbers")):
        with pytest.raises(mw.ParameterError, match=word):
            joint_profile(data, ["k", "f"], x, y, base=base)


def test_fit_refuses_huge_starts_and_a_non_finite_until(no_runs):
    data = wound_data_from_table({"day": [1.0, 2.0], "radius": [4.3, 4.2],
                                  "sd": [0.01, 0.01]})
    for kwargs, word in (({"starts": calibration.MAX_STARTS + 1}, "starts"),
                         ({"max_profile_points": 10**9}, "max_profile_points"),
                         ({"until": float("inf")}, "until"), ({"until": 1e300}, "until"),
                         ({"workers": "x"}, "workers")):
        with pytest.raises(mw.ParameterError, match=word):
            fit(data, ["k"], **kwargs)


# -- 10. the per-run time limit, and simulate's options checked once ----------------------
def test_the_per_run_time_limit_reaches_every_run(monkeypatch):
    real = simulation._drive  # the driver of simulate and of simulate_series (a sweep's)
    seen: list[object] = []

    @functools.wraps(real)
    def spy(*args, **kwargs):
        seen.append(kwargs.get("time_limit", "default"))
        return real(*args, **kwargs)

    monkeypatch.setattr(simulation, "_drive", spy)
    d = Design.from_list(TWO)
    ds = sweep(d, until=2, times=[2.0], time_limit=30.0, workers=1)
    assert seen == [30.0, 30.0] and list(ds.status.values) == ["success", "success"]
    assert "time_limit" in ds.attrs["simulate_options"]
    seen.clear()
    sweep(d, until=2, times=[2.0], workers=1)  # left to simulate's own default
    assert seen == ["default", "default"]


@pytest.mark.parametrize("options, word", [
    ({"time_limit": -1.0}, "time_limit"), ({"time_limit": float("nan")}, "time_limit"),
    ({"time_limit": "60"}, "time_limit"), ({"rtol": float("nan")}, "rtol"),
    ({"nodes": 10**9}, "nodes"), ({"method": "euler"}, "method"),
    ({"backend": "gpu"}, "backend"), ({"resolution": "coarse"}, "resolution"),
    ({"bogus": 1}, "bogus"), ({"throw": True}, "throw"),
])
def test_simulate_options_that_would_fail_every_run_are_refused(tmp_path, options, word,
                                                                 no_runs):
    d = Design.from_list(TWO)
    with pytest.raises(mw.ParameterError, match=word):
        sweep(d, until=3, store=tmp_path / "s.zarr", **options)
    assert not (tmp_path / "s.zarr").exists()
    with pytest.raises(mw.ParameterError, match=word):
        batch.simulate_many([mw.parameters()], until=3, **options)
    with pytest.raises(mw.ParameterError, match=word):
        run_sensitivity({"f": (0.1, 0.3)}, n=4, until=3, **options)


# -- the same classes of defect in the other arguments ------------------------------------
@pytest.mark.parametrize("kwargs, word", [
    ({"workers": "x"}, "workers"), ({"workers": 2.5}, "workers"), ({"workers": 0}, "workers"),
    ({"chunk_size": 0}, "chunk_size"), ({"chunk_size": 1.5}, "chunk_size"),
    ({"outputs": "wound_radius"}, "outputs"), ({"outputs": ["bogus"]}, "bogus"),
    ({"outputs": ["wound_radius", "wound_radius"]}, "repeat"),
    ({"times": [float("nan")]}, "times"), ({"executor": 3}, "executor"),
    ({"progress": 3}, "progress"), ({"base": {"k": 1}}, "base"),
])
def test_sweep_refuses_other_bad_arguments_before_any_work(kwargs, word, no_runs):
    with pytest.raises(mw.ParameterError, match=word):
        sweep(Design.from_list(TWO), until=3, **kwargs)


@pytest.mark.parametrize("samples", [mw.parameters(), "abc", None, 3])
def test_simulate_many_refuses_what_is_not_a_list_of_parameters(samples, no_runs):
    with pytest.raises(mw.ParameterError, match="samples"):
        batch.simulate_many(samples, until=3)


def test_a_valid_small_sweep_still_runs_and_matches_simulate(tmp_path):
    ds = sweep(Design.from_list(TWO), until=3, times=[1.0, 3.0], store=tmp_path / "s.zarr")
    assert list(ds.status.values) == ["success", "success"]
    single = mw.simulate(mw.parameters(k=0.3), until=3, times=[1.0, 3.0])
    np.testing.assert_array_equal(ds.wound_radius.values[1], single.wound_radius)
    with xr.open_zarr(tmp_path / "s.zarr", consolidated=False) as stored:
        assert bool(stored.done.values.all())
