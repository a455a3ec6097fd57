"""Functions for writing a law once: NumPy on numbers, SymPy on symbols.

A law's formula (a strain energy W(I1, I2), a growth rate) is written with arithmetic and
these functions. Called with arrays they compute with NumPy; called with the SymPy symbols
of :mod:`morphowound.lawgen` they build the expression from which the solver's derivatives
and compiled kernels are generated. NumPy's own ``np.exp`` etc. work as well while a law is
traced; these also accept plain SymPy expressions outside arrays.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["exp", "log", "sqrt", "tanh"]


def _symbolic(x: Any) -> bool:
    mod = type(x).__module__
    return mod.startswith("sympy") or (isinstance(x, np.ndarray) and x.dtype == object)


def _apply(name: str, x: Any) -> Any:
    if not _symbolic(x):
        return getattr(np, name)(x)
    import sympy

    fn = getattr(sympy, name)
    if isinstance(x, np.ndarray):
        return np.vectorize(fn, otypes=[object])(x)
    return fn(x)


def exp(x: Any) -> Any:
    """e**x, elementwise."""
    return _apply("exp", x)


def log(x: Any) -> Any:
    """The natural logarithm, elementwise."""
    return _apply("log", x)


def sqrt(x: Any) -> Any:
    """The square root, elementwise."""
    return _apply("sqrt", x)


def tanh(x: Any) -> Any:
    """The hyperbolic tangent, elementwise."""
    return _apply("tanh", x)
