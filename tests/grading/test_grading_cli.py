"""``sandbox grade`` and the runner: exit codes, JSON, errors, folders."""

from __future__ import annotations

import csv
import importlib.util
import json
import os
import shutil
import signal
import time
from pathlib import Path

import pytest

from sandbox.cli import main
from sandbox.errors import GradingError
from sandbox.grading import all_exercises, get_exercise, grade, grade_folder
from sandbox.grading.runner import run_student

HERE = Path(__file__).parent
BROKEN = HERE / "broken"
RIGHT = HERE / "right"
WRONG = HERE / "wrong"
TEMPLATES = Path(__file__).parents[2] / "lessons" / "exercises"

#: A student file with a syntax error on line 4 (written at test time, so that
#: linters of the repository do not trip on it).
SYNTAX_ERROR = (
    '"""A student file with a syntax error on line 4."""\n\n\n'
    "def link_transform(a, alpha, d, theta)\n"
    "    return None\n"
)


@pytest.fixture
def syntax_error(tmp_path):
    path = tmp_path / "syntax_error.py"
    path.write_text(SYNTAX_ERROR)
    return path


def _run(capsys, *argv):
    code = main(["grade", *map(str, argv)])
    out, err = capsys.readouterr()
    return code, out, err


def test_json_pass_exit_0(capsys):
    code, out, err = _run(capsys, "link-sdh", RIGHT / "link-sdh.py", "--json")
    data = json.loads(out)
    assert code == 0
    assert {"exercise", "passed", "score", "diagnosis", "message"} <= set(data)
    assert data["exercise"] == "link-sdh"
    assert data["passed"] is True and data["score"] == 1.0 and data["diagnosis"] == []


def test_json_fail_exit_1_names_the_mistake(capsys):
    code, out, _ = _run(
        capsys, "fkine", WRONG / "fkine" / "theta-offset-ignored.py", "--json"
    )
    data = json.loads(out)
    assert code == 1
    assert data["passed"] is False and 0 <= data["score"] < 1
    assert data["diagnosis"] == ["theta-offset-ignored"]
    assert data["lessons"] == ["lesson 2 (SDH vs MDH)"]
    assert data["failure"]["expected"] != data["failure"]["got"]


def test_text_report_reads_well(capsys):
    code, out, _ = _run(
        capsys, "link-sdh", WRONG / "link-sdh" / "degrees-for-radians.py"
    )
    assert code == 1
    assert out.startswith("link-sdh: FAILED  score 0.07 (1 of 14 cases right)")
    flat = " ".join(out.split())
    assert (
        "Diagnosis [degrees-for-radians]: your function equals the reference "
        "with alpha and theta read as degrees." in flat
    )
    assert "Read: lesson 1 (radians and units), 'sandbox lesson 1'" in flat
    assert "inputs: a = 0.3, alpha = pi/2, d = 0.1, theta = 0.5" in flat
    assert "worst element [2, 2]: expected 0.000000, got 0.999624" in flat
    assert_width_rule(out)


#: Report width [columns]: the grader's text report promises 79.
REPORT_WIDTH = 79


def assert_width_rule(out: str) -> None:
    """The report's width rule, as ``GradeReport.render`` states it.

    Every line is at most 79 columns, except one: a path too long for
    ``file: PATH`` stands alone, unbroken and indented by two spaces, on the
    line after a bare ``file:``.
    """
    lines = out.splitlines()
    for i, line in enumerate(lines):
        exempt = i > 0 and lines[i - 1] == "file:" and line.startswith("  ")
        assert exempt or len(line) <= REPORT_WIDTH, (i, len(line), line)


LONG_FOLDER = (
    "a class folder with spaces, accents (Élève Ångström, ñandú) and a name "
    "long enough to push any path past the width of a terminal"
)


