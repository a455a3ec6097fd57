"""The explorer's logic without a browser or a server (morphowound.explorer.core and the
app's models): controls from the metadata, settings -> library objects or the library's
messages, the command line that reproduces a run, runs in a worker, exports."""

from __future__ import annotations

import dataclasses
import json
import shlex
import threading
import time
import tomllib

import numpy as np
import pytest
from click.testing import CliRunner

import morphowound as mw
from morphowound.cli import main
from morphowound.errors import ParameterError
from morphowound.explorer import core
from morphowound.explorer.core import (
    Prepared,
    RunData,
    Runner,
    Settings,
    control_of,
    controls,
    end_value_text,
    execute,
    heal_command,
    prepare,
    protocol_toml,
    run_label,
    settings_for_set,
)
from morphowound.parameters import OPTIONS, PARAMETERS, load_parameters
from morphowound.result import read_result_dataset


def with_values(s: Settings, **values: str) -> Settings:
    return dataclasses.replace(s, values={**s.values, **values})


def with_options(s: Settings, **options: str) -> Settings:
    return dataclasses.replace(s, options={**s.options, **options})


DEFAULT = settings_for_set()


# --------------------------------------------------------------------------- controls


def test_the_controls_are_the_metadata_in_its_order():
    params, options = controls()
    assert [c.name for c in params] == [p.symbol for p in PARAMETERS]
    assert [c.name for c in options] == [o.name for o in OPTIONS]
    for c, info in zip(params, PARAMETERS, strict=True):
        assert info.unit in c.label and info.range_text() in c.hint
        assert core.format_number(info.default) in c.hint
        assert c.description == info.description
    for c, opt in zip(options, OPTIONS, strict=True):
        assert c.choices == tuple(opt.choices) and c.number == opt.allows_number


@pytest.mark.parametrize("name", mw.available_parameter_sets())
def test_a_parameter_set_unchanged_prepares_to_itself(name):
    prepared = prepare(settings_for_set(name))
    assert prepared.ok, prepared.errors
    assert prepared.params == load_parameters(name)
    assert prepared.protocol == mw.Protocol() and prepared.until == 25.0


# --------------------------------------------------------------------------- messages


def library_message(fn, *args, **kwargs) -> str:  # type: ignore[no-untyped-def]
    with pytest.raises(mw.ParameterError) as info:
        fn(*args, **kwargs)
    return str(info.value)


@pytest.mark.parametrize(("name", "text"), [("mu", "-1"), ("mu", "abc"), ("mu", ""),
                                            ("k", "nan"), ("t_m", "0"), ("f", "1e999")])
def test_a_wrong_value_gets_the_library_message_beside_its_control(name, text):
    prepared = prepare(with_values(DEFAULT, **{name: text}))
    assert prepared.errors == {f"param:{name}": library_message(mw.parameters,
                                                                **{name: text})}


def test_a_wrong_option_gets_the_library_message():
    prepared = prepare(with_options(DEFAULT, axial="sideways"))
    assert prepared.errors == {"option:axial": library_message(mw.parameters,
                                                               axial="sideways")}
    assert prepare(with_options(DEFAULT, growth_onset="5")).ok  # a number is allowed
    assert "option:growth_onset" in prepare(with_options(DEFAULT, growth_onset="-1")).errors


def test_a_relation_is_checked_on_the_whole_and_shown_where_the_library_points():
    alone = prepare(with_values(DEFAULT, a_R="3"))
    assert alone.errors == {"param:a_R": library_message(mw.parameters, a_R=3)}
    assert prepare(with_values(DEFAULT, a_R="3", A="2")).ok  # together they are fine
    assert set(prepare(with_values(DEFAULT, B="4")).errors) == {"param:B"}
    assert set(prepare(with_values(DEFAULT, mu="-1", k="-1")).errors) == {"param:mu",
                                                                         "param:k"}


