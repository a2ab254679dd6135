"""The teacher's view: grade a folder of submissions into a table and a CSV.

Owns finding the submissions in a folder (every entry is a student: a
misnamed or missing file is a failed row saying what was found, never a
silent skip), grading each one (an ungradable file is a row, not an abort),
writing the CSV and the per-student feedback files atomically.  Rendering
the table is the CLI's job.
"""

from __future__ import annotations

import csv
import io
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from sandbox._io import atomic_write_text
from sandbox.errors import GradingError
from sandbox.grading.diagnose import DEFAULT_SEED, grade
from sandbox.grading.exercises import get_exercise
from sandbox.grading.runner import DEFAULT_TIMEOUT_S

__all__ = [
    "FolderRow",
    "FolderGrade",
    "Submission",
    "CSV_COLUMNS",
    "find_submissions",
    "submissions",
    "grade_folder",
]

#: Columns of the CSV, in order.
CSV_COLUMNS = (
    "student",
    "file",
    "score",
    "passed",
    "diagnosis",
    "status",
    "message",
    "notes",
)
#: Most file names a "found ..." message lists for one student.
_LISTED = 4


@dataclass(frozen=True)
class Submission:
    """One student's entry in a class folder.

    ``path`` is the file to grade, or None when none could be chosen; then
    ``problem`` says what was found and what was expected, and ``where``
    names the folder entry (``"dave/"``, ``"notes.txt"``).
    """

    student: str
    path: Path | None
    problem: str = ""
    where: str = ""


@dataclass(frozen=True)
class FolderRow:
    """One student: the file graded (relative to the folder) and its grade.

    ``status`` is ``"graded"``, ``"ungradable"`` (the file could not be run;
    ``message`` says why) or ``"missing"`` (no file with the expected name:
    ``message`` says what was found).  Both give score 0.  ``feedback`` is
    the text written to the student's feedback file: the same report the
    single-file mode prints.
    """

    file: str
    score: float
    passed: bool
    diagnosis: tuple[str, ...]
    status: str
    message: str
    notes: tuple[str, ...] = ()
    student: str = ""
    feedback: str = ""


@dataclass(frozen=True)
class FolderGrade:
    """A graded folder: one row per student (sorted) and where the CSV went."""

    exercise: str
    folder: Path
    rows: tuple[FolderRow, ...]
    csv_path: Path
    feedback_dir: Path | None = None

    @property
    def all_passed(self) -> bool:
        """Every student graded and passed."""
        return all(r.passed for r in self.rows)


def _hidden(path: Path, top: Path) -> bool:
    return any(part.startswith((".", "_")) for part in path.relative_to(top).parts)


def _found(files: list[Path], top: Path) -> str:
    names = [p.relative_to(top).as_posix() for p in files[:_LISTED]]
    more = f" and {len(files) - _LISTED} more" if len(files) > _LISTED else ""
    return ", ".join(names) + more


def _in_subfolder(entry: Path, template: str) -> Submission:
    """The submission of the student whose folder is ``entry``."""
    files = sorted(p for p in entry.rglob("*") if p.is_file() and not _hidden(p, entry))
    matches = [p for p in files if p.name == template]
    if len(matches) == 1:
        return Submission(entry.name, matches[0])
    if matches:
        problem = (
            f"found {len(matches)} copies of {template} "
            f"({_found(matches, entry.parent)}); keep one"
        )
    elif not files:
        problem = f"found nothing; expected {template}"
    else:
        problem = f"found {_found(files, entry.parent)}; expected {template}"
    return Submission(entry.name, None, problem, f"{entry.name}/")


def find_submissions(
    folder: Path, template: str, skip: tuple[Path, ...] = ()
) -> list[Submission]:
    """Every student of ``folder``: each entry is one, nothing is dropped.

    A ``.py`` file is a student's submission (named by its stem); a subfolder
    is a student's (named by the folder) holding ``template`` somewhere
    inside (a nested copy, as unpacking a zip gives, counts); anything else
    (a misnamed file, an empty folder, a file that is not Python) is a
    student without a gradable file, reported with what was found.  Names
    starting with ``.`` or ``_``, the grader's own CSVs (``grades_*.csv``)
    and the paths in ``skip`` (the outputs) are not students.
    """
    skipped = {p.resolve() for p in skip}
    found = []
    for entry in sorted(folder.iterdir()):
        if entry.name.startswith((".", "_")) or entry.resolve() in skipped:
            continue
        if entry.is_dir():
            found.append(_in_subfolder(entry, template))
        elif entry.suffix == ".py":
            found.append(Submission(entry.stem, entry))
        elif not (entry.name.startswith("grades_") and entry.suffix == ".csv"):
            found.append(
                Submission(
                    entry.stem or entry.name,
                    None,
                    f"found {entry.name}; expected a .py file (or a folder "
                    f"holding {template})",
                    entry.name,
                )
            )
    return found


