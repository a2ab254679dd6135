"""Lessons and exercises as Jupyter notebooks (``sandbox notebooks``).

One source of truth: a lesson notebook is *written from* the lesson file
(``lessons/lNN_topic.py``), never edited by hand.  Its cells are the
module docstring (title, goals, habit), the lesson's imports, constants and
helpers, and for each ``step_K_*`` function a markdown cell in the step's
own words, the function's source, and a cell that runs it with a
:class:`sandbox.lesson.NotebookNarrator` (narrative and ticks printed,
figures inline, a claim that does not hold fails the cell).  The script
(``sandbox lesson N``, ``python -m lessons.lNN_topic``) is untouched.

An exercise notebook holds the template's task, the template as the cell a
student fills in, and a grading cell calling :func:`sandbox.grading.check`.

Every notebook starts with an install cell (``pip install dh-sandbox`` when
``import sandbox`` fails, as on Colab), has no outputs unless executed, and
no absolute path.  Building needs ``nbformat``, executing ``nbclient`` and
``ipykernel``: the ``notebooks`` extra (``pip install
"dh-sandbox[notebooks]"``); without it these functions raise a
:class:`~sandbox.errors.SandboxError` saying so.
"""

from __future__ import annotations

import importlib
import re
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sandbox._checks import check_out_dir
from sandbox._io import atomic_write_text
from sandbox.errors import SandboxError
from sandbox.grading import ExerciseSpec, all_exercises, get_exercise
from sandbox.lesson import (
    LESSONS_PACKAGE,
    LessonInfo,
    discover,
    package_folders,
    select,
)
from sandbox.notebooks._build import (
    INSTALL_CELL,
    MISSING_EXTRA,
    exercise_cells,
    lesson_cells,
    nbformat_module,
)
from sandbox.notebooks._source import lesson_parts, template_parts

__all__ = [
    "INSTALL_CELL",
    "MISSING_EXTRA",
    "NotebookRun",
    "lesson_notebook",
    "exercise_notebook",
    "all_notebooks",
    "execute",
    "require",
    "write_notebooks",
]

#: Seconds one cell may run when executed (the slowest lesson step takes
#: about 20 s on a shared 2-core machine).
CELL_TIMEOUT_S = 600


def require(*, execute: bool = False) -> None:
    """Raise :class:`SandboxError` (naming the extra) if a package is missing.

    ``nbformat`` writes notebooks; ``nbclient`` and ``ipykernel`` run them.
    """
    names = ("nbformat", "nbclient", "ipykernel") if execute else ("nbformat",)
    for name in names:
        try:
            importlib.import_module(name)
        except ImportError:
            raise SandboxError(f"{name} is missing: {MISSING_EXTRA}") from None


def _package_dir() -> Path:
    return Path(package_folders(LESSONS_PACKAGE)[0])


def lesson_notebook(lesson: LessonInfo | int | str, *, quick: bool = False) -> Any:
    """The notebook of one lesson, without outputs.

    Parameters
    ----------
    lesson : LessonInfo, int or str
        A lesson found by :func:`sandbox.lesson.discover`, its number or slug.
    quick : bool
        Write ``quick=True`` into the narrator cell (smaller samples).

    Returns
    -------
    nbformat.NotebookNode
    """
    if not isinstance(lesson, LessonInfo):
        lesson = select(str(lesson), discover())[0]
    source = (_package_dir() / f"{lesson.slug}.py").read_text(encoding="utf-8")
    return lesson_cells(lesson, lesson_parts(source), quick=quick)


def exercise_notebook(exercise: ExerciseSpec | str) -> Any:
    """The notebook of one exercise (template unfilled), without outputs."""
    spec = get_exercise(exercise) if isinstance(exercise, str) else exercise
    stem = Path(spec.template).stem
    path = _package_dir() / "exercises" / spec.template
    task, template = template_parts(path.read_text(encoding="utf-8"))
    match = re.match(r"ex(\d+)_", stem)
    number = int(match.group(1)) if match else 0
    return exercise_cells(spec, stem, number, task, template)


def all_notebooks(*, quick: bool = False) -> dict[str, Any]:
    """Every lesson notebook, then every exercise notebook, by file name."""
    books = {
        f"{info.slug}.ipynb": lesson_notebook(info, quick=quick) for info in discover()
    }
    for spec in all_exercises():
        books[f"{Path(spec.template).stem}.ipynb"] = exercise_notebook(spec)
    return books


def execute(nb: Any, cwd: str | Path, *, timeout: float = CELL_TIMEOUT_S) -> Any:
    """Run every cell of ``nb`` in a fresh kernel started in ``cwd``.

    The notebook is changed in place (outputs filled in) and returned.

    Raises
    ------
    nbclient.exceptions.CellExecutionError
        When a cell raises (a lesson claim that did not hold, a bug).
    SandboxError
        When ``nbclient`` or ``ipykernel`` is not installed.
    """
    require(execute=True)
    from nbclient import NotebookClient

    client = NotebookClient(
        nb,
        timeout=timeout,
        kernel_name="python3",
        resources={"metadata": {"path": str(cwd)}},
        # The kernel's start-up warning about unencrypted local TCP, once
        # per notebook, says nothing about the notebook; errors still show.
        extra_arguments=["--log-level=ERROR"],
    )
    client.execute()
    return nb


@dataclass(frozen=True)
class NotebookRun:
    """A notebook written by :func:`write_notebooks`."""

    path: Path
    seconds: float  # execution time, 0 when not executed
    error: str  # the failing cell's error name and message, "" when fine


def write_notebooks(
    out: str | Path,
    *,
    execute_them: bool = False,
    quick: bool = False,
    progress: Callable[[str], None] | None = None,
) -> list[NotebookRun]:
    """Write the lesson and exercise notebooks into ``out`` (atomically).

    Parameters
    ----------
    out : str or Path
        Folder, created if needed.  Executed lessons write their files
        under ``out/out/<lesson>/``.
    execute_them : bool
        Run each notebook in a fresh kernel first and keep the outputs; a
        notebook whose cell fails is written with the outputs so far.
    quick : bool
        Lessons run smaller samples.
    progress : callable, optional
        Called with a line per notebook.

    Returns
    -------
    list of NotebookRun
    """
    require(execute=execute_them)
    nbformat = nbformat_module()
    folder = check_out_dir(out)
    runs = []
    for name, nb in all_notebooks(quick=quick).items():
        seconds, error = 0.0, ""
        if execute_them:
            start = time.perf_counter()
            try:
                execute(nb, folder)
            except SandboxError:
                raise
            except Exception as exc:  # noqa: BLE001 - reported per notebook
                error = _last_line(exc)
            seconds = time.perf_counter() - start
        path = atomic_write_text(folder / name, nbformat.writes(nb) + "\n")
        runs.append(NotebookRun(path, seconds, error))
        if progress:
            status = f"FAILED: {error}" if error else "ok"
            timing = f" {seconds:.1f} s" if execute_them else ""
            progress(f"{path}{timing} {status}" if execute_them else str(path))
    return runs


def _last_line(exc: Exception) -> str:
    """The error name and message of a failing cell, in one line."""
    ename = getattr(exc, "ename", type(exc).__name__)
    evalue = getattr(exc, "evalue", str(exc))
    return f"{ename}: {' '.join(str(evalue).split())}"[:300]
