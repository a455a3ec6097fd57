"""The old import path of :mod:`morphowound.inference.sensitivity`, kept for existing code.

The module moved to :mod:`morphowound.inference` (inference apart from the paper's
studies).
"""

from __future__ import annotations

from ..inference.sensitivity import *  # noqa: F403 (the names of its __all__, listed there once)
from ..inference.sensitivity import __all__  # noqa: F401
