"""Every exercise: the reference passes, every known mistake is named alone.

The in-process tests feed the reference's and each mistaken variant's outputs
straight to ``grade_outputs`` (no child process, so every variant of every
exercise is covered quickly); ``test_student_files`` grades the handwritten
files in ``right/`` and ``wrong/`` through the real child process.
"""

from __future__ import annotations

import itertools
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from sandbox.grading import all_exercises, get_exercise, grade
from sandbox.grading.diagnose import case_list, grade_outputs
from sandbox.grading.runner import Output

HERE = Path(__file__).parent
SPECS = all_exercises()
NAMES = [s.name for s in SPECS]


def _outputs(fn, cases):
    return [Output(np.asarray(fn(*c.args), dtype=float).tolist(), None) for c in cases]


@pytest.mark.parametrize("name", NAMES)
def test_reference_scores_one_without_diagnosis(name):
    spec = get_exercise(name)
    cases = case_list(spec)
    report = grade_outputs(spec, cases, _outputs(spec.reference, cases))
    assert report.passed and report.score == 1.0
    assert report.diagnosis == ()
    assert report.failure is None


@pytest.mark.parametrize(
    ("name", "index"),
    [(s.name, i) for s in SPECS for i in range(len(s.mistakes))],
)
def test_each_variant_is_diagnosed_with_its_code_only(name, index):
    spec = get_exercise(name)
    mistake = spec.mistakes[index]
    cases = case_list(spec)
    report = grade_outputs(spec, cases, _outputs(mistake.variant, cases))
    assert not report.passed
    assert report.diagnosis == (mistake.code,), report.render()
    assert mistake.sentence in " ".join(report.render().split())


@pytest.mark.parametrize("name", NAMES)
def test_cases_separate_the_mistakes(name):
    """Each variant differs from the reference, and from other codes' variants."""
    spec = get_exercise(name)
    cases = case_list(spec)
    want = [np.asarray(spec.reference(*c.args), dtype=float) for c in cases]
    outs = {
        i: [np.asarray(m.variant(*c.args), dtype=float) for c in cases]
        for i, m in enumerate(spec.mistakes)
    }

    gap = max(100 * spec.atol, 10 * (spec.loose_atol or 0.0))

    def differ(xs, ys):
        return any(
            x.shape != y.shape or np.max(np.abs(x - y)) > gap
            for x, y in zip(xs, ys, strict=True)
        )

    for i, out in outs.items():
        assert differ(out, want), f"{spec.mistakes[i].sentence} equals the reference"
    for i, j in itertools.combinations(outs, 2):
        if spec.mistakes[i].code != spec.mistakes[j].code:
            assert differ(outs[i], outs[j]), (
                f"cases cannot tell {spec.mistakes[i].code} from "
                f"{spec.mistakes[j].code}"
            )


def _twists(name, args):
    """The alpha values a case passes, for the exercises that take DH rows."""
    if name.startswith("link-"):
        return [args[1]]
    if name in ("fkine", "jacobian"):
        return [row[1] for row in args[0]]
    return []


@pytest.mark.parametrize("name", NAMES)
def test_cases_cover_quarter_twists_and_are_seeded(name):
    spec = get_exercise(name)
    assert [c.args for c in case_list(spec, 7)] == [c.args for c in case_list(spec, 7)]
    # The seed reaches the random cases (equal lists above prove nothing alone).
    assert [c.args for c in case_list(spec, 7)] != [c.args for c in case_list(spec, 8)]
    assert len(case_list(spec)) >= 8
    twists = [a for c in case_list(spec) for a in _twists(name, c.args)]
    if twists:  # STYLE 11: alpha = +-pi/2 among the cases
        assert any(np.isclose(a, np.pi / 2, rtol=0, atol=1e-12) for a in twists)
        assert any(np.isclose(a, -np.pi / 2, rtol=0, atol=1e-12) for a in twists)


def _student_files():
    files = []
    for spec in SPECS:
        files += [
            (spec.name, p, ())
            for p in sorted((HERE / "right").glob(f"{spec.name}*.py"))
        ]
        for p in sorted((HERE / "wrong" / spec.name).glob("*.py")):
            files.append((spec.name, p, (p.stem.split("__")[0],)))
    return files


def test_wrong_files_cover_every_code():
    """A handwritten wrong solution exists for every code of every exercise."""
    have = {(name, codes[0]) for name, _, codes in _student_files() if codes}
    need = {(s.name, code) for s in SPECS for code in s.codes}
    assert need <= have, f"no wrong file for {sorted(need - have)}"


def _grade_all(files):
    """Grade (exercise, path, expected codes) items, two child processes at once."""

    def one(item):
        name, path, want = item
        report = grade(name, path)
        ok = report.diagnosis == want and report.passed == (not want)
        ok = ok and (report.score < 1.0 if want else report.score == 1.0)
        return None if ok else f"{path.relative_to(HERE)}: got {report.diagnosis}"

    with ThreadPoolExecutor(max_workers=2) as pool:
        return [p for p in pool.map(one, files) if p]


def test_student_files():
    """right/ files pass with score 1; wrong/<exercise>/<code>.py get <code>.

    One wrong file per code here; the other spellings of the same mistake
    (``<code>__<how>.py``) run under ``-m slow``.  Every variant is also
    covered in-process by ``test_each_variant_is_diagnosed_with_its_code_only``.
    """
    files = [f for f in _student_files() if "__" not in f[1].stem or not f[2]]
    problems = _grade_all(files)
    assert not problems, "\n".join(problems)
    assert len(files) >= 30


@pytest.mark.slow
def test_student_files_other_spellings():
    files = [f for f in _student_files() if "__" in f[1].stem and f[2]]
    problems = _grade_all(files)
    assert not problems, "\n".join(problems)
    assert len(files) >= 12


def test_package_docstring_lists_every_code():
    import sandbox.grading

    doc = " ".join(sandbox.grading.__doc__.split())
    for spec in SPECS:
        assert spec.name in doc
        for code in spec.codes:
            assert code in doc, (spec.name, code)
