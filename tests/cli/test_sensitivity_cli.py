"""`morphowound sensitivity SPEC.toml` as a user types it: JSON, files, resume, failures
(exit 1 with the reasons), refusals (exit 2), and the shipped example."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

from morphowound.cli import main
from morphowound.inference.sensitivity import load_spec, sensitivity

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "sensitivity.toml"

SMALL = """\
method = "sobol"
n = 8
seed = 7
outputs = ["wound_radius"]
times = [10, 25]
until = 25

[ranges]
n = [0.05, 0.15]
f = [0.1, 0.3]
"""
TINY = SMALL.replace("n = 8", "n = 2").replace("times = [10, 25]", "times = [25]")


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


def _spec(tmp_path: Path, text: str = SMALL, name: str = "spec.toml") -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_json_out_and_plot(runner, tmp_path):
    out, plot = tmp_path / "s.nc", tmp_path / "s.png"
    res = runner.invoke(main, ["sensitivity", _spec(tmp_path), "--json", "--out", str(out),
                               "--plot", str(plot)])
    assert res.exit_code == 0, res.output
    data = json.loads(res.output)
    assert data["method"] == "sobol" and data["runs"] == 8 * 6 and data["failed"] == 0
    assert data["times"] == [10.0, 25.0] and data["parameters"] == ["n", "f"]
    st = data["indices"]["wound_radius"]["ST"]
    assert st["f"][1] > 0.5 > 0.01 > st["n"][1]
    assert plot.stat().st_size > 10_000
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert float(ds.ST.sel(output="wound_radius", time=25.0, parameter="f")) == st["f"][1]
        assert int(ds.attrs["seed"]) == 7


def test_method_option_overrides_the_spec_and_text_output(runner, tmp_path):
    res = runner.invoke(main, ["sensitivity", _spec(tmp_path), "--method", "morris"])
    assert res.exit_code == 0, res.output
    assert "Morris" in res.output and "mu_star" in res.output
    assert "wound_radius at t = 25 day [mm]" in res.output


def test_set_option_equals_the_spec_set_table(runner, tmp_path):
    by_option = runner.invoke(main, ["sensitivity", _spec(tmp_path, TINY), "--json",
                                     "--set", "mu=0.3"])
    assert by_option.exit_code == 0, by_option.output
    by_table = runner.invoke(main, ["sensitivity", _spec(tmp_path, TINY + "[set]\nmu = 0.3\n",
                                                         "set.toml"), "--json"])
    a, b = (json.loads(r.output)["indices"] for r in (by_option, by_table))
    assert a == b
    plain = sensitivity(**load_spec(_spec(tmp_path, TINY, "plain.toml")))
    assert float(plain.ST.sel(parameter="f").item()) != a["wound_radius"]["ST"]["f"][0]


def test_store_resumes(runner, tmp_path):
    spec, store = _spec(tmp_path, TINY), str(tmp_path / "runs.zarr")
    first = json.loads(runner.invoke(main, ["sensitivity", spec, "--json", "--store", store])
                       .output)
    again = runner.invoke(main, ["sensitivity", spec, "--json", "--store", store])
    assert again.exit_code == 0, again.output
    second = json.loads(again.output)
    assert first["samples_computed"] == 12 and second["samples_reused"] == 12
    assert second["indices"] == first["indices"]


def test_failed_runs_exit_1_with_count_and_reason(runner, tmp_path):
    spec = _spec(tmp_path, TINY.replace("n = [0.05, 0.15]", "A = [4.0, 4.8]"))
    out = tmp_path / "f.nc"
    res = runner.invoke(main, ["sensitivity", spec, "--json", "--out", str(out)])
    assert res.exit_code == 1
    data = json.loads(res.stdout)
    assert data["failed"] == data["invalid"] > 0 and data["not_computed"] == 1
    assert all("a_R" in r for r in data["failure_reasons"])
    assert data["indices"]["wound_radius"]["ST"]["f"] == [None]
    assert "narrow the ranges" in res.stderr and out.exists()
    # drop: the complete groups are analysed, and the run says so
    res = runner.invoke(main, ["sensitivity", _spec(tmp_path, SMALL.replace(
        "n = [0.05, 0.15]", "A = [4.0, 4.45]").replace("n = 8", 'n = 8\non_failure = "drop"'),
        "drop.toml")])
    assert res.exit_code == 0, res.output
    assert "Saltelli groups left out" in res.output


@pytest.mark.parametrize(
    ("args", "text", "words"),
    [
        ([], "colour = 3\n" + SMALL, ["unknown keys", "'colour'"]),
        ([], SMALL.replace("n = 8", "n = 6"), ["power of two"]),
        ([], SMALL.replace('["wound_radius"]', '["wound_area"]'), ["wound_area"]),
        ([], SMALL.replace("[ranges]\nn = [0.05, 0.15]\nf = [0.1, 0.3]", 'ranges = ["k"]'),
         ["k", "no default range"]),
        (["--out", "x.zarr"], SMALL, ["--out", ".nc"]),
        (["--plot", "x.txt"], SMALL, ["--plot", ".png"]),
        (["--workers", "0"], SMALL, ["--workers"]),
        (["--set", "mu=0.2", "--set", "shear_modulus=0.3"], SMALL, ["twice"]),
    ],
)
def test_bad_input_exits_2_with_a_message(runner, tmp_path, args, text, words):
    res = runner.invoke(main, ["sensitivity", _spec(tmp_path, text), *args])
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output
    for w in words:
        assert w in res.stderr


def test_missing_spec_exits_2(runner, tmp_path):
    res = runner.invoke(main, ["sensitivity", str(tmp_path / "none.toml")])
    assert res.exit_code == 2 and "does not exist" in res.stderr


def test_the_shipped_example_is_valid_and_runs_small():
    kw = load_spec(EXAMPLE)
    assert kw["method"] == "sobol" and kw["n"] == 256 and kw["times"][-1] == 25
    assert list(kw["ranges"]) == ["k", "m", "n", "f", "mu"]
    kw.update(n=2, times=[25.0])  # the same spec, 24 runs instead of 3072
    ds = sensitivity(**kw)
    assert ds.attrs["runs"] == 2 * 12 and ds.attrs["failed"] == 0
    assert np.all(np.isfinite(ds.S1.values))
