"""The grade a student gets: a dataclass, and its rendering as text or JSON.

Owns :class:`GradeReport` (what the CLI prints, what ``--json`` writes) and
the number and matrix formatting a student reads.  The grader builds reports
and never prints; ``sandbox.cli.grade`` renders them.
"""

from __future__ import annotations

import math
import os
import textwrap
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["Check", "Finding", "Failure", "GradeReport", "format_value"]


@dataclass(frozen=True)
class Check:
    """One graded case: its label, whether it passed, a short detail."""

    label: str
    passed: bool
    detail: str = ""


@dataclass(frozen=True)
class Finding:
    """A recognised mistake: code, what it equals, the fix, the lesson."""

    code: str
    sentence: str
    fix: str
    lesson: str
    lesson_number: int


@dataclass(frozen=True)
class Failure:
    """The first failing case, as shown to the student."""

    index: int
    label: str
    inputs: str
    expected: Any
    got: Any
    error: str | None
    worst: str


@dataclass(frozen=True)
class GradeReport:
    """The result of grading one file.

    Parameters
    ----------
    exercise : str
        Exercise name (``"link-sdh"``).
    file : str
        The graded file, as given.
    passed : bool
        Every case matched the reference.
    score : float
        Fraction of cases that matched, 0..1.
    checks : tuple of Check
        One per case, in order.
    diagnosis : tuple of str
        Codes of the recognised mistakes; empty when none (or passed).
    message : str
        A short summary in plain words.
    findings : tuple of Finding
        The explanation behind each code.
    failure : Failure or None
        The first failing case.
    hint : str
        Extra advice when no known mistake matched (may be empty).
    notes : tuple of str
        Remarks beside the grade (the file imports the sandbox package).
    """

    exercise: str
    file: str
    passed: bool
    score: float
    checks: tuple[Check, ...]
    diagnosis: tuple[str, ...]
    message: str
    findings: tuple[Finding, ...] = field(default_factory=tuple)
    failure: Failure | None = None
    hint: str = ""
    notes: tuple[str, ...] = ()

    @property
    def n_passed(self) -> int:
        """Number of cases that matched."""
        return sum(c.passed for c in self.checks)

    def to_json(self) -> dict[str, Any]:
        """The contract's JSON object (plus ``file``, ``checks``, ``failure``)."""
        failure = None
        if self.failure is not None:
            fail = self.failure
            failure = {
                "case": fail.index + 1,
                "label": fail.label,
                "inputs": fail.inputs,
                "expected": fail.expected,
                "got": fail.got,
                "error": fail.error,
                "worst": fail.worst,
            }
        return {
            "exercise": self.exercise,
            "passed": self.passed,
            "score": self.score,
            "diagnosis": list(self.diagnosis),
            "message": self.message,
            "file": self.file,
            "lessons": [f.lesson for f in self.findings],
            "checks": [
                {"label": c.label, "passed": c.passed, "detail": c.detail}
                for c in self.checks
            ],
            "failure": failure,
            "notes": list(self.notes),
        }

    def __str__(self) -> str:
        return self.render()

    def _repr_pretty_(self, printer: Any, cycle: bool) -> None:
        """IPython and Jupyter show a report as the text a student reads."""
        printer.text(self.render())

    def render(self) -> str:
        """The report as a student reads it (plain text, 79 columns).

        Every line fits in :data:`WIDTH` columns except the graded file's
        path when even relative to the working folder it is too long: it then
        stands alone on the line after ``file:``, unbroken.
        """
        total = len(self.checks)
        verdict = "PASSED" if self.passed else "FAILED"
        lines = [
            f"{self.exercise}: {verdict}  score {self.score:.2f} "
            f"({self.n_passed} of {total} cases right)",
            *_file_lines(self.file),
            "",
            *_wrap(self.message),
        ]
        for f in self.findings:
            lines += [
                "",
                *_wrap(
                    f"Diagnosis [{f.code}]: your function equals the reference "
                    f"{f.sentence}."
                ),
                *_wrap(f"Fix:  {f.fix}", "  ", "        "),
                *_wrap(
                    f"Read: {f.lesson}, 'sandbox lesson {f.lesson_number}'",
                    "  ",
                    "        ",
                ),
            ]
        if self.hint:
            lines += ["", *_wrap(self.hint)]
        if self.failure is not None:
            fail = self.failure
            lines += [
                "",
                *_wrap(
                    f"First failing case ({fail.index + 1} of {total}): {fail.label}"
                ),
            ]
            lines += _wrap("inputs:   " + fail.inputs, "  ", " " * 12)
            lines += _block("expected", fail.expected)
            if fail.error is not None:
                lines += _wrap(f"got:      raised {fail.error}", "  ", " " * 12)
            else:
                lines += _block("got", fail.got)
            if fail.worst:
                lines += ["  " + fail.worst]
        for note in self.notes:
            lines += ["", *_wrap(note)]
        return "\n".join(lines)


#: Width of every report line, except a path that cannot fit (see
#: :func:`_file_lines`).
WIDTH = 79


def _shown_path(file: str) -> str:
    """``file`` relative to the working folder when it lies inside it.

    A student who typed ``sandbox grade link-sdh my_ex01.py`` reads
    ``my_ex01.py`` back, wherever the folder lives; a path outside the working
    folder is shown as given.
    """
    if not file:
        return file
    try:
        rel = os.path.relpath(os.path.abspath(file))
    except (OSError, ValueError):  # no working folder; another drive (Windows)
        return file
    inside = rel != os.pardir and not rel.startswith(os.pardir + os.sep)
    return rel if inside and len(rel) < len(file) else file


def _file_lines(file: str) -> list[str]:
    """The ``file:`` line, or a ``file:`` head and the path on its own line.

    A path is never broken (it must stay copyable), so a path too long for
    ``file: PATH`` in :data:`WIDTH` columns goes alone on the next line,
    indented by two spaces: the one line the width rule exempts.
    """
    if not file:
        return []
    path = _shown_path(file)
    line = f"file: {path}"
    return [line] if len(line) <= WIDTH else ["file:", f"  {path}"]


def _wrap(text: str, first: str = "", rest: str = "") -> list[str]:
    return textwrap.wrap(
        text,
        width=WIDTH,
        initial_indent=first,
        subsequent_indent=rest,
        break_on_hyphens=False,
    )


def _num(x: float) -> str:
    if x is None or not math.isfinite(x):
        return f"{x}"
    x = 0.0 if abs(x) < 5e-10 else x
    return f"{x:.6f}"


def format_value(value: Any) -> list[str]:
    """Numbers as aligned lines: a scalar, a vector, or a matrix.

    Examples
    --------
    >>> format_value(-65.0)
    ['-65']
    >>> format_value([0.5, -1e-12])
    ['[0.500000, 0.000000]']
    """
    if value is None:
        return ["None"]
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 0:
        x = float(arr)
        return [f"{int(x)}" if x.is_integer() and abs(x) < 1e15 else _num(x)]
    if arr.ndim == 1:
        return ["[" + ", ".join(_num(float(v)) for v in arr) + "]"]
    if arr.ndim == 2:
        return ["  ".join(f"{_num(float(v)):>10}" for v in row) for row in arr]
    return [repr(arr.tolist())]


def _block(name: str, value: Any) -> list[str]:
    body = format_value(value)
    head = f"  {name + ':':<10}"
    if len(body) == 1:
        return [head + body[0]]
    return [head.rstrip()] + ["    " + line for line in body]
