r"""Laws written once, run compiled: tracing a law and generating its kernel.

A strain energy (:class:`~morphowound.materials.StrainEnergy`) and a growth law
(:class:`~morphowound.growth.GrowthLaw`) are each defined once, by Python methods written
with arithmetic and the functions of :mod:`morphowound.lawmath` (or NumPy's). This module
calls those methods once with SymPy symbols in place of the stretches, the stresses, the
growth stretches and the law's numeric fields, and so obtains the law as expressions.
From them it derives what the solver needs:

* the stress differences :math:`T_{\theta\theta}-T_{rr}` and :math:`T_{zz}-T_{rr}` [MPa]
  (Eq 9), from ``stress_differences`` (by default from ``principal_terms``, or from an
  energy of the invariants :math:`W(I_1, I_2)`);
* the growth rates :math:`d\ln\gamma_i/dt` [1/day] (Eq 24 for the built-in law), and
  their linearisation :math:`d\ln\det G/dt \approx \kappa T_{rr} + s_0` at fixed
  kinematics (exact for rates affine in the stress; a Newton linearisation otherwise),
  with :math:`\kappa = \partial(\sum_i d\ln\gamma_i/dt)/\partial T_{rr}` derived
  symbolically;

and emits them twice from the same expressions: as numba source (C callbacks, the compiled
hooks) and as NumPy source (the interpreted backend), in one generated module written once
to a cache folder and imported, so that numba's on-disk cache keeps its machine code for
the next process. The integrator (:mod:`morphowound.kernels`) is compiled once for every
law and calls the hooks by address (:mod:`morphowound.lawcalls`): a new law compiles its
three hooks (about a second), never the integrator. The law's numeric fields are not
compiled in: they are slots of the kernel's constant vector, so sweeping, fitting or
changing them needs no new compile.

A law whose methods cannot be traced (a branch on a value, a NumPy function SymPy has no
counterpart of) runs on the interpreted backend with its own methods, and
:func:`kernel_laws` says why.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import importlib.util
import inspect
import json
import math
import os
import sys
import tempfile
import threading
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

__all__ = ["CACHE_ENV", "KernelLaws", "LawTraceError", "LawWarning", "Tracing", "cache_folder",
           "check_law", "invariant_derivatives", "kernel_laws", "law_fields",
           "law_from_parameters", "law_parameter", "law_values", "parameter_names",
           "write_once"]

#: Environment variable naming the folder of generated kernels (default: the user's cache).
CACHE_ENV = "MORPHOWOUND_CACHE_DIR"
#: Version of the hooks' calling convention (lawcalls.py): part of every generated name.
HOOK_ABI = "cfunc-2"
_LOCK = threading.Lock()
# tracing patches SymPy's Expr class for its duration (Tracing): one trace at a time
_TRACE_LOCK = threading.RLock()
_BY_KEY: dict[tuple[Any, ...], KernelLaws] = {}
_MODULES: dict[str, ModuleType] = {}


class LawTraceError(Exception):
    """A law's methods could not be turned into expressions (the reason is the message)."""


class LawWarning(UserWarning):
    """A law runs on the slower interpreted backend (the message says why)."""


