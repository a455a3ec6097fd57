"""The explorer's logic as plain functions: no server, no browser, no Bokeh.

* :func:`controls` lists the controls, built from the parameter metadata
  (:data:`~morphowound.parameters.PARAMETERS`, :data:`~morphowound.parameters.OPTIONS`):
  there is no second list of parameters here.
* :class:`Settings` holds what the controls show (text as typed); :func:`prepare`
  turns it into :class:`~morphowound.Parameters`, a :class:`~morphowound.Protocol` and an
  end time, or into the library's own messages, each keyed by the control it belongs
  to (:func:`control_of`, from the error's field ``name``).
* :func:`execute` runs a prepared setting (progress and cancellation for long runs).
* :func:`heal_command` and :func:`protocol_toml` give the ``morphowound heal`` command
  line and the protocol file that reproduce a run.
* :class:`RunData` is a run as the views need it, from a
  :class:`~morphowound.Result` or from a saved run (an :class:`xarray.Dataset`).
"""

from __future__ import annotations

import json
import math
import re
import shlex
import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ..errors import ParameterError
from ..parameters import (
    DEFAULT_SET,
    OPTIONS,
    PARAMETERS,
    OptionInfo,
    ParameterInfo,
    Parameters,
    load_parameters,
)
from ..protocols import AxialCondition, Cut, Halt, Protocol, Step

if TYPE_CHECKING:
    import xarray as xr

    from ..result import Result

__all__ = [
    "DEFAULT_CUT",
    "DEFAULT_HALT",
    "DEFAULT_LOAD",
    "Cancelled",
    "Control",
    "Outcome",
    "Prepared",
    "RunData",
    "Runner",
    "Settings",
    "closed_percent",
    "control_of",
    "controls",
    "end_value_text",
    "execute",
    "format_number",
    "heal_command",
    "prepare",
    "protocol_toml",
    "run_label",
    "settings_for_set",
]

Array = npt.NDArray[np.float64]

#: Starting values of the experiment controls (each off until ticked): the pressure
#: window of Sec 3.6.2 (+10 N negative-pressure therapy over the contraction phase), a
#: rewounding cut (Sec 3.6.1) and the halt of Sec 3.5 at day 25.
DEFAULT_LOAD = ("10", "2", "14")  # N [N], T1, T2 [day]
DEFAULT_CUT = ("2", "10")  # R [mm], T [day]
DEFAULT_HALT = "25"  # T [day]
DEFAULT_UNTIL = "25"

#: The file names the exports use (and the command line names).
RUN_FILE = "morphowound-run.nc"
PROTOCOL_FILE = "morphowound-run.protocol.toml"


def format_number(x: float) -> str:
    """The shortest text that reads back as ``x`` (``10`` for 10.0, ``0.3``, ``2e-05``)."""
    x = float(x)
    if x.is_integer() and abs(x) < 1e15:
        return str(int(x))
    return repr(x)


# --------------------------------------------------------------------------- controls


@dataclass(frozen=True)
class Control:
    """One control of the explorer, from the metadata of a parameter or an option.

    ``key`` names the control (``param:mu``, ``option:axial``); ``choices`` are the
    named values of an option (empty for a number); ``number`` says what a numeric
    value of an option means (empty when none is allowed).
    """

    key: str
    name: str
    label: str
    hint: str
    description: str
    choices: tuple[str, ...] = ()
    number: str = ""


def _parameter_control(info: ParameterInfo) -> Control:
    hint = f"{info.name}; default {format_number(info.default)}; valid {info.range_text()}"
    if info.physical_range:
        hint += f"; paper {info.physical_range}"
    unit = f" [{info.unit}]" if info.unit else ""
    return Control(f"param:{info.symbol}", info.symbol, f"{info.symbol}{unit}", hint,
                   info.description)


def _option_control(info: OptionInfo) -> Control:
    choices = " | ".join(info.choices)
    number = info.allows_number
    hint = f"default {info.default}" + (f"; {choices}" if choices else "") + (
        f"; or {number}" if number and choices else f"; {number}" if number else "")
    return Control(f"option:{info.name}", info.name, info.name, hint, info.description,
                   tuple(info.choices), number)