def submissions(folder: Path, template: str) -> list[Path]:
    """The gradable files of :func:`find_submissions`, sorted."""
    return sorted(
        s.path for s in find_submissions(folder, template) if s.path is not None
    )


def _row(
    exercise: str, folder: Path, entry: Submission, timeout: float, seed: int
) -> FolderRow:
    if entry.path is None:
        return FolderRow(
            entry.where,
            0.0,
            False,
            (),
            "missing",
            entry.problem,
            student=entry.student,
            feedback=f"{exercise}: no submission graded: {entry.problem}.\n",
        )
    rel = entry.path.relative_to(folder).as_posix()
    try:
        report = grade(exercise, entry.path, timeout=timeout, seed=seed)
    except GradingError as exc:
        return FolderRow(
            rel,
            0.0,
            False,
            (),
            "ungradable",
            str(exc),
            student=entry.student,
            feedback=f"{exercise}: cannot be graded: {exc}\n",
        )
    return FolderRow(
        rel,
        report.score,
        report.passed,
        report.diagnosis,
        "graded",
        report.message,
        report.notes,
        student=entry.student,
        feedback=report.render() + "\n",
    )


def _feedback_names(rows: tuple[FolderRow, ...]) -> list[str]:
    """One file name per row: the student's name, made unique."""
    names: list[str] = []
    for r in rows:
        base = r.student or Path(r.file).stem or "student"
        name, k = f"{base}.txt", 2
        while name in names:
            name, k = f"{base}_{k}.txt", k + 1
        names.append(name)
    return names


def _write_csv(rows: tuple[FolderRow, ...], out: Path) -> None:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for r in rows:
        writer.writerow(
            [
                r.student,
                r.file,
                f"{r.score:.3f}",
                str(r.passed).lower(),
                ";".join(r.diagnosis),
                r.status,
                r.message,
                " ".join(r.notes),
            ]
        )
    atomic_write_text(out, buf.getvalue())


def grade_folder(
    exercise: str,
    folder: str | os.PathLike[str],
    *,
    csv_path: str | os.PathLike[str] | None = None,
    timeout: float = DEFAULT_TIMEOUT_S,
    seed: int = DEFAULT_SEED,
    jobs: int = 1,
    feedback_dir: str | os.PathLike[str] | None = None,
) -> FolderGrade:
    """Grade every submission in ``folder`` and write a CSV.

    Parameters
    ----------
    exercise : str
        Exercise name.
    folder : str or path-like
        Holds one ``.py`` file per student, or one subfolder per student with
        the template's file name in it (see :func:`find_submissions`: every
        entry is a student, and one without a gradable file is a failed row
        saying what was found).
    csv_path : str or path-like, optional
        Where the CSV goes; default ``FOLDER/grades_<exercise>.csv``.
    timeout : float
        Seconds per submission.
    seed : int
        Seed of the random cases (the same for every student).
    jobs : int
        Submissions graded at the same time (one child process each).
    feedback_dir : str or path-like, optional
        Where to write one feedback file per student (``<student>.txt``, the
        report the single-file mode prints); none by default.

    Returns
    -------
    FolderGrade

    Raises
    ------
    GradingError
        Unknown exercise, a folder that does not exist, or one without
        submissions.
    """
    spec = get_exercise(exercise)
    folder = Path(folder)
    if not folder.is_dir():
        raise GradingError(f"{folder}: no such folder")
    if jobs < 1:
        raise GradingError(f"jobs must be at least 1, got {jobs!r}")
    out = Path(csv_path) if csv_path is not None else folder / f"grades_{spec.name}.csv"
    outputs = (out,) + ((Path(feedback_dir),) if feedback_dir is not None else ())
    found = find_submissions(folder, spec.template, skip=outputs)
    if not found:
        raise GradingError(
            f"{folder}: no submissions (expected .py files, or "
            f"SUBFOLDER/{spec.template})"
        )
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        rows = tuple(
            pool.map(lambda s: _row(spec.name, folder, s, timeout, seed), found)
        )
    _write_csv(rows, out)
    feedback = None
    if feedback_dir is not None:
        feedback = Path(feedback_dir)
        feedback.mkdir(parents=True, exist_ok=True)
        for row, name in zip(rows, _feedback_names(rows), strict=True):
            atomic_write_text(feedback / name, row.feedback)
    return FolderGrade(spec.name, folder, rows, out, feedback)