def test_text_report_long_student_path_keeps_the_width_rule(
    capsys, tmp_path, monkeypatch
):
    """A student folder with spaces, accents and 130 characters of name."""
    folder = tmp_path / LONG_FOLDER / "élève 1"
    folder.mkdir(parents=True)
    student = folder / "my ex01 (version 2).py"
    shutil.copyfile(WRONG / "link-sdh" / "degrees-for-radians.py", student)
    monkeypatch.chdir(HERE)  # the working folder is not above the file
    code, out, _ = _run(capsys, "link-sdh", student)
    assert code == 1
    lines = out.splitlines()
    assert lines[1:3] == ["file:", f"  {student}"]
    assert_width_rule(out)
    # From the student's folder the same report names the file relatively.
    monkeypatch.chdir(folder)
    code, out, _ = _run(capsys, "link-sdh", student)
    assert code == 1 and out.splitlines()[1] == "file: my ex01 (version 2).py"
    assert max(len(line) for line in out.splitlines()) <= REPORT_WIDTH


@pytest.mark.parametrize(
    ("file", "match"),
    [
        (
            "missing_function.py",
            r"no function 'link_transform' in the file "
            r"\(it defines link_transfrom\)",
        ),
        (
            "import_error.py",
            r"ModuleNotFoundError: No module named 'numpyy' "
            r"\(line 3\)",
        ),
        ("hard_exit.py", r"exited with code 3 before answering"),
        ("not_there.py", r"not_there\.py: no such file"),
    ],
)
def test_ungradable_files_raise(file, match):
    with pytest.raises(GradingError, match=match):
        grade("link-sdh", BROKEN / file)


def test_endless_loop_is_stopped_exit_2_one_line(capsys):
    start = time.perf_counter()
    code, out, err = _run(
        capsys, "link-sdh", BROKEN / "endless_loop.py", "--timeout", "1.5"
    )
    # The limit runs from the child's start (wall clock), so this returns after
    # about 1.5 s plus a kill at any load; 15 s, ten times the limit, only
    # tells a stop from a loop left running (it holds at load 4 on 2 cores).
    assert time.perf_counter() - start < 15
    assert code == 2 and out == ""
    assert err == (
        "sandbox grade: error: endless_loop.py: stopped after 1.5 s (time "
        "limit); look for an endless loop\n"
    )


def test_time_limit_also_stops_what_the_file_started(tmp_path):
    pid_file = tmp_path / "grandchild.pid"
    student = tmp_path / "spawner.py"
    student.write_text(
        "import subprocess, sys\n"
        "child = subprocess.Popen([sys.executable, '-c', "
        "'import time; time.sleep(60)'])\n"
        f"open({str(pid_file)!r}, 'w').write(str(child.pid))\n"
        "def link_transform(a, alpha, d, theta):\n"
        "    while True:\n"
        "        pass\n"
    )
    # The limit must cover the interpreter, the worker, the student import and
    # Popen before the pid file is written; on a loaded machine 1.5 s may not,
    # so the limit doubles until the file started its grandchild (the claim
    # under test is that whatever it started is stopped, at any limit).
    for limit in (1.5, 3.0, 6.0, 12.0):
        with pytest.raises(
            GradingError, match=rf"spawner\.py: stopped after {limit:g} s"
        ):
            grade("link-sdh", student, timeout=limit)
        if pid_file.is_file() and pid_file.read_text():
            break
    else:
        pytest.fail("the student file never started its grandchild")
    pid = int(pid_file.read_text())
    # The grandchild was killed before grade() returned; the loop ends as soon as
    # it is gone, so a wide deadline costs nothing and holds at any load.
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            break
        stat = Path(f"/proc/{pid}/stat")
        if stat.is_file() and stat.read_text().rsplit(")", 1)[1].split()[0] == "Z":
            break  # killed, waiting for init to reap it
        time.sleep(0.05)
    else:
        os.kill(pid, signal.SIGKILL)
        pytest.fail(f"grandchild {pid} outlived the time limit")


@pytest.mark.slow
def test_endless_loop_default_timeout_under_15_s(capsys):
    start = time.perf_counter()
    code, _, err = _run(capsys, "fkine", BROKEN / "endless_loop.py")
    assert code == 2 and err.count("\n") == 1
    assert time.perf_counter() - start < 15


