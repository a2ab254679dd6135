"""Classroom exercises graded automatically, with a diagnosis of the mistake.

A student fills in a template from ``lessons/exercises/``; :func:`grade` runs
the file in a child process with a time limit, compares its function with the
sandbox's own on fixed and seeded random cases, and when they differ tries the
classic mistakes (degrees for radians, SDH/MDH swapped, reversed product, ...)
to name the one made and the lesson that explains it.

:func:`check` grades a function object in this process instead (a
notebook's grading cell): the same cases and diagnosis, no time limit.

Modules: ``spec`` (what an exercise is), ``runner`` (the child process),
``diagnose`` (comparison and mistakes), ``report`` (the grade and its text),
``inprocess`` (:func:`check`), ``classroom`` (a folder of submissions),
``student`` (the per-exercise pytest files), ``exercises`` (the registry).

Exercises (``sandbox grade --list``) and the diagnosis codes each can report:

=========  ==========================================================
link-sdh   degrees-for-radians, convention-swapped, alpha-sign,
link-mdh   transposed-rotation, a-d-swapped, alpha-theta-swapped,
           not-homogeneous, low-precision
fkine      degrees-for-radians, convention-swapped, convention-ignored,
           reversed-order, alpha-sign, theta-offset-ignored,
           transposed-rotation, not-homogeneous, low-precision
jacobian   angular-first, axis-off-by-one, cross-product-order,
           convention-swapped, convention-ignored, degrees-for-radians,
           low-precision
encoder    truncation-bias, not-rounded, degrees-for-radians,
           gear-ratio-ignored
quintic    cubic-instead-of-quintic, missing-chain-rule,
           time-not-normalized, low-precision
dls-step   damping-not-squared, damping-ignored, jacobian-transpose,
           error-sign, low-precision
=========  ==========================================================

The codes of ``docs/contract.md`` keep their meaning everywhere; the others
are this package's: ``convention-ignored`` (the convention argument not
read: always SDH or always MDH), ``a-d-swapped`` (link length and offset exchanged),
``alpha-theta-swapped`` (twist and joint angle exchanged), ``low-precision``
(right formula, float32 or rounded constants), ``angular-first`` ([w; v]
rows), ``axis-off-by-one`` (joint axes from the wrong frame),
``cross-product-order`` ((p - o) x z), ``truncation-bias`` (int() or floor
for counts), ``not-rounded`` (fractional counts), ``gear-ratio-ignored``,
``cubic-instead-of-quintic``, ``missing-chain-rule`` (derivatives not
divided by T, T^2), ``time-not-normalized`` (t used for t/T),
``damping-not-squared``, ``damping-ignored`` (plain pseudo-inverse),
``jacobian-transpose`` (J^T e) and ``error-sign`` (a step away from the
target).
"""

from __future__ import annotations

from sandbox.grading.classroom import FolderGrade, grade_folder
from sandbox.grading.diagnose import DEFAULT_SEED, grade
from sandbox.grading.exercises import all_exercises, exercise_names, get_exercise
from sandbox.grading.inprocess import check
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
    "check",
    "exercise_names",
    "get_exercise",
    "grade",
    "grade_folder",
]
