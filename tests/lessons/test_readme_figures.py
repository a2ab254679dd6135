"""The README's counts hold: each number is compared with what the code gives.

Read from ``README.md`` ("The lessons" and "Reliability, counted") and
compared with

* the number of lessons: :func:`sandbox.lesson.discover`, and one row per
  lesson in the README's lesson table;
* the checks and images: the summaries of the lesson runs this session already
  made (``test_lessons.py``, recorded by ``conftest.py``; quick mode gives the
  same counts as full mode). This file sits next to them and runs after
  them, and runs the lessons the session did not (slow: it needs all 11);
* the bad inputs: the length of the case lists the reliability tests are
  parametrized over (each case is one bad input tried);
* the fuzz and property cases: counted by a fresh run of
  ``python -m tests.reliability.figures`` (slow: it runs the reliability suite);
  the default run checks only that the README's parts add up.

A README number that drifts from the code fails here: regenerate it with
``sandbox lesson all --out DIR`` and ``python -m tests.reliability.figures``.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from sandbox.lesson import discover

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text(encoding="utf-8")
#: A count as the README writes it: "305", "5 084", "45 449".
N = r"(\d{1,3}(?: \d{3})*)"


def claim(pattern: str) -> tuple[int, ...]:
    """The numbers of the one README sentence matching ``pattern``."""
    found = re.findall(pattern.replace("N", N), README)
    assert len(found) == 1, f"README: expected one match of {pattern!r}, got {found}"
    groups = found[0] if isinstance(found[0], tuple) else (found[0],)
    return tuple(int(g.replace(" ", "")) for g in groups)


def lessons_claim() -> tuple[int, int, int, int]:
    """(lessons, checks passed, checks, images) of "11 lessons, 158 of 158 ..."."""
    return claim(r"N lessons, N of N checks, N images")  # type: ignore[return-value]


def bad_inputs_claim() -> tuple[int, int, int, int]:
    """(tried, through the CLI, through the API, answered correctly)."""
    tried, cli, api = claim(
        r"bad inputs tried: N \(N through the command line, N through the Python API\)"
    )
    (correct,) = claim(r"answered correctly: N \(")
    return tried, cli, api, correct


def fuzz_claim() -> tuple[int, int, int]:
    """(fuzz cases, of the table loader and waypoint reader, of the MATLAB reader)."""
    return claim(  # type: ignore[return-value]
        r"fuzz cases: N \(table loader and waypoint reader N, MATLAB reader N\)"
    )


def property_claim() -> int:
    return claim(r"property cases: N \(")[0]


def test_readme_lesson_count_is_the_discovered_lessons():
    lessons = discover()
    assert lessons_claim()[0] == len(lessons)
    section = README.split("## The lessons", 1)[1].split("\n## ", 1)[0]
    rows = [int(n) for n in re.findall(r"^\| (\d+) \| \*\*", section, re.M)]
    assert rows == [info.number for info in lessons], "README lesson table"


@pytest.mark.xdist_group("every_lesson_run")  # the lesson tests' worker and run
def test_readme_checks_and_images_are_the_lessons_summaries(every_lesson_run):
    lessons = discover()
    runs = [every_lesson_run[info.module]["summary"] for info in lessons]
    passed = sum(r["checks_passed"] for r in runs)
    total = sum(r["checks_total"] for r in runs)
    images = sum(len(r["images"]) for r in runs)
    _, said_passed, said_total, said_images = lessons_claim()
    assert (said_passed, said_total, said_images) == (passed, total, images), (
        "README 'The lessons': regenerate with 'sandbox lesson all --out DIR'"
    )


def test_readme_bad_input_counts_are_the_case_lists():
    from tests.reliability._api_cases import RAISES, RETURNS
    from tests.reliability._bad_inputs import CLI_CASES
    from tests.reliability.test_cli_bad_input import SUBPROCESS_IDS

    cli = len(CLI_CASES) + len(SUBPROCESS_IDS)  # the in-process and real-process runs
    api = len(RAISES) + len(RETURNS)
    tried, said_cli, said_api, correct = bad_inputs_claim()
    assert (said_cli, said_api) == (cli, api)
    assert tried == cli + api and correct <= tried


def test_readme_fuzz_and_property_parts_add_up():
    total, tables, matlab = fuzz_claim()
    assert total == tables + matlab
    assert property_claim() > 0


@pytest.mark.slow
@pytest.mark.timeout(1800)
def test_readme_reliability_figures_are_a_fresh_run():
    """Rerun ``python -m tests.reliability.figures`` (seed 0, ci profile)."""
    env = {k: v for k, v in os.environ.items() if k != "HYPOTHESIS_PROFILE"}
    env["PYTHONPATH"] = str(ROOT)
    proc = subprocess.run(
        [sys.executable, "-m", "tests.reliability.figures", "--json"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=env,
        timeout=1700,
        check=False,
    )
    fig = json.loads(proc.stdout)
    assert fig["crashes"] == 0, fig["crashed_tests"]
    assert bad_inputs_claim() == (
        fig["bad_inputs_tried"],
        fig["bad_inputs_cli"],
        fig["bad_inputs_api"],
        fig["bad_inputs_answered_correctly"],
    )
    assert fuzz_claim() == (
        fig["fuzz_cases"],
        fig["fuzz_cases_tables_waypoints"],
        fig["fuzz_cases_matlab"],
    )
    assert property_claim() == fig["property_cases"]
