"""Posterior calibration (morphowound.inference.bayes): priors, the sampler's output, its
diagnostics, files and predictions. One small posterior (f free, 8 walkers) is shared."""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate, stats

import morphowound as mw
from morphowound.errors import ConvergenceWarning, ParameterError
from morphowound.inference.bayes import (
    PRIOR_KINDS,
    Prior,
    parse_priors,
    posterior,
)
from morphowound.inference.calibration import read_wound_data

ROOT = str(Path(__file__).resolve().parents[2])
DATA = ROOT + "/examples/data/identifiability/daily_radii_healing.csv"


@pytest.fixture(scope="module")
def small() -> mw.inference.bayes.PosteriorResult:  # type: ignore[name-defined]
    """f alone (k = 0.25, the truth), 8 walkers x 60 steps after 30: about 700 runs."""
    base = mw.parameters(k=0.25)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        return posterior(DATA, ["f"], base=base, walkers=8, draws=480, tune=30, starts=1,
                         profile=False, seed=3)


# -- priors ------------------------------------------------------------------------------
@pytest.mark.parametrize("kind,a,b", [("uniform", 0.1, 0.5), ("loguniform", 0.05, 1.0),
                                      ("normal", 0.2, 0.05), ("lognormal", 0.2, 0.5)])
def test_prior_density_integrates_to_one_on_its_range(kind: str, a: float, b: float) -> None:
    p = Prior("k", kind, a, b, 0.06, 0.8) if kind != "uniform" else Prior(
        "k", kind, a, b, a, b)
    mass, _ = integrate.quad(lambda x: math.exp(float(p.logpdf(np.array([x]))[0])), p.low,
                             p.high, limit=200)
    assert mass == pytest.approx(1.0, abs=1e-6)
    assert p.logpdf(np.array([p.low - 1e-3, p.high + 1e-3])).tolist() == [-np.inf, -np.inf]


def test_prior_draws_follow_the_truncated_density() -> None:
    p = Prior("k", "lognormal", 0.2, 0.5, 0.1, 0.4)
    x = p.sample(np.random.default_rng(0), 4000)
    assert x.min() >= 0.1 and x.max() <= 0.4
    d = stats.truncnorm((math.log(0.1) - math.log(0.2)) / 0.5,
                        (math.log(0.4) - math.log(0.2)) / 0.5, loc=math.log(0.2), scale=0.5)
    # Kolmogorov-Smirnov against ln x ~ truncated normal: p > 0.001 for a correct sampler
    assert stats.kstest(np.log(x), d.cdf).pvalue > 1e-3


def test_parse_priors_reads_every_kind_and_refuses_bad_text() -> None:
    got = parse_priors(["k=lognormal:0.2,0.5", "f=uniform:0.1,0.4"])
    assert got == {"k": ("lognormal", 0.2, 0.5), "f": ("uniform", 0.1, 0.4)}
    assert set(PRIOR_KINDS) == {"uniform", "loguniform", "normal", "lognormal"}
    for bad, says in [("k=lognormal:0.2", "NAME=KIND:A,B"), ("k=cauchy:0,1", "cauchy"),
                      ("k=normal:a,1", "numbers"), ("k:normal:0,1", "NAME=KIND:A,B"),
                      ("k=normal:0,inf", "finite")]:
        with pytest.raises(ParameterError, match=says):
            parse_priors([bad])
    with pytest.raises(ParameterError, match="twice"):
        parse_priors(["k=normal:0.2,0.1", "k=normal:0.3,0.1"])


@pytest.mark.parametrize("kind,a,b,says", [("normal", 0.2, -1.0, "sd = -1 must be > 0"),
                                           ("lognormal", -0.2, 0.5, "median = -0.2"),
                                           ("loguniform", 0.0, 1.0, "low = 0 must be > 0"),
                                           ("uniform", 0.5, 0.1, "low < high")])
def test_prior_refuses_bad_numbers_naming_them(kind: str, a: float, b: float,
                                               says: str) -> None:
    with pytest.raises(ParameterError, match=says) as info:
        Prior("k", kind, a, b, 0.0, 2.0)
    assert info.value.name == "k"


def test_posterior_refuses_bad_input_before_any_run(tmp_path) -> None:  # type: ignore[no-untyped-def]
    nosd = tmp_path / "nosd.csv"
    nosd.write_text("day,radius\n5,4.0\n10,3.0\n15,2.0\n")
    with pytest.raises(ParameterError, match="needs the measurement sd"):
        posterior(nosd, ["k"], noise="known")  # (the default, auto, estimates it)
    with pytest.raises(ParameterError, match="walkers"):
        posterior(DATA, ["k", "f"], walkers=4)
    with pytest.raises(ParameterError, match="draws"):
        posterior(DATA, ["k"], draws=0)
    with pytest.raises(ParameterError, match="not free"):
        posterior(DATA, ["k"], priors={"f": "normal:0.2,0.1"}, starts=1, profile=False)


# -- the sampler's output ----------------------------------------------------------------
def test_log_likelihood_is_the_gaussian_of_an_independent_run(small) -> None:  # type: ignore[no-untyped-def]
    """The stored pointwise ln p(y_i | f) of a draw against a fresh simulate at that f."""
    wd = read_wound_data(DATA)
    f = float(small.chains["f"][5, 17])
    run = mw.simulate(mw.parameters(k=0.25, f=f), until=25.0, times=wd.day)
    a = np.asarray(run.series["wound_radius"], dtype=float)
    ll = -0.5 * ((a - wd.value) / wd.sd) ** 2 - np.log(math.sqrt(2 * math.pi) * wd.sd)
    np.testing.assert_allclose(small.log_likelihood[5, 17], ll, rtol=0, atol=1e-9)
    # the prior: uniform on the search range of f
    lo, hi = small.fit.bounds["f"]
    assert small.log_prior[5, 17] == pytest.approx(-math.log(hi - lo), rel=1e-12)