def controls() -> tuple[list[Control], list[Control]]:
    """The parameter and the option controls, in the order of the metadata."""
    return ([_parameter_control(p) for p in PARAMETERS],
            [_option_control(o) for o in OPTIONS])


# --------------------------------------------------------------------------- settings


@dataclass(frozen=True)
class Settings:
    """What the controls hold, as typed (text or numbers).

    ``values`` (by symbol) and ``options`` (by name) override the parameter set's;
    ``load`` is ``(N, T1, T2)``, ``cut`` ``(R, T, reheal)``, ``halt`` ``T``, each ``None``
    when that experiment is off; ``until`` is the end time [day].
    """

    parameter_set: str = DEFAULT_SET
    values: Mapping[str, Any] = field(default_factory=dict)
    options: Mapping[str, Any] = field(default_factory=dict)
    load: tuple[Any, Any, Any] | None = None
    cut: tuple[Any, Any, bool] | None = None
    halt: Any = None
    until: Any = DEFAULT_UNTIL


def settings_for_set(name: str = DEFAULT_SET) -> Settings:
    """The settings that show parameter set ``name`` unchanged (every control filled)."""
    p = load_parameters(name)
    return Settings(name, {k: format_number(v) for k, v in p.values().items()},
                    {k: format_number(v) if isinstance(v, float) else str(v)
                     for k, v in p.options().items()})


@dataclass(frozen=True)
class Prepared:
    """Settings made into library objects, or the messages that say why not.

    ``errors`` maps a control key (``param:mu``, ``option:axial``, ``load``, ``cut``,
    ``halt``, ``until``, ``set`` or ``run``) to the library's message.
    """

    settings: Settings
    params: Parameters | None = None
    protocol: Protocol | None = None
    until: float | None = None
    errors: dict[str, str] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return not self.errors


_STEP_CONTROLS = {"AxialCondition": "load", "Cut": "cut", "Halt": "halt", "until": "until"}
_SYMBOLS = {p.symbol for p in PARAMETERS}
_OPTION_NAMES = {o.name for o in OPTIONS}


def control_of(error: ParameterError) -> str:
    """The control a library error is about, from the field ``error.name``.

    A parameter's symbol (``mu``) is its control ``param:mu``, an option (``axial``)
    ``option:axial``; a step's field (``Cut.radius``, ``Halt.time``,
    ``AxialCondition.end``) is the control of that step (``cut``, ``halt``, ``load``) and
    ``until`` the end time; anything else belongs to ``run``.

    An error that names nothing (``error.name is None``: raised by code that does not
    set the fields yet, such as the run's check of a cut outside the tissue) is routed by
    the first word of its message instead, which the library's messages start with.
    """
    name = error.name
    if name is None:
        m = re.match(r"\s*(?:option\s+)?([A-Za-z_]\w*)", str(error))
        name = m.group(1) if m else ""
    if name in _SYMBOLS:
        return f"param:{name}"
    if name in _OPTION_NAMES:
        return f"option:{name}"
    return _STEP_CONTROLS.get(name.split(".")[0], "run")


def _own_error(base: Parameters, name: str, value: Any) -> str | None:
    """The library's message if ``name = value`` is wrong on its own (its type or range),
    not only together with another value (a relation such as a_R > A)."""
    try:
        base.with_values(**{name: value})
    except ParameterError as exc:
        message = str(exc)
        if exc.name != name:  # about another value (a relation such as a_R > A)
            return None
    else:
        return None
    info = next((p for p in PARAMETERS if p.symbol == name), None)
    if info is None:
        return message  # an option: its checks involve itself only
    try:
        x = float(value)
    except (TypeError, ValueError):
        return message
    if not math.isfinite(x):
        return message
    try:
        info.check(x)
    except ParameterError:
        return message
    return None  # in range: the message is a relation, shown once all values are read


def _until(value: Any) -> float:
    """The end time [day], checked by the library's own check of ``simulate(until=)``."""
    from ..validation import check_until

    try:
        x: Any = float(value)
    except (TypeError, ValueError):
        x = value  # not a number: the check says so, in its words
    return check_until(x)


