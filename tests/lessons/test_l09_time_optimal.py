"""Lesson 9 (time-optimal trajectories): its claims hold and its images are real.

The lesson runs once (quick mode, fresh interpreter, ``-W error``) and its
key claims are looked up by their text.  tests/lessons/test_lessons.py already
runs every lesson in the default suite, so this deeper check is marked slow.
"""

from __future__ import annotations

import pytest

from tests.lessons._quick_run import (
    assert_every_claim_holds,
    assert_no_pyplot_and_no_noise,
    assert_real_pngs,
    claims,
    run_quick,
)

pytestmark = pytest.mark.slow


MODULE = "lessons.l09_time_optimal"
#: Wall-clock budget of the quick run in a fresh interpreter [s] (shared,
#: loaded 2-core machine; about 4 s when idle).
BUDGET_S = 60
IMAGES = {
    "trapezoid.png",
    "toppra.png",
    "toppra_defaults_overshoot.png",
    "toppra_defaults.png",
    "jerk_profiles.png",
    "replay_error.png",
}


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> dict:
    return run_quick(
        MODULE, tmp_path_factory.mktemp("l09") / "l09_time_optimal", BUDGET_S
    )


def test_every_claim_holds(run) -> None:
    assert_every_claim_holds(run, at_least=22)


def test_no_pyplot_and_no_noise(run) -> None:
    assert_no_pyplot_and_no_noise(run)


def test_images_are_real_pngs(run) -> None:
    assert_real_pngs(run, IMAGES)


def test_the_lesson_claims_what_its_goals_say(run) -> None:
    claimed = list(claims(run))
    expected = (
        "toppra < trapezoid < quintic in duration",
        "the independent uniform check: within 0.1 % (qd) and 1 % (qdd)",
        "toppra's own solution respects the limits at its grid points",
        "the trajectory it returns exceeds a limit by more than the tolerance",
        "kinematic replay reproduces our FK at every sample",
        "position-control replay lags behind",
        "toppra's time-optimal plan exceeds Franka's jerk limit at 1000 Hz",
        "the jerk-limited plan is within 0.1 % (qd), 1 % (qdd) and 1 % (jerk)",
        "the jerk-limited plan passes through every waypoint",
        "respecting the jerk limit costs",
        "every profile stays inside the joint limits",
        "Ruckig stopping at every waypoint is slower",
    )
    for text in expected:
        assert any(text in claim for claim in claimed), (text, claimed)
    transcript = (run["out"] / "transcript.txt").read_text()
    assert transcript.count("Step ") >= 6
