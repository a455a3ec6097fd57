"""Contraction laws (Eqs 27-28 and the decaying alternative): the switch against its
formula written out, the edge traction the runs impose, a limit, the records.

The protocol integrates H(t) exactly (linear per segment, split at every knot), so the
edge condition T_rr(A0) = f a H(t) holds to the round-off of the linear solve that imposes
it (1e-12 MPa, as for the default law in test_simulation.py).
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
import pytest
from click.testing import CliRunner

import morphowound as mw
from morphowound.cli import main
from morphowound.contraction import (
    CONTRACTION_LAWS,
    ContractionLaw,
    DecayingContraction,
    LinearSwitch,
    contraction_from_parameters,
)
from morphowound.errors import ParameterError
from morphowound.lawgen import law_parameter

T = np.linspace(-1.0, 40.0, 4101)


def _eq28(t, t_c, t_m):
    return np.clip((t - t_c) / (t_m - t_c), 0.0, 1.0)


def _decay(t, t_c, t_m, t_d):
    return np.where(t <= t_m, _eq28(t, t_c, t_m), np.clip(1.0 - (t - t_m) / t_d, 0.0, 1.0))


def test_the_switches_against_their_formulas():
    assert np.allclose(LinearSwitch(2.0, 14.0)(T), _eq28(T, 2.0, 14.0), atol=1e-15)
    assert np.allclose(DecayingContraction(3.0, 9.0, 5.0)(T), _decay(T, 3.0, 9.0, 5.0),
                       atol=1e-15)
    assert LinearSwitch(2.0, 14.0)(8.0) == 0.5
    assert set(CONTRACTION_LAWS) == {"switch", "decay"}
    p = mw.parameters(contraction="decay", t_c=3.0, t_m=9.0, t_d=5.0)
    assert contraction_from_parameters(p) == DecayingContraction(3.0, 9.0, 5.0)


def test_the_edge_traction_of_a_decaying_run_is_f_a_h():
    p = mw.parameters(contraction="decay", t_d=4.0)
    times = np.linspace(0.3, 29.7, 50)  # none at a knot (2, 14, 18 day)
    res = mw.simulate(p, until=30.0, times=times)
    want = p.f * res.wound_radius * _decay(times, p.t_c, p.t_m, p.t_d)
    assert np.allclose(res.T_rr[:, 0], want, atol=1e-12, rtol=0)
    assert np.allclose(res.contraction_stress, want, atol=1e-12, rtol=0)
    laws = res.solver["laws"]["contraction"]
    assert laws["class"] == "morphowound.contraction.DecayingContraction"
    assert laws["fields"] == {"t_c": 2.0, "t_m": 14.0, "t_d": 4.0}


def test_a_slow_decay_tends_to_eq28_at_first_order():
    """H differs from Eq 28 by (t - t_m)/t_d after t_m: a(25) approaches the Eq 28 run
    as 1/t_d (the response is smooth in H), so doubling t_d halves the gap."""
    times = [25.0]
    base = mw.simulate(mw.parameters(), times=times).wound_radius[-1]
    gaps = [abs(mw.simulate(mw.parameters(contraction="decay", t_d=t_d), times=times)
                .wound_radius[-1] - base) for t_d in (400.0, 800.0)]
    assert gaps[0] > 1e-4  # well above the solver's 1e-6 mm
    assert gaps[0] / gaps[1] == pytest.approx(2.0, rel=0.02)


def test_contraction_laws_refuse_bad_fields():
    with pytest.raises(ParameterError, match=r"t_d = 0.0 day is outside its valid range"):
        DecayingContraction(2.0, 14.0, 0.0)
    with pytest.raises(ParameterError, match="t_d"):
        mw.parameters(contraction="decay", t_d=-1.0)

    @dataclass(frozen=True)
    class Backwards(ContractionLaw):
        t_on: float = law_parameter(5.0, unit="day", low=0.0)

        def knots(self):
            return ((self.t_on, 0.0), (self.t_on - 1.0, 1.0))

    with pytest.raises(ParameterError, match="must increase strictly"):
        Backwards()


def test_the_cli_runs_and_records_the_decaying_law():
    out = CliRunner().invoke(main, ["heal", "--set", "contraction=decay", "--set", "t_d=5",
                                    "--times", "10,20", "--json"])
    assert out.exit_code == 0, out.output
    summary = json.loads(out.output)
    assert summary["laws"]["contraction"]["fields"]["t_d"] == 5.0
    assert summary["laws"]["contraction"]["class"].endswith("DecayingContraction")
