"""The identifiability study: synthetic data reproducible from the seed (the shipped
files byte for byte), labelled SYNTHETIC; a tiny study recovers the truth in its
intervals, and the post-cut data narrow them; the joint profile's chi2 against an
independent residual sum; the files written read back."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import morphowound as mw
from morphowound import Cut, ParameterError, Protocol
from morphowound.figures.identifiability import write_study
from morphowound.inference.calibration import read_wound_data
from morphowound.inference.identifiability import (
    DEFAULT_CUT,
    DEFAULT_SEED,
    SAMPLINGS,
    Sampling,
    identifiability_study,
    joint_profile,
    synthetic_data,
)

SHIPPED = Path(__file__).resolve().parents[2] / "examples" / "data" / "identifiability"
TINY = Sampling("tiny", "radius", (5.0, 10.0, 15.0, 20.0, 25.0), (25.1, 26.0), sd=0.01)


def test_synthetic_data_same_seed_same_bytes_and_labelled():
    a = synthetic_data(TINY, seed=11)
    b = synthetic_data(TINY, seed=11)
    c = synthetic_data(TINY, seed=12)
    assert a.csv("rewound").encode() == b.csv("rewound").encode()
    assert a.csv("rewound") != c.csv("rewound")
    text = a.csv("rewound")
    assert text.startswith("# SYNTHETIC DATA (not measurements)")
    for needle in ("k = 0.25", "f = 0.22", "sd 0.01 mm", "seed 11", "cut of radius 1 mm"):
        assert needle in text
    # the true values are the model's; the noise is the seeded draw
    days = np.array([*TINY.healing_days, *TINY.post_cut_days])
    run = mw.simulate(mw.parameters(k=0.25, f=0.22), Protocol((DEFAULT_CUT,)), until=26.0,
                      times=days)
    np.testing.assert_allclose(a.true_value, run.series["wound_radius"], rtol=1e-12)
    z = np.random.default_rng([11, 0]).standard_normal(days.size)
    np.testing.assert_allclose(a.value, a.true_value + 0.01 * z, atol=5e-6)
    # the healing file is the rewound file's rows before the cut
    assert len(a.healing()) == 5 and len(a.rewound()) == 7
    assert "25.1" not in a.csv("healing").split("sd\n", 1)[1]


@pytest.mark.parametrize("index", range(len(SAMPLINGS)))
def test_shipped_datasets_are_reproducible_from_the_seed(index):
    """examples/data/identifiability/*.csv are exactly what the seed gives."""
    s = SAMPLINGS[index]
    data = synthetic_data(s, seed=DEFAULT_SEED, index=index)
    for case in ("healing", "rewound"):
        shipped = (SHIPPED / data.file_name(case)).read_bytes()
        assert shipped == data.csv(case).encode(), f"{data.file_name(case)} differs"
    readme = (SHIPPED / "README.md").read_text()
    assert "SYNTHETIC" in readme and f"seed {DEFAULT_SEED}" in readme
    assert Protocol.load(SHIPPED / "cut.toml") == Protocol((DEFAULT_CUT,))


def test_area_sampling_has_relative_sd():
    s = SAMPLINGS[1]
    assert s.observable == "area" and s.relative_sd == pytest.approx(0.10)
    data = synthetic_data(s, index=1)
    np.testing.assert_allclose(data.sd, 0.1 * data.true_value, rtol=1e-5)
    assert "10 % of the true area" in data.csv("healing")


def test_sampling_and_data_refusals():
    with pytest.raises(ParameterError, match="sd or relative_sd"):
        Sampling("x", "radius", (1.0,), (), sd=0.01, relative_sd=0.1)
    with pytest.raises(ParameterError, match="observable"):
        Sampling("x", "volume", (1.0,), (), sd=0.01)
    with pytest.raises(ParameterError, match="after the"):
        synthetic_data(Sampling("x", "radius", (5.0,), (20.0,), sd=0.01))
    with pytest.raises(ParameterError, match="grid"):
        identifiability_study(samplings=(TINY,), grid=1)


@pytest.fixture(scope="module")
def tiny_study():
    """Five healing radii, two post-cut radii; coarse 3 x 3 joint grids, one start."""
    return identifiability_study(samplings=(TINY,), grid=3, starts=1, pairs=False)


def test_tiny_study_intervals_contain_the_truth_and_narrow(tiny_study):
    st = tiny_study
    heal, rew = st.fits["tiny"]["healing"], st.fits["tiny"]["rewound"]
    assert heal.n_data == 5 and rew.n_data == 7
    assert rew.protocols["1"] == Protocol((DEFAULT_CUT,)) and heal.protocols["1"] is None
    for r in (heal, rew):
        assert r.status == "success"
        for k, v in st.truth.items():
            lo, hi = r.intervals[k]
            assert lo is not None and hi is not None and lo <= v <= hi, (k, r.intervals)
    for k in ("k", "f"):
        w_h = heal.intervals[k][1] - heal.intervals[k][0]
        w_r = rew.intervals[k][1] - rew.intervals[k][0]
        assert w_r < w_h
    assert heal.correlation[0, 1] < -0.5  # the ridge: more growth, less contraction
    rows = st.rows()
    assert [r["case"] for r in rows] == ["healing", "rewound"]
    assert rows[1]["narrowing"]["k"] > 1
    assert rows[0]["k"]["covers_truth"] and rows[1]["f"]["covers_truth"]
    # each case's joint profile on its own grid; D >= 0 with its minimum at the fit's
    for case, jp in st.joint["tiny"].items():
        assert jp.statistic.shape == (3, 3)
        assert np.nanmin(jp.statistic) >= -1e-6
        assert jp.chi2_min == pytest.approx(st.fits["tiny"][case].chi2, rel=1e-6)
    assert "narrower" in st.table()


def test_joint_profile_chi2_against_the_residuals():
    """D at a grid point = sum of squared standardised residuals of the run there minus
    chi2_min: computed here from simulate, independently."""
    data = synthetic_data(TINY, seed=5)
    wd = data.rewound()
    jp = joint_profile(wd, ["k", "f"], [0.2, 0.3], [0.22], base=mw.parameters(),
                       protocol=data.protocol, chi2_min=1.5)
    days = np.unique(wd.day)
    for i, k in enumerate((0.2, 0.3)):
        run = mw.simulate(mw.parameters(k=k, f=0.22), data.protocol, until=26.0, times=days)
        r = (run.series["wound_radius"] - wd.value) / wd.sd
        assert jp.statistic[0, i] == pytest.approx(float(r @ r) - 1.5, rel=1e-9)
    assert jp.threshold == pytest.approx(5.991, abs=1e-3)
    with pytest.raises(ParameterError, match="two"):
        joint_profile(wd, ["k"], [0.2], [0.2], base=mw.parameters())


def test_write_study_files_read_back(tiny_study, tmp_path):
    paths = write_study(tiny_study, tmp_path / "out")
    names = {p.name for p in paths}
    assert {"tiny_healing.csv", "tiny_rewound.csv", "cut.toml", "README.md", "results.json",
            "results.md", "data.png", "profiles.png", "joint.png"} <= names
    data = tiny_study.data["tiny"]
    back = read_wound_data(tmp_path / "out" / "data" / "tiny_rewound.csv")
    np.testing.assert_array_equal(back.value, data.value)
    np.testing.assert_array_equal(back.day, data.day)
    js = json.loads((tmp_path / "out" / "results.json").read_text(),
                    parse_constant=lambda c: (_ for _ in ()).throw(AssertionError(c)))
    assert js["synthetic"] is True and js["seed"] == DEFAULT_SEED
    row = js["rows"][1]
    assert row["case"] == "rewound" and row["k"]["interval"][0] is not None
    md = (tmp_path / "out" / "results.md").read_text()
    assert "SYNTHETIC" in md and "healing + post-cut" in md
    assert (tmp_path / "out" / "data.png").stat().st_size > 10_000
    with pytest.raises(ParameterError, match="file"):
        write_study(tiny_study, tmp_path / "out" / "results.md")


def test_cut_on_a_healing_day_is_refused():
    with pytest.raises(ParameterError, match="after the cut"):
        synthetic_data(TINY, cut=Cut(radius=1.0, time=20.0))
    assert math.isfinite(synthetic_data(TINY).value.sum())
