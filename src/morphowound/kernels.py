r"""The numerical kernel: the generic Radau IIA (:mod:`morphowound.radau`) bound to the
annulus model (:mod:`morphowound.annulus`), with the compiled batch
(:mod:`morphowound.batchkernel`), compiled once per machine for every law.

The binding is by source. The kernel is one module, the integrator's source followed by
the model's and the batch's, written once to the cache folder
(:func:`morphowound.lawgen.cache_folder`) under a name hashed from the sources and from
:mod:`morphowound.lawcalls`, and imported; numba caches its machine code beside it. One
file means numba's cache cannot mix the machine code of an edited model with that of an
unedited integrator, and the hash means an edit of any makes a new kernel. The laws are
not part of it: their compiled hooks (:mod:`morphowound.lawgen`) are called by address,
from the model's ``hooks`` vector (:func:`hook_vector`).

Two backends (:func:`namespace`):

* **compiled** (default): the kernel's functions as compiled;
* **interpreted**: the very same code objects (``.py_func``) bound to a namespace in which
  the array helpers are NumPy expressions of what their compiled loops compute
  (``radau.INTERPRETED``, ``annulus.INTERPRETED``) and the law hooks are the laws' NumPy
  forms (or, for a law that cannot be traced, its own methods). The algorithm (right-hand
  side, boundary conditions, the Radau step and its control, events) is one source: steps,
  events and statistics are identical on both backends; only the speed differs.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.util
import os
import sys
import threading
import types
from collections.abc import Callable, Iterator
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from . import annulus, batchkernel, lawcalls, radau
from .lawgen import KernelLaws, cache_folder, write_once

__all__ = ["PRELOAD_BLAS_ENV", "gathering", "hook_vector", "module", "namespace", "source"]

_LOCK = threading.Lock()
_MODULE: list[ModuleType] = []
_GATHER = threading.local()  # .call: the batch's stand-in for radau in this thread (gathering)


#: Set to 1 to keep numba's own loading of cached machine code (module start-up, below).
FULL_REFRESH_ENV = "MORPHOWOUND_NUMBA_FULL_REFRESH"


def _lean_cache_loads() -> None:
    """Load machine code from numba's disk cache without first setting up numba's CPU
    target for compiling (issue 19, start-up).

    numba's ``Cache.load_overload`` calls ``target_context.refresh()`` before every load:
    on the first, that imports and installs every lowering registry numba has (NumPy,
    random generators, typed containers, jitclass, ...; its BLAS check imports
    scipy.linalg), 0.2-0.3 s of a process that only loads (``bench_startup.py``,
    "numba targets"). Loading needs none of it, only numba's runtime (NRT), which is set
    up here instead; a compile still sets the registries up itself (numba's ``Compiler``
    refreshes both contexts), so a cache miss or a new law compiles as before. The
    machine code loaded is the same bytes either way (a(25) bit for bit the same). Only
    morphowound's own functions (the kernel, the law hooks, the package's) load this way;
    any other numba code in the process loads as numba does.
    ``$MORPHOWOUND_NUMBA_FULL_REFRESH=1`` keeps numba's own behaviour.
    """
    if os.environ.get(FULL_REFRESH_ENV, "") not in ("", "0"):
        return
    try:
        from numba.core import caching
        from numba.core.runtime import rtsys
    except ImportError:  # another numba layout: keep its own loading
        return
    cache = getattr(caching, "Cache", None)
    if cache is None or getattr(cache.load_overload, "_morphowound_lean", False):
        return
    if not hasattr(cache, "_load_overload") or not hasattr(
            cache, "_guard_against_spurious_io_errors"):
        return

    numba_load = cache.load_overload

    def load_overload(self: Any, sig: Any, target_context: Any) -> Any:
        owner = getattr(getattr(self, "_py_func", None), "__module__", "") or ""
        if not owner.startswith("morphowound"):  # others' functions: numba's own loading
            return numba_load(self, sig, target_context)
        rtsys.initialize(target_context)  # what running the loaded code needs
        with self._guard_against_spurious_io_errors():
            return self._load_overload(sig, target_context)
        return None  # (the guard swallowed an I/O error: a cache miss)

    load_overload._morphowound_lean = True  # type: ignore[attr-defined]
    cache.load_overload = load_overload


#: Set to 1 to load SciPy's BLAS module for numba without ``scipy.linalg`` (start-up; the
#: command line sets it for its own process: :func:`morphowound.cli.app.run`).
PRELOAD_BLAS_ENV = "MORPHOWOUND_PRELOAD_BLAS"
#: The module numba's compiled np.dot takes its BLAS functions from (by address, on each
#: function's first call) and its parent package, whose import is the slow part.
_BLAS, _BLAS_PARENT = "scipy.linalg.cython_blas", "scipy.linalg"


def _preload_blas() -> None:
    """With ``$MORPHOWOUND_PRELOAD_BLAS=1``: put SciPy's ``cython_blas`` into ``sys.modules``
    without importing ``scipy.linalg`` (issue 19, start-up).

    The kernel's matrix products (``np.dot`` in :func:`morphowound.annulus.coupling_matrix`
    and in the Radau step) are BLAS calls: numba's runtime imports
    ``scipy.linalg.cython_blas`` on the first call of each BLAS function to read its
    address. That import runs ``scipy.linalg``'s ``__init__`` first, 0.15-0.27 s of a
    process that needs a few addresses; the extension module alone loads in 0.02 s
    (measured). Loaded from its file under its own name, it is what numba's import finds;
    the addresses it reads are the same functions of the same library either way.

    The catch, and why only the command line does it (in its own process, where no user
    code runs): a ``scipy.linalg`` imported later does not get the attribute
    ``cython_blas`` (``import scipy.linalg.cython_blas`` and ``from scipy.linalg import
    cython_blas`` still work). Not done when ``scipy.linalg`` is already imported.
    """
    if (os.environ.get(PRELOAD_BLAS_ENV, "") in ("", "0") or _BLAS in sys.modules
            or _BLAS_PARENT in sys.modules):
        return
    try:
        import scipy

        folder = Path(str(scipy.__file__)).parent / "linalg"
        files = [f for f in sorted(folder.glob("cython_blas.*")) if f.suffix in (".so", ".pyd")]
        spec = importlib.util.spec_from_file_location(_BLAS, files[0]) if files else None
        if spec is None or spec.loader is None:
            return
        mod = importlib.util.module_from_spec(spec)
        sys.modules[_BLAS] = mod
        spec.loader.exec_module(mod)
    except Exception:  # any other layout of SciPy: numba imports it as it does
        sys.modules.pop(_BLAS, None)


def _strip_future(text: str) -> str:
    return text.replace("from __future__ import annotations\n", "", 1)


def source() -> str:
    """The kernel's source: the integrator's, then the model's (whose definitions of the
    integrator's contract replace its placeholders), then the batch's (whose calls of
    ``radau`` are the integrator's above)."""
    parts = [Path(str(m.__file__)).read_text(encoding="utf-8")
             for m in (radau, annulus, batchkernel)]
    return ("# generated by morphowound.kernels: morphowound/radau.py, then "
            "morphowound/annulus.py, then morphowound/batchkernel.py (do not edit)\n"
            "from __future__ import annotations\n\n"
            + "\n\n".join(_strip_future(p) for p in parts))


@contextlib.contextmanager
def gathering(call: Callable[..., Any]) -> Iterator[None]:
    """Within the block, the compiled runs of this thread call ``call`` (with radau's
    arguments, for radau's return) instead of the integrator: the batch layer's stand-in,
    which makes the calls of many runs in one compiled call."""
    previous = getattr(_GATHER, "call", None)
    _GATHER.call = call
    try:
        yield
    finally:
        _GATHER.call = previous


def module() -> ModuleType:
    """The compiled kernel (written on first use; numba compiles it once per machine)."""
    with _LOCK:
        if _MODULE:
            return _MODULE[0]
        text = source()
        calls = Path(str(lawcalls.__file__)).read_text(encoding="utf-8")
        key = hashlib.sha256((text + calls).encode()).hexdigest()[:20]
        path = cache_folder() / f"kernel_{key}.py"
        write_once(path, text)
        name = f"morphowound_kernel_{key}"
        spec = importlib.util.spec_from_file_location(name, path)
        assert spec is not None and spec.loader is not None
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
        _preload_blas()
        assert mod.ST_STEADY == mod.ST_MONITOR  # the steady state is the integrator's monitor
        _MODULE.append(mod)
        return mod


def hook_vector(laws: KernelLaws | None = None, affine: bool = True) -> np.ndarray:
    """The model's ``hooks`` (``annulus.H_*``): the laws' compiled hooks by address and
    whether their growth rates are affine in the stress. Without ``laws`` (a law run by
    its own methods, interpreted) the addresses are 0 and never called (and the strain
    energy's domain is then watched through its NaN stresses only)."""
    hooks = np.zeros(annulus.N_HOOKS, dtype=np.int64)
    if laws is not None:
        hooks[[annulus.H_STRESS, annulus.H_LINEARISATION, annulus.H_RATES,
               annulus.H_DOMAIN]] = laws.addresses()
        affine = laws.affine
    hooks[annulus.H_AFFINE] = int(bool(affine))
    return hooks


def namespace(interpreted: bool = False, laws: KernelLaws | None = None, material: Any = None,
              growth: Any = None) -> dict[str, Any]:
    """The kernel's functions and constants by name: compiled (default) or interpreted.

    Interpreted, the law hooks are the NumPy forms of ``laws``; with ``material`` (a
    :class:`~morphowound.materials.StrainEnergy`) and ``growth`` (a
    :class:`~morphowound.growth.GrowthLaw`) instead, those objects' own methods (for laws
    that cannot be traced into expressions).
    """
    K = module()
    g = vars(K)
    if not interpreted:
        call = getattr(_GATHER, "call", None)
        if call is None:
            return g
        gathered = dict(g)
        gathered["radau"] = call
        return gathered
    from numba.core.registry import CPUDispatcher

    ns: dict[str, Any] = dict(g)
    for name, obj in g.items():
        if isinstance(obj, CPUDispatcher):
            fn = obj.py_func
            ns[name] = types.FunctionType(fn.__code__, ns, name, fn.__defaults__, fn.__closure__)
    ns.update(radau.INTERPRETED)
    ns.update(annulus.INTERPRETED)
    ns.update(_numpy_hooks(laws) if laws is not None else _object_hooks(material, growth))
    return ns


def _numpy_hooks(laws: KernelLaws) -> dict[str, Any]:
    """The model's three hook calls bound to the laws' NumPy forms (constants p[P_LAW:])."""
    np_hooks = laws.numpy_hooks()
    law = annulus.P_LAW
    sd, gl, gr, ld = (np_hooks[k] for k in ("stress_differences", "growth_linearisation",
                                            "growth_log_rates", "law_domain"))

    def stress_differences(ar: Any, at: Any, az: Any, p: Any, d_t: Any, d_z: Any,
                           hooks: Any) -> None:
        sd(ar, at, az, p[law:], d_t, d_z)

    def growth_linearisation(t_rr: Any, d_t: Any, d_z: Any, y: Any, p: Any, kappa: Any,
                             s0: Any, hooks: Any) -> None:
        gl(t_rr, d_t, d_z, y, p[law:], kappa, s0)

    def growth_log_rates(t_rr: Any, d_t: Any, d_z: Any, y: Any, p: Any, rate: Any,
                         hooks: Any) -> None:
        gr(t_rr, d_t, d_z, y, p[law:], rate)

    def law_domain(ar: Any, at: Any, az: Any, p: Any, out: Any, hooks: Any) -> None:
        ld(ar, at, az, p[law:], out)

    return {"stress_differences": stress_differences,
            "growth_linearisation": growth_linearisation, "growth_log_rates": growth_log_rates,
            "law_domain": law_domain}


def _object_hooks(material: Any, growth: Any) -> dict[str, Any]:
    """The model's three hook calls bound to the laws' own methods."""
    def gamma(y: Any, nn: int) -> Any:
        return np.exp(y[:3 * nn]).reshape(3, nn)

    def stress_differences(ar: Any, at: Any, az: Any, p: Any, d_t: Any, d_z: Any,
                           hooks: Any) -> None:
        d_t[:], d_z[:] = material.stress_differences(ar, at, az)

    def growth_linearisation(t_rr: Any, d_t: Any, d_z: Any, y: Any, p: Any, kappa: Any,
                             s0: Any, hooks: Any) -> None:
        kappa[:], s0[:] = growth.volumetric_linearisation(t_rr, d_t, d_z, gamma(y, t_rr.size))

    def growth_log_rates(t_rr: Any, d_t: Any, d_z: Any, y: Any, p: Any, rate: Any,
                         hooks: Any) -> None:
        nn = t_rr.size
        rate[:3 * nn] = np.asarray(growth.log_rates(
            t_rr, t_rr + d_t, t_rr + d_z, gamma(y, nn))).ravel()

    def law_domain(ar: Any, at: Any, az: Any, p: Any, out: Any, hooks: Any) -> None:
        margin = material.domain(ar, at, az)
        out[:] = 1.0 if margin is None else margin

    return {"stress_differences": stress_differences,
            "growth_linearisation": growth_linearisation, "growth_log_rates": growth_log_rates,
            "law_domain": law_domain}


_lean_cache_loads()
