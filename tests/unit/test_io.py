"""Atomic writes: nothing half-written is ever visible or left behind."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from morphowound._io import atomic_write


def test_a_failed_write_leaves_neither_target_nor_temporary(tmp_path):
    target = tmp_path / "r.nc"
    target.write_text("old")

    def fail(tmp: str) -> None:
        with open(tmp, "w") as fh:
            fh.write("half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        atomic_write(target, fail)
    assert target.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["r.nc"]


def test_permissions_follow_the_umask_which_stays_unchanged(tmp_path):
    old = os.umask(0o027)
    try:
        path = atomic_write(tmp_path / "a.txt", _write_done)
        assert os.umask(0o027) == 0o027  # nobody changed it meanwhile
    finally:
        os.umask(old)
    assert path.stat().st_mode & 0o777 == 0o640


def test_an_io_error_names_the_requested_path_not_the_temporary(tmp_path):
    missing = tmp_path / "no" / "such" / "r.nc"
    with pytest.raises(OSError) as info:
        atomic_write(missing, lambda tmp: None)
    assert str(missing) in str(info.value) and "mwtmp" not in str(info.value)


def _write_done(tmp: str) -> None:
    with open(tmp, "w") as fh:
        fh.write("done")


def test_a_temporary_left_by_a_killed_writer_is_removed_by_the_next_write(tmp_path):
    target = tmp_path / "r.nc"
    code = (f"import time; from morphowound._io import atomic_write\n"
            f"def slow(tmp):\n    open(tmp, 'w').write('x' * 10)\n    time.sleep(60)\n"
            f"atomic_write({str(target)!r}, slow)\n")
    proc = subprocess.Popen([sys.executable, "-c", code])
    deadline = time.monotonic() + 30
    while not list(tmp_path.glob(".r.nc.mwtmp-*")) and time.monotonic() < deadline:
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert list(tmp_path.glob(".r.nc.mwtmp-*")) and not target.exists()  # what a kill leaves
    atomic_write(target, _write_done)
    assert target.read_text() == "done"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.nc"]
