"""Lesson 7 (PyBullet's IK): its claims hold, its images are real, no pyplot.

The lesson runs once (quick mode, fresh interpreter, ``-W error``); the
claims that carry the lesson's point are looked up by their text, so a
library change that silently drops one fails here.

The default suite already runs every lesson (tests/lessons/test_lessons.py);
this check of the claims by their text is marked slow.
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


MODULE = "lessons.l07_pybullet_ik"
#: Wall-clock budget of the quick run in a fresh interpreter [s] (shared,
#: loaded 2-core machine; about 3 s when idle).
BUDGET_S = 60
IMAGES = {"position_errors.png", "rotation_errors.png", "position_only.png"}


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> dict:
    return run_quick(
        MODULE, tmp_path_factory.mktemp("l07") / "l07_pybullet_ik", BUDGET_S
    )


def test_every_claim_holds(run) -> None:
    assert_every_claim_holds(run, at_least=15)


def test_no_pyplot_and_no_noise(run) -> None:
    assert_no_pyplot_and_no_noise(run)


def test_images_are_real_pngs(run) -> None:
    assert_real_pngs(run, IMAGES)


def test_the_traps_are_demonstrated(run) -> None:
    claimed = list(claims(run))
    expected = (
        "PyBullet's defaults almost never solve the pose",
        "three histories, three different answers",
        "one short list: bit for bit the answer without any null space",
        "without a null space many answers break a limit",
        "PyBullet answers an unreachable target as if it were solved",
        "the loop stopped on position",
        "position-only: the point is reached, the orientation is left to chance",
        "our closed form (every branch) and numeric LM solve every target",
    )
    for text in expected:
        assert any(text in claim for claim in claimed), (text, claimed)
    transcript = (run["out"] / "transcript.txt").read_text()
    assert transcript.count("Step ") >= 5