def _number(value: Any) -> Any:
    """A widget's text as a float; text that is not a number stays as it is, so that the
    step's own check refuses it in the library's words."""
    try:
        return float(value)
    except (TypeError, ValueError):
        return value


def _steps(settings: Settings, errors: dict[str, str]) -> list[Step]:
    steps: list[Step] = []
    if settings.load is not None:
        n, t1, t2 = map(_number, settings.load)
        try:
            steps.append(AxialCondition("load", value=n, start=t1, end=t2))
        except ParameterError as exc:
            errors["load"] = str(exc)
    if settings.cut is not None:
        r, t, reheal = settings.cut
        r, t = _number(r), _number(t)
        try:
            # unticked reheal leaves it to the option rewound, as the CLI without --reheal
            steps.append(Cut(radius=r, time=t, reheal=True if reheal else None))
        except ParameterError as exc:
            errors["cut"] = str(exc)
    if settings.halt is not None:
        try:
            steps.append(Halt(time=_number(settings.halt)))
        except ParameterError as exc:
            errors["halt"] = str(exc)
    return steps


def prepare(settings: Settings) -> Prepared:
    """Parameters, protocol and end time of ``settings``, or the library's messages.

    Every control is checked on its own first, so that each wrong value gets its own
    message beside it; a combination that is wrong only as a whole (``a_R > A``, a
    halt at the end time) gets the library's message beside the control it names.
    """
    errors: dict[str, str] = {}
    try:
        base = load_parameters(settings.parameter_set)
    except ParameterError as exc:
        return Prepared(settings, errors={"set": str(exc)})
    overrides = {**settings.values, **settings.options}
    for name, value in overrides.items():
        message = _own_error(base, name, value)
        if message is not None:
            errors[f"param:{name}" if name in _SYMBOLS else f"option:{name}"] = message
    params: Parameters | None = None
    if not errors:
        try:
            params = base.with_values(**overrides)
        except ParameterError as exc:
            errors[control_of(exc)] = str(exc)
    steps = _steps(settings, errors)
    protocol: Protocol | None = None
    try:
        protocol = Protocol(tuple(steps))
    except ParameterError as exc:
        errors.setdefault("run", str(exc))
    until: float | None = None
    try:
        until = _until(settings.until)
    except ParameterError as exc:
        errors["until"] = str(exc)
    if not errors and params is not None and protocol is not None and until is not None:
        from ..protocols import compile_protocol

        try:  # steps that could not act (at or after the end, a cut after the halt, ...)
            compile_protocol(params, protocol, until)
        except ParameterError as exc:
            errors[control_of(exc)] = str(exc)
    if errors:
        return Prepared(settings, errors=errors)
    return Prepared(settings, params, protocol, until)


# --------------------------------------------------------------------------- running


class Cancelled(Exception):
    """Raised inside a run's progress callback to stop it (the run is discarded)."""


@dataclass(frozen=True)
class Outcome:
    """What :func:`execute` gives: a result (which may have failed or closed), or the
    library's messages by control (bad input found by the run), or ``cancelled``."""

    result: Result | None = None
    errors: dict[str, str] = field(default_factory=dict)
    cancelled: bool = False
    seconds: float = 0.0


def execute(prepared: Prepared, progress: Callable[[float, float], None] | None = None,
            cancel: threading.Event | None = None) -> Outcome:
    """Run ``prepared`` with :func:`morphowound.simulate` (``throw=False``).

    ``progress(t, until)`` is called about 100 times; setting ``cancel`` stops the run
    at the next of them (the outcome is then ``cancelled``).
    """
    import time

    from ..simulation import simulate

    if not prepared.ok or prepared.params is None or prepared.until is None:
        return Outcome(errors=dict(prepared.errors) or {"run": "nothing to run"})

    def report(t: float, until: float) -> None:
        if cancel is not None and cancel.is_set():
            raise Cancelled
        if progress is not None:
            progress(t, until)

    start = time.perf_counter()
    try:
        result = simulate(prepared.params, prepared.protocol, until=prepared.until,
                          progress=report, throw=False, warn=False)  # (shown from .warnings)
    except Cancelled:
        return Outcome(cancelled=True, seconds=time.perf_counter() - start)
    except ParameterError as exc:
        return Outcome(errors={control_of(exc): str(exc)},
                       seconds=time.perf_counter() - start)
    return Outcome(result=result, seconds=time.perf_counter() - start)


