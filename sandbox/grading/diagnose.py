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
from dataclasses import dataclass, replace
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


@dataclass(frozen=True)
class _Compared:
    """The student's outputs next to the reference's, case by case."""

    want: list[np.ndarray]
    got: list[np.ndarray | None]
    ok: list[bool]
    checks: tuple[Check, ...]

    @property
    def failing(self) -> list[int]:
        return [i for i, passed in enumerate(self.ok) if not passed]


def _compare(
    spec: ExerciseSpec, cases: Sequence[Case], outputs: Sequence[Output]
) -> _Compared:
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
    return _Compared(want, got, ok, checks)


def _first_failure(
    spec: ExerciseSpec, cases: Sequence[Case], outputs: Sequence[Output], c: _Compared
) -> Failure:
    fmt = spec.fmt_args or (lambda args: ", ".join(repr(a) for a in args))
    first = c.ok.index(False)
    got_first = c.got[first]
    return Failure(
        first,
        cases[first].label,
        fmt(cases[first].args),
        c.want[first].tolist(),
        None if got_first is None else got_first.tolist(),
        outputs[first].error,
        _worst(got_first, c.want[first], spec.element_names),
    )


def _all_raised_message(spec: ExerciseSpec, first_error: str) -> str:
    kind = first_error.split(":")[0]
    return f"{spec.function} raised an error on every case ({first_error})." + (
        " The template is not filled in yet: replace the "
        "'raise NotImplementedError' with your code."
        if kind == "NotImplementedError"
        else " Run it by hand on the case below and read the traceback."
    )


_NOT_HOMOGENEOUS = Finding(
    "not-homogeneous",
    "except for the last row, which is not [0, 0, 0, 1]",
    "a homogeneous transform is [[R, p], [0, 0, 0, 1]]: "
    "return the full 4x4 matrix with that last row.",
    LESSONS[3],
    3,
)


def _low_precision(spec: ExerciseSpec) -> Finding:
    return Finding(
        "low-precision",
        f"only to about {spec.loose_atol:g} (the right formula, computed "
        "in float32 or with rounded constants such as pi = 3.1416)",
        "compute in float64 (numpy's default; drop dtype=np.float32) "
        "and use math.pi / np.pi, not a rounded value.",
        LESSONS[10],
        10,
    )


def _all_close(
    got: Sequence[np.ndarray | None], want: Sequence[np.ndarray | None], atol: float
) -> bool:
    return all(_close(g, w, atol) for g, w in zip(got, want, strict=True))


def _known_mistakes(
    spec: ExerciseSpec,
    cases: Sequence[Case],
    compare: list[np.ndarray | None],
    projected: bool,
    failing: list[int],
) -> tuple[list[Finding], str]:
    """The mistakes that reproduce every output; else a hint at the closest.

    ``compare`` holds the student's outputs (top three rows when
    ``projected``); the closest mistake is the one reproducing the most
    failing cases.
    """
    found: list[Finding] = []
    seen: set[str] = set()
    best: tuple[int, Mistake] | None = None
    for mistake in spec.mistakes:
        variant: list[np.ndarray | None] = list(_variant_outputs(mistake, cases))
        if projected:
            variant = [_top(v) for v in variant]
        hits = [_close(g, v, spec.atol) for g, v in zip(compare, variant, strict=True)]
        if all(hits):
            if mistake.code not in seen:
                found.append(_finding(mistake))
                seen.add(mistake.code)
        else:
            explained = sum(hits[i] for i in failing)
            if explained and (best is None or explained > best[0]):
                best = (explained, mistake)
    if found or best is None:
        return found, ""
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
    return found, f"Closest known mistake ({m.code}): the reference {m.sentence} " + how


def _diagnose(
    spec: ExerciseSpec, cases: Sequence[Case], c: _Compared
) -> tuple[list[Finding], str, str]:
    """(findings, hint, the message's last sentence) for failing outputs."""
    findings: list[Finding] = []
    compare: list[np.ndarray | None] = list(c.got)
    reference: list[np.ndarray | None] = list(c.want)
    projected = spec.homogeneous and any(_bad_last_row(g, spec.atol) for g in c.got)
    if projected:
        findings.append(_NOT_HOMOGENEOUS)
        compare = [_top(g) for g in c.got]
        reference = [_top(w) for w in c.want]
    if _all_close(compare, reference, spec.atol):
        return findings, "", ""
    if spec.loose_atol is not None and _all_close(compare, reference, spec.loose_atol):
        return [*findings, _low_precision(spec)], "", ""
    known, hint = _known_mistakes(spec, cases, compare, projected, c.failing)
    if known:
        return findings + known, hint, ""
    missing = "No other known mistake" if findings else "No known mistake"
    tail = (
        f"{missing} explains your outputs. Check your function against "
        f"the formula in the docstring of lessons/exercises/"
        f"{spec.template}, starting with the worst element of the first "
        f"failing case below; {LESSONS[spec.lesson]} explains it "
        f"('sandbox lesson {spec.lesson}')."
    )
    return findings, hint, tail


def _message(
    spec: ExerciseSpec, c: _Compared, diagnosis: tuple[str, ...], errors: list[str]
) -> str:
    parts = [
        f"{len(c.ok) - sum(c.ok)} of {len(c.ok)} cases do not match the reference."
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
    return " ".join(parts)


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
    c = _compare(spec, cases, outputs)
    if all(c.ok):
        return GradeReport(
            exercise=spec.name,
            file=file,
            passed=True,
            score=1.0,
            checks=c.checks,
            diagnosis=(),
            message=f"All {len(cases)} cases match the reference within "
            f"{spec.atol:g}. Well done.",
        )
    failure = _first_failure(spec, cases, outputs, c)
    errors = [o.error for o in outputs if o.error]
    if len(errors) == len(outputs):
        return GradeReport(
            exercise=spec.name,
            file=file,
            passed=False,
            score=0.0,
            checks=c.checks,
            diagnosis=(),
            message=_all_raised_message(spec, errors[0]),
            failure=failure,
        )
    findings, hint, tail = _diagnose(spec, cases, c)
    diagnosis = tuple(f.code for f in findings)
    message = _message(spec, c, diagnosis, errors)
    return GradeReport(
        exercise=spec.name,
        file=file,
        passed=False,
        score=sum(c.ok) / len(cases),
        checks=c.checks,
        diagnosis=diagnosis,
        message=f"{message} {tail}" if tail else message,
        findings=tuple(findings),
        failure=failure,
        hint=hint,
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
