"""A class folder as teachers receive it: every student accounted for.

The class below has 30 students in every layout a class produces: flat files,
per-student folders, a zip-like nested folder, misnamed files, a missing
file, an empty folder, a file that is not Python, two copies, names with
spaces and accents.  Each gets one row, one CSV line and one feedback file.
"""

from __future__ import annotations

import csv
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from sandbox.cli import main
from sandbox.grading import grade, grade_folder
from sandbox.grading.classroom import find_submissions

HERE = Path(__file__).parent
RIGHT = HERE / "right" / "link-sdh.py"
WRONG = HERE / "wrong" / "link-sdh"
TEMPLATE = "ex01_link_sdh.py"
TEMPLATES = Path(__file__).parents[2] / "lessons" / "exercises"


def _class(root: Path) -> dict[str, tuple[str, str]]:
    """Write the class; return student -> (expected status, expected code)."""
    expect: dict[str, tuple[str, str]] = {}

    def put(rel: str, source: Path | str | None) -> None:
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(source, Path):
            shutil.copy(source, path)
        elif source is not None:
            path.write_text(source, encoding="utf-8")

    mistakes = sorted(p for p in WRONG.glob("*.py") if "__" not in p.name)
    for k, wrong in enumerate(mistakes[:6]):  # flat files, each a known mistake
        put(f"flat{k:02d}.py", wrong)
        expect[f"flat{k:02d}"] = ("graded", wrong.stem)
    for k in range(6):  # flat files, right
        put(f"right{k:02d}.py", RIGHT)
        expect[f"right{k:02d}"] = ("graded", "")
    for k in range(6):  # per-student folders with the template's name
        put(f"folder{k:02d}/{TEMPLATE}", RIGHT if k % 2 else mistakes[k])
        expect[f"folder{k:02d}"] = ("graded", "" if k % 2 else mistakes[k].stem)
    put(f"zoë nested/zoë_submission/src/{TEMPLATE}", RIGHT)  # unpacked zip
    expect["zoë nested"] = ("graded", "")
    put(f"ann marie/{TEMPLATE}", RIGHT)  # a space in the name
    expect["ann marie"] = ("graded", "")
    put("syntax.py", "def link_transform(a, alpha, d, theta)\n    return 1\n")
    expect["syntax"] = ("ungradable", "")
    put("dave/link_sdh.py", RIGHT)  # misnamed
    expect["dave"] = ("missing", "found dave/link_sdh.py; expected " + TEMPLATE)
    put("gina/ex01.py", RIGHT)  # misnamed, with a notes file
    put("gina/notes.md", "my notes")
    expect["gina"] = ("missing", "found gina/ex01.py, gina/notes.md; expected")
    (root / "empty").mkdir()
    expect["empty"] = ("missing", "found nothing; expected " + TEMPLATE)
    put("ivan.txt", "def link_transform(a, alpha, d, theta): pass\n")
    expect["ivan"] = ("missing", "found ivan.txt; expected a .py file")
    put("jane.ipynb", "{}")
    expect["jane"] = ("missing", "found jane.ipynb; expected a .py file")
    put(f"kim/a/{TEMPLATE}", RIGHT)
    put(f"kim/b/{TEMPLATE}", RIGHT)
    expect["kim"] = ("missing", f"found 2 copies of {TEMPLATE}")
    put("leo/__pycache__/x.pyc", "")  # only hidden content: nothing found
    expect["leo"] = ("missing", "found nothing")
    put("mia/README", "see attachment")
    expect["mia"] = ("missing", "found mia/README; expected")
    put("noah/ex01_link_sdh.txt", "")
    expect["noah"] = ("missing", "found noah/ex01_link_sdh.txt")
    put("_private_teacher_notes.py", "x = 1\n")  # not a student
    put(".hidden/ex01_link_sdh.py", RIGHT)  # not a student
    assert len(expect) == 30
    return expect


@pytest.fixture(scope="module")
def graded(tmp_path_factory: pytest.TempPathFactory):
    root = tmp_path_factory.mktemp("class") / "ex01 submissions, année 1"
    root.mkdir()
    expect = _class(root)
    feedback = root.parent / "feedback"
    out = subprocess.run(
        [sys.executable, "-m", "sandbox", "grade", "link-sdh", str(root)]
        + ["--jobs", "2", "--feedback", str(feedback)],
        capture_output=True,
        text=True,
        check=False,
        timeout=600,
    )
    with (root / "grades_link-sdh.csv").open(encoding="utf-8") as fh:
        rows = {r["student"]: r for r in csv.DictReader(fh)}
    return expect, out, rows, feedback, root