def test_syntax_error_exit_2_one_line(capsys, syntax_error):
    with pytest.raises(
        GradingError,
        match=r"syntax_error\.py: cannot be imported: SyntaxError: expected ':' "
        r"\(line 4\)",
    ):
        grade("link-sdh", syntax_error)
    code, out, err = _run(capsys, "link-sdh", syntax_error)
    assert code == 2 and out == "" and err.count("\n") == 1


def test_exit_2_with_json_still_prints_json(capsys, syntax_error):
    code, out, err = _run(capsys, "link-sdh", syntax_error, "--json")
    assert code == 2 and err.count("\n") == 1
    data = json.loads(out)
    assert data["passed"] is False and data["gradable"] is False
    assert "SyntaxError" in data["message"]


def test_unknown_exercise_and_missing_arguments(capsys):
    unknown = r"unknown exercise 'link-dh' \(did you mean 'link-sdh'\?\); expected"
    with pytest.raises(GradingError, match=unknown):
        get_exercise("link-dh")
    code, _, err = _run(capsys, "link-dh", RIGHT / "link-sdh.py")
    assert code == 2 and "unknown exercise 'link-dh'" in err
    code, _, err = _run(capsys)
    assert code == 2
    assert "expected EXERCISE and STUDENT_FILE" in err


def test_bad_timeout_raises():
    with pytest.raises(GradingError, match=r"timeout must be positive seconds, got 0"):
        run_student(RIGHT / "link-sdh.py", "link_transform", [], timeout=0)


def test_list(capsys):
    code, out, _ = _run(capsys, "--list")
    assert code == 0
    for name in ("link-sdh", "link-mdh", "fkine"):
        assert name in out
    code, out, _ = _run(capsys, "--list", "--json")
    names = [e["exercise"] for e in json.loads(out)]
    assert names == [
        "link-sdh",
        "link-mdh",
        "fkine",
        "jacobian",
        "encoder",
        "quintic",
        "dls-step",
    ]


def test_function_errors_are_a_verdict_not_exit_2():
    report = grade("link-sdh", BROKEN / "raises_sometimes.py")
    assert not report.passed and 0 < report.score < 1
    assert "ValueError: negative theta (line 8)" in report.message
    report = grade("link-sdh", BROKEN / "returns_none.py")
    assert report.score == 0 and "is a 'return' statement missing?" in report.message


def test_importing_sandbox_is_noted(tmp_path, capsys):
    report = grade("link-sdh", BROKEN / "uses_sandbox.py")
    assert report.passed and len(report.notes) == 1
    assert "imports the sandbox package" in report.render()
    assert grade("link-sdh", RIGHT / "link-sdh.py").notes == ()
    shutil.copy(BROKEN / "uses_sandbox.py", tmp_path / "eve.py")
    code, out, _ = _run(capsys, "link-sdh", tmp_path)
    assert code == 0 and "eve.py" in out and "[imports sandbox]" in out
    with (tmp_path / "grades_link-sdh.csv").open() as fh:
        (row,) = list(csv.DictReader(fh))
    assert "imports the sandbox package" in row["notes"]


def test_memory_hog_is_a_verdict():
    report = grade("link-sdh", BROKEN / "memory_hog.py")
    assert report.score == 0 and "MemoryError" in report.message


def test_not_a_python_file(tmp_path):
    text = tmp_path / "answer.txt"
    text.write_text("def link_transform(a, alpha, d, theta): pass\n")
    with pytest.raises(GradingError, match=r"answer\.txt: expected a Python file"):
        grade("link-sdh", text)


def test_closest_mistake_is_a_hint_without_a_code():
    report = grade("fkine", BROKEN / "fkine_two_mistakes.py")
    assert report.diagnosis == ()
    assert report.hint.startswith(
        "Closest known mistake (theta-offset-ignored): the reference with the "
        "theta column ignored"
    )
    assert "together with another mistake" in report.hint


def test_unknown_mistake_is_said_honestly():
    for name in ("two_mistakes.py", "wrong_entry.py"):
        report = grade("link-sdh", BROKEN / name)
        assert report.diagnosis == ()
        assert "No known mistake explains your outputs" in report.message


