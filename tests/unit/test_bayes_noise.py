"""The posterior with the measurement sd unknown (issue 22): sigma sampled as a nuisance
parameter beside the free ones. One small posterior (f free, k = 0.25 the truth, the
example radii without their sd column; 8 walkers) is shared; each check is exact or has
its Monte Carlo tolerance stated."""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import morphowound as mw
from morphowound.errors import ConvergenceWarning, ParameterError
from morphowound.inference.bayes import SIGMA_RANGE, PosteriorResult, posterior
from morphowound.inference.calibration import WoundData, read_wound_data

ROOT = str(Path(__file__).resolve().parents[2])
DATA = ROOT + "/examples/data/identifiability/daily_radii_healing.csv"


def _table_without_sd() -> dict[str, np.ndarray]:
    wd = read_wound_data(DATA)
    return {"day": np.asarray(wd.day), "radius": np.asarray(wd.value)}


@pytest.fixture(scope="module")
def est() -> PosteriorResult:
    """f and sigma: 8 walkers x 60 steps after 30 (about 700 runs)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        return posterior(_table_without_sd(), ["f"], base=mw.parameters(k=0.25), walkers=8,
                         draws=480, tune=30, starts=1, profile=False, seed=3)


def test_without_an_sd_the_noise_is_estimated_and_reported(est: PosteriorResult) -> None:
    assert est.noise == "estimated" and est.sampled == ("f", "sigma")
    assert est.fit.sd_source == "estimated"
    sig = est.chains["sigma"]
    assert sig.shape == (8, 60) and np.all(sig > 0)
    s = est.summary()
    assert set(s) == {"f", "sigma"}
    # the prior's default range: 1e-4 to 1 x the largest radius (4.40 mm)
    top = float(np.max(read_wound_data(DATA).value))
    assert est.sigma_prior is not None and est.sigma_prior.unit == "mm"
    assert (est.sigma_prior.low, est.sigma_prior.high) == pytest.approx(
        (SIGMA_RANGE[0] * top, SIGMA_RANGE[1] * top), rel=1e-12)
    out = json.loads(json.dumps(est.to_json(), allow_nan=False))
    assert set(out["posterior"]["sigma"]) == {"mean", "sd", "median", "interval"}
    assert out["noise"]["mode"] == "estimated" and out["noise"]["unit"] == "mm"
    assert "sigma" in out["rhat"] and "sigma" in out["ess"] and "sigma" in out["priors"]
    assert "sigma" in est.table() and "noise: one sd sigma" in est.table()
    # the data were made with sd 0.01 mm: its posterior is of that size (the 25 residuals
    # of this noise draw give 0.0080 mm: the interval holds both)
    lo, hi = s["sigma"]["interval"]
    assert lo < float(est.fit.sd[0]) < hi and lo < 0.01 < hi


def test_log_likelihood_uses_each_draws_sigma(est: PosteriorResult) -> None:
    """The stored pointwise ln p(y_i | f, sigma) of a draw against a fresh simulate at
    that f with that draw's sigma; every draw's against the stored model values."""
    wd = read_wound_data(DATA)
    w, d = 5, 17
    f, sigma = float(est.chains["f"][w, d]), float(est.chains["sigma"][w, d])
    run = mw.simulate(mw.parameters(k=0.25, f=f), until=25.0, times=wd.day)
    a = np.asarray(run.series["wound_radius"], dtype=float)
    ll = -0.5 * ((a - wd.value) / sigma) ** 2 - math.log(math.sqrt(2 * math.pi) * sigma)
    np.testing.assert_allclose(est.log_likelihood[w, d], ll, rtol=0, atol=1e-9)
    s = est.chains["sigma"][..., None]
    every = -0.5 * ((est.predicted - wd.value) / s) ** 2 - np.log(math.sqrt(2 * math.pi) * s)
    np.testing.assert_allclose(est.log_likelihood, every, rtol=1e-12, atol=1e-12)
    # the prior in the walkers' coordinates: f uniform, ln sigma uniform (log-uniform
    # sigma times the Jacobian sigma): a constant, -ln(range of f) - ln ln(high/low)
    lo, hi = est.fit.bounds["f"]
    assert est.sigma_prior is not None
    const = -math.log(hi - lo) - math.log(math.log(est.sigma_prior.high /
                                                   est.sigma_prior.low))
    np.testing.assert_allclose(est.log_prior, const, rtol=1e-12)


def test_loo_and_waic_follow_sigma(est: PosteriorResult) -> None:
    """LOO and WAIC come from the stored log-likelihood (with sigma). WAIC recomputed by
    hand from it: lppd - p_waic, p_waic the summed variance of ln p over the draws."""
    ll = est.log_likelihood.reshape(-1, est.log_likelihood.shape[-1])
    lppd = np.log(np.mean(np.exp(ll), axis=0))
    p_waic = np.var(ll, axis=0)  # (ArviZ: the variance over the draws, ddof 0)
    w = est.waic()
    assert w["elpd_waic"] == pytest.approx(float(np.sum(lppd - p_waic)), rel=1e-9)
    assert w["p_waic"] == pytest.approx(float(np.sum(p_waic)), rel=1e-9)
    loo = est.loo()
    assert est.loo_pointwise().sum() == pytest.approx(loo["elpd_loo"], rel=1e-9)
    # two parameters now (f and sigma): p_loo about 2; with sigma moving every row's
    # likelihood, even the days before contraction count in the Pareto diagnostic
    assert 1.0 < loo["p_loo"] < 4.0


def test_inference_data_holds_sigma(est: PosteriorResult, tmp_path: Path) -> None:
    import arviz as az

    path = est.to_netcdf(tmp_path / "chain.nc")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        back = az.from_netcdf(path)
    np.testing.assert_array_equal(back.posterior["sigma"].values, est.chains["sigma"])
    assert back.posterior["sigma"].attrs["units"] == "mm"
    assert back.attrs["noise"] == "estimated"
    assert "sd" not in back.constant_data  # not a constant: it is in the posterior
    # the predictive draws carry each draw's sigma: their residuals from the model have
    # that sd. Over 480 x 25 values, the ratio's sd is 1/sqrt(2 x 12,000) = 0.0065: 5 of
    # those, 0.033
    z = (back.posterior_predictive["y"].values - est.predicted) / est.chains["sigma"][..., None]
    assert float(np.std(z)) == pytest.approx(1.0, abs=0.033)


def test_predictive_noise_band_uses_sigma(est: PosteriorResult) -> None:
    wd = read_wound_data(DATA)
    pred = est.predictive(times=wd.day, draws=200)
    assert pred.sd == pytest.approx(float(np.median(est.chains["sigma"])), rel=1e-12)
    half = 0.5 * (pred.noise_upper - pred.noise_lower)
    # where the curve's band is narrow beside the noise, half the predictive band is about
    # 1.96 sigma; the 2.5 % quantile of 200 draws has a Monte Carlo sd of about 0.19 sigma
    # (sqrt(p (1 - p) / n) / phi(1.96)), so the half-width is within 4 x 0.19 / 1.96 = 40 %
    wide = pred.width < 0.5 * half
    assert wide.sum() >= 10
    np.testing.assert_array_less(np.abs(half[wide] / (1.96 * pred.sd) - 1), 0.4)
    with pytest.raises(ParameterError, match="estimated for radius"):
        est.predictive(observable="area")
    # the plot's error bars are the posterior median of sigma
    from morphowound.inference.bayes import plot_posterior

    fig = plot_posterior(est, pred)
    bars = fig.axes[0].containers[0]
    seg = bars.lines[2][0].get_segments()[0]
    assert seg[1][1] - seg[0][1] == pytest.approx(2 * pred.sd, rel=1e-9)
    assert fig.axes[2].get_ylabel() == "sigma [mm]"  # f against sigma


def test_noise_modes_and_refusals(tmp_path: Path) -> None:
    nosd = _table_without_sd()
    with pytest.raises(ParameterError, match="noise = 'known' needs the measurement sd"):
        posterior(nosd, ["k"], noise="known")
    with pytest.raises(ParameterError, match="noise = 'estimate' asks") as info:
        posterior(DATA, ["k"], noise="estimate", sd=0.01)
    assert info.value.name == "sd"
    with pytest.raises(ParameterError, match="noise = 'guess'"):
        posterior(DATA, ["k"], noise="guess")
    with pytest.raises(ParameterError, match="sigma is the noise sd"):
        posterior(nosd, ["k", "sigma"])
    with pytest.raises(ParameterError, match="here the sd is known"):
        posterior(DATA, ["k"], priors={"sigma": "loguniform:0.001,0.1"})
    with pytest.raises(ParameterError, match="low end > 0 mm"):
        posterior(nosd, ["k"], priors={"sigma": "uniform:0,0.1"})
    with pytest.raises(ParameterError, match="walkers"):  # 2 x (2 + 1) + 2 = 8 at least
        posterior(nosd, ["k", "f"], walkers=6)
    both = WoundData(day=np.array([5.0, 10.0, 5.0, 10.0]), value=np.array([4.0, 3.0, 50.0, 28.0]),
                     sd=np.full(4, np.nan), observable=("radius", "radius", "area", "area"),
                     wound=("w",) * 4, where=tuple(f"row {i}" for i in range(4)))
    with pytest.raises(ParameterError, match="one noise sd cannot serve both units"):
        posterior(both, ["k"])


def test_a_given_sigma_prior_is_used() -> None:
    """A half-normal prior (normal:0,S truncated to the default range): the stored log
    prior is ln p(sigma) + ln sigma of that density, normalised on the range."""
    from scipy import stats

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        r = posterior(_table_without_sd(), ["f"], base=mw.parameters(k=0.25), walkers=8,
                      draws=16, tune=2, starts=1, profile=False,
                      priors={"sigma": "normal:0,0.02"})
    p = r.sigma_prior
    assert p is not None and p.kind == "normal" and "sigma: normal" in r.to_json()["priors"][
        "sigma"]
    s = r.chains["sigma"]
    mass = stats.norm.cdf(p.high, 0, 0.02) - stats.norm.cdf(p.low, 0, 0.02)
    want = stats.norm.logpdf(s, 0, 0.02) - math.log(mass) + np.log(s)
    lo, hi = r.fit.bounds["f"]
    np.testing.assert_allclose(r.log_prior, want - math.log(hi - lo), rtol=1e-10)


def test_known_noise_is_unchanged_by_an_sd_column() -> None:
    """With the sd column, auto means known: sigma is not sampled."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        r = posterior(DATA, ["f"], base=mw.parameters(k=0.25), walkers=8, draws=16, tune=2,
                      starts=1, profile=False)
    assert r.noise == "known" and "sigma" not in r.chains and r.sigma_prior is None
    assert r.to_json()["noise"] == {"mode": "known", "unit": "mm", "prior": None}
