"""What the commands share: the option decorators, the error guard, and the few helpers
that turn option text into the library's objects. No checks of values live here: the
library's own (:mod:`morphowound.validation`, the constructors) say what is wrong, and
the CLI passes its option names to them so that the message names the option."""

from __future__ import annotations

import contextlib
import functools
import math
import sys
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from .._io import all_or_none, atomic_write
from ..errors import MorphowoundError, ParameterError, SolverError
from ..options import DEFAULT_TIME_LIMIT, SolverOptions
from ..parameters import Parameters, available_parameter_sets, load_parameters, parse_assignment
from ..validation import check_output_path

if TYPE_CHECKING:
    from ..protocols import Protocol

__all__ = [
    "CLUSTER_NAMES",
    "IMAGE_FORMATS",
    "check_output",
    "cluster_options",
    "float_list",
    "guard",
    "json_option",
    "overrides",
    "params_of",
    "params_option",
    "parse_times",
    "plausible",
    "process_pool_of",
    "processes_option",
    "protocol_of",
    "protocol_path",
    "renamed",
    "renamed_value",
    "save_figure",
    "set_option",
    "solver_options",
    "solver_options_of",
    "strict_option",
    "time_limit_of",
    "time_limit_option",
    "write_all",
]

IMAGE_FORMATS = ("png", "pdf", "svg")
#: Options renamed for one vocabulary across commands (docs/cli.md), by command:
#: old spelling -> new. The old spelling still works in this release, with a deprecation
#: message, and goes in the next.
RENAMED: dict[str, dict[str, str]] = {"sweep": {"--out": "--store"}}
#: The CLI's names of a Dask cluster's worker processes and scheduler (the library calls
#: them processes and scheduler: :func:`morphowound.sweeps.dask_executor`; its
#: ``workers`` are threads in one process).
CLUSTER_NAMES = ("--workers", "--scheduler")


def renamed(command: str, old: str, **kwargs: Any) -> Callable[..., Any]:
    """The old spelling ``old`` of an option of ``command`` (:data:`RENAMED`), hidden from
    ``--help``, into the parameter ``deprecated_<name>``: :func:`renamed_value` reads it."""
    return click.option(old, "deprecated_" + old.lstrip("-").replace("-", "_"), hidden=True,
                        default=None, **kwargs)


def renamed_value(command: str, old: str, old_value: Any, new_value: Any) -> Any:
    """The value of a renamed option: the new spelling's, or the old one's with a
    deprecation message on stderr; both given is refused (a UsageError naming both)."""
    new = RENAMED[command][old]
    if old_value is None:
        return new_value
    if new_value is not None:
        raise click.UsageError(f"{old} is the old spelling of {new}: give {new} only")
    click.echo(f"warning: {command} {old} is deprecated: use {new} (the same value; {old} "
               "goes in the next release)", err=True)
    return old_value


