"""Guided lessons: the :class:`Narrator` and the runner of ``sandbox lesson``.

A lesson (``lessons/lNN_topic.py``) is a handful of step functions that each
take a :class:`Narrator` (private module ``_narrator``): the sandbox does the
maths, the lesson explains it through the narrator, and every claim is
checked.  The runner (``_runner``) finds the lesson modules (``lessons.lNN_*``,
in number order, without importing them), runs one or all through their own
``main`` and prints a summary table; ``_handout`` writes ``index.md`` and
``index.html`` (the handout).  ``_docstring`` reads a lesson's title, goals
and MATLAB habit.  ``_notebook`` holds the :class:`NotebookNarrator` a lesson
notebook runs the steps with (figures inline, a failed claim fails the cell).

This package and ``sandbox.cli`` are the only places in ``sandbox`` that print.
"""

from __future__ import annotations

from sandbox.lesson._docstring import parse_docstring
from sandbox.lesson._handout import write_index
from sandbox.lesson._narrator import (
    DEFAULT_SEED,
    Narrator,
)
from sandbox.lesson._narrator import SUMMARY_FILE as SUMMARY_FILE
from sandbox.lesson._narrator import TRANSCRIPT_FILE as TRANSCRIPT_FILE
from sandbox.lesson._narrator import WIDTH as WIDTH
from sandbox.lesson._narrator import format_value as format_value
from sandbox.lesson._notebook import NotebookNarrator
from sandbox.lesson._runner import LESSONS_PACKAGE as LESSONS_PACKAGE
from sandbox.lesson._runner import (
    LessonInfo,
    LessonRun,
    discover,
    iter_lessons,
    run_lessons,
    select,
)
from sandbox.lesson._runner import format_table as format_table
from sandbox.lesson._runner import package_folders as package_folders

__all__ = [
    "DEFAULT_SEED",
    "Narrator",
    "NotebookNarrator",
    "LessonInfo",
    "LessonRun",
    "discover",
    "select",
    "run_lessons",
    "iter_lessons",
    "write_index",
    "parse_docstring",
]
