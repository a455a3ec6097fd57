"""Shared test configuration.

Kept light on purpose: a headless matplotlib backend and a seeded random
generator. Heavy fixtures belong next to the tests that use them.
"""

from __future__ import annotations

import os
from pathlib import Path

# Must run before anything imports matplotlib (figure tests run headless in CI).
os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np
import pytest
from hypothesis import settings

SEED = 20160419  # fixed, so that a failure can be reproduced exactly

# Every property test draws the same examples on every run and machine (a test's own
# @settings inherit this): what CI checks is what was checked here, and a failure
# reproduces. New examples come from changing max_examples or the strategy, on purpose.
settings.register_profile("morphowound", derandomize=True, database=None)
settings.load_profile("morphowound")


@pytest.fixture
def rng() -> np.random.Generator:
    """A freshly seeded generator per test (no global seeding)."""
    return np.random.default_rng(SEED)


SUITES = ("unit", "verification", "validation", "cli", "browser", "integration", "fuzz")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Mark every test with its folder's suite (``pytest -m cli`` runs tests/cli)."""
    root = Path(__file__).parent
    for item in items:
        try:
            suite = item.path.relative_to(root).parts[0]
        except ValueError:
            continue
        if suite in SUITES:
            item.add_marker(suite)
