"""Atomic file output: write to a temporary file beside the target, fsync, then rename.

The temporary file is named ``.<target name>.mwtmp-<pid>-<random><suffix>``, so a
process killed while writing leaves a file that the next write to the same target
recognises (its process is gone) and removes.
"""

from __future__ import annotations

import contextlib
import os
import secrets
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

__all__ = ["all_or_none", "atomic_write", "check_output_folder", "read_csv_rows", "read_text",
           "read_toml"]

_MARK = ".mwtmp-"
_umask_lock = threading.Lock()


def _umask() -> int:
    """The process umask, read without changing it (Linux), else under a lock."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    with _umask_lock:  # pragma: no cover - not Linux
        mask = os.umask(0o22)
        os.umask(mask)
        return mask


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process: leave its file alone
        return True
    return True


def _remove_stale(folder: Path, name: str) -> None:
    """Remove temporaries of earlier writes to ``name`` whose process no longer runs."""
    prefix = f".{name}{_MARK}"
    with contextlib.suppress(OSError):
        for entry in folder.iterdir():
            if not entry.name.startswith(prefix):
                continue
            try:
                pid = int(entry.name[len(prefix):].split("-", 1)[0])
            except ValueError:
                continue
            if pid != os.getpid() and not _alive(pid):
                with contextlib.suppress(OSError):
                    entry.unlink()


def _fsync_dir(folder: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def atomic_write(path: str | os.PathLike[str], write: Callable[[str], None]) -> Path:
    """Call ``write(tmp_path)`` and move the file to ``path`` only if it succeeds.

    A failure leaves no file at ``path`` (an older file there stays as it was) and no
    temporary file behind; an I/O error names ``path``, not the temporary file. The
    data is flushed to disk before the rename. The result gets the usual permissions
    (0666 less the umask).
    """
    from .errors import ParameterError

    text = os.fspath(path)
    target = Path(path)
    if not str(text).strip() or not target.name or str(text).endswith(("/", os.sep)):
        raise ParameterError(f"cannot write to {str(text)!r}: not a file name")
    folder = target.parent if str(target.parent) else Path(".")
    _remove_stale(folder, target.name)
    tmp = folder / (f".{target.name}{_MARK}{os.getpid()}-{secrets.token_hex(4)}"
                    f"{target.suffix or '.tmp'}")
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        os.close(fd)
    except OSError as exc:
        raise OSError(exc.errno, f"cannot write {target}: {exc.strerror}", str(target)) from None
    try:
        write(str(tmp))
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, target)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            tmp.unlink()
        if isinstance(exc, OSError) and exc.filename == str(tmp):
            raise OSError(exc.errno, f"cannot write {target}: {exc.strerror}",
                          str(target)) from None
        raise
    _fsync_dir(folder)
    return target


def read_text(path: str | os.PathLike[str], where: str) -> str:
    """The UTF-8 text of an input file (a BOM is dropped); ``where`` names the file in the
    :class:`~morphowound.ParameterError` raised when it is missing, unreadable or binary."""
    from .errors import ParameterError

    p = Path(path)
    if not p.is_file():
        raise ParameterError(f"{where} does not exist")
    try:
        return p.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ParameterError(f"{where} is not UTF-8 text (byte {exc.start})") from None
    except OSError as exc:
        raise ParameterError(f"{where} cannot be read: {exc.strerror or exc}") from None


def read_toml(path: str | os.PathLike[str], where: str) -> dict[str, Any]:
    """The table of a TOML input file; ``where`` names the file in the
    :class:`~morphowound.ParameterError` raised when it is missing, unreadable or not TOML."""
    import tomllib

    from .errors import ParameterError

    text = read_text(path, where)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{where} is not valid TOML: {exc}") from None
    except RecursionError:  # arrays nested thousands deep
        raise ParameterError(f"{where} is not valid TOML: nested too deeply") from None


#: The delimiters :func:`read_csv_rows` recognises with ``delimiters="auto"``.
CSV_DELIMITERS = {",": "comma", ";": "semicolon", "\t": "tab"}


def _delimiter(text: str, where: str) -> str:
    """The delimiter of a CSV text, from its first line that is neither blank nor a
    comment: the one of :data:`CSV_DELIMITERS` it holds (a comma when it holds several,
    the CSV default); a header of several words with none of them is refused, saying
    which delimiters are read."""
    from .errors import ParameterError

    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        found = [d for d in CSV_DELIMITERS if d in line]
        if found:
            return found[0]
        other = next((c for c in "|:" if c in line), None)
        if other is not None or len(line.split()) > 1:
            how = f"by {other!r}" if other else "by spaces"
            raise ParameterError(
                f"{where}, line {number}: the columns are separated {how}; the file must "
                "separate them by commas, semicolons or tabs (e.g. day,radius,sd)")
        return ","
    return ","


def read_csv_rows(path: str | os.PathLike[str], where: str, delimiters: str = ","
                  ) -> tuple[list[str] | None, str, list[tuple[str, list[str]]]]:
    """The header and the rows of a CSV input file, cells stripped: ``(header, "line N"
    of the header, [("line N", cells), ...])``. Blank lines and lines whose first cell
    starts with ``#`` are skipped; ``header`` is None for a file without one. ``where``
    names the file (and the line) in the :class:`~morphowound.ParameterError` raised.

    ``delimiters``: ``","`` (the default), or ``"auto"``: a comma, semicolon or tab,
    whichever the header holds (:data:`CSV_DELIMITERS`)."""
    import csv

    from .errors import ParameterError

    text = read_text(path, where)
    delimiter = _delimiter(text, where) if delimiters == "auto" else delimiters
    reader = csv.reader(text.splitlines(), delimiter=delimiter)
    header: list[str] | None = None
    head = "line 1"
    rows: list[tuple[str, list[str]]] = []
    try:
        for cells in reader:
            line = reader.line_num
            if not cells or all(not c.strip() for c in cells):
                continue
            if cells[0].lstrip().startswith("#"):
                continue
            cells = [c.strip() for c in cells]
            if header is None:
                header, head = cells, f"line {line}"
                continue
            rows.append((f"line {line}", cells))
    except csv.Error as exc:
        raise ParameterError(f"{where}, line {reader.line_num}: {exc}") from None
    return header, head, rows


def check_output_folder(path: str | os.PathLike[str], where: str) -> Path:
    """Refuse an output folder before any work: empty, an existing file, or a missing folder
    whose nearest existing ancestor is not a writable folder. Returns the folder (which is
    created only when the first file is written into it). The one check of output paths
    is :func:`morphowound.validation.check_output_path`; this is its folder form."""
    from .validation import check_output_path

    return check_output_path(path, where, kind="folder", parents=True)


@contextlib.contextmanager
def all_or_none() -> Iterator[list[Path]]:
    """The outputs of one command, all or none: append each path once written; if the
    block fails, the files written in it are removed."""
    written: list[Path] = []
    try:
        yield written
    except BaseException:
        for path in written:
            Path(path).unlink(missing_ok=True)
        raise
