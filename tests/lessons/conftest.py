"""The session's one run of every lesson, shared by the lesson tests.

``test_lessons.py`` checks each lesson's claims on it and
``test_readme_figures.py`` compares the README's check and image counts with
its summaries, so the default run executes each lesson once.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from sandbox.lesson import discover
from tests.lessons import _quick_run

#: Wall-clock limit of the one interpreter that runs all eleven quick lessons
#: [s]: it only catches a hang (about 30 s idle, up to 3x that with both cores
#: busy and Numba's first compile).
ALL_LESSONS_BUDGET_S = 900


@pytest.fixture(scope="session")
def every_lesson_run(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """Every lesson, quick, in one fresh interpreter (``-W error``), as
    ``sandbox lesson all`` runs them: ``{module: run}`` (see ``run_quick``)."""
    modules = [info.module for info in discover()]
    out = Path(tmp_path_factory.mktemp("every_lesson"))
    return _quick_run.run_quick_all(modules, out, ALL_LESSONS_BUDGET_S)