def test_templates_raise_not_implemented():
    """Every template imports, defines the function, and raises exNN: ..."""
    for spec in all_exercises():
        report = grade(spec, TEMPLATES / spec.template)
        assert report.score == 0 and report.diagnosis == (), spec.name
        assert "The template is not filled in yet" in report.message
        assert f"NotImplementedError: ex{spec.number:02d}: " in report.message


def test_student_pytest_file(monkeypatch):
    """lessons/exercises/test_exNN_*.py grades $SANDBOX_SOLUTION or the template."""
    for spec in all_exercises():
        assert (TEMPLATES / f"test_{spec.template}").is_file(), spec.name
    path = TEMPLATES / "test_ex03_fkine.py"
    loader = importlib.util.spec_from_file_location("student_test_ex03", path)
    module = importlib.util.module_from_spec(loader)
    loader.loader.exec_module(module)
    monkeypatch.setenv("SANDBOX_SOLUTION", str(RIGHT / "fkine.py"))
    module.test_fkine()  # passes silently
    monkeypatch.setenv("SANDBOX_SOLUTION", str(WRONG / "fkine" / "reversed-order.py"))
    with pytest.raises(pytest.fail.Exception, match=r"Diagnosis \[reversed-order\]"):
        module.test_fkine()
    monkeypatch.delenv("SANDBOX_SOLUTION")
    with pytest.raises(pytest.fail.Exception, match="template is not filled in"):
        module.test_fkine()


def test_student_file_is_not_modified(tmp_path):
    student = tmp_path / "mine.py"
    shutil.copy(RIGHT / "fkine.py", student)
    before = (student.read_bytes(), student.stat().st_mtime_ns)
    assert grade("fkine", student).passed
    assert (student.read_bytes(), student.stat().st_mtime_ns) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine.py"]


def test_folder_table_and_csv(tmp_path, capsys):
    syntax = tmp_path / "carol.py"
    syntax.write_text(SYNTAX_ERROR)
    shutil.copy(RIGHT / "link-mdh.py", tmp_path / "alice.py")
    shutil.copy(WRONG / "link-mdh" / "convention-swapped.py", tmp_path / "bob.py")
    (tmp_path / "dave").mkdir()
    shutil.copy(
        WRONG / "link-mdh" / "alpha-sign.py", tmp_path / "dave" / "ex02_link_mdh.py"
    )
    code, out, _ = _run(capsys, "link-mdh", tmp_path, "--jobs", "2")
    assert code == 1
    lines = out.splitlines()
    assert lines[0].split() == ["file", "score", "diagnosis"]
    assert lines[1].split() == ["alice.py", "1.00", "-"]
    assert lines[2].split()[:3] == ["bob.py", "0.07", "convention-swapped"]
    assert lines[3].startswith("carol.py") and "ungradable" in lines[3]
    assert lines[4].split() == ["dave/ex02_link_mdh.py", "0.21", "alpha-sign"]
    csv_path = tmp_path / "grades_link-mdh.csv"
    assert lines[5] == f"1 of 4 students passed; CSV written to {csv_path}"
    with csv_path.open() as fh:
        rows = list(csv.DictReader(fh))
    assert [r["file"] for r in rows] == [
        "alice.py",
        "bob.py",
        "carol.py",
        "dave/ex02_link_mdh.py",
    ]
    assert rows[1]["diagnosis"] == "convention-swapped"
    assert rows[2]["status"] == "ungradable" and rows[2]["score"] == "0.000"
    # Grading again does not pick up the CSV, and --csv moves it.
    other = tmp_path / "out" / "grades.csv"
    result = grade_folder("link-mdh", tmp_path, csv_path=other)
    assert len(result.rows) == 4 and other.is_file()


def test_folder_errors(tmp_path):
    with pytest.raises(GradingError, match=r"no submissions \(expected \.py files"):
        grade_folder("fkine", tmp_path)
    with pytest.raises(GradingError, match=r"nope: no such folder"):
        grade_folder("fkine", tmp_path / "nope")
    with pytest.raises(GradingError, match=r"jobs must be at least 1, got 0"):
        grade_folder("fkine", tmp_path, jobs=0)
