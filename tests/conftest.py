"""Shared test configuration.

Kept light on purpose: a headless matplotlib backend and a seeded random
generator. Heavy fixtures belong next to the tests that use them.
"""

from __future__ import annotations

import os

# Must run before anything imports matplotlib (figure tests run headless in CI).
os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np
import pytest

SEED = 20160419  # fixed, so that a failure can be reproduced exactly


@pytest.fixture
def rng() -> np.random.Generator:
    """A freshly seeded generator per test (SPEC 7 style; no global seeding)."""
    return np.random.default_rng(SEED)
