"""Grade a function object in this process (a notebook's grading cell).

``sandbox grade`` and :func:`sandbox.grading.grade` take a *file* and run it
in a child process with a time limit (``runner``).  A notebook has no file:
the student's function lives in the kernel.  :func:`check` grades that
function with the same cases (same seed), the same JSON-shaped arguments, the
same conversion of the returned value and the same comparison and diagnosis
(``diagnose.grade_outputs``), so its report equals the file grade of the same
code, except for what only a child process can give:

* **no time limit and no memory limit**: the function runs in the caller's
  interpreter, so an endless loop hangs the cell (interrupt the kernel) and
  a crash takes the kernel with it;
* **no isolation**: the function sees and may change the caller's state
  (the reference solutions of ``sandbox`` included);
* **no "imports sandbox" note**: the grading cell itself imports sandbox.

For a grade that counts, run ``sandbox grade EXERCISE FILE`` on a file.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

import numpy as np

from sandbox.errors import GradingError
from sandbox.grading import _worker
from sandbox.grading.diagnose import DEFAULT_SEED, case_list, grade_outputs
from sandbox.grading.report import GradeReport
from sandbox.grading.runner import Output
from sandbox.grading.spec import ExerciseSpec

__all__ = ["check"]


def _call(function: Callable[..., Any], args: tuple[Any, ...]) -> Output:
    # The arguments go through JSON, as they do to the child process: the
    # student gets lists and floats, and a function that changes them cannot
    # change the next case or the reference's inputs.  The value and the
    # error become text as in the child process (its converters, _worker).
    fresh = json.loads(json.dumps(list(args)))
    try:
        return Output(_worker.as_lists(function(*fresh), np), None)
    except Exception as exc:  # noqa: BLE001 - a raising case is a failed case
        code = getattr(function, "__code__", None)
        path = None if code is None else code.co_filename
        return Output(None, _worker.describe(exc, path))


def check(
    exercise: str | ExerciseSpec,
    function: Callable[..., Any],
    *,
    seed: int = DEFAULT_SEED,
) -> GradeReport:
    """Grade ``function`` in this process, as ``sandbox grade`` grades a file.

    Runs in the caller's process, with no time limit and no isolation (see
    the module docstring); for a grade that counts use ``sandbox grade``.

    Parameters
    ----------
    exercise : str or ExerciseSpec
        Exercise name (``"fkine"``; :func:`sandbox.grading.exercise_names`)
        or its spec.
    function : callable
        The student's function, e.g. ``fkine`` as defined in a notebook.
    seed : int
        Seed of the random cases (the file grader's default).

    Returns
    -------
    GradeReport
        Its ``render()`` (also what ``print(report)`` and a notebook show)
        is the text ``sandbox grade`` prints: the verdict, the named
        mistake and the first failing case.

    Raises
    ------
    GradingError
        Unknown exercise, a ``function`` that is not callable, a bad seed.

    Examples
    --------
    >>> from sandbox.grading import check
    >>> def link_transform(a, alpha, d, theta):
    ...     raise NotImplementedError("ex01: write the SDH link transform")
    >>> report = check("link-sdh", link_transform)
    >>> report.passed, report.score
    (False, 0.0)
    """
    from sandbox.grading.exercises import get_exercise

    if not isinstance(exercise, (str, ExerciseSpec)):
        raise GradingError(
            f"exercise: expected a name such as 'fkine' or an ExerciseSpec, got "
            f"{type(exercise).__name__} {exercise!r:.40}"
        )
    spec = get_exercise(exercise) if isinstance(exercise, str) else exercise
    if not callable(function):
        raise GradingError(
            f"{spec.name}: expected the function {spec.function!r} itself, got "
            f"{type(function).__name__} {function!r:.40}; pass it without "
            f"calling it: check({spec.name!r}, {spec.function})"
        )
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool):
        raise GradingError(f"seed: expected an integer, got {seed!r}")
    cases = case_list(spec, seed)
    outputs = [_call(function, c.args) for c in cases]
    return grade_outputs(spec, cases, outputs)
