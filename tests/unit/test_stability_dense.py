"""The stability analysis at any time of a run, from its dense output (issue 18 with issue
20): the default set's short n = 2 window (onset day 13.53, docs/stability.md, found there
on outputs every 0.25 day) is missed by a run with sparse outputs and found again from
the dense output of the same run."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

import morphowound as mw
from morphowound.cli import main

SPARSE = [0.0, 3.0, 7.0, 11.0, 12.75, 25.0]


@pytest.fixture(scope="module")
def sparse_run() -> mw.Result:
    return mw.simulate(mw.parameters(), times=SPARSE)


def test_the_dense_output_finds_the_window_the_outputs_straddle(sparse_run) -> None:
    assert np.isnan(float(mw.stability(sparse_run, "2:4").onset_time))
    st = mw.stability(sparse_run, "2:4", every=0.1)
    assert int(st.onset_mode) == 2
    assert float(st.onset_time) == pytest.approx(13.53, abs=0.01)
    at = mw.stability(sparse_run, "2:4", times=[13.0, 13.5, 13.6, 14.0])
    assert list(at.time.values) == [13.0, 13.5, 13.6, 14.0]


def test_what_it_refuses(sparse_run) -> None:
    with pytest.raises(mw.ParameterError, match="times or every, not both"):
        mw.stability(sparse_run, "2:4", times=[13.0], every=0.5)
    with pytest.raises(mw.ParameterError, match="a Dataset holds only its outputs"):
        mw.stability(sparse_run.to_xarray(), "2:4", times=[13.0])
    with pytest.raises(mw.ParameterError, match="every"):
        mw.stability(sparse_run, "2:4", every=0.0)


def test_the_command_analyses_a_saved_run_every_days(sparse_run, tmp_path) -> None:
    path = sparse_run.to_netcdf(tmp_path / "run.nc")
    out = CliRunner().invoke(main, ["stability", str(path), "--modes", "2:4", "--every",
                                    "0.1", "--json"])
    assert out.exit_code == 0, out.output
    got = json.loads(out.output)
    assert got["onset_mode"] == 2 and got["onset_time"] == pytest.approx(13.53, abs=0.01)
