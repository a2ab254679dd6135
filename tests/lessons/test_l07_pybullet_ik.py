"""Lesson 7 (PyBullet's IK): its claims hold, its images are real, no pyplot.

The lesson runs once (quick mode, fresh interpreter, ``-W error``); the
claims that carry the lesson's point are looked up by their text, so a
library change that silently drops one fails here.

The default suite already runs every lesson (tests/lessons/test_lessons.py);
this check of the claims by their text is marked slow.
"""

from __future__ import annotations

import pytest

from tests.lessons._quick_run import run_quick

pytestmark = pytest.mark.slow

pytest.importorskip("pybullet")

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


def _claims(summary: dict) -> dict[str, bool]:
    return {c["claim"]: c["passed"] for c in summary["checks"]}


def test_every_claim_holds(run) -> None:
    failed = [c for c, ok in _claims(run["summary"]).items() if not ok]
    assert run["code"] == 0 and not failed, failed
    assert run["summary"]["checks_total"] >= 15


def test_no_pyplot_and_no_noise(run) -> None:
    assert not run["pyplot"]
    assert not run["noise"], run["proc"].stderr


def test_images_are_real_pngs(run) -> None:
    files = {image["file"] for image in run["summary"]["images"]}
    assert files == IMAGES
    for name in files:
        data = (run["out"] / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000, name


def test_the_traps_are_demonstrated(run) -> None:
    claims = list(_claims(run["summary"]))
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
        assert any(text in claim for claim in claims), (text, claims)
    transcript = (run["out"] / "transcript.txt").read_text()
    assert transcript.count("Step ") >= 5
