"""The teacher's view: grade a folder of submissions into a table and a CSV.

Owns finding the submissions in a folder, grading each one (an ungradable
file is a row, not an abort) and writing the CSV atomically.  Rendering the
table is the CLI's job.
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

__all__ = ["FolderRow", "FolderGrade", "CSV_COLUMNS", "submissions", "grade_folder"]

#: Columns of the CSV, in order.
CSV_COLUMNS = ("file", "score", "passed", "diagnosis", "status", "message", "notes")


@dataclass(frozen=True)
class FolderRow:
    """One submission: its path relative to the folder and its grade.

    ``status`` is ``"graded"`` or ``"ungradable"`` (then ``score`` is 0 and
    ``message`` says why); ``diagnosis`` holds the codes.
    """

    file: str
    score: float
    passed: bool
    diagnosis: tuple[str, ...]
    status: str
    message: str
    notes: tuple[str, ...] = ()


@dataclass(frozen=True)
class FolderGrade:
    """A graded folder: the rows (sorted by file) and where the CSV went."""

    exercise: str
    folder: Path
    rows: tuple[FolderRow, ...]
    csv_path: Path

    @property
    def all_passed(self) -> bool:
        """Every submission graded and passed."""
        return all(r.passed for r in self.rows)


def submissions(folder: Path, template: str) -> list[Path]:
    """The ``.py`` files of ``folder``, and ``SUBFOLDER/<template>`` files.

    Files whose names start with ``_`` or ``.`` are skipped.
    """
    found = [p for p in folder.glob("*.py") if not p.name.startswith(("_", "."))]
    found += [p for p in folder.glob(f"*/{template}") if p.is_file()]
    return sorted(found)


def _row(
    exercise: str, folder: Path, path: Path, timeout: float, seed: int
) -> FolderRow:
    rel = path.relative_to(folder).as_posix()
    try:
        report = grade(exercise, path, timeout=timeout, seed=seed)
    except GradingError as exc:
        return FolderRow(rel, 0.0, False, (), "ungradable", str(exc))
    return FolderRow(
        rel,
        report.score,
        report.passed,
        report.diagnosis,
        "graded",
        report.message,
        report.notes,
    )


def grade_folder(
    exercise: str,
    folder: str | os.PathLike[str],
    *,
    csv_path: str | os.PathLike[str] | None = None,
    timeout: float = DEFAULT_TIMEOUT_S,
    seed: int = DEFAULT_SEED,
    jobs: int = 1,
) -> FolderGrade:
    """Grade every submission in ``folder`` and write a CSV.

    Parameters
    ----------
    exercise : str
        Exercise name.
    folder : str or path-like
        Holds one ``.py`` file per student, or one subfolder per student with
        the template's file name in it.
    csv_path : str or path-like, optional
        Where the CSV goes; default ``FOLDER/grades_<exercise>.csv``.
    timeout : float
        Seconds per submission.
    seed : int
        Seed of the random cases (the same for every student).
    jobs : int
        Submissions graded at the same time (one child process each).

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
    files = submissions(folder, spec.template)
    if not files:
        raise GradingError(
            f"{folder}: no submissions (expected .py files, or "
            f"SUBFOLDER/{spec.template})"
        )
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        rows = tuple(
            pool.map(lambda p: _row(spec.name, folder, p, timeout, seed), files)
        )
    out = Path(csv_path) if csv_path is not None else folder / f"grades_{spec.name}.csv"
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for r in rows:
        writer.writerow(
            [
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
    return FolderGrade(spec.name, folder, rows, out)