def test_steps_and_the_end_time_get_the_library_messages():
    halt = prepare(dataclasses.replace(DEFAULT, halt="25"))
    assert halt.errors == {"halt": library_message(
        mw.simulate, mw.parameters(), mw.Protocol((mw.Halt(25.0),)), until=25.0)}
    load = prepare(dataclasses.replace(DEFAULT, load=("10", "5", "3")))
    assert load.errors == {"load": library_message(mw.AxialCondition, "load", 10, 5, 3)}
    cut = prepare(dataclasses.replace(DEFAULT, cut=("1", "x", False)))
    assert set(cut.errors) == {"cut"}
    until = prepare(dataclasses.replace(DEFAULT, until="abc"))
    assert until.errors == {"until": library_message(mw.simulate, mw.parameters(),
                                                     until="abc")}
    assert set(prepare(dataclasses.replace(DEFAULT, until="-1")).errors) == {"until"}
    assert set(prepare(dataclasses.replace(DEFAULT, until="1e9")).errors) == {"until"}
    # a cut outside the tissue is found by the run: its message goes beside the cut
    outcome = execute(prepare(dataclasses.replace(DEFAULT, cut=("30", "10", False))))
    assert set(outcome.errors) == {"cut"} and "outside the tissue" in outcome.errors["cut"]


@pytest.mark.parametrize(("name", "key"), [
    ("mu", "param:mu"), ("axial", "option:axial"),
    ("steady_state_threshold", "option:steady_state_threshold"),
    ("Cut.radius", "cut"), ("Cut.time", "cut"), ("Halt.time", "halt"),
    ("AxialCondition.end", "load"), ("until", "until"), ("times", "run"), ("rtol", "run"),
])
def test_control_of_routes_by_the_error_name(name, key):
    # the message says something else: the field decides
    assert control_of(ParameterError("something else entirely", name=name)) == key


@pytest.mark.parametrize(("message", "key"), [
    ("Cut radius = 30 mm at t = 10 day lies outside", "cut"),
    ("mu (shear_modulus) = -1 MPa is outside", "param:mu"),
    ("something else", "run"), ("", "run"),
])
def test_an_error_without_a_name_goes_by_its_first_word(message, key):
    assert control_of(ParameterError(message)) == key


def test_the_library_errors_name_their_controls():
    for make, key in ((lambda: mw.parameters(mu=-1), "param:mu"),
                      (lambda: mw.parameters(axial="x"), "option:axial"),
                      (lambda: mw.Cut(radius=-1, time=3), "cut"),
                      (lambda: mw.Halt(time=0), "halt"),
                      (lambda: mw.AxialCondition("load", 10, 5, 3), "load")):
        with pytest.raises(ParameterError) as info:
            make()
        assert info.value.name is not None
        assert control_of(info.value) == key


# --------------------------------------------------------------------------- reproducing

CASES = [
    DEFAULT,
    with_options(with_values(DEFAULT, mu="0.3", k="0.25"), axial="free"),
    dataclasses.replace(DEFAULT, load=("-10", "2", "14"), halt="25", until="60"),
    dataclasses.replace(with_options(DEFAULT, remodel="equilibrium"), halt="20", until="40"),
    dataclasses.replace(DEFAULT, cut=("2", "10", True), until="30"),
    dataclasses.replace(with_options(DEFAULT, growth_onset="4", start="recoiled"),
                        cut=("2.5", "12", False), until="20"),
    dataclasses.replace(settings_for_set("bowden2016_equal_rates"), until="12.5"),
]


