"""sandbox.grading.check: a function object graded in-process like a file.

The same handwritten solutions the file grader is tested with (``right/``,
``wrong/<exercise>/<code>.py``) are loaded here as modules and their function
objects passed to ``check``: each must get the same verdict and diagnosis, and
for a few of them the whole rendered report must equal the one ``grade``
(child process) gives for the file, apart from the ``file:`` line.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from sandbox.errors import GradingError
from sandbox.grading import all_exercises, check, get_exercise, grade

HERE = Path(__file__).parent


def _function(path: Path, name: str):
    spec = importlib.util.spec_from_file_location(f"student_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return getattr(module, name)


def _files():
    files = []
    for spec in all_exercises():
        files += [
            (spec.name, p, ())
            for p in sorted((HERE / "right").glob(f"{spec.name}*.py"))
        ]
        files += [
            (spec.name, p, (p.stem.split("__")[0],))
            for p in sorted((HERE / "wrong" / spec.name).glob("*.py"))
        ]
    return files


FILES = _files()


@pytest.mark.parametrize(
    ("name", "path", "codes"), FILES, ids=[f"{n}:{p.stem}" for n, p, _ in FILES]
)
def test_same_verdict_and_diagnosis_as_the_files(name, path, codes):
    fn = _function(path, get_exercise(name).function)
    report = check(name, fn)
    assert report.diagnosis == codes, report.render()
    assert report.passed == (not codes)
    assert (report.score < 1.0) if codes else (report.score == 1.0)


def test_every_exercise_has_a_right_and_a_wrong_file():
    names = {n for n, _, c in FILES if not c} & {n for n, _, c in FILES if c}
    assert names == {s.name for s in all_exercises()}
    assert len(FILES) >= 60


@pytest.mark.parametrize(
    ("name", "relative"),
    [
        ("fkine", "right/fkine.py"),
        ("fkine", "wrong/fkine/alpha-sign.py"),
        ("link-sdh", "wrong/link-sdh/not-homogeneous.py"),
        ("encoder", "wrong/encoder/truncation-bias.py"),
    ],
)
def test_report_equals_the_file_grade(name, relative):
    path = HERE / relative
    by_file = grade(name, path)
    in_process = check(name, _function(path, get_exercise(name).function))
    assert by_file.notes == ()  # these files do not import sandbox
    # The file grade names the file (relative to the working folder, or on a
    # line of its own when long); the in-process grade has no file line.
    rendered = by_file.render().splitlines()
    assert rendered[1].startswith("file:"), rendered[:3]
    file_block = 2 if rendered[1] == "file:" else 1  # a long path: next line
    assert path.name in " ".join(rendered[1 : 1 + file_block])
    without = rendered[:1] + rendered[1 + file_block :]
    assert in_process.render().splitlines() == without
    assert in_process.to_json() | {"file": ""} == by_file.to_json() | {"file": ""}


def test_a_raising_case_names_the_line_in_the_students_code():
    def fkine(rows, q, convention):
        if convention == "modified":
            raise ValueError("not done yet")
        return [[1.0, 0, 0, 0], [0, 1.0, 0, 0], [0, 0, 1.0, 0], [0, 0, 0, 1.0]]

    line = fkine.__code__.co_firstlineno + 2
    report = check("fkine", fkine)
    assert not report.passed
    details = [c.detail for c in report.checks if c.detail.startswith("raised")]
    assert details and all(
        d == f"raised ValueError: not done yet (line {line})" for d in details
    ), details


def test_the_unfilled_template_says_so():
    def link_transform(a, alpha, d, theta):
        raise NotImplementedError("ex01: write the SDH link transform")

    report = check("link-sdh", link_transform)
    assert (report.passed, report.score) == (False, 0.0)
    assert "template is not filled in yet" in report.render()


def test_arguments_are_fresh_lists_for_every_call():
    """A function that changes its arguments changes neither the reference's
    inputs nor later cases: each call gets lists of its own, as from JSON."""
    reference = get_exercise("fkine").reference
    kinds = set()

    def fkine(rows, q, convention):
        kinds.add((type(rows).__name__, type(q).__name__))
        answer = reference(rows, q, convention)
        q[0] += 1.0
        rows.clear()
        return answer

    report = check("fkine", fkine)
    assert kinds == {("list", "list")}
    assert report.passed, report.render()


def test_bad_arguments():
    with pytest.raises(
        GradingError, match=r"unknown exercise 'fkin'.*did you mean 'fkine'"
    ):
        check("fkin", print)
    with pytest.raises(GradingError, match=r"expected the function 'fkine' itself.*"):
        check("fkine", 42)
    with pytest.raises(GradingError, match=r"seed: expected an integer"):
        check("fkine", print, seed=1.5)


def test_the_report_prints_and_shows_as_its_text():
    def fkine(rows, q, convention):
        return None

    report = check("fkine", fkine)
    assert str(report) == report.render()

    class Printer:
        text_ = ""

        def text(self, s):
            self.text_ += s

    p = Printer()
    report._repr_pretty_(p, False)
    assert p.text_ == report.render()
    assert "returned None" in p.text_
