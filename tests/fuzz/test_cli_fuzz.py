"""Fuzzing the command line (issue 10): whatever the arguments and files, no traceback, a
documented exit code (0 done, 1 a run that failed, 2 bad input) with a one-line message,
and nothing left behind but the outputs of a command that succeeded."""

from __future__ import annotations

import os
import string

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from morphowound.cli import main

NUMBERS = st.one_of(
    st.sampled_from(["0", "-1", "nan", "inf", "-inf", "1e300", "1e-300", "", " ", "abc", "2",
                     "0.2", "1e6", "3,4", "25"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
)
NAMES = st.sampled_from(["k", "m", "n", "f", "mu", "eta", "q", "A", "a_R", "B", "L", "c2",
                         "t_c", "t_m", "shear_modulus", "axial", "start", "growth_onset",
                         "residual_stress", "remodel", "material", "nonsense", ""])
SET = st.builds(lambda k, v: f"{k}={v}", NAMES, NUMBERS | st.sampled_from(
    ["free", "spring", "recoiled", "paper", "x"]))
TEXT = st.text(alphabet=string.printable, max_size=40)

OPTION_VALUES = {
    "heal": {"--until": st.sampled_from(["0", "-1", "nan", "2", "3", "1e300", "abc", "1e9",
                                         "1e-300"]),
             "--times": st.sampled_from(["0,1,2", "2,1", "nan", "", "a,b", "-5", "0,100"]),
             "--nodes": st.sampled_from(["0", "4", "16", "1000000", "x"]),
             "--rtol": st.sampled_from(["0", "1e-6", "0.5", "nan", "-1"]),
             "--load": st.sampled_from(["10@1:2", "10@2:1", "x", "@:", "1e300@0:1"]),
             "--cut": st.sampled_from(["1@1", "50@1", "0@1", "x", "1@-1", "1@1e-300"]),
             "--halt-at": st.sampled_from(["1", "0", "-1", "nan", "100", "1e-300"]),
             "--change": st.sampled_from(["mu=0.3@1", "A=3@1", "x", "mu=-1@1", "k=0.3@100",
                                          "k=1e300@1", "mu=0.3@1e-300"]),
             "--time-limit": st.sampled_from(["0", "-1", "nan", "inf", "x", "30"])},
    "reference": {},
    "figure": {},
}


def _args(command: str) -> st.SearchStrategy[list[str]]:
    sets = st.lists(SET, max_size=3).map(lambda xs: [a for x in xs for a in ("--set", x)])
    if command == "heal":
        opts = st.lists(st.sampled_from(sorted(OPTION_VALUES["heal"])), max_size=3, unique=True)
        return st.tuples(sets, opts).flatmap(lambda so: st.tuples(
            st.just(so[0]), *[OPTION_VALUES["heal"][o].map(lambda v, o=o: [o, v])
                              for o in so[1]])).map(
            lambda parts: ["heal", "--until", "2", *parts[0]]
            + [a for p in parts[1:] for a in p])
    if command == "figure":
        return st.sampled_from(["2", "3", "17", "x", "-1", "9"]).map(
            lambda n: ["figure", n, "--out", "f.xyz"])
    return sets.map(lambda s: ["reference", *s])


def _check(result, workdir, before) -> None:
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        f"{type(result.exception).__name__}: {result.exception}")
    assert "Traceback" not in result.output
    assert result.exit_code in (0, 1, 2)
    if result.exit_code == 2:
        assert result.output.strip().splitlines()[-1].startswith(("error:", "Error:", "Usage:")) \
            or "error:" in result.output
    left = {p.name for p in workdir.iterdir()} - before
    assert not [n for n in left if n.startswith(".")], left  # no temporaries, ever
    if result.exit_code != 0:
        assert not left, left  # a refused or failed command writes nothing


@pytest.mark.parametrize("command", ["reference", "heal", "figure"])
@settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck), derandomize=True)
@given(data=st.data())
def test_cli_arguments_never_give_a_traceback(command, data, tmp_path_factory):
    workdir = tmp_path_factory.mktemp("cli")
    args = data.draw(_args(command))
    before = {p.name for p in workdir.iterdir()}
    old = os.getcwd()
    os.chdir(workdir)  # relative output paths (f.xyz) land in the work folder
    try:
        result = CliRunner().invoke(main, args)
    finally:
        os.chdir(old)
    _check(result, workdir, before)


TOML_FILES = st.one_of(
    st.binary(max_size=60),
    TEXT,
    st.builds(lambda k, v: f"[values]\n{k} = {v}\n", NAMES, NUMBERS | st.just('"x"')),
    st.builds(lambda k, v: f"[options]\n{k} = {v}\n", NAMES, st.sampled_from(
        ['"free"', '"x"', "1", "true", "[1, 2]", "{a = 1}"])),
    st.sampled_from(['values = "x"', "options = 3", "[values]\nmu = 0.3\nshear_modulus = 0.3",
                     "name = 1\n[values]\nmu = 0.2", "[[values]]\nmu = 1", "[values]\nmu = nan",
                     "[values]\nmu = inf", "[values]\nk = 1e300"]),
)


