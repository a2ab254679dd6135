"""Classroom exercises graded automatically, with a diagnosis of the mistake.

A student fills in a template from ``lessons/exercises/``; :func:`grade` runs
the file in a child process with a time limit, compares its function with the
sandbox's own on fixed and seeded random cases, and when they differ tries the
classic mistakes (degrees for radians, SDH/MDH swapped, reversed product, ...)
to name the one made and the lesson that explains it.

Modules: ``spec`` (what an exercise is), ``runner`` (the child process),
``diagnose`` (comparison and mistakes), ``report`` (the grade and its text),
``classroom`` (a folder of submissions), ``exercises`` (the registry).
"""

from __future__ import annotations

from sandbox.grading.classroom import FolderGrade, grade_folder
from sandbox.grading.diagnose import DEFAULT_SEED, grade
from sandbox.grading.exercises import all_exercises, exercise_names, get_exercise
from sandbox.grading.report import GradeReport
from sandbox.grading.runner import DEFAULT_TIMEOUT_S
from sandbox.grading.spec import Case, ExerciseSpec, Mistake

__all__ = [
    "Case",
    "DEFAULT_SEED",
    "DEFAULT_TIMEOUT_S",
    "ExerciseSpec",
    "FolderGrade",
    "GradeReport",
    "Mistake",
    "all_exercises",
    "exercise_names",
    "get_exercise",
    "grade",
    "grade_folder",
]
