"""Every lesson runs (quick mode) into a temporary folder and all its claims hold.

Each lesson runs in a fresh interpreter with ``-W error``, so a lesson that
warns, imports ``matplotlib.pyplot`` or fails a claim fails here; a library
change that breaks a lesson's claim fails CI.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from sandbox.lesson import discover
from tests.lessons._quick_run import run_quick

LESSONS = discover()
#: Wall-clock budget of one quick lesson in a fresh interpreter [s]; the whole
#: set must stay under two minutes at full size on a shared 2-core machine.
QUICK_BUDGET_S = 60


def test_lessons_are_found_in_order() -> None:
    numbers = [info.number for info in LESSONS]
    assert numbers == sorted(numbers) and len(set(numbers)) == len(numbers)
    assert {1, 2, 3, 4, 5, 6, 8, 10, 11} <= set(numbers)


@pytest.mark.parametrize("info", LESSONS, ids=[i.slug for i in LESSONS])
def test_lesson_docstring_follows_the_skeleton(info) -> None:
    module = __import__(info.module, fromlist=["main"])
    doc = module.__doc__
    assert info.title and info.title != info.slug
    assert len(info.goals) == 3, info.goals
    assert info.habit, "the MATLAB habit being unlearned is missing"
    assert f"python -m {info.module}" in doc
    assert f"sandbox lesson {info.number}" in doc
    steps = [name for name in vars(module) if name.startswith("step_")]
    assert steps, "a lesson is made of step_K_<idea>(nr) functions"


@pytest.mark.parametrize("info", LESSONS, ids=[i.slug for i in LESSONS])
def test_lesson_runs_and_every_claim_holds(info, tmp_path: Path) -> None:
    run = run_quick(info.module, tmp_path / info.slug, QUICK_BUDGET_S)
    out, summary = run["out"], run["summary"]
    failed = [c["claim"] for c in summary["checks"] if not c["passed"]]
    assert run["code"] == 0 and not failed, (
        f"failed claims: {failed}\n{run['proc'].stdout}"
    )
    assert not run["pyplot"], "the lesson imported matplotlib.pyplot"
    assert summary["checks_total"] >= 3
    assert summary["images"], "every lesson draws at least one real image"
    for image in summary["images"]:
        data = (out / image["file"]).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000, image
    assert (out / "transcript.txt").read_text().count("Step ") >= 3
    # pybullet prints its build time on import; nothing else may appear
    assert not run["noise"], run["proc"].stderr
