"""Shared fixtures and the hypothesis profiles."""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

import sandbox

# The default run draws the same examples every time (derandomize): a CI run
# must not fail on an example no earlier run met. The slow profile explores
# new ones (HYPOTHESIS_PROFILE=slow); what it finds is pinned with @example.
settings.register_profile(
    "ci",
    max_examples=40,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "slow",
    max_examples=500,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

BUILTINS = sandbox.list_robots()


@pytest.fixture(params=BUILTINS)
def builtin_robot(request: pytest.FixtureRequest) -> sandbox.DHRobot:
    """Every built-in arm, one test each."""
    return sandbox.load_robot(request.param)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261214)
