"""The old import path of :mod:`morphowound.inference.experiment_design`, kept for existing code.

The module moved to :mod:`morphowound.inference` (inference apart from the paper's
studies).
"""

from __future__ import annotations

from ..inference.experiment_design import *  # noqa: F403 (the names of its __all__, listed there once)
from ..inference.experiment_design import __all__  # noqa: F401
