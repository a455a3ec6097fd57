"""What the CLI prints comes from the library: Result.summary() (JSON values),
Result.table() and Protocol.describe() / Step.describe()."""

from __future__ import annotations

import json
import math

import pytest
from click.testing import CliRunner

import morphowound as mw
from morphowound.cli import main


@pytest.fixture(scope="module")
def run():
    protocol = mw.Protocol((mw.AxialCondition("load", 10.0, 2.0, 5.0), mw.Halt(8.0)))
    return mw.simulate(mw.parameters(), protocol, until=10.0, times=[0.0, 2.0, 5.0, 8.0, 10.0])


def test_summary_is_plain_json_of_the_run(run):
    s = run.summary()
    assert json.loads(json.dumps(s, allow_nan=False)) == s
    assert s["times"] == [0.0, 2.0, 5.0, 8.0, 10.0]
    assert s["wound_radius"] == [float(a) for a in run.series["wound_radius"]]
    assert s["edge_T_rr"] == [float(v) for v in run.fields["T_rr"][:, 0]]
    assert s["T_res"] == run.reference.T_res and s["status"] == run.status.value
    assert s["protocol"] == run.protocol.as_dict()
    assert all(v is None or math.isfinite(v) for v in s["contraction_stress"])  # NaN: null


def test_table_shows_the_times_protocol_steady_state_and_status(run):
    text = run.table(until=10.0)
    assert text.startswith(f"residual tension T_res = {run.reference.T_res:.6g} MPa")
    assert "protocol: N_z = 10 N on [2, 5) day; halt at day 8 (paper)" in text
    assert "remodelling from day 8" in text and "status: success" in text
    assert f"{run.series['wound_radius'][2]:.5f}" in text  # day 5, a switch of the protocol


def test_heal_prints_the_library_summaries(run):
    args = ["heal", "--until", "10", "--times", "0,2,5,8,10", "--load", "10@2:5",
            "--halt-at", "8"]
    out = CliRunner().invoke(main, [*args, "--json"])
    assert out.exit_code == 0, out.output
    got = json.loads(out.output)
    want = run.summary()
    assert got["wound_radius"] == want["wound_radius"] and got["protocol"] == want["protocol"]
    table = CliRunner().invoke(main, args)
    assert table.exit_code == 0
    assert run.table(until=10.0).split("status:")[0] in table.output


@pytest.mark.parametrize(("step", "text"), [
    (mw.AxialCondition("load", -10.0, 2.0, 14.0), "N_z = -10 N on [2, 14) day"),
    (mw.AxialCondition("free", 0.0, 2.0, 14.0), "axial free on [2, 14) day"),
    (mw.Halt(25.0), "halt at day 25 (option remodel)"),
    (mw.Halt(25.0, mode="equilibrium"), "halt at day 25 (equilibrium)"),
    (mw.Cut(radius=2.0, time=10.0, reheal=True), "cut to r = 2 mm at day 10 (reheal)"),
    (mw.Cut(radius=2.0, time=10.0), "cut to r = 2 mm at day 10 (option rewound)"),
    (mw.ParameterChange(25.0, {"mu": 0.22}), "from day 25: mu = 0.22"),
])
def test_each_step_describes_itself(step, text):
    assert step.describe() == text
    assert mw.Protocol((step,)).describe() == text


def test_a_protocol_describes_its_steps_in_order():
    p = mw.Protocol((mw.Cut(radius=1.0, time=5.0, reheal=False), mw.Halt(20.0)))
    assert p.describe() == "cut to r = 1 mm at day 5 (no contraction); halt at day 20 " \
                           "(option remodel)"
    assert mw.Protocol().describe() == ""
