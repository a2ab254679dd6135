"""``sandbox grade``: grade a student's exercise file, or a folder of them."""

from __future__ import annotations

import argparse
import importlib.resources
import sys
from pathlib import Path

from sandbox._io import atomic_write_text
from sandbox.cli._common import print_json
from sandbox.errors import GradingError
from sandbox.grading import (
    DEFAULT_SEED,
    DEFAULT_TIMEOUT_S,
    all_exercises,
    exercise_names,
    get_exercise,
    grade,
    grade_folder,
)
from sandbox.grading.classroom import FolderGrade


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "grade",
        help="grade an exercise file and diagnose the mistake",
        description=(
            "Run the student's function from STUDENT_FILE (in a separate "
            "process, with a time limit) against the sandbox's own on fixed and "
            "seeded random cases; on a mismatch, name the classic mistake it "
            "matches and the lesson to read. With a folder, grade every .py "
            "file in it (or SUBFOLDER/<template name>) into a table and a CSV: "
            "every entry is a student, and one without the expected file is a "
            "failed row saying what was found. Get a template with "
            "'sandbox grade --template EXERCISE'."
        ),
        epilog=(
            "Exit codes: 0 passed, 1 failed (or, for a folder, any submission "
            "failed), 2 cannot be graded (missing file, syntax error, missing "
            "function, time limit)."
        ),
    )
    p.add_argument(
        "exercise", metavar="EXERCISE", nargs="?", help="exercise name (see --list)"
    )
    p.add_argument(
        "path",
        metavar="STUDENT_FILE",
        nargs="?",
        help="the student's .py file, or a folder of submissions",
    )
    p.add_argument("--list", action="store_true", help="list the exercises")
    p.add_argument(
        "--template",
        metavar="EXERCISE",
        help="write the exercise's template (to -o FILE, default its own name "
        "in the current folder; an existing file is never overwritten)",
    )
    p.add_argument(
        "-o",
        "--output",
        metavar="FILE",
        type=Path,
        help="with --template: where to write it",
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="print JSON: exercise, passed, score, diagnosis, message",
    )
    p.add_argument(
        "--timeout",
        type=float,
        default=DEFAULT_TIMEOUT_S,
        metavar="SECONDS",
        help=f"time limit per file (default {DEFAULT_TIMEOUT_S:g} s)",
    )
    p.add_argument(
        "--seed",
        type=int,
        default=DEFAULT_SEED,
        help="seed of the random cases (default: the course's)",
    )
    _add_folder_options(p)
    p.set_defaults(func=run)


def _add_folder_options(p: argparse.ArgumentParser) -> None:
    """--csv, --jobs and --feedback: what grading a folder writes, and how fast."""
    p.add_argument(
        "--csv",
        metavar="FILE",
        type=Path,
        help="folder mode: where to write the CSV "
        "(default FOLDER/grades_<exercise>.csv)",
    )
    p.add_argument(
        "--jobs",
        type=int,
        default=1,
        help="folder mode: files graded at once (default 1)",
    )
    p.add_argument(
        "--feedback",
        metavar="DIR",
        type=Path,
        help="folder mode: write one report per student to DIR/<student>.txt "
        "(the text the single-file mode prints)",
    )


def _list(as_json: bool) -> int:
    specs = all_exercises()
    if as_json:
        print_json(
            [
                {
                    "exercise": s.name,
                    "number": s.number,
                    "title": s.title,
                    "signature": s.signature,
                    "template": f"lessons/exercises/{s.template}",
                    "get_template": f"sandbox grade --template {s.name}",
                    "diagnosis_codes": list(s.codes),
                }
                for s in specs
            ]
        )
        return 0
    for s in specs:
        print(f"{s.name:<10} ex{s.number:02d}  {s.title}")
        print(f"{'':<16}{s.signature}")
        print(f"{'':<16}template: {s.template}, get it with")
        print(f"{'':<16}  sandbox grade --template {s.name}")
        print(f"{'':<16}diagnoses: {', '.join(s.codes)}")
    return 0


def _folder(args: argparse.Namespace) -> int:
    result: FolderGrade = grade_folder(
        args.exercise,
        args.path,
        csv_path=args.csv,
        timeout=args.timeout,
        seed=args.seed,
        jobs=args.jobs,
        feedback_dir=args.feedback,
    )
    if args.json:
        print_json(
            {
                "exercise": result.exercise,
                "passed": result.all_passed,
                "csv": str(result.csv_path),
                "feedback": None
                if result.feedback_dir is None
                else str(result.feedback_dir),
                "submissions": [
                    {
                        "student": r.student,
                        "file": r.file,
                        "score": r.score,
                        "passed": r.passed,
                        "diagnosis": list(r.diagnosis),
                        "status": r.status,
                        "message": r.message,
                        "notes": list(r.notes),
                    }
                    for r in result.rows
                ],
            }
        )
    else:
        _print_folder(result)
    return 0 if result.all_passed else 1


def _print_folder(result: FolderGrade) -> None:
    """The class table: one line per student, then the count of students."""
    width = max(len("file"), *(len(r.file) for r in result.rows))
    print(f"{'file':<{width}}  score  diagnosis")
    for r in result.rows:
        if r.status == "graded":
            what = ", ".join(r.diagnosis) or ("-" if r.passed else "(no known mistake)")
        elif r.status == "missing":
            what = f"not graded: {r.message}"
        else:
            what = f"ungradable: {r.message}"
        if r.notes:
            what += "  [imports sandbox]"
        print(f"{r.file:<{width}}  {r.score:5.2f}  {what}")
    n = len(result.rows)
    n_pass = sum(r.passed for r in result.rows)
    n_missing = sum(r.status == "missing" for r in result.rows)
    missing = f", {n_missing} without a gradable file" if n_missing else ""
    print(
        f"{n_pass} of {n} student{'s' if n != 1 else ''} passed{missing}; "
        f"CSV written to {result.csv_path}"
    )
    if result.feedback_dir is not None:
        print(f"{n} feedback files written to {result.feedback_dir}")


def _template(args: argparse.Namespace) -> int:
    spec = get_exercise(args.template)
    text = (
        importlib.resources.files("lessons.exercises")
        .joinpath(spec.template)
        .read_text(encoding="utf-8")
    )
    out = args.output if args.output is not None else Path(spec.template)
    if out.is_dir():
        out = out / spec.template
    if out.exists():
        raise GradingError(
            f"{out}: exists; not overwritten (choose another name with -o FILE)"
        )
    atomic_write_text(out, text)
    print(f"wrote {out}: fill in {spec.signature.split('(')[0]}, then run")
    print(f"  sandbox grade {spec.name} {out}")
    return 0


def run(args: argparse.Namespace) -> int:
    if args.list:
        return _list(args.json)
    if args.template is not None:
        return _template(args)
    if args.exercise is None or args.path is None:
        raise GradingError(
            "expected EXERCISE and STUDENT_FILE (or a folder); exercises: "
            f"{', '.join(exercise_names())}"
        )
    if Path(args.path).is_dir():
        return _folder(args)
    try:
        report = grade(args.exercise, args.path, timeout=args.timeout, seed=args.seed)
    except GradingError as exc:
        if args.json:
            print_json(
                {
                    "exercise": args.exercise,
                    "passed": False,
                    "score": 0.0,
                    "diagnosis": [],
                    "message": str(exc),
                    "gradable": False,
                }
            )
        raise
    if args.json:
        print_json(report.to_json() | {"gradable": True})
    else:
        print(report.render())
    sys.stdout.flush()
    return 0 if report.passed else 1
