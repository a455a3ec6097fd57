"""`fit` says when the model does not fit (issue 18, item 5): reduced chi2, a goodness-of-fit
p-value, AIC and BIC; the status poor_fit with a warning on a misfit; the failed-runs note
only when the failures lie where the answer is; the correlation as a labelled DataArray.

The misfit is the issue's: a rewounding experiment (`fit rewound.csv --free f --protocol
cut.toml`) whose data come from a growth rate k = 0.4 MPa-1 day-1 while the fit holds k at
the base 0.2 and frees only f. The clean fit frees both and must pass the test.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner
from scipy.stats import chi2

import morphowound as mw
from morphowound.cli import main
from morphowound.inference.calibration import REJECT_P, _failures, fit

TRUTH = {"k": 0.4, "f": 0.22}
SD = 0.01  # mm
DAYS = np.arange(1.0, 33.0)  # 32 radii, a cut at day 10


@pytest.fixture(scope="module")
def rewound(tmp_path_factory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("rewound")
    cut = folder / "cut.toml"
    cut.write_text('[[step]]\ntype = "cut"\nradius = 1.0\ntime = 10.0\n')
    run = mw.simulate(mw.parameters(**TRUTH), mw.Protocol.load(cut), until=32.0, times=DAYS)
    y = run.series["wound_radius"] + np.random.default_rng(1).normal(0.0, SD, DAYS.size)
    data = folder / "rewound.csv"
    data.write_text("day,radius,sd\n" + "".join(f"{d:g},{v:.6f},{SD:g}\n"
                                                 for d, v in zip(DAYS, y, strict=True)))
    return data, cut


def _run(args: list[str]) -> tuple[dict, str]:
    out = CliRunner().invoke(main, args)
    assert out.exit_code == 0, out.output
    return json.loads(out.stdout), out.stderr


def test_the_misfit_is_a_poor_fit_with_a_warning(rewound) -> None:
    data, cut = rewound
    got, err = _run(["fit", str(data), "--free", "f", "--protocol", str(cut), "--starts", "1",
                     "--json"])
    assert got["status"] == "poor_fit"
    assert got["dof"] == DAYS.size - 1
    # with k held at half its true value the curve after the cut cannot follow the data:
    # the residuals are many sd, far beyond chi2's spread sqrt(2 dof) ~ 8 about dof = 31
    assert got["chi2"] > got["dof"] + 10 * math.sqrt(2 * got["dof"])
    assert got["reduced_chi2"] == pytest.approx(got["chi2"] / got["dof"], rel=1e-12)
    assert got["p_value"] < REJECT_P
    assert "does not fit the data" in got["message"]
    assert "warning: the model is rejected by the data" in err
    table = CliRunner().invoke(main, ["fit", str(data), "--free", "f", "--protocol",
                                      str(cut), "--starts", "1", "--no-profile"])
    assert "status: poor_fit" in table.stdout and "reduced chi2 = " in table.stdout


def test_the_right_model_passes_and_its_criteria_follow_the_likelihood(rewound) -> None:
    data, cut = rewound
    got, err = _run(["fit", str(data), "--free", "k", "f", "--protocol", str(cut),
                     "--starts", "1", "--no-profile", "--json"])
    assert got["status"] == "success" and "warning" not in err
    n, p = DAYS.size, 2
    assert got["dof"] == n - p
    assert got["p_value"] == pytest.approx(float(chi2.sf(got["chi2"], n - p)), rel=1e-9)
    assert got["p_value"] > REJECT_P  # Gaussian noise of the stated sd: chi2 ~ dof
    # Gaussian log-likelihood with the sd known: -chi2/2 - n ln(sqrt(2 pi) sd)
    log_l = -0.5 * got["chi2"] - n * math.log(math.sqrt(2 * math.pi) * SD)
    assert got["aic"] == pytest.approx(2 * p - 2 * log_l, rel=1e-12)
    assert got["bic"] == pytest.approx(p * math.log(n) - 2 * log_l, rel=1e-12)
    assert "runs failed" not in got["message"]  # no failure near the answer


def test_an_estimated_sd_has_no_goodness_test_and_one_more_parameter() -> None:
    days = np.arange(3.0, 25.0, 3.0)
    run = mw.simulate(mw.parameters(k=0.25, f=0.22), until=24.0, times=days)
    y = run.series["wound_radius"] + np.random.default_rng(3).normal(0, 0.01, days.size)
    r = fit({"day": days, "radius": y}, ["f"], starts=1, profile=False)
    assert r.sd_source == "estimated" and math.isnan(r.reduced_chi2)
    assert math.isnan(r.p_value) and r.status != "poor_fit"
    js = r.to_json()
    assert js["reduced_chi2"] is None and js["p_value"] is None
    n, rss = days.size, r.chi2  # unweighted cost when the sd is estimated
    log_l = -0.5 * n * (math.log(2 * math.pi * rss / n) + 1)
    assert r.aic == pytest.approx(2 * 2 - 2 * log_l, rel=1e-12)  # f and the sd
    assert "no goodness-of-fit test" in r.table()


def test_the_correlation_is_a_labelled_data_array() -> None:
    days = np.arange(2.0, 25.0, 2.0)
    run = mw.simulate(mw.parameters(k=0.25, f=0.22), until=24.0, times=days)
    y = run.series["wound_radius"] + np.random.default_rng(4).normal(0, 0.01, days.size)
    r = fit({"day": days, "radius": y, "sd": np.full(days.size, 0.01)}, ["k", "f"], starts=1,
            profile=False)
    c = r.correlation
    assert isinstance(c, xr.DataArray) and c.dims == ("parameter", "other")
    assert list(c["parameter"].values) == ["k", "f"] == list(c["other"].values)
    assert c.attrs["units"] == "1"
    kf = float(c.sel(parameter="k", other="f"))
    assert kf == float(c.sel(parameter="f", other="k"))  # symmetric
    assert -1.0 < kf < 0.0  # more growth, less contraction: the healing ridge
    assert float(c.sel(parameter="k", other="k")) == 1.0
    assert r.to_json()["correlation"]["k"]["f"] == kf


def test_a_failure_counts_only_inside_the_intervals() -> None:
    names = ("k", "f")
    lo, hi = np.array([0.0, 0.0]), np.array([2.0, 1.3])
    intervals = {"k": (0.2, 0.3), "f": (0.2, None)}  # f open above: up to its bound 1.3
    found = [(np.array([0.25, 1.0]), "inside"), (np.array([1.5, 0.25]), "k outside"),
             (np.array([0.25, 0.1]), "f outside")]
    out = _failures(found, names, intervals, lo, hi, True, np.array([0.25, 0.25]),
                    np.array([0.01, 0.01]))
    assert [f["near"] for f in out] == [True, False, False]
    assert out[0]["params"] == {"k": 0.25, "f": 1.0} and out[0]["message"] == "inside"
    # without profiles: within 3 standard errors of the estimate
    out = _failures(found, names, intervals, lo, hi, False, np.array([0.25, 1.0]),
                    np.array([0.01, 0.01]))
    assert [f["near"] for f in out] == [True, False, False]
