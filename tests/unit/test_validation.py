"""The one validation module: shared checks whose errors carry name, value and valid range,
the public accessors of parameter metadata, and no private name crossing modules."""

from __future__ import annotations

import ast
import math
import pickle
from pathlib import Path

import numpy as np
import pytest

import morphowound as mw
from morphowound import validation
from morphowound.errors import ParameterError
from morphowound.parameters import (
    is_option,
    is_parameter,
    parameter_info,
    parameter_label,
    resolve_names,
)
from morphowound.sweeps import SweepStoreError, check_store
from morphowound.validation import (
    check_integer,
    check_number,
    check_output_path,
    check_positive,
    check_threads,
    check_times,
    check_until,
)

SRC = Path(mw.__file__).parent


# -- the error's fields ------------------------------------------------------------------
def test_a_plain_message_still_works():
    err = ParameterError("something is wrong")
    assert str(err) == "something is wrong"
    assert (err.name, err.value, err.valid) == (None, None, None)


def test_fields_survive_pickling():  # errors cross processes (Dask, process pools)
    err = pickle.loads(pickle.dumps(ParameterError("m", name="mu", value=-1, valid="(0, inf)")))
    assert (str(err), err.name, err.value, err.valid) == ("m", "mu", -1, "(0, inf)")
    store = pickle.loads(pickle.dumps(SweepStoreError("s", name="store")))
    assert isinstance(store, SweepStoreError) and store.name == "store"


@pytest.mark.parametrize(("make", "name", "value", "valid"), [
    (lambda: mw.parameters(mu=-1), "mu", -1.0, "(0, inf) MPa"),
    (lambda: mw.parameters(shear_modulus="abc"), "mu", "abc", "(0, inf) MPa"),
    (lambda: mw.parameters(k=math.nan), "k", math.nan, "[0, inf) MPa-1 day-1"),
    (lambda: mw.parameters(axial="bogus"), "axial", "bogus", "spring, spring_intact, free"),
    (lambda: mw.parameters(a_R=3.0), "a_R", 3.0, "a_R > A = 4.0 mm"),
    (lambda: mw.parameters(B=4.2), "B", 4.2, "B > a_R = 4.4 mm"),
    (lambda: mw.parameters(t_m=1.0), "t_m", 1.0, "t_m > t_c = 2.0 day"),
    (lambda: mw.parameters(steady_state_threshold=0), "steady_state_threshold", 0.0,
     "(0, inf) day-1"),
    (lambda: mw.parameters(bogus=1), "bogus", "bogus", None),
    (lambda: mw.Cut(radius=-1, time=10), "Cut.radius", -1, "(0, inf) mm"),
    (lambda: mw.Halt(time="x"), "Halt.time", "x", "(0, inf) day"),
    (lambda: mw.AxialCondition("load", 10, 5, 3), "AxialCondition.end", 3.0,
     "> start = 5 day"),
    (lambda: mw.sweep([{"k": 0.1}], until=-1), "until", -1, "(0, 36500] day"),
    (lambda: mw.sweep([{"k": 0.1}], until=3, workers=0), "workers", 0, None),
    (lambda: mw.Protocol((mw.Halt(30.0),)) and __import__("morphowound.protocols").protocols
     .compile_protocol(mw.parameters(), mw.Protocol((mw.Halt(30.0),)), 25.0),
     "Halt.time", 30.0, "< until = 25 day"),
])
def test_library_errors_carry_name_value_and_range(make, name, value, valid):
    with pytest.raises(ParameterError) as info:
        make()
    err = info.value
    assert err.name == name
    if isinstance(value, float) and math.isnan(value):
        assert math.isnan(err.value)
    else:
        assert err.value == value
    if valid is not None:
        assert err.valid == valid
    else:
        assert err.valid
    assert str(err)  # and the message says it in words