def law_parameter(default: float | None = None, *, unit: str, low: float = -math.inf,
                  high: float = math.inf, low_open: bool = False,
                  parameter: str | None = None) -> Any:
    """A law's numeric field: its unit, valid range and the model parameter it reads.

    ``parameter`` is the name of the :class:`~morphowound.parameters.Parameters` field
    that sets it when the law is chosen by the parameters and that a ``ParameterChange``
    of that name changes (default: the field's own name). Use as a dataclass field::

        J_m: float = law_parameter(unit="1", low=0.0, low_open=True, parameter="gent_Jm")
    """
    meta = {"unit": unit, "low": low, "high": high, "low_open": low_open,
            "parameter": parameter}
    if default is None:
        return dataclasses.field(metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def parameter_names(law: Any) -> dict[str, str]:
    """{field: parameter name} of a law's numeric fields (see :func:`law_parameter`)."""
    if law is None or not dataclasses.is_dataclass(law):
        return {}
    meta = {f.name: f.metadata.get("parameter") for f in dataclasses.fields(law)}
    return {f: meta.get(f) or f for f in law_fields(law)}


def law_from_parameters(cls: type, params: Any, **given: float) -> Any:
    """An instance of the law class ``cls`` with each field set from its parameter of
    ``params`` (a :class:`~morphowound.parameters.Parameters`), or from ``given``."""
    names = _parameter_names_of(cls)
    values = tuple((f, given[f] if f in given else getattr(params, p)) for f, p in names)
    return _law(cls, values)


@lru_cache(maxsize=64)
def _parameter_names_of(cls: type) -> tuple[tuple[str, str], ...]:
    """(field, parameter) of each numeric field of a law class."""
    proto: Any = object.__new__(cls)
    for f in getattr(cls, "__dataclass_fields__", {}):
        object.__setattr__(proto, f, 0.0)
    names = parameter_names(proto)
    return tuple((f, names[f]) for f in law_fields(proto))


@lru_cache(maxsize=1024)
def _law(cls: type, values: tuple[tuple[str, Any], ...]) -> Any:
    """The law of those field values, built (and validated) once: laws are frozen, so one
    object serves every run with the same values."""
    return cls(**dict(values))


def check_law(law: Any) -> None:
    """Refuse a law whose numeric fields are not finite or outside their declared range.

    Raises :class:`~morphowound.errors.ParameterError` naming the law, the field, its
    value and the valid range.
    """
    from .errors import ParameterError

    if not dataclasses.is_dataclass(law):
        return
    for f in dataclasses.fields(law):
        v = getattr(law, f.name)
        if type(v).__module__.startswith("sympy"):
            return  # a traced copy
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
            continue
        m = f.metadata
        lo, hi = m.get("low", -math.inf), m.get("high", math.inf)
        lo_open = m.get("low_open", False)
        ok = math.isfinite(v) and (lo < v if lo_open else lo <= v) and v <= hi
        if not ok:
            lb = "(" if lo_open else "["
            raise ParameterError(
                f"{type(law).__name__}.{f.name} = {v!r} {m.get('unit', '')} is outside its "
                f"valid range {lb}{lo:g}, {hi:g}]".replace("  ", " "))


def cache_folder() -> Path:
    """The folder of generated kernels: ``$MORPHOWOUND_CACHE_DIR``, else the user cache."""
    env = os.environ.get(CACHE_ENV)
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "morphowound" / "kernels"


def law_fields(law: Any) -> tuple[str, ...]:
    """The numeric fields of a law object: its parameters, slots of the kernel's constants.

    For a dataclass, its fields holding real numbers (not booleans); other objects have
    none (their attributes are compiled in as constants).
    """
    if law is None or not dataclasses.is_dataclass(law):
        return ()
    return tuple(f.name for f in dataclasses.fields(law)
                 if isinstance(getattr(law, f.name), (int, float, np.integer, np.floating))
                 and not isinstance(getattr(law, f.name), (bool, np.bool_)))


def law_values(material: Any, growth: Any) -> np.ndarray:
    """The values of the laws' fields in kernel-slot order (material first) [their units]."""
    vals = [float(getattr(material, f)) for f in law_fields(material)]
    vals += [float(getattr(growth, f)) for f in law_fields(growth)]
    return np.array(vals, dtype=float)


@dataclass(frozen=True)
class KernelLaws:
    """A pair of laws made into hooks of the kernel: the generated module and its metadata.

    ``key`` names the generated module; ``fields`` lists ``(owner, name)`` of each law slot
    in order (owner ``"material"`` or ``"growth"``); ``affine`` says whether the growth rates
    are affine in the stress (then one linear solve per evaluation couples growth and drag
    exactly; otherwise Newton iterations do). ``source`` is the generated module's source
    (None when it was found in the cache folder, already written).
    """

    key: str
    fields: tuple[tuple[str, str], ...]
    affine: bool
    source: str | None = None

    @property
    def path(self) -> Path:
        """The generated module's file."""
        return cache_folder() / f"hooks_{self.key}.py"

    def module(self) -> ModuleType:
        """The compiled hooks (compiled on first import; numba caches them on disk)."""
        with _LOCK:
            mod = _MODULES.get(self.key)
            if mod is None:
                mod = _load(self)
                _MODULES[self.key] = mod
            return mod

    def addresses(self) -> tuple[int, int, int, int]:
        """The compiled hooks' addresses: stress differences, growth linearisation, growth
        log-rates and the strain energy's domain margin, 0 for a law without a bound
        (:mod:`morphowound.lawcalls`; valid while this process runs)."""
        mod = self.module()
        return (int(mod.stress_differences.address), int(mod.growth_linearisation.address),
                int(mod.growth_log_rates.address),
                int(mod.law_domain.address) if mod.BOUNDED else 0)

    def compiled_now(self) -> bool:
        """Whether importing the hooks compiled them (False: loaded from numba's cache)."""
        mod = self.module()
        return any(getattr(mod, h).cache_hits == 0 for h in (
            "stress_differences", "growth_linearisation", "growth_log_rates", "law_domain"))

    def numpy_hooks(self) -> dict[str, Any]:
        """The same three hooks as NumPy functions (the interpreted backend), by name."""
        return dict(self.module().LAW_HOOKS_NUMPY)


@lru_cache(maxsize=256)
def _class_source(cls: type) -> str:
    """Source of a law class and its bases (what its traced expressions come from).

    Under the trace lock: ``inspect.getsource`` parses the file, and CPython 3.11's parser
    is not safe in concurrent threads (SystemError "AST constructor recursion depth
    mismatch", seen with four threads asking for one new law at once)."""
    parts = []
    with _TRACE_LOCK:
        for c in cls.__mro__:
            if c.__module__ in ("builtins", "abc"):
                continue
            try:
                parts.append(inspect.getsource(c))
            except (OSError, TypeError):  # no source (a REPL): unique to this process
                parts.append(f"{c.__module__}.{c.__qualname__}:{id(c)}:{os.getpid()}")
    return "\n".join(parts)


def _structure(law: Any) -> str:
    """What, besides the class, the traced expressions depend on: the non-slot state."""
    slots = set(law_fields(law))
    if dataclasses.is_dataclass(law):
        rest = {f.name: getattr(law, f.name) for f in dataclasses.fields(law)
                if f.name not in slots}
    else:
        rest = dict(vars(law)) if hasattr(law, "__dict__") else {"repr": repr(law)}
    return repr(sorted((k, repr(v)) for k, v in rest.items()))


def kernel_laws(material: Any, growth: Any) -> KernelLaws:
    """The kernel of a strain energy and a growth law.

    Traced once per law structure (class and non-numeric state); the generated kernel and
    its metadata are kept in :func:`cache_folder`, so a later process neither traces
    (no SymPy import) nor compiles.

    Raises
    ------
    LawTraceError
        If a law's methods do not give expressions (the message says which and why).
    """
    mtype: Any = type(material)
    gtype: Any = type(growth)
    local = (mtype, _structure(material), gtype, _structure(growth))
    with _LOCK:
        found = _BY_KEY.get(local)
    if found is not None:
        return found
    ident = hashlib.sha256("\0".join(
        (HOOK_ABI, _class_source(mtype), str(local[1]), _class_source(gtype),
         str(local[3]))).encode()).hexdigest()[:24]
    index = cache_folder() / f"laws_{ident}.json"
    with _TRACE_LOCK:
        laws = _from_index(index)
        if laws is None:
            source, fields, affine = _generate(material, growth)
            key = hashlib.sha256((HOOK_ABI + source).encode()).hexdigest()[:20]
            laws = KernelLaws(key, fields, affine, source)
            write_once(laws.path, source)
            write_once(index, json.dumps({"key": key, "fields": [list(f) for f in fields],
                                      "affine": affine}))
    with _LOCK:
        _BY_KEY[local] = laws
    return laws


def _from_index(index: Path) -> KernelLaws | None:
    try:
        meta = json.loads(index.read_text(encoding="utf-8"))
        laws = KernelLaws(str(meta["key"]), tuple((str(o), str(n)) for o, n in meta["fields"]),
                          bool(meta["affine"]))
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return laws if laws.path.exists() else None


def write_once(path: Path, text: str) -> None:
    """Write ``path`` atomically, once: an existing file is kept (numba's cache is keyed
    on the source file's time stamp, so a rewrite would discard the machine code)."""
    if path.exists():
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=path.suffix)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)  # a concurrent writer wrote the same bytes: either wins
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


