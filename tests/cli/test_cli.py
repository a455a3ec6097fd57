"""The command line as a user types it (click's runner, plus real subprocesses)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from click.testing import CliRunner

import morphowound as mw
from morphowound.cli import main


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


def test_reference_json_matches_the_library(runner):
    out = runner.invoke(main, ["reference", "--json", "--set", "shear_modulus=0.3"])
    assert out.exit_code == 0, out.output
    data = json.loads(out.output)
    ref = mw.solve_reference_state(mw.parameters(mu=0.3))
    for key in ("A0", "B0", "L0", "lambda_1", "lambda_2", "b_R", "T_res"):
        assert data[key] == pytest.approx(getattr(ref, key), rel=1e-14)


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["reference", "--set", "a_R=3.9"], ["a_R", "3.9", "a_R > A"]),
        (["reference", "--set", "mu=0"], ["mu", "0.0", "(0, inf)"]),
        (["reference", "--set", "B=nan"], ["B", "nan", "finite"]),
        (["heal", "--set", "nonsense=1"], ["nonsense", "shear_modulus"]),
        (["heal", "--set", "axial=sideways"], ["axial", "spring", "free"]),
        (["heal", "--times", "5,2"], ["times", "increase"]),
        (["heal", "--until", "-1"], ["until", "-1"]),
    ],
)
def test_bad_input_is_refused_with_a_clear_message(runner, args, words):
    out = runner.invoke(main, args)
    assert out.exit_code == 2
    assert "Traceback" not in out.output
    for w in words:
        assert w in out.output


def test_heal_json_keys_and_files(runner, tmp_path):
    nc, png = tmp_path / "run.nc", tmp_path / "run.png"
    out = runner.invoke(main, ["heal", "--times", "0,2,14,25", "--json", "--out", str(nc),
                               "--plot", str(png), "--set", "growth_onset=contraction"])
    assert out.exit_code == 0, out.output
    data = json.loads(out.output)
    for key in ("times", "wound_radius", "outer_radius", "axial_stretch", "thickness",
                "tissue_volume", "net_volume_change", "edge_T_rr", "edge_T_tt", "edge_T_zz"):
        assert len(data[key]) == 4
    assert data["status"] == "success" and data["T_res"] > 0
    assert nc.stat().st_size > 0 and png.stat().st_size > 0
    assert not list(tmp_path.glob(".*"))  # atomic writes leave no temporary files
    plot = runner.invoke(main, ["plot", str(nc), "--out", str(tmp_path / "p")])
    assert plot.exit_code == 0, plot.output
    assert (tmp_path / "p_fig9.png").exists() and (tmp_path / "p_fig10.png").exists()


def test_heal_table_summary(runner):
    out = runner.invoke(main, ["heal", "--until", "3", "--set", "start=recoiled"])
    assert out.exit_code == 0, out.output
    assert "T_res" in out.output and "closed [%]" in out.output


def test_every_command_has_help(runner):
    for cmd in ([], ["reference"], ["heal"], ["plot"], ["figure"], ["figures"], ["params"]):
        out = runner.invoke(main, [*cmd, "--help"])
        assert out.exit_code == 0 and "Usage" in out.output


def test_console_script_and_module_entry_points():
    ver = subprocess.run([sys.executable, "-m", "morphowound", "--version"],
                         capture_output=True, text=True, check=True)
    assert mw.__version__ in ver.stdout
    bad = subprocess.run([sys.executable, "-m", "morphowound", "reference", "--set", "B=1"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "B (domain_radius)" in bad.stderr
    assert "Traceback" not in bad.stderr


def test_a_failed_run_writes_nothing_and_says_how_far_it_got(runner, tmp_path):
    nc = tmp_path / "fail.nc"
    out = runner.invoke(main, ["heal", "--set", "f=1.3", "--set", "k=2", "--set", "m=0.5",
                               "--nodes", "16", "--resolution", "fixed", "--out", str(nc)])
    assert out.exit_code == 1
    assert "run failed" in out.output and "last output at t =" in out.output
    assert not nc.exists() and not list(tmp_path.iterdir())


def test_atomic_write_leaves_nothing_on_error(tmp_path):
    from morphowound._io import atomic_write

    target = tmp_path / "x.nc"

    def broken(tmp: str) -> None:
        with open(tmp, "w") as fh:
            fh.write("half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        atomic_write(target, broken)
    assert not list(tmp_path.iterdir())


# -- protocols: --halt-at, --load, --cut, --protocol (issue 6) --------------------------------


def _json(out):
    """Parse the --json output, refusing NaN/Infinity (invalid JSON)."""
    assert out.exit_code == 0, out.output

    def bad(token):
        raise AssertionError(f"invalid JSON constant {token}")

    return json.loads(out.stdout, parse_constant=bad)


@pytest.fixture(scope="module")
def halted_paper():
    out = CliRunner().invoke(main, ["heal", "--halt-at", "25", "--until", "200",
                                    "--times", "0,25,100,200", "--json"])
    return _json(out)


def test_halt_reaches_steady_state_in_paper_mode(halted_paper):
    data = halted_paper
    # the bowden2016 set reaches steady state at about 135 days in paper mode
    assert 100 < data["steady_state_time"] < 200
    for key in ("inner_traction", "outer_traction", "axial_load", "contraction_stress"):
        assert len(data[key]) == 4
    assert data["contraction_stress"][2] is None  # NaN while the edge is held -> null
    assert data["protocol"] == {"step": [{"type": "halt", "time": 25.0, "mode": "paper",
                                          "stop_at_steady_state": False}]}
    # the held wound does not move during remodelling
    assert data["wound_radius"][1] == data["wound_radius"][3]


def test_equilibrium_remodelling_changes_the_steady_state_time(runner, halted_paper):
    out = runner.invoke(main, ["heal", "--halt-at", "25", "--until", "200", "--times",
                               "0,25,100,200", "--json", "--set", "remodel=equilibrium"])
    data = _json(out)
    assert 100 < data["steady_state_time"] < 200  # about 176 days
    assert abs(data["steady_state_time"] - halted_paper["steady_state_time"]) > 10
    assert data["protocol"]["step"][0]["mode"] == "equilibrium"


def test_halt_table_says_when_steady_state_was_reached(runner):
    out = runner.invoke(main, ["heal", "--halt-at", "25", "--until", "50", "--times", "0,25,50"])
    assert out.exit_code == 0, out.output
    assert "steady state not reached by day 50" in out.output
    out = runner.invoke(main, ["heal", "--halt-at", "25", "--until", "200", "--times",
                               "0,25,200"])
    assert out.exit_code == 0, out.output
    assert "steady state at t = 13" in out.output  # about 135 days


LOAD_ARGS = ["heal", "--until", "20", "--times", "0,5,20", "--set", "axial=free", "--json"]


def test_load_window_adds_tissue(runner):
    loaded = _json(runner.invoke(main, [*LOAD_ARGS, "--load", "10@5:20"]))
    control = _json(runner.invoke(main, LOAD_ARGS))
    assert loaded["tissue_volume"][2] > control["tissue_volume"][2]
    assert loaded["tissue_volume"][1] == pytest.approx(control["tissue_volume"][1], rel=1e-9)
    assert loaded["axial_load"] == pytest.approx([0.0, 0.0, 10.0], abs=1e-9)  # left limits
    assert loaded["steady_state_time"] is None


def test_protocol_file_equals_cli_options_and_is_written_beside_the_result(runner, tmp_path):
    toml = tmp_path / "pressure.toml"
    toml.write_text('[[step]]\ntype = "load"\nvalue = 10.0\nstart = 5.0\nend = 20.0\n')
    from_file = _json(runner.invoke(main, [*LOAD_ARGS, "--protocol", str(toml)]))
    from_cli = _json(runner.invoke(main, [*LOAD_ARGS, "--load", "10@5:20"]))
    assert from_file == from_cli  # exactly the same numbers

    nc = tmp_path / "x.nc"
    out = runner.invoke(main, [*LOAD_ARGS[:-1], "--protocol", str(toml), "--out", str(nc)])
    assert out.exit_code == 0, out.output
    saved = tmp_path / "x.protocol.toml"
    assert f"wrote {saved}" in out.output
    ran = mw.Protocol.from_dict(from_file["protocol"])
    assert mw.Protocol.load(saved) == ran == mw.Protocol.load(toml)
    import xarray as xr

    with xr.open_dataset(nc, engine="h5netcdf") as ds:
        assert mw.Protocol.from_dict(json.loads(ds.attrs["protocol"])) == ran
        assert ds.R0.dims == ("time", "node")
    assert not list(tmp_path.glob(".*"))  # atomic writes leave no temporary files


def test_protocol_file_steps_come_first_then_the_options(runner, tmp_path):
    toml = tmp_path / "p.toml"
    toml.write_text('[[step]]\ntype = "load"\nvalue = 10.0\nstart = 5.0\nend = 20.0\n')
    data = _json(runner.invoke(main, [*LOAD_ARGS, "--protocol", str(toml),
                                      "--load", "-10@10:20"]))
    assert [s["value"] for s in data["protocol"]["step"]] == [10.0, -10.0]
    assert data["axial_load"][2] == pytest.approx(-10.0, abs=1e-9)  # the later step wins


@pytest.mark.parametrize(
    ("args", "toml", "words"),
    [
        (["--load", "10@5"], None, ["--load", "10@5", "N@T1:T2"]),
        (["--load", "ten@5:20"], None, ["--load", "ten@5:20"]),
        (["--cut", "abc"], None, ["--cut", "abc", "R@T"]),
        (["--halt-at", "30", "--until", "25"], None, ["Halt", "30", "25"]),
        (["--load", "10@30:40", "--until", "25"], None, ["30", "25"]),
        (["--cut", "30@5", "--until", "10", "--times", "0,10"], None,
         ["Cut radius", "30", "outside the tissue"]),
        (["--halt-at", "20", "--cut", "1@22", "--until", "25"], None, ["Cut", "22", "Halt"]),
        ([], '[[step]]\ntype = "squeeze"\ntime = 5\n', ["squeeze", "load, halt, cut"]),
        ([], '[[step]]\ntype = "halt"\ntime = 5\nspeed = 2\n', ["speed", "halt"]),
        ([], '[[step]\ntype = "halt"\n', ["protocol file"]),
        ([], "step = 3\n", ["protocol file", "[[step]]"]),
        ([], '[[step]]\ntype = "halt"\ntime = 5\n[[step]]\ntype = "halt"\ntime = 9\n',
         ["Halt", "once"]),
    ],
)
def test_bad_protocols_are_refused_with_a_clear_message(runner, tmp_path, args, toml, words):
    if toml is not None:
        path = tmp_path / "bad.toml"
        path.write_text(toml)
        args = [*args, "--protocol", str(path)]
    # the last --times/--until given wins
    out = runner.invoke(main, ["heal", "--times", "0,5", "--until", "25", *args])
    assert out.exit_code == 2, out.output
    assert "Traceback" not in out.output
    assert len(out.output.strip().splitlines()) == 1
    for w in words:
        assert w in out.output


def test_missing_protocol_file_is_bad_input(runner, tmp_path):
    out = runner.invoke(main, ["heal", "--protocol", str(tmp_path / "nothere.toml")])
    assert out.exit_code == 2
    assert "nothere.toml" in out.output and "Traceback" not in out.output


def test_cut_runs_and_reheal_flag_sets_the_step(runner):
    base = ["heal", "--cut", "1@25", "--until", "27", "--times", "0,25,27", "--json"]
    data = _json(runner.invoke(main, base))
    assert data["status"] == "success"
    assert data["protocol"]["step"] == [{"type": "cut", "radius": 1.0, "time": 25.0,
                                         "reheal": False}]  # option rewound = remove
    assert data["wound_radius"][2] > data["wound_radius"][1]  # the freed edge recoils
    healed = _json(runner.invoke(main, [*base, "--reheal"]))
    assert healed["protocol"]["step"][0]["reheal"] is True
    table = runner.invoke(main, base[:-1])
    assert table.exit_code == 0, table.output
    assert "cut to r = 1 mm at day 25" in table.output


def test_heal_help_documents_the_protocol_options(runner):
    out = runner.invoke(main, ["heal", "--help"])
    assert out.exit_code == 0
    for word in ("--halt-at", "--load N@T1:T2", "--cut R@T", "--reheal", "--protocol",
                 "[N]", "[mm]", "[day]", "remodel=paper|equilibrium"):
        assert word in out.output


def test_change_option_adds_a_parameter_change_step_that_acts(runner):
    base = ["heal", "--halt-at", "25", "--until", "300", "--times", "25", "--json",
            "--set", "steady_state_threshold=2e-4"]
    plain, stiffer = _json(runner.invoke(main, base)), _json(runner.invoke(
        main, [*base, "--change", "mu=0.22@25"]))
    assert {"type": "change", "time": 25.0, "values": {"mu": 0.22}} in stiffer["protocol"]["step"]
    # Fig 14: a stiffer tissue remodels faster (docs/validation.md: 126.6 against 135.0 days)
    assert stiffer["steady_state_time"] < plain["steady_state_time"] - 5
    bad = runner.invoke(main, ["heal", "--change", "A=3@20"])
    assert bad.exit_code == 2 and "cannot act" in bad.output
    garbled = runner.invoke(main, ["heal", "--change", "mu0.3"])
    assert garbled.exit_code == 2 and "NAME=VALUE@T" in garbled.output


def test_figures_command_writes_every_figure_its_data_and_an_index(tmp_path):
    """As a new user runs it (a real process): the smoke test of every figure, quick."""
    out = tmp_path / "figs"
    done = subprocess.run([sys.executable, "-m", "morphowound", "figures", "--out", str(out),
                           "--quick", "--dpi", "40"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    for n in range(3, 17):
        assert (out / f"fig{n:02d}.png").stat().st_size > 0
        assert (out / f"fig{n:02d}.nc").stat().st_size > 0
    index = (out / "index.md").read_text()
    for n in range(3, 17):
        assert f"## Fig {n}\n" in index and f"morphowound figure {n} --out fig{n:02d}.png" in index
    assert "bowden2016_equal_rates" in index and not list(out.glob(".*"))


def test_figure_command_writes_image_and_data_and_refuses_bad_input(runner, tmp_path):
    import xarray as xr

    png, nc = tmp_path / "f.png", tmp_path / "f.nc"
    out = runner.invoke(main, ["figure", "16", "--out", str(png), "--data", str(nc)])
    assert out.exit_code == 0, out.output
    with xr.open_dataset(nc, engine="h5netcdf") as ds:
        assert float(ds.volume_added_ratio.sel(N_z=10.0)) > 2.5  # docs/validation.md: 2.65
    for args, words in ((["figure", "2", "--out", str(png)], ["2", "3, 4"]),
                        (["figure", "9", "--out", str(tmp_path / "f.xyz")], [".png", ".pdf"]),
                        (["figures", "--out", str(tmp_path), "--only", "9,x"], ["--only"]),
                        (["figures", "--out", str(tmp_path), "--only", "99"], ["99"])):
        bad = runner.invoke(main, args)
        assert bad.exit_code == 2, (args, bad.output)
        assert all(w in bad.output for w in words) and "Traceback" not in bad.output


def test_figure_set_overrides_start_from_the_papers_parameters_for_it(runner, tmp_path):
    import xarray as xr

    nc = tmp_path / "f9.nc"
    out = runner.invoke(main, ["figure", "9", "--set", "mu=0.3", "--out", str(tmp_path / "f.png"),
                               "--data", str(nc)])
    assert out.exit_code == 0, out.output
    with xr.open_dataset(nc, engine="h5netcdf") as ds:
        assert ds.attrs["parameter_set"] == "bowden2016_equal_rates, mu = 0.3"
        a25 = float(ds.wound_radius.sel(time=25.0))
    expected = mw.simulate(mw.parameters("bowden2016_equal_rates", mu=0.3), times=[25.0])
    assert a25 == pytest.approx(float(expected.wound_radius[-1]), rel=1e-12)


@pytest.mark.parametrize(("setup", "args", "words"), [
    (None, ["reference", "--set", "mu=0.3", "--set", "shear_modulus=0.4"], ["mu", "twice"]),
    (None, ["reference", "--set", "mu=0.3", "--set", "mu=0.4"], ["mu", "twice"]),
    ("[values]\nmu = 0.3\nshear_modulus = 0.4\n", ["reference", "--params", "{f}"],
     ["p.toml", "mu", "twice"]),
    ('values = "x"\n', ["reference", "--params", "{f}"], ["p.toml", "values", "table"]),
    (b"\xff\xfe[values]", ["reference", "--params", "{f}"], ["p.toml", "UTF-8"]),
    (None, ["heal", "--out", ""], ["--out", "empty"]),
    (None, ["heal", "--out", "{d}/r.nc", "--plot", "{d}/r.xyz"], ["--plot", ".png"]),
    (None, ["heal", "--out", "{d}/missing/r.nc"], ["does not exist"]),
    (None, ["heal", "--out", "{d}/r.txt"], [".nc"]),
])
def test_bad_input_is_refused_before_any_work_and_writes_nothing(runner, tmp_path, setup, args,
                                                                 words):
    f = tmp_path / "p.toml"
    if setup is not None:
        f.write_bytes(setup if isinstance(setup, bytes) else setup.encode())
    before = set(tmp_path.iterdir())
    out = runner.invoke(main, [a.format(f=f, d=tmp_path) for a in args])
    assert out.exit_code == 2, out.output
    assert "Traceback" not in out.output and all(w in out.output for w in words), out.output
    assert set(tmp_path.iterdir()) == before  # nothing written, no temporaries


def test_plot_checks_its_input_and_draws_nothing_on_bad_input(runner, tmp_path):
    import xarray as xr

    nc = tmp_path / "run.nc"
    assert runner.invoke(main, ["heal", "--times", "0,2,14,25", "--out", str(nc)]).exit_code == 0
    foreign = tmp_path / "other.nc"
    xr.Dataset({"x": ("t", [1.0])}).to_netcdf(foreign, engine="h5netcdf")
    newer = tmp_path / "newer.nc"
    with xr.open_dataset(nc, engine="h5netcdf") as ds:
        ds.load().assign_attrs(format="morphowound.result/99").to_netcdf(newer, engine="h5netcdf")
    text = tmp_path / "t.nc"
    text.write_text("not netcdf")
    for path, extra, word in ((foreign, [], "not a morphowound result"),
                              (newer, [], "newer"), (text, [], "not a NetCDF-4 file"),
                              (nc, ["--times", "100"], "[0, 25]")):
        before = set(tmp_path.iterdir())
        out = runner.invoke(main, ["plot", str(path), "--out", str(tmp_path / "p"), *extra])
        assert out.exit_code == 2 and word in out.output and "Traceback" not in out.output
        assert set(tmp_path.iterdir()) == before


def test_ctrl_c_ends_a_long_run_quickly_with_exit_130_and_no_file(tmp_path):
    import signal
    import time

    out = tmp_path / "r.nc"
    # a deliberately slow run (fixed fine grid, tight tolerance, a century of remodelling)
    proc = subprocess.Popen([sys.executable, "-m", "morphowound", "heal", "--halt-at", "25",
                             "--until", "36000", "--set", "remodel=equilibrium", "--nodes",
                             "160", "--resolution", "fixed", "--rtol", "1e-11",
                             "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    time.sleep(3.0)  # imports and the first days of the run
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert time.monotonic() - sent < 2.0  # the issue asks for one second; slack for CI
    assert proc.returncode == 130 and "interrupted" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_a_failed_write_of_heal_removes_the_outputs_written_before_it(runner, tmp_path,
                                                                     monkeypatch):
    """The outputs of heal are all written or none: a plot that cannot be written (here a
    full disk, simulated) removes the NetCDF and protocol written before it, exit 2."""
    import morphowound.cli.run as run_command

    def full_disk(fig: object, path: str) -> None:
        raise OSError(28, "No space left on device", path)

    monkeypatch.setattr(run_command, "save_figure", full_disk)
    out = runner.invoke(main, ["heal", "--until", "3", "--out", str(tmp_path / "r.nc"),
                               "--plot", str(tmp_path / "r.png")])
    assert out.exit_code == 2 and "No space left on device" in out.output
    assert "Traceback" not in out.output
    assert list(tmp_path.iterdir()) == []


def test_a_heal_killed_while_writing_leaves_no_result_and_the_next_run_cleans_up(tmp_path):
    """SIGKILL of `heal --out` during the write of its result: the target never appears
    half-written; the hidden temporary the kill leaves is removed by the next write."""
    import os
    import signal
    import time

    from morphowound.result import read_result_dataset

    out = tmp_path / "r.nc"
    # 10,001 output times: a 14 MB result, whose write takes long enough to be caught
    times = ",".join(f"{i * 0.0025:.4f}" for i in range(10001))
    proc = subprocess.Popen([sys.executable, "-m", "morphowound", "heal", "--times", times,
                             "--out", str(out)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 240
    caught = False
    while proc.poll() is None and time.monotonic() < deadline:
        if any(name.startswith(".r.nc.mwtmp-") for name in os.listdir(tmp_path)):
            os.kill(proc.pid, signal.SIGKILL)
            caught = True
            break
        time.sleep(0.001)
    proc.wait(timeout=30)
    assert caught, "the write finished before it could be interrupted"
    left = sorted(os.listdir(tmp_path))
    assert not out.exists() and len(left) == 1 and left[0].startswith(".r.nc.mwtmp-")
    done = subprocess.run([sys.executable, "-m", "morphowound", "heal", "--until", "5",
                           "--out", str(out)], capture_output=True, text=True, timeout=240)
    assert done.returncode == 0, done.stderr
    assert sorted(os.listdir(tmp_path)) == ["r.nc", "r.protocol.toml"]
    with read_result_dataset(out) as ds:
        assert float(ds["time"][-1]) == 5.0


def test_runs_outside_the_models_regime_succeed_with_warnings(runner):
    """docs/validity.md: the equations have a solution, but the user must be told."""
    quiet = _json(runner.invoke(main, ["heal", "--times", "5,25", "--json"]))
    assert quiet["warnings"] == []
    for sets, word in ((["--set", "mu=20"], "opens to"),
                       (["--set", "residual_stress=10"], "thins to"),
                       (["--set", "k=0.8", "--set", "f=0.3"], "growth stretches")):
        data = _json(runner.invoke(main, ["heal", "--times", "5,25", "--json", *sets]))
        assert data["status"] == "success"
        assert any(word in w for w in data["warnings"]), data["warnings"]


def test_figures_options_act(runner, tmp_path):
    """--only, --format and --dpi each change what is written."""
    from matplotlib.image import imread

    small, large = tmp_path / "s", tmp_path / "l"
    for out, dpi in ((small, "30"), (large, "60")):
        done = runner.invoke(main, ["figures", "--out", str(out), "--only", "9", "--quick",
                                    "--dpi", dpi])
        assert done.exit_code == 0, done.output
    assert sorted(p.name for p in small.iterdir()) == ["fig09.nc", "fig09.png", "index.md"]
    h_small, h_large = imread(small / "fig09.png").shape[0], imread(large / "fig09.png").shape[0]
    assert h_large == pytest.approx(2 * h_small, rel=0.02)
    pdf = tmp_path / "p"
    assert runner.invoke(main, ["figures", "--out", str(pdf), "--only", "16", "--quick",
                                "--format", "pdf"]).exit_code == 0
    assert (pdf / "fig16.pdf").read_bytes()[:5] == b"%PDF-" and not (pdf / "fig16.png").exists()


@pytest.fixture(scope="module")
def saved_run(tmp_path_factory):
    path = tmp_path_factory.mktemp("saved") / "good.nc"
    mw.simulate(mw.parameters(), until=3.0).to_netcdf(path)
    return path


@pytest.mark.parametrize(("args", "word"), [
    (["plot", "{run}", "--out", ""], "--out is empty"),
    (["report", "{run}", "--out", ""], "--out is empty"),
    (["figure", "3", "--out", "f.png", "--data", ""], "--data is empty"),
    (["figure", "3", "--out", "f.png", "--data", "f.png"], "must end in .nc"),
    (["figure", "3", "--out", "f.png", "--data", "d.xyz"], "must end in .nc"),
    (["figure", "3", "--out", "nodir/f.png"], "does not exist"),
    (["figure", "3", "--out", "f.png", "--data", "nodir/d.nc"], "does not exist"),
    (["figures", "--out", "figs", "--only", ""], "--only expects figure numbers"),
    (["figures", "--out", "figs", "--only", ","], "--only expects figure numbers"),
    (["heal", "--until", "3", "--out", "run.nc/"], "ends with a separator"),
    (["heal", "--until", "3", "--params", ""], "--params is empty"),
    (["heal", "--until", "5", "--change", "mu=0.3@3", "--change", "shear_modulus=0.4@3"],
     "mu is changed twice at t = 3 day"),
])
def test_bad_output_and_input_options_are_refused_before_any_work(args, word, saved_run,
                                                                  tmp_path, monkeypatch):
    """Cases of the campaign against main (issue 10) that were accepted silently, wrote a
    partial set of files or exited 1: each now exits 2 with its reason, writing nothing."""
    monkeypatch.chdir(tmp_path)
    out = CliRunner().invoke(main, [a.format(run=saved_run) for a in args])
    assert out.exit_code == 2 and word in out.output, out.output
    assert "Traceback" not in out.output and list(tmp_path.iterdir()) == []


NESTED = "a = " + "[" * 3000 + "]" * 3000 + "\n"


@pytest.mark.parametrize(("option", "content", "word"), [
    # parameter files, checked as a whole
    ("--params", "[values]\naxial = 'free'\n", "belongs in [options]"),
    ("--params", "[options]\nk = 0.3\n", "belongs in [values]"),
    ("--params", "name = 3\n[values]\nk = 0.3\n", "name must be a string"),
    ("--params", NESTED, "nested too deeply"),
    # protocol files: values of the wrong type
    ("--protocol", "[[step]]\ntype = 'halt'\ntime = true\n", "must be a number"),
    ("--protocol", "[[step]]\ntype = 'load'\nvalue = '10'\nstart = 1\nend = 2\n",
     "must be a number"),
    ("--protocol", "step = 3\n", "must be a list of tables"),
    ("--protocol", "step = [3]\n", "must be a table"),
    ("--protocol", NESTED, "nested too deeply"),
])
def test_input_files_are_refused_naming_what_is_wrong(option, content, word, tmp_path):
    f = tmp_path / "f.toml"
    f.write_text(content)
    out = CliRunner().invoke(main, ["heal", "--until", "5", option, str(f)])
    assert out.exit_code == 2 and word in out.output, out.output
    assert "Traceback" not in out.output


def test_heal_time_limit_acts(runner):
    """--time-limit ends a stiff extreme (q = 1e3 refines to 160 nodes and runs for minutes)
    as a failed run that says so; the default run is unaffected by a generous limit."""
    import time

    start = time.perf_counter()
    out = runner.invoke(main, ["heal", "--set", "q=1e3", "--time-limit", "1", "--json"])
    assert time.perf_counter() - start < 15.0
    assert out.exit_code == 1 and "time limit" in out.output
    ok = runner.invoke(main, ["heal", "--until", "3", "--time-limit", "inf", "--json"])
    assert ok.exit_code == 0, ok.output
    bad = runner.invoke(main, ["heal", "--until", "3", "--time-limit", "0"])
    assert bad.exit_code == 2 and "time_limit" in bad.output


def test_sweep_time_limit_reaches_every_run(runner, tmp_path):
    """sweep --time-limit is the wall-clock limit of each run: the stiff sample fails by it,
    the ordinary one succeeds."""
    import xarray as xr

    design = tmp_path / "s.csv"
    design.write_text("q,k\n1000,0.2\n0.001,0.2\n")
    store = tmp_path / "s.zarr"
    out = runner.invoke(main, ["sweep", str(design), "--store", str(store), "--until", "5",
                               "--time-limit", "1", "--json"])
    assert out.exit_code == 0, out.output
    ds = xr.open_zarr(store, consolidated=False).load()
    status = [str(s) for s in ds["status"].values]
    message = [str(m) for m in ds["message"].values]
    assert status == ["failed", "success"] and "time limit" in message[0]


def test_figures_writes_all_or_nothing(runner, tmp_path, monkeypatch):
    """A target that is a folder is refused before any work; a write that fails after
    other figures were written removes them (exit 2, an I/O error)."""
    import morphowound.figures.catalog as catalog

    out = tmp_path / "figs"
    (out / "fig03.png").mkdir(parents=True)
    res = runner.invoke(main, ["figures", "--out", str(out), "--only", "3", "--quick"])
    assert res.exit_code == 2 and "is a folder" in res.output
    assert sorted(p.name for p in out.iterdir()) == ["fig03.png"]
    (out / "fig03.png").rmdir()
    real = catalog._write_dataset
    calls = []

    def fail_second(ds, path):
        calls.append(path)
        if len(calls) == 2:
            raise OSError(28, "No space left on device", str(path))
        real(ds, path)

    monkeypatch.setattr(catalog, "_write_dataset", fail_second)
    res = runner.invoke(main, ["figures", "--out", str(out), "--only", "3,4", "--quick"])
    assert res.exit_code == 2 and "No space left" in res.output and len(calls) == 2
    assert list(out.iterdir()) == []
