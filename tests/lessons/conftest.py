"""Keep the summary of every lesson run of this session (for the README's counts).

Every lesson test runs its lesson through :func:`tests.lessons._quick_run.run_quick`
or the session's one run of every lesson (:func:`every_lesson_run`).  The
wrapper, installed before the test modules import ``run_quick``, records each
run's ``summary.json`` in :data:`tests.lessons._record.SUMMARIES`, so that
``test_readme_figures.py`` can compare the README's number of checks and images
with the runs the suite already made, without running a lesson again.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import pytest

from sandbox.lesson import discover
from tests.lessons import _quick_run
from tests.lessons._record import SUMMARIES

_run_quick = _quick_run.run_quick


@functools.wraps(_run_quick)
def _recording_run_quick(module: str, *args: Any, **kwargs: Any) -> dict[str, Any]:
    run = _run_quick(module, *args, **kwargs)
    SUMMARIES[module] = run["summary"]
    return run


_quick_run.run_quick = _recording_run_quick  # type: ignore[assignment]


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
    runs = _quick_run.run_quick_all(modules, out, ALL_LESSONS_BUDGET_S)
    for module, run in runs.items():
        SUMMARIES[module] = run["summary"]
    return runs