# -- the shared checks ----------------------------------------------------------------------
def test_check_number():
    assert check_number(2, "x", low=0.0) == 2.0
    assert check_number(np.float32(0.5), "x") == 0.5
    for bad in (True, "1", None, math.nan, math.inf, [1.0]):
        with pytest.raises(ParameterError) as info:
            check_number(bad, "x", low=0.0, unit="mm")
        assert info.value.name == "x" and info.value.valid == "[0, inf) mm"
    with pytest.raises(ParameterError, match=r"x = -1 mm must be >= 0 mm"):
        check_number(-1, "x", low=0.0, unit="mm")
    with pytest.raises(ParameterError, match=r"x = 0\.0 must be > 0"):
        check_positive(0.0, "x")
    with pytest.raises(ParameterError, match=r"x = 2 is outside its valid range \(0, 1\]"):
        check_number(2, "x", low=0.0, high=1.0, low_open=True)
    assert check_number(math.inf, "x", low=0.0, infinite_ok=True) == math.inf
    with pytest.raises(ParameterError, match="not finite as a float"):
        check_number(10**400, "x")


def test_check_integer():
    assert check_integer(3, "n", low=1) == 3
    assert check_integer(np.int64(3), "n", low=1, high=5) == 3
    for bad in (0, 2.0, True, "3", None):
        with pytest.raises(ParameterError, match="n must be an integer >= 1") as info:
            check_integer(bad, "n", low=1, high=5)
        assert info.value.valid == "an integer in [1, 5]" and info.value.name == "n"
    with pytest.raises(ParameterError, match=r"beyond the limit of 5 \(the cap\)"):
        check_integer(6, "n", low=1, high=5, limit="the cap")


def test_check_threads_is_the_batch_check():
    from morphowound import batch

    assert batch.check_workers is check_threads
    assert check_threads(None) == validation.default_threads() >= 1
    assert check_threads(2) == 2
    with pytest.raises(ParameterError, match="workers = 0 must be an integer >= 1"):
        check_threads(0)


def test_check_times_and_until():
    assert check_until(25) == 25.0
    np.testing.assert_array_equal(check_times(None, 1.0), [0.0, 0.25, 0.5, 0.75, 1.0])
    assert check_times(None, 1000.0).size == validation.DEFAULT_OUTPUTS + 1
    np.testing.assert_array_equal(check_times([0, 1, 2], 2), [0.0, 1.0, 2.0])
    for times, until, name in (([1, 1], 2, "times"), ([0, 3], 2, "times"), ("1,2", 2, "times"),
                               ([], 2, "times"), (None, 0, "until"), (None, 1e9, "until"),
                               (None, True, "until"), ([0, math.nan], 2, "times")):
        with pytest.raises(ParameterError) as info:
            check_times(times, until)
        assert info.value.name == name


# -- the one output-path check ------------------------------------------------------------
def test_check_output_path(tmp_path):
    (tmp_path / "a.txt").write_text("x")
    (tmp_path / "dir").mkdir()
    ok = check_output_path(tmp_path / "r.nc", "--out", suffixes=("nc",))
    assert ok == tmp_path / "r.nc"
    cases = [
        ("", {}, "is empty"),
        (str(tmp_path / "r.nc") + "/", {}, "ends with a separator"),
        (tmp_path / "r.png", {"suffixes": ("nc",)}, "must end in .nc"),
        (tmp_path / "no" / "r.nc", {}, "does not exist"),
        (tmp_path / "dir", {}, "is a folder"),
        (tmp_path / "a.txt", {"kind": "folder"}, "is a file"),
        (tmp_path / "a.txt" / "sub", {"kind": "folder", "parents": True}, "is a file, not a"),
        (tmp_path / "no" / "store.zarr", {"kind": "folder"}, "does not exist"),
        (42, {}, "must be a path"),
    ]
    for path, kw, text in cases:
        with pytest.raises(ParameterError, match=text) as info:
            check_output_path(path, "--out", **kw)
        assert info.value.name == "--out"
    # missing folders are fine with parents (created when the first file is written)
    assert check_output_path(tmp_path / "x" / "y", "out", kind="folder", parents=True)