# --------------------------------------------------------------------------- reproducing


def _option_text(value: Any) -> str:
    return format_number(value) if isinstance(value, float) else str(value)


def _flags_of_steps(params: Parameters, steps: tuple[Step, ...]
                    ) -> list[tuple[str, str | None]] | None:
    """The steps as ``--load``/``--cut``/``--reheal``/``--change``/``--halt-at`` options,
    or None when the options cannot say them (then a protocol file is needed)."""
    from ..protocols import ParameterChange

    loads: list[tuple[str, str | None]] = []
    cuts: list[tuple[str, str | None]] = []
    changes: list[tuple[str, str | None]] = []
    halts: list[tuple[str, str | None]] = []
    reheal: set[bool] = set()
    for step in steps:
        if isinstance(step, AxialCondition):
            if step.kind != "load" or math.isinf(step.end):
                return None
            loads.append(("--load", f"{format_number(step.value)}@{format_number(step.start)}:"
                                    f"{format_number(step.end)}"))
        elif isinstance(step, Cut):
            # --reheal gives every cut reheal = True; without it the option rewound decides
            reheal.add(bool(step.reheal) if step.reheal is not None
                       else params.rewound == "reheal")
            if step.reheal is False and params.rewound == "reheal":
                return None
            cuts.append(("--cut", f"{format_number(step.radius)}@{format_number(step.time)}"))
        elif isinstance(step, Halt):
            if step.stop_at_steady_state or step.mode not in (None, params.remodel):
                return None
            halts.append(("--halt-at", format_number(step.time)))
        elif isinstance(step, ParameterChange):
            changes += [("--change", f"{k}={format_number(v)}@{format_number(step.time)}")
                        for k, v in step.values.items()]
        else:
            return None
    if len(reheal) > 1:
        return None
    if True in reheal and params.rewound != "reheal":
        cuts.append(("--reheal", None))
    return loads + cuts + changes + halts


def _cli_options(prepared: Prepared, protocol_file: str | None = None
                 ) -> list[tuple[str, str | None]]:
    """The ``heal`` options of ``prepared`` after ``--params``: (flag, value or None)."""
    if not prepared.ok or prepared.params is None or prepared.protocol is None:
        raise ParameterError("no command: the settings are not valid")
    p = prepared.params
    base = load_parameters(prepared.settings.parameter_set)
    out: list[tuple[str, str | None]] = []
    for sym, v in p.values().items():
        if v != base.values()[sym]:
            out.append(("--set", f"{sym}={format_number(v)}"))
    for name, v in p.options().items():
        if v != base.options()[name]:
            out.append(("--set", f"{name}={_option_text(v)}"))
    steps = prepared.protocol.steps
    flags = None if protocol_file else _flags_of_steps(p, steps)
    if flags is None and steps:
        out.append(("--protocol", protocol_file or PROTOCOL_FILE))
    else:
        out += flags or []
    out.append(("--until", format_number(float(prepared.until or 0.0))))
    return out


def heal_command(prepared: Prepared, out: str | None = RUN_FILE,
                 protocol_file: str | None = None) -> str:
    """The ``morphowound heal`` command line that runs ``prepared`` (shell-quoted).

    The parameter set is named, every value and option that differs from it is a
    ``--set``, the experiments are ``--load N@T1:T2``, ``--cut R@T`` (``--reheal``),
    ``--change NAME=VALUE@T`` and ``--halt-at T`` - or ``--protocol protocol_file``
    when that is given or the options cannot say the steps (see :func:`protocol_toml`)
    - the end time ``--until``; ``out`` adds ``--out`` (the NetCDF file).
    """
    args = ["morphowound", "heal", "--params", prepared.settings.parameter_set]
    for flag, text in _cli_options(prepared, protocol_file):
        args += [flag] if text is None else [flag, text]
    if out:
        args += ["--out", out]
    return shlex.join(args)


