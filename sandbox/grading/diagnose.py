"""Compare a student's outputs with the reference and name the mistake.

Owns the grading flow: run the file (``runner``), compare every case with the
reference within the exercise's ``atol``, and on a mismatch try each known
mistake (``ExerciseSpec.mistakes``): a variant that reproduces *every* output
of the student names the mistake.  A 4x4 output with a wrong last row is
``not-homogeneous``; the other mistakes are then tried on the top three rows,
so "not homogeneous and alpha in degrees" is diagnosed as both.  When no known
mistake explains the outputs the report says so, and points at the closest
one only as a hint, without a code.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from sandbox.errors import GradingError
from sandbox.grading.report import Check, Failure, Finding, GradeReport
from sandbox.grading.runner import DEFAULT_TIMEOUT_S, Output, run_student
from sandbox.grading.spec import LESSONS, Case, ExerciseSpec, Mistake

__all__ = ["DEFAULT_SEED", "grade", "grade_outputs", "case_list"]

#: Seed of the random cases.  Fixed, so that a grade is reproducible; the
#: cases are many and varied enough that fitting them is harder than solving.
DEFAULT_SEED = 20261214

_LAST_ROW = np.array([0.0, 0.0, 0.0, 1.0])


def case_list(spec: ExerciseSpec, seed: int = DEFAULT_SEED) -> list[Case]:
    """The cases of ``spec``: fixed ones, then seeded random ones."""
    return list(spec.cases(np.random.default_rng(seed)))


def _array(value: Any) -> np.ndarray | None:
    if value is None:
        return None
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        return None


def _close(got: np.ndarray | None, want: np.ndarray | None, atol: float) -> bool:
    if got is None or want is None or got.shape != want.shape:
        return False
    with np.errstate(invalid="ignore"):
        return bool(np.all(np.abs(got - want) <= atol))


def _top(value: np.ndarray | None) -> np.ndarray | None:
    """Top three rows of a 4x4 (or a 3x4 as it is); None for other shapes."""
    if value is None:
        return None
    if value.shape == (4, 4):
        return value[:3]
    if value.shape == (3, 4):
        return value
    return None


def _bad_last_row(got: np.ndarray | None, atol: float) -> bool:
    if got is None:
        return False
    if got.shape == (3, 4):
        return True
    return got.shape == (4, 4) and not np.all(np.abs(got[3] - _LAST_ROW) <= atol)


def _worst(
    got: np.ndarray | None, want: np.ndarray, names: tuple[str, ...] | None = None
) -> str:
    if got is None:
        return ""
    if got.shape != want.shape:
        return f"shape: expected {want.shape}, got {got.shape}"
    diff = np.abs(got - want)
    if not np.all(np.isfinite(got)):
        idx = np.unravel_index(int(np.argmin(np.isfinite(got))), got.shape)
    else:
        idx = np.unravel_index(int(np.argmax(diff)), got.shape)
    where = f" [{', '.join(str(int(i)) for i in idx)}]" if got.ndim else ""
    if names is not None and got.ndim == 1 and len(names) == got.shape[0]:
        where = f" {names[int(idx[0])]}"
    w, g = float(want[idx]), float(got[idx])
    if w.is_integer() and g.is_integer() and max(abs(w), abs(g)) < 1e15:
        shown = f"expected {int(w)}, got {int(g)}"
    else:
        shown = f"expected {w:.6f}, got {g:.6f}"
    return f"worst element{where}: {shown} (off by {float(diff[idx]):.3g})"


def _variant_outputs(mistake: Mistake, cases: Sequence[Case]) -> list[np.ndarray]:
    return [np.asarray(mistake.variant(*c.args), dtype=np.float64) for c in cases]


def _finding(m: Mistake) -> Finding:
    return Finding(m.code, m.sentence, m.fix, LESSONS[m.lesson], m.lesson)


def grade_outputs(
    spec: ExerciseSpec,
    cases: Sequence[Case],
    outputs: Sequence[Output],
    *,
    file: str = "",
) -> GradeReport:
    """Grade outputs already collected from a student's function.

    Parameters
    ----------
    spec : ExerciseSpec
    cases : sequence of Case
    outputs : sequence of Output
        One per case, as :func:`sandbox.grading.runner.run_student` returns.
    file : str
        Name of the graded file, for the report.

    Returns
    -------
    GradeReport
    """
    fmt = spec.fmt_args or (lambda args: ", ".join(repr(a) for a in args))
    want = [np.asarray(spec.reference(*c.args), dtype=np.float64) for c in cases]
    got = [_array(o.value) for o in outputs]
    ok = [_close(g, w, spec.atol) for g, w in zip(got, want, strict=True)]
    checks = tuple(
        Check(
            c.label,
            passed,
            ""
            if passed
            else (f"raised {o.error}" if o.error else _worst(g, w, spec.element_names)),
        )
        for c, o, g, w, passed in zip(cases, outputs, got, want, ok, strict=True)
    )
    score = sum(ok) / len(cases)
    if all(ok):
        return GradeReport(
            spec.name,
            file,
            True,
            1.0,
            checks,
            (),
            f"All {len(cases)} cases match the reference within {spec.atol:g}. "
            "Well done.",
        )
    first = ok.index(False)
    got_first = got[first]
    failure = Failure(
        first,
        cases[first].label,
        fmt(cases[first].args),
        want[first].tolist(),
        None if got_first is None else got_first.tolist(),
        outputs[first].error,
        _worst(got_first, want[first], spec.element_names),
    )
    errors = [o.error for o in outputs if o.error]
    if len(errors) == len(outputs):
        kind = errors[0].split(":")[0]
        message = f"{spec.function} raised an error on every case ({errors[0]})." + (
            " The template is not filled in yet: replace the "
            "'raise NotImplementedError' with your code."
            if kind == "NotImplementedError"
            else " Run it by hand on the case below and read the traceback."
        )
        return GradeReport(
            spec.name, file, False, 0.0, checks, (), message, (), failure
        )

    findings: list[Finding] = []
    compare: list[np.ndarray | None] = list(got)
    reference: list[np.ndarray | None] = list(want)
    projected = spec.homogeneous and any(_bad_last_row(g, spec.atol) for g in got)
    if projected:
        findings.append(
            Finding(
                "not-homogeneous",
                "except for the last row, which is not [0, 0, 0, 1]",
                "a homogeneous transform is [[R, p], [0, 0, 0, 1]]: "
                "return the full 4x4 matrix with that last row.",
                LESSONS[3],
                3,
            )
        )
        compare = [_top(g) for g in got]
        reference = [_top(w) for w in want]
    rest_ok = all(
        _close(g, w, spec.atol) for g, w in zip(compare, reference, strict=True)
    )
    hint = ""
    if (
        not rest_ok
        and spec.loose_atol is not None
        and all(
            _close(g, w, spec.loose_atol)
            for g, w in zip(compare, reference, strict=True)
        )
    ):
        findings.append(
            Finding(
                "low-precision",
                f"only to about {spec.loose_atol:g} (the right formula, computed "
                "in float32 or with rounded constants such as pi = 3.1416)",
                "compute in float64 (numpy's default; drop dtype=np.float32) "
                "and use math.pi / np.pi, not a rounded value.",
                LESSONS[10],
                10,
            )
        )
        rest_ok = True
    if not rest_ok:
        seen: set[str] = set()
        best: tuple[int, Mistake] | None = None
        failing = [i for i, passed in enumerate(ok) if not passed]
        for mistake in spec.mistakes:
            variant: list[np.ndarray | None] = list(_variant_outputs(mistake, cases))
            if projected:
                variant = [_top(v) for v in variant]
            hits = [
                _close(g, v, spec.atol) for g, v in zip(compare, variant, strict=True)
            ]
            if all(hits):
                if mistake.code not in seen:
                    findings.append(_finding(mistake))
                    seen.add(mistake.code)
            else:
                explained = sum(hits[i] for i in failing)
                if explained and (best is None or explained > best[0]):
                    best = (explained, mistake)
        if not seen and best is not None:
            k, m = best
            if k == len(failing):
                how = (
                    f"reproduces all {k} of your failing cases but also "
                    "changes cases you got right: you may have made it only in "
                    "some branch of your code."
                )
            else:
                how = (
                    f"reproduces {k} of your {len(failing)} failing cases: you "
                    "may have made it together with another mistake."
                )
            hint = (
                f"Closest known mistake ({m.code}): the reference {m.sentence} " + how
            )
        if not seen:
            missing = "No other known mistake" if findings else "No known mistake"
            message_tail = (
                f"{missing} explains your outputs. Check your function against "
                f"the formula in the docstring of lessons/exercises/"
                f"{spec.template}, starting with the worst element of the first "
                f"failing case below; {LESSONS[spec.lesson]} explains it "
                f"('sandbox lesson {spec.lesson}')."
            )
        else:
            message_tail = ""
    else:
        message_tail = ""
    diagnosis = tuple(f.code for f in findings)
    parts = [
        f"{len(cases) - sum(ok)} of {len(cases)} cases do not match the reference."
    ]
    if diagnosis:
        parts.append(
            "Recognised mistake"
            + ("s: " if len(diagnosis) > 1 else ": ")
            + ", ".join(diagnosis)
            + "."
        )
    if errors:
        parts.append(
            f"{spec.function} raised an error on {len(errors)} of them "
            f"(first: {errors[0]})."
        )
    if message_tail:
        parts.append(message_tail)
    return GradeReport(
        spec.name,
        file,
        False,
        score,
        checks,
        diagnosis,
        " ".join(parts),
        tuple(findings),
        failure,
        hint,
    )


def grade(
    exercise: str | ExerciseSpec,
    path: str | os.PathLike[str],
    *,
    timeout: float = DEFAULT_TIMEOUT_S,
    seed: int = DEFAULT_SEED,
) -> GradeReport:
    """Grade one student file.

    Parameters
    ----------
    exercise : str or ExerciseSpec
        Exercise name (see :func:`sandbox.grading.exercise_names`) or spec.
    path : str or path-like
        The student's ``.py`` file; it is only read.
    timeout : float
        Seconds the file may run in its child process.
    seed : int
        Seed of the random cases.

    Returns
    -------
    GradeReport

    Raises
    ------
    GradingError
        Unknown exercise, or a file that cannot be graded (missing, syntax or
        import error, missing function, time limit).
    """
    from sandbox.grading.exercises import get_exercise

    if not isinstance(exercise, (str, ExerciseSpec)):
        raise GradingError(
            f"exercise: expected a name such as 'link-sdh' or an ExerciseSpec, got "
            f"{type(exercise).__name__} {exercise!r:.40}"
        )
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool):
        raise GradingError(f"seed: expected an integer, got {seed!r}")
    spec = get_exercise(exercise) if isinstance(exercise, str) else exercise
    cases = case_list(spec, seed)
    run = run_student(path, spec.function, [c.args for c in cases], timeout=timeout)
    report = grade_outputs(spec, cases, run.outputs, file=str(Path(path)))
    if run.uses_sandbox:
        note = (
            "Note: this file imports the sandbox package, whose functions are "
            "the reference solutions; ask your teacher whether that is allowed."
        )
        report = replace(report, notes=(*report.notes, note))
    return report