@pytest.mark.parametrize("settings", CASES)
def test_the_heal_command_reproduces_the_run(settings, tmp_path, monkeypatch):
    prepared = prepare(settings)
    assert prepared.ok, prepared.errors
    want = mw.simulate(prepared.params, prepared.protocol, until=prepared.until)
    command = shlex.split(heal_command(prepared))
    assert command[:2] == ["morphowound", "heal"] and command[-2:] == ["--out", core.RUN_FILE]
    monkeypatch.chdir(tmp_path)
    out = CliRunner().invoke(main, [*command[1:], "--json"])
    assert out.exit_code == 0, out.output
    got = json.loads(out.stdout)
    np.testing.assert_array_equal(got["wound_radius"], want.series["wound_radius"])
    saved = read_result_dataset(tmp_path / core.RUN_FILE)
    np.testing.assert_array_equal(saved.T_tt.values, want.fields["T_tt"])
    # the protocol file says the same steps
    toml = tomllib.loads(protocol_toml(prepared))
    assert mw.Protocol.from_dict(toml) == prepared.protocol
    # and the form with --protocol runs the same
    (tmp_path / core.PROTOCOL_FILE).write_text(protocol_toml(prepared))
    via_file = shlex.split(heal_command(prepared, out=None, protocol_file=core.PROTOCOL_FILE))
    out = CliRunner().invoke(main, [*via_file[1:], "--json"])
    assert out.exit_code == 0, out.output
    assert json.loads(out.stdout)["wound_radius"] == got["wound_radius"]


def test_the_command_of_a_saved_run_reproduces_it():
    p = mw.parameters(mu=0.25, rewound="reheal")
    protocol = mw.Protocol((mw.Cut(2.0, 8.0), mw.ParameterChange(12.0, {"k": 0.3}),
                            mw.Halt(20.0)))
    result = mw.simulate(p, protocol, until=30.0)
    data = RunData.from_dataset(result.to_xarray())
    command = heal_command(data.prepared(), out=None)
    assert "--set mu=0.25" in command and "--change k=0.3@12" in command
    out = CliRunner().invoke(main, [*shlex.split(command)[1:], "--json"])
    assert out.exit_code == 0, out.output
    np.testing.assert_array_equal(json.loads(out.stdout)["wound_radius"],
                                  result.series["wound_radius"])
    # steps the options cannot say need the protocol file
    odd = mw.Protocol((mw.AxialCondition("free", 0.0, 2.0, 5.0),))
    data = RunData.from_result(mw.simulate(mw.parameters(), odd, until=6.0))
    assert f"--protocol {core.PROTOCOL_FILE}" in heal_command(data.prepared())


def test_run_labels_name_what_differs():
    assert run_label(prepare(DEFAULT)) == "bowden2016"
    assert run_label(prepare(CASES[1])) == "k=0.25, mu=0.3, axial=free"
    assert run_label(prepare(CASES[4])) == "cut 2@10, reheal, until 30"
    assert run_label(prepare(CASES[6])) == "bowden2016_equal_rates, until 12.5"


def test_heal_command_refuses_invalid_settings():
    with pytest.raises(mw.ParameterError):
        heal_command(prepare(with_values(DEFAULT, mu="-1")))


# --------------------------------------------------------------------------- run data


def test_run_data_of_a_result_and_of_its_saved_file_agree(tmp_path):
    result = mw.simulate(mw.parameters(mu=0.3), mw.Protocol((mw.Cut(2.0, 10.0),)), until=30)
    result.to_netcdf(tmp_path / "r.nc")
    a = RunData.from_result(result)
    b = RunData.from_dataset(read_result_dataset(tmp_path / "r.nc"))
    for f in dataclasses.fields(RunData):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if f.name == "provenance":
            assert x["source"] == y["source"]
        elif isinstance(x, np.ndarray):
            np.testing.assert_array_equal(x, y)
        elif f.name in ("series", "fields"):
            assert set(x) == set(y)
            for k in x:
                np.testing.assert_array_equal(x[k], y[k])
        else:
            assert x == y, f.name
    assert a.until == 30.0
    assert end_value_text(a) == f"a(30) = {result.series['wound_radius'][-1]:.4f} mm"
    closed = core.closed_percent(a)
    assert closed[-1] == pytest.approx(100 * (1 - (result.series["wound_radius"][-1] / 4) ** 2))


# --------------------------------------------------------------------------- the worker


def wait(event: threading.Event, seconds: float = 30.0) -> None:
    assert event.wait(seconds), "the worker did not answer"