def run_label(prepared: Prepared) -> str:
    """A short name of a run: what differs from its parameter set, e.g.
    ``mu=0.3, load 10@2:14, until 400`` (the end time when not 25 days), or the set's
    name (for the legend of pinned runs)."""
    parts: list[str] = []
    for flag, text in _cli_options(prepared):
        if flag == "--until" and text == DEFAULT_UNTIL:
            continue
        word = flag.removeprefix("--").removesuffix("-at")
        parts.append(word if text is None else text if flag == "--set" else f"{word} {text}")
    name = prepared.settings.parameter_set
    if not parts:
        return name
    return ", ".join([name, *parts] if name != DEFAULT_SET else parts)


def protocol_toml(prepared: Prepared) -> str:
    """The protocol of ``prepared`` as a TOML file (``morphowound heal --protocol FILE``)."""
    if prepared.protocol is None:
        raise ParameterError("no protocol: the settings are not valid")
    return prepared.protocol.to_toml()


# --------------------------------------------------------------------------- run data

#: The fields the views draw against R0 [mm].
STRESSES = ("T_rr", "T_tt", "T_zz")
GROWTH = ("gamma_r", "gamma_theta", "gamma_z")


@dataclass(frozen=True)
class RunData:
    """A run as the views draw it [day, mm, MPa, N]; made by :meth:`from_result` or
    :meth:`from_dataset` (a saved run), which give the same for the same run."""

    times: Array
    series: dict[str, Array]
    fields: dict[str, Array]
    reference: dict[str, float]
    values: dict[str, float]
    options: dict[str, Any]
    parameter_set: str
    protocol: dict[str, Any]
    status: str
    message: str
    warnings: list[str]
    stats: dict[str, Any]
    solver: dict[str, Any]
    until: float = math.nan
    provenance: dict[str, str] = field(default_factory=dict)

    @classmethod
    def from_result(cls, result: Result) -> RunData:
        from .._version import __version__

        return cls(
            times=np.asarray(result.times, dtype=float),
            series={k: np.asarray(v, dtype=float) for k, v in result.series.items()},
            fields={k: np.asarray(v, dtype=float) for k, v in result.fields.items()},
            reference=dict(result.reference.as_dict()),
            values=dict(result.params.values()),
            options=dict(result.params.options()),
            parameter_set=result.params.name,
            protocol=result.protocol.as_dict(),
            status=result.status.value,
            message=result.message,
            warnings=list(result.warnings),
            stats=dict(result.stats),
            solver=json.loads(json.dumps(result.solver)),
            until=_until_of(result.segments, result.times),
            provenance={"source": f"morphowound {__version__}"},
        )

    @classmethod
    def from_dataset(cls, ds: xr.Dataset) -> RunData:
        from ..result import VARIABLES

        attrs = ds.attrs
        per_time = [k for k in VARIABLES if k in ds.variables and ds[k].dims == ("time",)]
        per_node = [k for k in VARIABLES if k in ds.variables
                    and ds[k].dims == ("time", "node")]

        def loads(name: str, default: Any) -> Any:
            try:
                return json.loads(attrs[name])
            except (KeyError, TypeError, ValueError):
                return default

        provenance = {k: str(attrs[k]) for k in ("title", "source", "format", "references")
                      if k in attrs}
        return cls(
            times=np.asarray(ds["time"].values, dtype=float),
            series={k: np.asarray(ds[k].values, dtype=float) for k in per_time},
            fields={k: np.asarray(ds[k].values, dtype=float) for k in per_node},
            reference=loads("reference_state", {}),
            values=loads("parameters", {}),
            options=loads("options", {}),
            parameter_set=str(attrs.get("parameter_set", "custom")),
            protocol=loads("protocol", {"step": []}),
            status=str(attrs.get("status", "")),
            message=str(attrs.get("message", "")),
            warnings=list(loads("warnings", [])),
            stats=loads("solver_stats", {}),
            solver=loads("solver", {}),
            until=_until_of(loads("segments", []), ds["time"].values),
            provenance=provenance,
        )

    def prepared(self) -> Prepared:
        """The run as :class:`Prepared` settings (for :func:`heal_command`): its parameter
        set (the shipped set it started from, else the default), values, options,
        protocol and end time."""
        from ..parameters import available_parameter_sets

        name = self.parameter_set.split("+")[0]
        if name not in available_parameter_sets():
            name = DEFAULT_SET
        params = Parameters.from_dict({"values": self.values, "options": self.options},
                                      name=self.parameter_set)
        protocol = Protocol.from_dict(self.protocol)
        return Prepared(Settings(name), params, protocol, self.until)

    @property
    def end_time(self) -> float:
        return float(self.times[-1]) if self.times.size else math.nan

    def index_at(self, t: float) -> int:
        """The output nearest to time ``t`` [day]."""
        return int(np.abs(self.times - float(t)).argmin())