# ------------------------------------------------------------------------------ tracing
def _sympy() -> Any:
    import sympy

    return sympy


class Tracing:
    """While a law is traced with SymPy symbols (a context manager; it holds the trace
    lock): NumPy's ufuncs on object arrays call a method of the element's name
    (``x.exp()``), so SymPy expressions get those methods for its duration."""

    NAMES = ("exp", "log", "sqrt", "tanh", "sinh", "cosh", "sin", "cos", "tan", "arctan",
             "log1p", "expm1")

    def __enter__(self) -> None:
        _TRACE_LOCK.acquire()
        sp = _sympy()
        fns = {"arctan": sp.atan, "log1p": lambda x: sp.log(1 + x),
               "expm1": lambda x: sp.exp(x) - 1}
        self.added = []
        for name in self.NAMES:
            if not hasattr(sp.Expr, name):
                fn = fns.get(name) or getattr(sp, name)
                setattr(sp.Expr, name, lambda self, _f=fn: _f(self))
                self.added.append(name)

    def __exit__(self, *exc: Any) -> None:
        sp = _sympy()
        for name in self.added:
            delattr(sp.Expr, name)
        _TRACE_LOCK.release()


def _shadow(law: Any, prefix: str) -> tuple[Any, list[Any]]:
    """A copy of ``law`` whose numeric fields are SymPy symbols (no validation runs).

    The symbols are named by position (``prefix0``, ``prefix1``, ...), not by field, so
    that laws of the same formula share one generated kernel whatever their fields' names.
    """
    sp = _sympy()
    shadow = copy.copy(law)
    symbols = []
    for j, name in enumerate(law_fields(law)):
        s = sp.Symbol(f"{prefix}{j}", real=True)
        object.__setattr__(shadow, name, s)
        symbols.append(s)
    return shadow, symbols


