"""Shared fixtures, the hypothesis profiles, and the default run's two workers."""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

import sandbox

#: Worker processes of the whole default run (``python -m pytest`` with no
#: paths): CI has 2 cores, and one process left one idle (274 s against 166 s
#: with two, measured idle).  ``-n 0`` runs in one process; a run given
#: paths (one file, one test) stays in one process unless ``-n`` is given.
DEFAULT_WORKERS = 2


@pytest.hookimpl(tryfirst=True)
def pytest_cmdline_main(config: pytest.Config) -> None:
    """Before pytest-xdist reads ``-n``: give the whole default run its workers.

    Tests that share a session fixture are kept on one worker with
    ``@pytest.mark.xdist_group`` (``--dist loadgroup``).
    """
    if not config.pluginmanager.hasplugin("xdist") or hasattr(config, "workerinput"):
        return
    whole_run = config.args_source == pytest.Config.ArgsSource.TESTPATHS
    if whole_run and config.option.numprocesses is None:
        config.option.numprocesses = DEFAULT_WORKERS
        if config.option.dist == "no":
            config.option.dist = "loadgroup"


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
