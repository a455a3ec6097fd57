"""SolverOptions: one frozen, validated object of simulate's solver options, passed on by
every study command unchanged (and recorded as what ran)."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

import morphowound as mw
from morphowound.batch import check_run_options
from morphowound.errors import ParameterError
from morphowound.options import SolverOptions, expand


@pytest.mark.parametrize(("field", "value", "match"), [
    ("rtol", 1.0, r"rtol = 1.0 must lie in \[1e-13, 1e-2\]"),
    ("atol", 0.0, r"atol = 0.0 must lie in \(0, 1e-2\]"),
    ("nodes", 4, r"nodes = 4 must be None or an integer in \[8, 160\]"),
    ("cluster", -1.0, r"cluster = -1.0 mm must be None or in \(0, 100\] mm"),
    ("method", "euler", r"method = 'euler'; choose one of 'radau', 'bdf'"),
    ("backend", "gpu", r"backend = 'gpu'; choose one of"),
    ("resolution", "fine", r"resolution = 'fine'; choose one of"),
    ("time_limit", 0.0, r"time_limit = 0.0 must be None \(no limit\) or a time > 0"),
])
def test_a_bad_option_is_refused_when_built_naming_it(field, value, match):
    with pytest.raises(ParameterError, match=match) as info:
        SolverOptions(**{field: value})
    assert info.value.name == field
    with pytest.raises(ParameterError, match=match):  # simulate's keyword: the same check
        mw.simulate(mw.parameters(), until=1.0, times=[1.0], **{field: value})


def test_options_are_frozen_and_replace_validates():
    o = SolverOptions(rtol=1e-7)
    with pytest.raises(dataclasses.FrozenInstanceError):
        o.rtol = 1e-3  # type: ignore[misc]
    assert o.replace(nodes=24).nodes == 24
    with pytest.raises(ParameterError, match="nodes"):
        o.replace(nodes=2)


def test_simulate_with_options_equals_simulate_with_the_keywords():
    p = mw.parameters()
    o = SolverOptions(rtol=1e-7, atol=1e-9, nodes=24)
    a = mw.simulate(p, times=[5.0, 25.0], options=o)
    b = mw.simulate(p, times=[5.0, 25.0], rtol=1e-7, atol=1e-9, nodes=24)
    assert np.array_equal(a.wound_radius, b.wound_radius)
    assert a.solver["rtol"] == 1e-7 and a.solver["atol"] == 1e-9


def test_an_option_given_twice_is_refused():
    with pytest.raises(ParameterError, match="rtol given both in options= and as a keyword"):
        mw.simulate(mw.parameters(), times=[1.0], until=1.0, options=SolverOptions(),
                    rtol=1e-7)
    with pytest.raises(ParameterError, match="must be a SolverOptions"):
        expand({"options": {"rtol": 1e-7}})
    with pytest.raises(ParameterError, match="nodes given both"):
        check_run_options({"options": SolverOptions(), "nodes": 30}, np.array([1.0]))


def test_a_batch_and_a_sweep_pass_the_options_on_and_record_them(tmp_path):
    o = SolverOptions(rtol=1e-7, atol=1e-9)
    samples = [mw.parameters(), mw.parameters(k=0.3)]
    runs = mw.simulate_many(samples, times=[25.0], options=o)
    single = [mw.simulate(s, times=[25.0], rtol=1e-7, atol=1e-9) for s in samples]
    for r, s in zip(runs, single, strict=True):
        assert np.array_equal(r.wound_radius, s.wound_radius)
        assert r.solver["rtol"] == 1e-7
    ds = mw.sweep([{"k": 0.2}, {"k": 0.3}], base=mw.parameters(), times=[25.0], options=o,
                  workers=1)
    assert np.array_equal(ds.wound_radius.sel(time=25.0).values,
                          [s.wound_radius[-1] for s in single])
    recorded = json.loads(ds.attrs["simulate_options"])  # by field, as keywords would be
    assert recorded["rtol"] == "1e-07" and recorded["atol"] == "1e-09"


def test_one_at_a_time_passes_the_options_on():
    from morphowound.analyses.studies import one_at_a_time

    o = SolverOptions(rtol=1e-7, atol=1e-9)
    ds = one_at_a_time(mw.parameters(), ["k"], (0.1,), times=[25.0], options=o)
    want = mw.simulate(mw.parameters(k=0.22), times=[25.0], rtol=1e-7, atol=1e-9)
    assert float(ds.wound_radius.sel(parameter="k", fraction=0.1)) == pytest.approx(
        want.wound_radius[-1], abs=1e-12)