def _scalar(x: Any, what: str) -> Any:
    sp = _sympy()
    arr = np.asarray(x, dtype=object)
    if arr.size != 1:
        raise LawTraceError(f"{what} gave {arr.size} values for one point")
    v = arr.reshape(-1)[0]
    try:
        return sp.sympify(v)
    except (sp.SympifyError, TypeError) as exc:
        raise LawTraceError(f"{what} gave {v!r}, not an expression") from exc


def _trace_material(material: Any) -> tuple[list[Any], list[Any]]:
    """(T_tt - T_rr, T_zz - T_rr, domain) as expressions of ar, at, az and the field
    symbols; ``domain`` > 0 inside the law's domain (1 when the law has none)."""
    sp = _sympy()
    ar, at, az = (sp.Symbol(n, positive=True) for n in ("_ar", "_at", "_az"))
    shadow, symbols = _shadow(material, "_pm_")
    vec = [np.array([s], dtype=object) for s in (ar, at, az)]
    try:
        with Tracing():
            d_t, d_z = shadow.stress_differences(*vec)
            dom = shadow.domain(*vec) if hasattr(shadow, "domain") else None
    except LawTraceError:
        raise
    except Exception as exc:
        raise LawTraceError(f"{type(material).__name__}.stress_differences: "
                            f"{type(exc).__name__}: {exc}") from exc
    domain = sp.Integer(1) if dom is None else _scalar(dom, "domain")
    return [_scalar(d_t, "stress_differences"), _scalar(d_z, "stress_differences"),
            domain], symbols


