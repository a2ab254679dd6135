"""Lesson 9 (time-optimal trajectories): its claims hold and its images are real.

The lesson runs once (quick mode, fresh interpreter, ``-W error``) and its
key claims are looked up by their text.  tests/lessons/test_lessons.py already
runs every lesson in the default suite, so this deeper check is marked slow.
"""

from __future__ import annotations

import pytest

from tests.lessons._quick_run import run_quick

pytestmark = pytest.mark.slow

pytest.importorskip("toppra")
pytest.importorskip("pybullet")

MODULE = "lessons.l09_time_optimal"
#: Wall-clock budget of the quick run in a fresh interpreter [s] (shared,
#: loaded 2-core machine; about 4 s when idle).
BUDGET_S = 60
IMAGES = {
    "trapezoid.png",
    "toppra.png",
    "toppra_defaults_overshoot.png",
    "toppra_defaults.png",
    "replay_error.png",
}


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> dict:
    return run_quick(
        MODULE, tmp_path_factory.mktemp("l09") / "l09_time_optimal", BUDGET_S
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


def test_the_lesson_claims_what_its_goals_say(run) -> None:
    claims = list(_claims(run["summary"]))
    expected = (
        "toppra < trapezoid < quintic in duration",
        "the independent uniform check: within 0.1 % (qd) and 1 % (qdd)",
        "toppra's own solution respects the limits at its grid points",
        "the trajectory it returns exceeds a limit by more than the tolerance",
        "kinematic replay reproduces our FK at every sample",
        "position-control replay lags behind",
    )
    for text in expected:
        assert any(text in claim for claim in claims), (text, claims)
    transcript = (run["out"] / "transcript.txt").read_text()
    assert transcript.count("Step ") >= 5