@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck), derandomize=True)
@given(content=TOML_FILES, command=st.sampled_from(["reference", "params"]))
def test_parameter_files_never_give_a_traceback(content, command, tmp_path_factory):
    workdir = tmp_path_factory.mktemp("toml")
    f = workdir / "p.toml"
    f.write_bytes(content if isinstance(content, bytes) else content.encode("utf-8",
                                                                             "surrogatepass"))
    args = ["reference", "--params", str(f)] if command == "reference" else ["params", str(f)]
    before = {p.name for p in workdir.iterdir()}
    _check(CliRunner().invoke(main, args), workdir, before)


PROTOCOL_FILES = st.one_of(
    st.binary(max_size=60), TEXT,
    st.sampled_from(["step = 3", "[[step]]\ntype = 'twist'", "[[step]]\ntype = 'cut'\nradius = -1",
                     "[[step]]\ntype = 'load'\nvalue = 'x'", "[[step]]\ntype = 'halt'\ntime = 1",
                     "[[step]]\ntype = 'change'\ntime = 1\nvalues = 3",
                     "[[step]]\ntype = 'change'\ntime = 1\nvalues = {A = 3}",
                     "[[step]]\ntype = 'cut'\nradius = 1\ntime = 1\nreheal = 'yes'",
                     "other = 1"]),
)


@settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck), derandomize=True)
@given(content=PROTOCOL_FILES)
def test_protocol_files_never_give_a_traceback(content, tmp_path_factory):
    workdir = tmp_path_factory.mktemp("proto")
    f = workdir / "s.toml"
    f.write_bytes(content if isinstance(content, bytes) else content.encode("utf-8",
                                                                             "surrogatepass"))
    before = {p.name for p in workdir.iterdir()}
    result = CliRunner().invoke(main, ["heal", "--until", "2", "--protocol", str(f)])
    _check(result, workdir, before)


def test_malformed_netcdf_files_are_refused_by_plot(tmp_path):
    runner = CliRunner()
    for i, content in enumerate((b"", b"\x89HDF\r\n\x1a\n" + b"\0" * 20, b"CDF\x01garbage")):
        f = tmp_path / f"bad{i}.nc"
        f.write_bytes(content)
        before = {p.name for p in tmp_path.iterdir()}
        _check(runner.invoke(main, ["plot", str(f)]), tmp_path, before)


#: output paths of every writing command: empty, unsupported, missing or file-as-folder
#: parents, a trailing separator, a folder, an over-long name, and good ones
PATHS = st.sampled_from(["", "x.{ext}", "x.xyz", "nodir/x.{ext}", "afile/x.{ext}", "x.{ext}/",
                         "adir", "y" * 300 + ".{ext}", "adir/x.{ext}"])
WRITERS = {
    "heal": (["heal", "--until", "2"], [("--out", "nc"), ("--plot", "png")]),
    "plot": (["plot", "{run}"], [("--out", "png")]),
    "report": (["report", "{run}"], [("--out", "html")]),
    "figure": (["figure", "3"], [("--out", "png"), ("--data", "nc")]),
    "figures": (["figures", "--only", "3", "--quick"], [("--out", "d")]),
}


@pytest.fixture(scope="module")
def saved_run(tmp_path_factory):
    from morphowound import parameters, simulate

    path = tmp_path_factory.mktemp("run") / "run.nc"
    simulate(parameters(), until=3.0).to_netcdf(path)
    return path


@pytest.mark.parametrize("command", sorted(WRITERS))
@settings(max_examples=12, deadline=None, suppress_health_check=list(HealthCheck), derandomize=True)
@given(data=st.data())
def test_output_paths_are_checked_before_any_work(command, data, saved_run, tmp_path_factory):
    """Any output path: a clean refusal (exit 2) that writes nothing, or the outputs."""
    workdir = tmp_path_factory.mktemp("out")
    (workdir / "afile").write_text("x")
    (workdir / "adir").mkdir()
    base, options = WRITERS[command]
    args = [a.format(run=saved_run) for a in base]
    for option, ext in options:
        args += [option, data.draw(PATHS).format(ext=ext)]
    if command == "figure" and "--out" not in args:
        args += ["--out", "f.png"]
    before = {p.name for p in workdir.iterdir()}
    old = os.getcwd()
    os.chdir(workdir)
    try:
        result = CliRunner().invoke(main, args)
    finally:
        os.chdir(old)
    _check(result, workdir, before)
    for p in workdir.rglob("*"):  # nothing hidden inside the folders either
        assert not p.name.startswith("."), p