def _trace_growth(growth: Any) -> tuple[list[Any], list[Any]]:
    """The three log rates as expressions of T_rr, D_t, D_z, gamma and the field symbols."""
    sp = _sympy()
    trr, dt, dz = (sp.Symbol(n, real=True) for n in ("_trr", "_dt", "_dz"))
    gr, gt, gz = (sp.Symbol(n, positive=True) for n in ("_gr", "_gt", "_gz"))
    shadow, symbols = _shadow(growth, "_pg_")
    one = [np.array([s], dtype=object) for s in (trr, trr + dt, trr + dz)]
    gamma = np.array([[gr], [gt], [gz]], dtype=object)
    try:
        with Tracing():
            rates = np.asarray(shadow.log_rates(*one, gamma), dtype=object)
    except Exception as exc:
        raise LawTraceError(f"{type(growth).__name__}.log_rates: "
                            f"{type(exc).__name__}: {exc}") from exc
    if rates.shape != (3, 1):
        raise LawTraceError(f"{type(growth).__name__}.log_rates returned shape {rates.shape} "
                            "for gamma of shape (3, 1); it must be the shape of gamma")
    return [_scalar(rates[i, 0], "log_rates") for i in range(3)], symbols


# ------------------------------------------------------------------------------ code
def _printers() -> tuple[Any, Any]:
    from sympy.printing.numpy import NumPyPrinter
    from sympy.printing.pycode import PythonCodePrinter

    return (PythonCodePrinter({"fully_qualified_modules": True, "standard": "python3"}),
            NumPyPrinter({"fully_qualified_modules": True}))


def _body(exprs: list[Any], targets: list[str], printer: Any, indent: str) -> list[str]:
    """Assignments of ``targets`` (common subexpressions first)."""
    sp = _sympy()
    temps, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("_c"))
    lines = [f"{indent}{s} = {printer.doprint(rhs)}" for s, rhs in temps]
    lines += [f"{indent}{t} = {printer.doprint(e)}" for t, e in zip(targets, reduced, strict=True)]
    return lines


def _loads(symbols: list[Any], offset: int, indent: str) -> list[str]:
    return [f"{indent}{s} = p[{offset + j}]" for j, s in enumerate(symbols)]


