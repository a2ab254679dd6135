"""The exercise registry: one module per exercise, ``exNN_<topic>.py``.

Each module defines ``SPEC``, an :class:`~sandbox.grading.spec.ExerciseSpec`;
the template a student fills in is ``lessons/exercises/<same file name>``.
"""

from __future__ import annotations

import difflib
import importlib

from sandbox.errors import GradingError
from sandbox.grading.spec import ExerciseSpec

__all__ = ["exercise_names", "get_exercise", "all_exercises"]

_MODULES = (
    "ex01_link_sdh",
    "ex02_link_mdh",
    "ex03_fkine",
    "ex04_jacobian",
    "ex05_encoder",
    "ex06_quintic",
    "ex07_dls_step",
)


def all_exercises() -> list[ExerciseSpec]:
    """Every exercise, in course order."""
    return [
        importlib.import_module(f"sandbox.grading.exercises.{m}").SPEC for m in _MODULES
    ]


def exercise_names() -> list[str]:
    """Exercise names as ``sandbox grade`` takes them, in course order."""
    return [spec.name for spec in all_exercises()]


def get_exercise(name: str) -> ExerciseSpec:
    """The spec of an exercise by name.

    Raises
    ------
    GradingError
        When there is no exercise of that name.
    """
    for spec in all_exercises():
        if spec.name == name:
            return spec
    close = difflib.get_close_matches(str(name), exercise_names(), n=1, cutoff=0.6)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    raise GradingError(
        f"unknown exercise {name!r}{hint}; expected one of "
        f"{', '.join(exercise_names())} (see 'sandbox grade --list')"
    )
