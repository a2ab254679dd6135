"""Numeric IK finds what is there on arms a user brings (issue 24).

Hypothesis-generated 6- and 7-joint arms (``general_arm`` of ``tests/strategies.py``:
random geometry, limits of +-3.1 rad or asymmetric sub-ranges), every target
the FK of a joint vector inside the limits, so every one is reachable.
Oracle: our public FK and the limits, through :func:`sandbox.ik.judge` (not
the solver's own verdict).  Required: at least 99.9% solved at 1e-10 m /
1e-10 rad, and no failure on a reachable target blamed on the workspace.
The slow profile runs 20 arms x 200 targets on both the one-target and the
batch path; the default run a small representative.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sandbox import accel
from sandbox.bench._timing import _numba_switched
from sandbox.dh import random_q
from sandbox.ik import judge, numeric, numeric_batch
from tests.reliability._tally import tally
from tests.strategies import general_arm

#: Share of reachable targets that must be solved (issue 24).
SOLVED_SHARE = 0.999


def _solve_all(arms, targets, seed, batch):
    """Judge every answer on every arm; returns (solved, total, failures)."""
    solved, total, failures = 0, 0, []
    for k, robot in enumerate(arms):
        T = robot.fkine(random_q(robot, rng=seed + k, size=targets))
        if batch:
            results = numeric_batch(robot, T)
        else:
            results = [numeric(robot, t) for t in T]
        Q = np.array([r.q for r in results])
        ok = judge(robot, T, Q).ok
        assert np.array_equal(ok, [r.success for r in results]), robot
        for r in results:
            # a reachable target is never blamed on the workspace
            assert not r.reason.startswith("target"), (robot, r.reason)
            assert r.success or "not shown to be outside the workspace" in r.reason
        solved += int(ok.sum())
        total += len(T)
        failures += [(robot.name, r.reason) for r in results if not r.success]
    tally("property", total)
    tally("ik_general_targets", total)
    tally("ik_general_solved", solved)
    return solved, total, failures


@settings(max_examples=2)
@given(
    arms=st.lists(general_arm(), min_size=2, max_size=2),
    seed=st.integers(0, 2**16),
    batch=st.booleans(),
)
def test_general_arms_solved(arms, seed, batch):
    """A small representative: 2 arms x 25 targets per example."""
    solved, total, failures = _solve_all(arms, 25, seed, batch)
    assert solved >= total - 1, failures  # 99.9% of 50 allows no real slack


@pytest.mark.slow
@pytest.mark.parametrize("compiled", [True, False], ids=["numba", "numpy"])
@pytest.mark.parametrize("batch", [False, True], ids=["single", "batch"])
@settings(max_examples=1)
@given(arms=st.lists(general_arm(), min_size=20, max_size=20))
def test_general_arms_solved_thousands(arms, batch, compiled):
    """20 arms x 200 targets: at least 99.9% solved, on both paths (the
    numpy path is what a plain install runs)."""
    with _numba_switched(compiled):
        assert accel.available() == compiled  # numba is in the test extra
        solved, total, failures = _solve_all(arms, 200, 7, batch)
    assert solved >= SOLVED_SHARE * total, failures
