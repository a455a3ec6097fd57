"""`morphowound design` and `morphowound identifiability` as a user types them: the
JSON summary naming the best candidate, infeasible candidates listed (not a crash),
bad input with exit status 2 and no traceback, the plot written."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from morphowound.cli import main


def _json(out) -> dict:
    assert out.exit_code == 0, out.output

    def bad(token):
        raise AssertionError(f"invalid JSON constant {token}")

    return json.loads(out.stdout, parse_constant=bad)


def test_design_json_names_the_best_and_lists_the_infeasible(tmp_path):
    plot = tmp_path / "design.png"
    out = CliRunner().invoke(main, ["design", "--free", "k", "f", "--cut-days", "20,40",
                                    "--cut-radii", "1,25", "--set", "k=0.25", "--set",
                                    "f=0.22", "--json", "--plot", str(plot)])
    js = _json(out)
    assert js["free"] == ["k", "f"]
    assert js["best"]["cut_day"] == 20.0 and js["best"]["cut_radius"] == 1.0
    assert js["best"]["log_det_gain"] > 0
    assert js["plot"] == str(plot) and plot.stat().st_size > 10_000
    bad = {(c["cut_day"], c["cut_radius"]): c["message"] for c in js["infeasible"]}
    assert "outside the tissue" in bad[(20.0, 25.0)]
    assert "not before until" in bad[(40.0, 1.0)]
    assert len(js["candidates"]) == 4
    assert js["partner"]["fitted"] == ["f"]


def test_design_table_and_no_feasible_candidate():
    out = CliRunner().invoke(main, ["design", "k,f", "--cut-days", "30,31", "--until", "30"])
    assert out.exit_code == 2
    assert "infeasible" in out.stdout
    assert "no feasible candidate" in out.stderr
    assert "Traceback" not in out.output


@pytest.mark.parametrize("args, message", [
    (["--cut-days", "ten"], "--cut-days expects comma-separated numbers"),
    (["--cut-radii", ","], "--cut-radii is empty"),
    (["--sd", "-1"], "sd = -1"),
    (["--free", "k", "--free", "axial"], "model option"),
    (["--partner", "k"], "--partner expects NAME=VALUE"),
    (["--plot", "x.txt"], "--plot x.txt"),
])
def test_design_bad_input_exit_2(args, message):
    out = CliRunner().invoke(main, ["design", *args])
    assert out.exit_code == 2, out.output
    assert message in out.stderr
    assert "Traceback" not in out.output


def test_identifiability_refuses_a_file_as_out(tmp_path):
    f = tmp_path / "x"
    f.write_text("")
    out = CliRunner().invoke(main, ["identifiability", "--out", str(f)])
    assert out.exit_code == 2 and "is a file" in out.stderr


@pytest.mark.slow
def test_identifiability_quick_writes_everything(tmp_path):
    """The whole study at a low resolution (8-20 s on two shared cores)."""
    out = CliRunner().invoke(main, ["identifiability", "--out", str(tmp_path), "--quick",
                                    "--json"])
    js = _json(out)
    assert js["synthetic"] is True and len(js["rows"]) == 4
    for name in ("data.png", "profiles.png", "joint.png", "pairs.png", "results.json",
                 "results.md", "data/README.md", "data/daily_radii_rewound.csv"):
        assert (Path(tmp_path) / name).exists(), name