def test_the_runner_runs_reports_progress_and_cancels():
    done: list[tuple[int, core.Outcome]] = []
    progress: list[float] = []
    finished = threading.Event()

    def on_done(gen: int, outcome: core.Outcome) -> None:
        done.append((gen, outcome))
        finished.set()

    runner = Runner(lambda fn: fn(), delay=0.02, report_after=0.0, interval=0.0)
    try:
        prepared = prepare(dataclasses.replace(DEFAULT, halt="25", until="400"))
        runner.submit(prepared, lambda g, f, t, u: progress.append(f), on_done)
        deadline = time.monotonic() + 30
        while len(progress) < 3 and time.monotonic() < deadline:
            time.sleep(0.01)
        runner.cancel()
        wait(finished)
        assert done[-1][1].cancelled and done[-1][1].result is None
        assert 0 < progress[-1] < 1 and progress == sorted(progress)
        # a newer request supersedes a running one: the older ends cancelled
        finished.clear()
        done.clear()
        first = runner.submit(prepared, lambda *a: None, lambda g, o: done.append((g, o)))
        second = runner.submit(prepare(DEFAULT), lambda *a: None, on_done)
        wait(finished)
        while len(done) < 2:
            time.sleep(0.01)
        outcomes = dict(done)
        assert outcomes[first].cancelled
        assert outcomes[second].result is not None and outcomes[second].result.success
        assert runner.generation == second
    finally:
        runner.shutdown()


def test_execute_refuses_what_prepare_refused():
    outcome = execute(Prepared(DEFAULT, errors={"param:mu": "bad"}))
    assert outcome.errors == {"param:mu": "bad"} and outcome.result is None


# --------------------------------------------------------------------------- the app models


def test_the_app_builds_runs_exports_and_pins_without_a_server(tmp_path):
    from morphowound.explorer.app import COMMAND_FILE, Explorer

    app = Explorer()  # no document: the runs call back in the worker thread
    try:
        def settle(want: str) -> None:
            deadline = time.monotonic() + 30
            while want not in app.status.text and time.monotonic() < deadline:
                time.sleep(0.01)
            assert want in app.status.text, app.status.text

        settle(end_value_text(RunData.from_result(mw.simulate(mw.parameters()))))
        assert app.settings() == settings_for_set()
        app.pin()
        app.inputs["param:mu"].value = "0.3"  # as the browser does
        want = mw.simulate(mw.parameters(mu=0.3))
        settle(end_value_text(RunData.from_result(want)))
        data, mime = app.export(core.RUN_FILE)  # type: ignore[misc]
        assert mime == "application/x-netcdf"
        (tmp_path / "run.nc").write_bytes(data)
        saved = read_result_dataset(tmp_path / "run.nc")
        np.testing.assert_array_equal(saved.wound_radius.values, want.series["wound_radius"])
        assert b"--set mu=0.3" in app.export(COMMAND_FILE)[0]  # type: ignore[index]
        assert app.export("nonsense") is None
        assert len(app.views.pins[0].data["a"]) == want.times.size
        # an invalid value: the message beside it, the last run stays
        app.inputs["param:mu"].value = "-2"
        assert "outside its valid range" in app.errors["param:mu"].text
        assert "Not run" in app.message.text
        # a new parameter set resets every control to its values
        app.set_select.value = "bowden2016_equal_rates"
        assert app.settings() == settings_for_set("bowden2016_equal_rates")
        assert app.errors["param:mu"].text == "<span class='mw-msg'></span>"
        # an option with a number: the menu says "number", the box the value
        app.apply_settings(with_options(settings_for_set(), growth_onset="3.5"))
        assert app.inputs["option:growth_onset"].value == "number"
        assert app.settings().options["growth_onset"] == "3.5"
    finally:
        app.close()


def test_the_app_module_starts_nothing_on_import():
    import morphowound.explorer.app as app

    assert app._SESSIONS == {}  # no session, no server
    server = app.make_server(port=0)  # built, bound to the loopback, not started
    try:
        assert server.address == "127.0.0.1" and server.port > 0
    finally:
        server.stop()
        server.unlisten()


def test_a_taken_port_is_a_clear_error():
    import socket

    from morphowound.explorer.app import make_server

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        with pytest.raises(OSError, match=f"cannot listen on 127.0.0.1:{port}"):
            make_server(port)


