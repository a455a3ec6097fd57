"""The old import path of :mod:`morphowound.inference.calibration`, kept for existing code.

The module moved to :mod:`morphowound.inference` (inference apart from the paper's
studies).
"""

from __future__ import annotations

from ..inference.calibration import *  # noqa: F403 (the names of its __all__, listed there once)
from ..inference.calibration import __all__  # noqa: F401
