"""The old import path of :mod:`morphowound.inference.identifiability`, kept for existing code.

The module moved to :mod:`morphowound.inference` (inference apart from the paper's
studies; the report writers are in :mod:`morphowound.figures.identifiability`).
"""

from __future__ import annotations

from ..inference.identifiability import *  # noqa: F403 (the names of its __all__, listed there once)
from ..inference.identifiability import __all__  # noqa: F401
