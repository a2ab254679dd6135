"""Every lesson runs (quick mode) into a temporary folder and all its claims hold.

The default run runs every lesson once, all in one fresh interpreter with
``-W error`` (as ``sandbox lesson all`` does), so a lesson that warns, imports
``matplotlib.pyplot`` or fails a claim fails here, and a library change that
breaks a lesson's claim fails the run.  Under ``-m slow`` each lesson also
runs alone in its own fresh interpreter (no state shared with other lessons).
In the same run every saved figure's text is checked: no two drawn texts
(labels, ticks, titles, legend entries) overlap by more than 1 px in both x
and y, and none reaches beyond the canvas (``tests/lessons/_layout.py``
states the rule).
"""

from __future__ import annotations

import io
from pathlib import Path

import pytest

from sandbox.lesson import discover
from tests.lessons._quick_run import (
    assert_every_claim_holds,
    assert_no_pyplot_and_no_noise,
    assert_no_text_overlaps,
    assert_real_pngs,
    run_quick,
)

LESSONS = discover()
#: Wall-clock limit of one quick lesson in a fresh interpreter [s].  It only
#: catches a hang: a lesson takes 2-9 s here, and Numba's first compile of the
#: kernels (about 10 s idle) can triple on a loaded 2-core machine, so the limit
#: sits far above both.  Lesson speed is measured by ``sandbox bench``, not here.
QUICK_BUDGET_S = 240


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


def _assert_lesson_ran_well(run: dict) -> None:
    assert_every_claim_holds(run, at_least=3)
    assert_no_pyplot_and_no_noise(run)
    assert_real_pngs(run)  # every lesson draws at least one real image
    assert_no_text_overlaps(run)  # labels readable: none overlaps or is clipped
    assert (run["out"] / "transcript.txt").read_text().count("Step ") >= 3


@pytest.mark.xdist_group("every_lesson_run")  # one worker runs the lessons once
@pytest.mark.parametrize("info", LESSONS, ids=[i.slug for i in LESSONS])
def test_lesson_runs_and_every_claim_holds(info, every_lesson_run) -> None:
    _assert_lesson_ran_well(every_lesson_run[info.module])


@pytest.mark.slow
@pytest.mark.parametrize("info", LESSONS, ids=[i.slug for i in LESSONS])
def test_lesson_runs_alone_in_a_fresh_interpreter(info, tmp_path: Path) -> None:
    run = run_quick(info.module, tmp_path / info.slug, QUICK_BUDGET_S)
    _assert_lesson_ran_well(run)


def test_the_layout_check_sees_overlaps_and_clipping() -> None:
    """Control: two labels on top of each other and one off the canvas."""
    from matplotlib.figure import Figure

    from tests.lessons._layout import problems_of, recording

    fig = Figure(figsize=(3, 2), dpi=100)
    ax = fig.add_subplot()
    ax.text(0.5, 0.5, "four")
    ax.text(0.52, 0.5, "five")  # a few pixels right of "four": overlaps
    fig.text(0.98, 0.5, "clipped on the right")
    with recording() as saves:
        fig.savefig(io.BytesIO(), format="png")
    found = saves[0][1]
    assert any("overlap: 'four' x 'five'" in p for p in found), found
    assert any("outside: 'clipped on the right'" in p for p in found), found
    assert (
        problems_of([("a", (0, 0, 10, 10)), ("b", (10.5, 0, 20, 10))], (30, 30)) == []
    )