# -- errors ------------------------------------------------------------------------------
def guard(fn: Callable[..., None]) -> Callable[..., None]:
    """Turn library errors into clean messages and exit codes (no tracebacks): bad input
    (and I/O errors) exit 2, a solver failure 1, Ctrl-C 130."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> None:
        import numpy as np

        try:
            # floating-point warnings of extreme inputs are noise here: every result is
            # checked (non-finite states end a run as failed, with a message)
            with np.errstate(all="ignore"):
                fn(*args, **kwargs)
        except KeyboardInterrupt:
            click.echo("interrupted: nothing half-written was left (outputs are written "
                       "atomically)", err=True)
            sys.exit(130)
        except SystemError as exc:  # Ctrl-C that arrived inside compiled code
            if isinstance(exc.__context__ or exc.__cause__, KeyboardInterrupt):
                click.echo("interrupted: nothing half-written was left", err=True)
                sys.exit(130)
            raise
        except (MorphowoundError, OSError) as exc:
            bad_input = isinstance(exc, (ParameterError, OSError))  # I/O errors: exit 2 too
            prefix = "solver error" if isinstance(exc, SolverError) else "error"
            click.echo(f"{prefix}: {exc}", err=True)
            sys.exit(2 if bad_input else 1)

    return wrapper


# -- options shared by several commands ------------------------------------------------------
params_option = click.option(
    "--params", "params_file", metavar="FILE|NAME", default=None,
    help=f"Parameter set: a TOML file (docs/heal.md; `morphowound params NAME --toml` writes "
         f"one) or a shipped set ({', '.join(available_parameter_sets())}) "
         "[default: bowden2016].",
)
strict_option = click.option(
    "--strict", is_flag=True,
    help="Refuse a parameter outside the physical range the paper supports (Table 1, Sec "
         "2.5; e.g. mu=200, kPa typed for MPa) instead of running it with a warning.")
set_option = click.option(
    "--set", "sets", multiple=True, metavar="NAME=VALUE",
    help="Override a parameter or option by paper symbol or name, e.g. --set mu=0.3 "
         "--set shear_modulus=0.3 --set axial=free. Repeatable.",
)
time_limit_option = click.option(
    "--time-limit", type=float, default=DEFAULT_TIME_LIMIT, show_default=True,
    metavar="SECONDS", help="Wall-clock limit of a run [s]: a longer run ends as failed and "
                            "says how far it got (inf: no limit).")
json_option = click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")


def solver_options(fn: Callable[..., Any]) -> Callable[..., Any]:
    """``--rtol``, ``--nodes``, ``--resolution`` and ``--time-limit``: how each run of a
    command is solved, the fields of :class:`morphowound.SolverOptions` (every command
    that runs simulations has them, with the same names and defaults)."""
    fn = time_limit_option(fn)
    fn = click.option("--resolution", type=click.Choice(["adaptive", "fixed"]), default=None,
                      help="Refine the grid until the solution is resolved, or not "
                           "[default: adaptive].")(fn)
    fn = click.option("--nodes", type=int, default=None,
                      help="Chebyshev nodes in R0 (the starting grid when the resolution is "
                           "adaptive) [default: from --rtol, 20 at 1e-6].")(fn)
    return click.option("--rtol", type=float, default=None,
                        help="Relative tolerance of the integrator; atol = rtol/100 "
                             "[default: 1e-6].")(fn)


def solver_options_of(rtol: float | None, nodes: int | None, resolution: str | None,
                      time_limit: float, base: SolverOptions | None = None) -> SolverOptions:
    """The :class:`~morphowound.SolverOptions` of the flags of :func:`solver_options`
    (over ``base``, e.g. a spec file's; a flag not given keeps its value)."""
    changes: dict[str, Any] = {"time_limit": time_limit_of(time_limit)}
    if rtol is not None:
        changes.update(rtol=rtol, atol=rtol * 1e-2)
    if nodes is not None:
        changes["nodes"] = nodes
    if resolution is not None:
        changes["resolution"] = resolution
    return (base or SolverOptions()).replace(**changes)


def cluster_options(fn: Callable[..., Any]) -> Callable[..., Any]:
    """``--workers N`` (a local Dask cluster of N worker processes) and ``--scheduler
    ADDRESS`` (a running one): the library's ``processes`` and ``scheduler`` of
    :func:`morphowound.sweeps.dask_executor`."""
    fn = click.option("--scheduler", default=None, metavar="ADDRESS",
                      help="Join a running Dask scheduler, e.g. tcp://10.0.0.1:8786 "
                           "(docs/sweeps.md).")(fn)
    return click.option("--workers", type=int, default=None, metavar="N",
                        help="Start a local Dask cluster of N worker processes (default: "
                             "this process, on every core).")(fn)


#: ``--workers N`` of the commands whose runs come in small batches (``fit``, ``compare``):
#: a pool of N worker processes on this machine (:func:`morphowound.batch.process_pool`);
#: a Dask cluster's round trip per task costs more than such a run.
processes_option = click.option(
    "--workers", type=int, default=None, metavar="N",
    help="Run the model on N worker processes of this machine (default: this process, on "
         "every core); faster than threads for a posterior (docs/bayes.md).")


def process_pool_of(workers: int | None) -> contextlib.AbstractContextManager[Executor | None]:
    """The executor of ``--workers N`` (N worker processes), or None (this process)."""
    if workers is None:
        return contextlib.nullcontext(None)
    from ..batch import process_pool

    return process_pool(workers, name="--workers")


# -- option text -> library objects ---------------------------------------------------------
def overrides(sets: Sequence[str]) -> dict[str, Any]:
    """--set NAME=VALUE pairs; a parameter set twice (by any of its names) is refused."""
    from ..parameters import resolve_name

    out: dict[str, Any] = {}
    seen: dict[str, str] = {}
    for text in sets:
        key, value = parse_assignment(text)
        field = resolve_name(key)
        if field in seen:
            raise ParameterError(f"--set gives {field} twice ({seen[field]} and {text}); give "
                                 "it once", name="--set", value=text, valid="each name once")
        seen[field] = text
        out[key] = value
    return out


def params_of(params_file: str | None, sets: Sequence[str],
              default: Parameters | None = None) -> Parameters:
    """The parameters of ``--params`` (or ``default``, else the default set) with ``--set``."""
    if params_file is not None and not params_file.strip():
        raise ParameterError("--params is empty; give a shipped set's name or a TOML file",
                             name="--params", value=params_file,
                             valid="a shipped set's name or a TOML file")
    if params_file:
        base = load_parameters(params_file)
    else:
        base = default if default is not None else load_parameters()
    return base.with_values(**overrides(sets))


def plausible(p: Parameters, strict: bool) -> list[str]:
    """Check ``p`` against the ranges the paper supports before any run
    (:func:`morphowound.parameters.check_plausible`): each value outside is said on
    stderr, once, as ``warning: ...``; with ``strict`` the first is refused (a
    ParameterError, exit status 2). Returns what was said."""
    import warnings

    from ..parameters import check_plausible

    with warnings.catch_warnings():  # said here, as the runs' other warnings are
        warnings.simplefilter("ignore")
        told = check_plausible(p, strict=strict)
    for text in told:
        click.echo(f"warning: {text}", err=True)
    return told


def time_limit_of(seconds: float) -> float | None:
    """``--time-limit``: ``inf`` is no limit (None)."""
    return None if seconds == math.inf else seconds


def float_list(text: str | None, option: str, unit: str) -> list[float] | None:
    """``10,15,20`` -> [10.0, 15.0, 20.0] (None for None); a bad entry is refused."""
    if text is None:
        return None
    out = []
    for part in text.split(","):
        if not part.strip():
            continue
        try:
            out.append(float(part))
        except ValueError:
            raise ParameterError(f"{option} expects comma-separated numbers [{unit}], got "
                                 f"{part.strip()!r} in {text!r}", name=option, value=text,
                                 valid=f"comma-separated numbers [{unit}]") from None
    if not out:
        raise ParameterError(f"{option} is empty; give comma-separated numbers [{unit}]",
                             name=option, value=text, valid=f"comma-separated numbers [{unit}]")
    return out


def parse_times(text: str | None) -> list[float] | None:
    """``--times T1,T2,...`` [day] (the library checks them: validation.check_times)."""
    if text is None:
        return None
    try:
        return [float(t) for t in text.split(",") if t.strip()]
    except ValueError:
        raise ParameterError(f"--times expects comma-separated days, got {text!r}",
                             name="--times", value=text, valid="comma-separated days"
                             ) from None


def protocol_of(protocol_file: str | None, loads: Sequence[str] = (), cuts: Sequence[str] = (),
                halt_at: float | None = None, reheal: bool = False,
                changes: Sequence[str] = ()) -> Protocol:
    """The protocol of a file (if any) with the steps of the CLI options appended."""
    from ..protocols import Protocol, protocol_from_options

    base = None
    if protocol_file is not None:
        try:
            base = Protocol.load(protocol_file)
        except ParameterError as exc:
            if str(exc).startswith("protocol file"):
                raise
            raise ParameterError(f"protocol file {protocol_file}: {exc}", name=exc.name,
                                 value=exc.value, valid=exc.valid) from None
        except OSError as exc:
            raise ParameterError(
                f"--protocol {protocol_file}: cannot read it ({exc.strerror or exc})",
                name="--protocol", value=protocol_file, valid="a readable TOML file") from None
        except (TypeError, ValueError, AttributeError) as exc:  # e.g. step = 3, not a table
            raise ParameterError(
                f"protocol file {protocol_file}: not a protocol ({exc}); expected [[step]] "
                "tables, see docs/protocols.md", name="--protocol", value=protocol_file,
                valid="a protocol file ([[step]] tables)") from None
    return protocol_from_options(loads=loads, cuts=cuts, halt_at=halt_at,
                                 reheal=True if reheal else None, base=base, changes=changes)


def protocol_path(out: str) -> Path:
    """``run.nc`` -> ``run.protocol.toml`` (the resolved protocol beside the NetCDF file)."""
    return Path(out).with_suffix(".protocol.toml")


# -- outputs ----------------------------------------------------------------------------------
def check_output(path: str | None, option: str, suffixes: Sequence[str]) -> None:
    """Refuse an output file before any work (:func:`morphowound.validation.check_output_path`);
    None (the option not given) passes."""
    if path is not None:
        check_output_path(path, option, suffixes=suffixes)


def write_all(jobs: Sequence[tuple[str, Callable[[], object]]]) -> list[str]:
    """Write the outputs of a command in order, all or none: each job writes its path
    (atomically); if one fails, the ones written before it are removed."""
    with all_or_none() as written:
        for path, write in jobs:
            write()
            written.append(Path(path))
    return [str(p) for p in written]


def save_figure(fig: Any, path: str) -> None:
    """A figure to ``path`` (its suffix is the format), atomically, at 200 dpi."""
    atomic_write(path, lambda tmp: fig.savefig(tmp, format=Path(path).suffix[1:] or "png",
                                               dpi=200))