def test_every_student_has_a_row_with_the_right_verdict(graded) -> None:
    expect, out, rows, _, _ = graded
    assert out.returncode == 1, out.stdout + out.stderr
    assert sorted(rows) == sorted(expect)
    for student, (status, detail) in expect.items():
        row = rows[student]
        assert row["status"] == status, (student, row)
        if status == "graded":
            assert row["diagnosis"] == detail, (student, row)
            assert row["passed"] == ("true" if not detail else "false")
        elif status == "missing":
            assert detail in row["message"], (student, row)
            assert row["score"] == "0.000" and row["passed"] == "false"


def test_the_summary_counts_students(graded) -> None:
    expect, out, rows, feedback, _ = graded
    n_pass = sum(r["passed"] == "true" for r in rows.values())
    n_missing = sum(s == "missing" for s, _ in expect.values())
    last = out.stdout.strip().splitlines()[-2]
    assert last.startswith(
        f"{n_pass} of 30 students passed, {n_missing} without a gradable file; "
    ), last
    assert out.stdout.strip().endswith(f"30 feedback files written to {feedback}")
    assert out.stdout.count("not graded: ") == n_missing


def test_one_feedback_file_per_student(graded) -> None:
    expect, _, _, feedback, root = graded
    files = sorted(p.stem for p in feedback.glob("*.txt"))
    assert files == sorted(expect)
    for student, file in [
        ("flat00", "flat00.py"),
        ("folder01", f"folder01/{TEMPLATE}"),
    ]:
        single = grade("link-sdh", root / file).render()  # what the single mode prints
        assert (feedback / f"{student}.txt").read_text("utf-8") == single + "\n"
    assert "found dave/link_sdh.py" in (feedback / "dave.txt").read_text("utf-8")


def test_outputs_inside_the_folder_are_not_students(tmp_path, capsys) -> None:
    shutil.copy(RIGHT, tmp_path / "alice.py")
    for _ in range(2):  # the second run meets its own CSV and feedback folder
        code = main(
            ["grade", "link-sdh", str(tmp_path), "--feedback", str(tmp_path / "fb")]
        )
        assert code == 0
    result = grade_folder("link-sdh", tmp_path, feedback_dir=tmp_path / "fb")
    assert [r.student for r in result.rows] == ["alice"]
    assert "1 of 1 student passed" in capsys.readouterr().out


def test_find_submissions_names_what_it_found(tmp_path) -> None:
    (tmp_path / "bob").mkdir()
    (tmp_path / "bob" / "ex01.py").write_text("")
    (found,) = find_submissions(tmp_path, TEMPLATE)
    assert found.path is None and found.where == "bob/"
    assert found.problem == f"found bob/ex01.py; expected {TEMPLATE}"


def test_template_is_written_anywhere_and_never_overwritten(tmp_path, capsys):
    target = tmp_path / "mine.py"
    assert main(["grade", "--template", "link-sdh", "-o", str(target)]) == 0
    assert target.read_text() == (TEMPLATES / TEMPLATE).read_text()
    assert f"sandbox grade link-sdh {target}" in capsys.readouterr().out
    assert main(["grade", "--template", "link-sdh", "-o", str(target)]) == 2
    err = capsys.readouterr().err
    assert err.endswith(
        "mine.py: exists; not overwritten (choose another name with -o FILE)\n"
    )
    assert main(["grade", "--template", "link-sdh", "-o", str(tmp_path)]) == 0
    assert (tmp_path / TEMPLATE).is_file()


def test_list_says_how_to_get_each_template(capsys) -> None:
    assert main(["grade", "--list"]) == 0
    out = capsys.readouterr().out
    assert "sandbox grade --template link-sdh" in out
    assert "lessons/exercises" not in out


def test_pytest_route_works_without_pytest_timeout(tmp_path) -> None:
    """The exercise's pytest file with plain pytest: the project's ini sets a
    per-test timeout, which must not stop a run without pytest-timeout."""
    env = dict(os.environ, SANDBOX_SOLUTION=str(RIGHT))
    test_file = TEMPLATES / "test_ex01_link_sdh.py"
    proc = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:timeout"]
        + ["-p", "no:cacheprovider", str(test_file)],
        capture_output=True,
        text=True,
        env=env,
        cwd=TEMPLATES.parents[1],
        check=False,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "1 passed" in proc.stdout
