"""The report command: writes one HTML file, refuses other suffixes and bad runs (the page
itself: tests/unit/test_report.py)."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

import morphowound as mw
from morphowound.cli import main


@pytest.fixture(scope="module")
def run(tmp_path_factory):  # type: ignore[no-untyped-def]
    path = tmp_path_factory.mktemp("report") / "run.nc"
    result = mw.simulate(mw.parameters(mu=0.3), until=5.0)
    result.to_netcdf(path)
    return path, result


def test_the_report_command(run, tmp_path):
    path, _ = run
    runner = CliRunner()
    out = tmp_path / "r.html"
    done = runner.invoke(main, ["report", str(path), "--out", str(out)])
    assert done.exit_code == 0, done.output
    assert f"wrote {out}" in done.output and out.stat().st_size > 100_000
    assert not list(tmp_path.glob(".*"))  # written atomically
    bad = runner.invoke(main, ["report", str(path), "--out", str(tmp_path / "r.pdf")])
    assert bad.exit_code == 2 and "must end in .html" in bad.output
    junk = tmp_path / "junk.nc"
    junk.write_bytes(b"not netcdf")
    bad = runner.invoke(main, ["report", str(junk), "--out", str(tmp_path / "j.html")])
    assert bad.exit_code == 2 and "not a NetCDF-4 file written by morphowound" in bad.output
    assert not (tmp_path / "j.html").exists()
    missing = runner.invoke(main, ["report", str(tmp_path / "none.nc")])
    assert missing.exit_code == 2
