r"""The compiled batch: many calls of the integrator (:func:`morphowound.radau.radau`) in one
compiled call, over the cores with numba's ``prange`` (:func:`radau_batch`) or on one thread
without the GIL (:func:`radau_each`, one per lane of :mod:`morphowound.batch`).

:mod:`morphowound.kernels` places this source after the integrator's and the model's in
the one generated kernel module (numba's disk cache tracks no dependency across files),
so ``radau`` below is the integrator bound to the annulus model.

A call is the tuple of the six arguments of :func:`~morphowound.radau.radau`, exactly as a
single run passes them (:mod:`morphowound.simulation`): the batch forwards it unchanged, so
a sample integrated in a batch takes the very steps, events and outputs of the same call
made on its own (bit for bit), and what the call writes in place (the step memory,
counters, outputs, fields) is written into the caller's own arrays. The calls of one batch
are a ``numba.typed.List`` built here (:func:`batch_list`, :func:`batch_push`: compiled and
cached, so that a process does not compile the typed list's own methods); every call of a
batch must have the same types (one grid size or another does not matter: the shapes are
not part of a type).

Each call has its own step size, events and status; one that fails (a non-finite state,
a step-size underflow, its budget of steps) ends with its status and never stops the
others. :func:`radau_batch` writes what the integrator returns, (t, y, status, iw), into
rows of ``times``, ``states`` (the first y.size entries of row i), ``status`` and ``iws``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numba import njit, prange
from numba.typed import List

if TYPE_CHECKING:  # in the generated kernel, radau is the integrator defined above this source
    from morphowound.radau import radau

__all__ = ["batch_list", "batch_push", "radau_batch", "radau_each"]


@njit(cache=True, nogil=True)
def batch_list(call):  # type: ignore[no-untyped-def]
    """A typed list of calls holding ``call`` (the type of every call of the batch)."""
    calls = List()
    calls.append(call)
    return calls


@njit(cache=True, nogil=True)
def batch_push(calls, call):  # type: ignore[no-untyped-def]
    """Append ``call`` to the batch ``calls``."""
    calls.append(call)


@njit(cache=True, nogil=True, parallel=True, error_model="numpy")
def radau_batch(calls, times, states, status, iws):  # type: ignore[no-untyped-def]
    """Every call of ``calls`` to :func:`~morphowound.radau.radau`, the calls spread over
    numba's threads (``prange``; ``numba.set_num_threads`` sets how many): call i's (t, y,
    status, iw) into times[i], states[i, :y.size], status[i] and iws[i]."""
    for i in prange(len(calls)):
        c = calls[np.int64(i)]  # (prange counts unsigned; the list takes a signed index)
        t, y, st, iw = radau(c[0], c[1], c[2], c[3], c[4], c[5])
        times[i] = t
        status[i] = st
        iws[i] = iw
        for j in range(y.size):
            states[i, j] = y[j]


@njit(cache=True, nogil=True, error_model="numpy")
def radau_each(calls, times, states, status, iws):  # type: ignore[no-untyped-def]
    """As :func:`radau_batch`, one call after another on the calling thread (which
    holds no GIL meanwhile)."""
    for i in range(len(calls)):
        c = calls[i]
        t, y, st, iw = radau(c[0], c[1], c[2], c[3], c[4], c[5])
        times[i] = t
        status[i] = st
        iws[i] = iw
        for j in range(y.size):
            states[i, j] = y[j]
