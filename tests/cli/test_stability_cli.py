"""``morphowound stability`` and ``heal --stability``: outputs, JSON keys, errors (the
analysis itself: tests/verification/test_stability.py)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

import morphowound as mw
from morphowound.cli import main


@pytest.fixture(scope="module")
def run(tmp_path_factory):  # type: ignore[no-untyped-def]
    path = tmp_path_factory.mktemp("stability") / "run.nc"
    result = mw.simulate(mw.parameters(f=0.4), until=10.0, times=np.arange(0.0, 10.01, 0.5))
    result.to_netcdf(path)
    return path


def test_the_stability_command(run, tmp_path):  # type: ignore[no-untyped-def]
    runner = CliRunner()
    plot, out = tmp_path / "st.png", tmp_path / "st.nc"
    done = runner.invoke(main, ["stability", str(run), "--modes", "2:30", "--plot", str(plot),
                                "--out", str(out)])
    assert done.exit_code == 0, done.output
    assert done.output.startswith("unstable: onset at t = ")
    assert "mode n = 2" in done.output and f"wrote {plot}" in done.output
    assert plot.stat().st_size > 10_000 and out.stat().st_size > 1_000
    assert not list(tmp_path.glob(".*"))  # written atomically
    saved = mw.stability(run, "2:30")
    import xarray as xr

    with xr.open_dataset(out, engine="h5netcdf") as ds:
        np.testing.assert_allclose(ds["margin"].values, saved["margin"].values, rtol=1e-12)


def test_the_json_object(run):  # type: ignore[no-untyped-def]
    done = CliRunner().invoke(main, ["stability", str(run), "--modes", "2,8,40", "--json"])
    assert done.exit_code == 0, done.output
    obj = json.loads(done.output)
    assert {"times", "critical_mode", "margin", "onset_time", "onset_mode"} <= obj.keys()
    assert len(obj["margin"]) == len(obj["times"]) == 21 and len(obj["margin"][0]) == 3
    assert obj["modes"] == [2, 8, 40] and 6.5 < obj["onset_time"] < 7.5
    assert obj["onset_mode"] == 2


def test_a_stable_run_says_so(tmp_path):  # type: ignore[no-untyped-def]
    path = tmp_path / "early.nc"
    mw.simulate(mw.parameters(), until=2.0, times=[0.5, 1.0, 2.0]).to_netcdf(path)
    done = CliRunner().invoke(main, ["stability", str(path), "--modes", "2:20", "--json"])
    obj = json.loads(done.output)
    assert obj["onset_time"] is None and obj["onset_mode"] is None
    text = CliRunner().invoke(main, ["stability", str(path), "--modes", "2:20"]).output
    assert text.startswith("stable at every output for modes 2:20 (follower edge loads)")


@pytest.mark.parametrize(("args", "message"), [
    (["--modes", "1:30"], "mode 1 is outside integers 2 ... 2000"),
    (["--modes", "x"], "is not a list of modes"),
    (["--density", "0"], "density = 0.0 is outside its valid range [0.25, 64]"),
    (["--load", "sticky"], "Invalid value for '--load'"),
    (["--plot", "f.txt"], "--plot"),
])
def test_bad_options_exit_2(run, args, message):  # type: ignore[no-untyped-def]
    done = CliRunner().invoke(main, ["stability", str(run), *args])
    assert done.exit_code == 2 and message in done.output, done.output


def test_a_file_that_is_not_a_run(tmp_path):  # type: ignore[no-untyped-def]
    junk = tmp_path / "junk.nc"
    junk.write_bytes(b"not netcdf")
    done = CliRunner().invoke(main, ["stability", str(junk)])
    assert done.exit_code == 2 and "not a NetCDF-4 file written by morphowound" in done.output


def test_heal_with_stability():  # type: ignore[no-untyped-def]
    runner = CliRunner()
    done = runner.invoke(main, ["heal", "--until", "8", "--times", "0,2,4,6,7,8", "--set",
                                "f=0.4", "--stability", "--json"])
    assert done.exit_code == 0, done.output
    obj = json.loads(done.output)
    assert obj["stability"]["onset_mode"] == 2 and 6 < obj["stability"]["onset_time"] < 7
    text = runner.invoke(main, ["heal", "--until", "4", "--times", "1,2,3,4", "--stability"])
    assert text.exit_code == 0 and "stable at every output for modes 2:120" in text.output