def _until_of(segments: Any, times: Any) -> float:
    """The end time [day] a run was asked for: the end of its last segment."""
    try:
        return float(max(float(s["t1"]) for s in segments))
    except (TypeError, ValueError, KeyError):
        pass
    t = np.asarray(times, dtype=float)
    return float(t[-1]) if t.size else math.nan


def closed_percent(data: RunData) -> Array:
    """Wound area closed relative to the cut [%]: 100 (1 - (a/A)^2), A the wound as cut."""
    a = data.series["wound_radius"]
    return np.asarray(100.0 * (1.0 - (a / float(data.reference["A"])) ** 2), dtype=float)


def end_value_text(data: RunData) -> str:
    """The run's end value, e.g. ``a(25) = 1.6046 mm``."""
    if not data.times.size:
        return "no output"
    return f"a({data.end_time:g}) = {float(data.series['wound_radius'][-1]):.4f} mm"


# --------------------------------------------------------------------------- the worker


class Runner:
    """Runs one prepared setting at a time in a worker thread.

    A newer :meth:`submit` cancels the run in progress (it stops at its next progress
    report); :meth:`cancel` stops it. ``post(fn)`` hands ``fn`` to the thread that owns
    the views (for a Bokeh document: ``doc.add_next_tick_callback``). ``on_progress(
    generation, fraction, t, until)`` is posted at most every ``interval`` seconds once a
    run has taken ``report_after`` seconds; ``on_done(generation, outcome)`` once per run.
    ``delay`` [s] slows every progress report (to try the progress bar and Cancel on a
    fast machine; the app reads it from ``MORPHOWOUND_EXPLORER_DELAY``).
    """

    def __init__(self, post: Callable[[Callable[[], None]], Any], *, delay: float = 0.0,
                 report_after: float = 0.15, interval: float = 0.1) -> None:
        from concurrent.futures import ThreadPoolExecutor

        self._post = post
        self._delay = float(delay)
        self._report_after = report_after
        self._interval = interval
        self._executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix="morphowound-run")
        self._cancel = threading.Event()
        self.generation = 0

    def submit(self, prepared: Prepared,
               on_progress: Callable[[int, float, float, float], None],
               on_done: Callable[[int, Outcome], None]) -> int:
        import time

        self._cancel.set()  # the run in progress, if any, stops at its next report
        cancel = self._cancel = threading.Event()
        self.generation += 1
        generation = self.generation

        def work() -> None:
            if cancel.is_set():
                outcome = Outcome(cancelled=True)
            else:
                start = time.perf_counter()
                last = [start]

                def progress(t: float, until: float) -> None:
                    if self._delay:
                        time.sleep(self._delay)
                    now = time.perf_counter()
                    if now - start >= self._report_after and now - last[0] >= self._interval:
                        last[0] = now
                        fraction = min(max(t / until, 0.0), 1.0) if until > 0 else 0.0
                        self._post(lambda: on_progress(generation, fraction, t, until))

                outcome = execute(prepared, progress, cancel)
            self._post(lambda: on_done(generation, outcome))

        self._executor.submit(work)
        return generation

    def cancel(self) -> None:
        """Stop the run in progress (its outcome is ``cancelled``)."""
        self._cancel.set()

    def shutdown(self) -> None:
        self._cancel.set()
        self._executor.shutdown(wait=False, cancel_futures=True)