def test_posterior_of_a_nearly_linear_parameter_matches_the_laplace_approximation(
        small) -> None:  # type: ignore[no-untyped-def]
    """f alone on daily radii is nearly linear: the posterior mean and sd are the
    least-squares estimate and its standard error, within the Monte Carlo error (the mean
    has sd sd/sqrt(ESS); the sd's relative error is ~1/sqrt(2 ESS)): 4 of those errors."""
    s = small.summary()["f"]
    ess = small.ess_bulk["f"]
    assert ess > 50  # enough for the check below to mean something
    est, se = small.fit.estimates["f"], small.fit.standard_errors["f"]
    assert abs(s["mean"] - est) < 4 * s["sd"] / math.sqrt(ess)
    assert abs(s["sd"] / se - 1) < 4 / math.sqrt(2 * ess)
    lo, hi = s["interval"]
    assert lo < est < hi
    assert small.chains["f"].shape == (8, 60)
    assert small.walkers == 8 and small.steps == 60 and small.tune == 30
    assert small.evaluations >= 8 * 60  # every step's proposals were run
    assert 0.1 < small.acceptance < 0.9


def test_json_has_the_posterior_and_its_diagnostics(small) -> None:  # type: ignore[no-untyped-def]
    out = small.to_json()
    text = json.dumps(out, allow_nan=False)
    assert set(json.loads(text)["posterior"]["f"]) == {"mean", "sd", "median", "interval"}
    for key in ("rhat", "ess", "ess_tail", "acceptance", "converged", "loo", "aic", "bic",
                "reduced_chi2", "p_value", "estimates"):
        assert key in out
    assert out["rhat"]["f"] == pytest.approx(small.rhat["f"])
    assert out["converged"] == (not small.problems)
    # PSIS-LOO: elpd sums the pointwise values; close to the log-likelihood at the
    # estimate less about one (p_loo ~ the free parameters)
    loo = small.loo()
    assert small.loo_pointwise().sum() == pytest.approx(loo["elpd_loo"], rel=1e-9)
    ll_hat = small.fit.log_likelihood
    assert ll_hat - 3.0 < loo["elpd_loo"] < ll_hat
    assert 0.3 < loo["p_loo"] < 3.0


def test_netcdf_is_arviz_inference_data(small, tmp_path) -> None:  # type: ignore[no-untyped-def]
    import arviz as az

    path = small.to_netcdf(tmp_path / "chain.nc")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        back = az.from_netcdf(path)
    np.testing.assert_array_equal(back.posterior["f"].values, small.chains["f"])
    assert back.log_likelihood["y"].shape == (8, 60, 25)
    assert back.posterior["f"].attrs["units"] == "MPa mm-1"
    assert float(az.rhat(back)["f"]) == pytest.approx(small.rhat["f"], rel=1e-9)
    with pytest.raises(OSError):
        small.to_netcdf(tmp_path / "missing" / "chain.nc")
    assert not (tmp_path / "missing").exists()


def test_predictive_band_holds_the_data_within_noise(small) -> None:  # type: ignore[no-untyped-def]
    wd = read_wound_data(DATA)
    pred = small.predictive(times=wd.day, draws=60)
    assert pred.curves.shape == (60, 25) and pred.failed == 0
    assert np.all(pred.lower <= pred.median) and np.all(pred.median <= pred.upper)
    assert np.all(pred.noise_upper - pred.noise_lower > pred.upper - pred.lower)
    inside = (wd.value >= pred.noise_lower) & (wd.value <= pred.noise_upper)
    # 95 % predictive intervals of 25 independent points: below 19 inside has probability
    # binom.cdf(18, 25, 0.95) = 1.6e-5 for a calibrated band
    assert inside.sum() >= 19
    with pytest.raises(ParameterError, match="observable"):
        small.predictive(observable="volume")


def test_short_chains_warn_of_non_convergence() -> None:
    with pytest.warns(ConvergenceWarning, match="R-hat|ESS"):
        r = posterior(DATA, ["f"], base=mw.parameters(k=0.25), walkers=8, draws=16, tune=0,
                      starts=1, profile=False)
    assert not r.converged and r.problems


def test_ctrl_c_in_a_batch_stops_the_posterior_without_emcees_traceback(
        monkeypatch, capsys) -> None:  # type: ignore[no-untyped-def]
    """emcee prints the traceback of anything the log density raises; a KeyboardInterrupt
    in the third batch of runs is kept and raised by the sampling loop itself, so the
    caller (the CLI: one line and exit status 130) sees it and nothing is printed."""
    from morphowound.inference.calibration import ForwardModel

    real = ForwardModel.predict_many
    calls = [0]

    def interrupted(self, X, workers):  # type: ignore[no-untyped-def]
        calls[0] += 1
        if calls[0] == 3:
            raise KeyboardInterrupt
        return real(self, X, workers)

    monkeypatch.setattr(ForwardModel, "predict_many", interrupted)
    with pytest.raises(KeyboardInterrupt):
        posterior(DATA, ["f"], base=mw.parameters(k=0.25), draws=80, tune=5, walkers=8,
                  starts=1, profile=False)
    assert calls[0] == 3
    captured = capsys.readouterr()
    assert "emcee" not in captured.out and "Traceback" not in captured.err