def _generate(material: Any, growth: Any) -> tuple[str, tuple[tuple[str, str], ...], bool]:
    """The law hooks' source (compiled and NumPy forms), the slots and affinity."""
    sp = _sympy()
    (d_t, d_z, dom), msyms = _trace_material(material)
    bounded = dom != 1
    rates, gsyms = _trace_growth(growth)
    trr = sp.Symbol("_trr", real=True)
    total = rates[0] + rates[1] + rates[2]
    kappa = sp.diff(total, trr)
    # affine: kappa free of T_rr, and s0 then too once expanded (no simplify: it can take
    # minutes on transcendental laws; a zero it misses only costs Newton iterations)
    affine = sp.diff(kappa, trr) == 0
    s0 = sp.expand(total - kappa * trr) if affine else total - kappa * trr
    state_m = {"_ar", "_at", "_az"}
    used_gamma = sorted(s.name for s in sp.Add(*rates, kappa, s0).free_symbols
                        if s.name in ("_gr", "_gt", "_gz"))
    allowed_m = state_m | {s.name for s in msyms}
    allowed_g = {"_trr", "_dt", "_dz", "_gr", "_gt", "_gz"} | {s.name for s in gsyms}
    for what, exprs, allowed in (("stress_differences", [d_t, d_z], allowed_m),
                                 ("log_rates", rates, allowed_g)):
        extra = {s.name for e in exprs for s in e.free_symbols} - allowed
        if extra:
            raise LawTraceError(f"{what} depends on unknown symbols {sorted(extra)}")
    py, npy = _printers()
    ng = len(msyms)
    gamma_rows = {"_gr": "i", "_gt": "nn + i", "_gz": "2 * nn + i"}
    gamma_slices = {"_gr": ":nn", "_gt": "nn:2 * nn", "_gz": "2 * nn:3 * nn"}
    nl = len(msyms) + len(gsyms)
    out = ['"""The law hooks of one strain energy and one growth law: generated by',
           'morphowound.lawgen from the law objects (do not edit). The compiled hooks are C',
           'callbacks of void(int64 n, double *...) (morphowound.lawcalls); p holds the laws\'',
           'constants (the kernel\'s P[P_LAW:])."""', "",
           "import math", "", "import numpy", "from numba import carray, cfunc, types", "",
           f"GROWTH_AFFINE = {bool(affine)}", f"BOUNDED = {bool(bounded)}", f"N_LAW = {nl}",
           "_V = types.CPointer(types.float64)",
           "SIG5 = types.void(types.int64, _V, _V, _V, _V, _V)",
           "SIG6 = types.void(types.int64, _V, _V, _V, _V, _V, _V)",
           "SIG7 = types.void(types.int64, _V, _V, _V, _V, _V, _V, _V)", "", "",
           '@cfunc(SIG6, cache=True, nopython=True, error_model="numpy")',
           "def stress_differences(n, ar_, at_, az_, p_, dt_, dz_):  "
           "# type: ignore[no-untyped-def]",
           '    """(T_tt - T_rr, T_zz - T_rr) [MPa] (Eq 9), generated."""',
           "    ar, at, az = carray(ar_, n), carray(at_, n), carray(az_, n)",
           "    d_t, d_z = carray(dt_, n), carray(dz_, n)",
           f"    p = carray(p_, {nl})",
           *_loads(msyms, 0, "    "),
           "    for i in range(n):",
           "        _ar = ar[i]", "        _at = at[i]", "        _az = az[i]",
           *_body([d_t, d_z, dom], ["d_t[i]", "d_z[i]", "_dom"], py, "        "),
           *(["        if not _dom > 0.0:  # outside the law's domain: no stress",
              "            d_t[i] = math.nan", "            d_z[i] = math.nan"]
             if bounded else []), "", "",
           '@cfunc(SIG5, cache=True, nopython=True, error_model="numpy")',
           "def law_domain(n, ar_, at_, az_, p_, out_):  # type: ignore[no-untyped-def]",
           '    """The strain energy\'s domain margin (> 0 inside; 1 without bound), generated."""',
           "    ar, at, az = carray(ar_, n), carray(at_, n), carray(az_, n)",
           f"    out, p = carray(out_, n), carray(p_, {nl})",
           *_loads(msyms, 0, "    "),
           "    for i in range(n):",
           "        _ar = ar[i]", "        _at = at[i]", "        _az = az[i]",
           *_body([dom], ["out[i]"], py, "        "), "", "",
           '@cfunc(SIG7, cache=True, nopython=True, error_model="numpy")',
           "def growth_linearisation(nn, trr_, dt_, dz_, y_, p_, kap_, s0_):  "
           "# type: ignore[no-untyped-def]",
           '    """(kappa, s0): d(ln det G)/dt = kappa T_rr + s0 about t_rr, generated."""',
           "    t_rr, d_t, d_z = carray(trr_, nn), carray(dt_, nn), carray(dz_, nn)",
           "    kappa, s0 = carray(kap_, nn), carray(s0_, nn)",
           f"    y, p = carray(y_, 3 * nn), carray(p_, {nl})",
           *_loads(gsyms, ng, "    "),
           "    for i in range(nn):",
           "        _trr = t_rr[i]", "        _dt = d_t[i]", "        _dz = d_z[i]",
           *[f"        {g} = math.exp(y[{gamma_rows[g]}])" for g in used_gamma],
           *_body([kappa, s0], ["kappa[i]", "s0[i]"], py, "        "), "", "",
           '@cfunc(SIG6, cache=True, nopython=True, error_model="numpy")',
           "def growth_log_rates(nn, trr_, dt_, dz_, y_, p_, rate_):  "
           "# type: ignore[no-untyped-def]",
           '    """d(ln gamma_i)/dt [1/day] into rate[:3N] (r, theta, z blocks), generated."""',
           "    t_rr, d_t, d_z = carray(trr_, nn), carray(dt_, nn), carray(dz_, nn)",
           f"    y, p, rate = carray(y_, 3 * nn), carray(p_, {nl}), carray(rate_, 3 * nn)",
           *_loads(gsyms, ng, "    "),
           "    for i in range(nn):",
           "        _trr = t_rr[i]", "        _dt = d_t[i]", "        _dz = d_z[i]",
           *[f"        {g} = math.exp(y[{gamma_rows[g]}])" for g in used_gamma],
           *_body(rates, ["rate[i]", "rate[nn + i]", "rate[2 * nn + i]"], py, "        "),
           "", "",
           "def _np_stress_differences(ar, at, az, p, d_t, d_z):  # type: ignore[no-untyped-def]",
           *_loads(msyms, 0, "    "),
           "    _ar, _at, _az = ar, at, az",
           *_body([d_t, d_z, dom], ["d_t[:]", "d_z[:]", "_dom"], npy, "    "),
           *(["    outside = ~(numpy.broadcast_to(_dom, d_t.shape) > 0.0)",
              "    d_t[outside] = numpy.nan", "    d_z[outside] = numpy.nan"]
             if bounded else []), "", "",
           "def _np_law_domain(ar, at, az, p, out):  # type: ignore[no-untyped-def]",
           *_loads(msyms, 0, "    "),
           "    _ar, _at, _az = ar, at, az",
           *_body([dom], ["out[:]"], npy, "    "), "", "",
           "def _np_growth_linearisation(t_rr, d_t, d_z, y, p, kappa, s0):  "
           "# type: ignore[no-untyped-def]",
           "    nn = t_rr.size",
           *_loads(gsyms, ng, "    "),
           "    _trr, _dt, _dz = t_rr, d_t, d_z",
           *[f"    {g} = numpy.exp(y[{gamma_slices[g]}])" for g in used_gamma],
           *_body([kappa, s0], ["kappa[:]", "s0[:]"], npy, "    "), "", "",
           "def _np_growth_log_rates(t_rr, d_t, d_z, y, p, rate):  # type: ignore[no-untyped-def]",
           "    nn = t_rr.size",
           *_loads(gsyms, ng, "    "),
           "    _trr, _dt, _dz = t_rr, d_t, d_z",
           *[f"    {g} = numpy.exp(y[{gamma_slices[g]}])" for g in used_gamma],
           *_body(rates, ["rate[:nn]", "rate[nn:2 * nn]", "rate[2 * nn:3 * nn]"], npy, "    "),
           "", "",
           "LAW_HOOKS_NUMPY = {'stress_differences': _np_stress_differences,",
           "                   'growth_linearisation': _np_growth_linearisation,",
           "                   'growth_log_rates': _np_growth_log_rates,",
           "                   'law_domain': _np_law_domain}"]
    fields = tuple(("material", n) for n in law_fields(material)) + tuple(
        ("growth", n) for n in law_fields(growth))
    return "\n".join(out) + "\n", fields, bool(affine)