def test_the_other_output_checks_are_this_one(tmp_path, monkeypatch):
    from morphowound import _io

    calls = []
    real = validation.check_output_path

    def spy(*args, **kwargs):
        calls.append(kwargs.get("kind", "file"))
        return real(*args, **kwargs)

    monkeypatch.setattr(validation, "check_output_path", spy)
    import morphowound.sweeps as sweeps_module

    monkeypatch.setattr(sweeps_module, "check_output_path", spy)
    _io.check_output_folder(tmp_path / "f", "--out")
    check_store(tmp_path / "s.zarr")
    assert calls == ["folder", "folder"]
    (tmp_path / "file").write_text("")
    with pytest.raises(SweepStoreError, match="is a file"):
        check_store(tmp_path / "file")


# -- parameter metadata and names ---------------------------------------------------------
def test_parameter_metadata_accessors():
    assert parameter_info("mu") is parameter_info("shear_modulus")
    assert parameter_info("mu").unit == "MPa"
    assert is_parameter("mu") and is_parameter("shear_modulus") and not is_parameter("axial")
    assert is_option("axial") and not is_option("mu")
    assert parameter_label("mu") == "mu (shear_modulus)"
    assert parameter_label("axial") == "axial"
    with pytest.raises(ParameterError, match="model option") as info:
        parameter_info("axial")
    assert info.value.name == "axial"
    with pytest.raises(ParameterError, match="unknown parameter") as info:
        parameter_info("nope")
    assert info.value.name == "nope"
    assert resolve_names(["shear_modulus", "k"]) == ("mu", "k")
    with pytest.raises(ParameterError, match="free: 'mu' and 'shear_modulus' both name") as info:
        resolve_names(["mu", "shear_modulus"], "free: ")
    assert info.value.name == "mu"


def _private_imports(path: Path) -> list[str]:
    tree = ast.parse(path.read_text())
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            for alias in node.names:
                if alias.name.startswith("_") and not alias.name.startswith("__"):
                    found.append(f"{path.relative_to(SRC)}:{node.lineno} {alias.name}")
    return found


def test_no_private_name_crosses_modules():
    """What one module uses of another is public (private modules such as _io and
    _version are the package's own and may be imported; their names are public)."""
    found = [hit for path in sorted(SRC.rglob("*.py")) for hit in _private_imports(path)]
    assert found == []


# -- one meaning per option name: workers are threads, Dask worker processes are processes --
def test_check_cluster_names_what_the_caller_calls_them():
    from morphowound.sweeps import check_cluster

    check_cluster(None, None)
    check_cluster(2, None)
    with pytest.raises(ParameterError, match=r"give --workers .* or --scheduler .* not both"):
        check_cluster(2, "tcp://127.0.0.1:8786", names=("--workers", "--scheduler"))
    with pytest.raises(ParameterError, match="--workers must be an integer >= 1") as info:
        check_cluster(0, None, names=("--workers", "--scheduler"))
    assert info.value.name == "--workers"
    with pytest.raises(ParameterError, match="processes must be an integer >= 1"):
        check_cluster(0)
    with pytest.raises(ParameterError) as info:
        check_cluster(None, "bogus://x")
    assert info.value.name == "scheduler" and info.value.value == "bogus://x"


def test_dask_executor_runs_on_as_many_processes():
    pytest.importorskip("distributed")
    from morphowound.sweeps import dask_executor

    with dask_executor(processes=1) as executor:
        assert executor.submit(sum, [1, 2, 3]).result() == 6
        import distributed

        client = distributed.get_client()
        assert len(client.scheduler_info()["workers"]) == 1
    with pytest.raises(ParameterError, match="give processes or scheduler"), \
            dask_executor():
        pass
