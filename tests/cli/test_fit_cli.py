"""`morphowound fit` as a user types it: JSON keys, open interval ends, plots, protocols,
and the exit codes of bad data (2, with the line and column named)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import morphowound as mw
from morphowound.cli import main

TRUTH = {"k": 0.25, "f": 0.22}


def _write(path: Path, days, values, sd: float, column: str = "radius") -> Path:
    lines = ["# synthetic: bowden2016 with k = 0.25, f = 0.22, seeded noise",
             f"day,{column},sd"]
    lines += [f"{d:g},{v:.6f},{sd:g}" for d, v in zip(days, values, strict=True)]
    path.write_text("\n".join(lines) + "\n")
    return path


def _synthetic(path: Path, days, sd: float = 0.01, seed: int = 5, protocol=None) -> Path:
    days = np.asarray(days, dtype=float)
    run = mw.simulate(mw.parameters(**TRUTH), protocol, until=float(days.max()), times=days)
    rng = np.random.default_rng(seed)
    return _write(path, days, run.series["wound_radius"] + rng.normal(0, sd, days.size), sd)


def _json(out) -> dict:
    assert out.exit_code == 0, out.output

    def bad(token):
        raise AssertionError(f"invalid JSON constant {token}")

    return json.loads(out.stdout, parse_constant=bad)


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


def test_fit_json_has_estimates_intervals_cost_status(runner, tmp_path):
    data = _synthetic(tmp_path / "radius.csv", np.arange(3.0, 25.0, 3.0))
    out = _json(runner.invoke(main, ["fit", str(data), "--free", "k", "f", "--starts", "1",
                                     "--json"]))
    assert {"estimates", "intervals", "cost", "status"} <= set(out)
    assert out["status"] == "success" and out["n_data"] == 8
    for name, true in TRUTH.items():
        lo, hi = out["intervals"][name]
        assert lo < out["estimates"][name] < hi
        assert lo < true < hi
    assert out["cost"] > 0 and out["correlation"]["k"]["f"] < 0


def test_free_names_may_be_given_three_ways(runner, tmp_path):
    data = _synthetic(tmp_path / "radius.csv", [5.0, 10.0, 15.0, 20.0])
    results = []
    for args in (["--free", "k", "f"], ["--free", "k", "--free", "f"], ["--free", "k,f"]):
        out = _json(runner.invoke(main, ["fit", str(data), *args, "--starts", "1",
                                         "--no-profile", "--json"]))
        results.append(out["estimates"])
    assert results[0] == results[1] == results[2]
    assert list(results[0]) == ["k", "f"]


def test_a_flat_direction_has_null_ends_and_plots(runner, tmp_path):
    """Contraction starts at day 2: radii up to day 2 do not fix f."""
    data = _synthetic(tmp_path / "early.csv", [0.5, 1.0, 1.5, 2.0])
    png = tmp_path / "fit.png"
    out = _json(runner.invoke(main, ["fit", str(data), "--free", "f", "--json",
                                     "--plot", str(png)]))
    assert out["intervals"]["f"] == [None, None]
    assert out["status"] == "non_identifiable" and out["non_identifiable"] == ["f"]
    assert png.stat().st_size > 0 and (tmp_path / "fit.profiles.png").stat().st_size > 0
    table = runner.invoke(main, ["fit", str(data), "--free", "f"])
    assert table.exit_code == 0
    assert "[open, open]" in table.output and "not identifiable" in table.output


def test_a_rewounded_wound_is_fitted_with_its_protocol(runner, tmp_path):
    cut = mw.Protocol((mw.Cut(radius=2.5, time=10.0, reheal=True),))
    data = _synthetic(tmp_path / "cut.csv", [4.0, 8.0, 11.0, 14.0, 18.0], protocol=cut)
    toml = tmp_path / "cut.toml"
    cut.save(toml)
    out = _json(runner.invoke(main, ["fit", str(data), "--free", "f", "--protocol", str(toml),
                                     "--set", "k=0.25", "--starts", "1", "--json"]))
    lo, hi = out["intervals"]["f"]
    assert lo < TRUTH["f"] < hi
    plain = _json(runner.invoke(main, ["fit", str(data), "--free", "f", "--set", "k=0.25",
                                       "--starts", "1", "--no-profile", "--json"]))
    assert plain["cost"] > 10 * out["cost"]  # without the cut the model misses the data


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("day,radius,sd\n5,3.1,0.01\n10,abc,0.01\n", ["line 3, column 2 (radius)", "abc"]),
        ("day,radius\n5,-3.1\n10,2.0\n", ["line 2, column 2 (radius)", "negative"]),
        ("days,radius\n5,3.1\n", ["line 1, column 1", "unknown column 'days'"]),
        ("radius\n3.1\n", ["line 1", "missing column 'day'"]),
        ("day,radius,sd\n5,3.1,0.01\n", ["1 data point (line 2) for 2 free parameters"]),
    ],
)
def test_bad_data_exits_2_naming_line_and_column(runner, tmp_path, text, words):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    out = runner.invoke(main, ["fit", str(path), "--free", "k", "f"])
    assert out.exit_code == 2, out.output
    assert "Traceback" not in out.output
    for w in words:
        assert w in out.output


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--free", "nonsense"], ["nonsense", "shear_modulus"]),
        (["--free", "k", "--bounds", "k=1"], ["NAME=LOW,HIGH"]),
        (["--free", "k", "--bounds", "f=0.1,0.3"], ["not free"]),
        (["--free", "k", "--plot", "fit.txt"], ["--plot", ".png"]),
        (["--free", "k", "--observable", "area"], ["missing column 'area'"]),
        ([], ["--free"]),
    ],
)
def test_bad_options_exit_2(runner, tmp_path, args, words):
    data = _write(tmp_path / "ok.csv", [5.0, 10.0], [3.0, 2.0], 0.1)
    out = runner.invoke(main, ["fit", str(data), *args])
    assert out.exit_code == 2, out.output
    assert "Traceback" not in out.output
    for w in words:
        assert w in out.output