@lru_cache(maxsize=64)
def invariant_derivatives(cls: type) -> tuple[Any, tuple[str, ...]]:
    """(dW/dI1, dW/dI2) of an energy class's ``W(I1, I2)``, as a NumPy function.

    Returns ``(fn, fields)``: ``fn(I1, I2, *values)`` with the values of ``fields`` in
    order. Derived symbolically once; the generated source is kept in
    :func:`cache_folder`, so later processes import it without SymPy.
    """
    proto: Any = object.__new__(cls)
    for f in getattr(cls, "__dataclass_fields__", {}):
        object.__setattr__(proto, f, 1.0)
    fields = law_fields(proto)
    ident = hashlib.sha256((_class_source(cls) + repr(fields)).encode()).hexdigest()[:24]
    path = cache_folder() / f"invariants_{ident}.py"
    if not path.exists():
        sp = _sympy()
        i1, i2 = sp.Symbol("_I1", positive=True), sp.Symbol("_I2", positive=True)
        shadow, symbols = _shadow(proto, "_pm_")
        with Tracing():
            w = sp.sympify(shadow.W(i1, i2))
        _, npy = _printers()
        args = ", ".join(["_I1", "_I2", *(str(x) for x in symbols)])
        lines = ["import numpy", "", "", f"def derivatives({args}):  # generated: dW/dI1, dW/dI2",
                 *_body([sp.diff(w, i1), sp.diff(w, i2)], ["w1", "w2"], npy, "    "),
                 "    one = numpy.ones(numpy.shape(_I1))", "    return w1 * one, w2 * one", ""]
        write_once(path, "\n".join(lines))
    name = f"morphowound_invariants_{ident}"
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.derivatives, fields


def _load(laws: KernelLaws) -> ModuleType:
    """Import the generated hooks from the cache folder (their cfuncs compile, or load from
    numba's cache, as the module runs)."""
    name = f"morphowound_hooks_{laws.key}"
    spec = importlib.util.spec_from_file_location(name, laws.path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod
