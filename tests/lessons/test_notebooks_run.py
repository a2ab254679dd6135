"""The notebooks run: nbclient executes them in a fresh kernel each.

By default one lesson notebook (lesson 2, quick) and one exercise notebook
(fkine) twice: filled with the reference solution from tests/grading/right/,
and with a planted mistake from tests/grading/wrong/ that the grading cell
must name.  Every other lesson and exercise runs under ``-m slow``.

The kernel inherits this process's environment (PYTHONPATH included), so it
imports the sandbox under test.
"""

from __future__ import annotations

from pathlib import Path

import nbformat
import pytest
from nbclient.exceptions import CellExecutionError

from sandbox import notebooks
from sandbox.grading import all_exercises
from sandbox.lesson import discover

GRADING = Path(__file__).resolve().parents[1] / "grading"
TICK, CROSS = "\u2713", "\u2717"


def _text(cell) -> str:
    out = []
    for o in cell.get("outputs", []):
        out.append(o.get("text", ""))
        out.append(o.get("data", {}).get("text/plain", ""))
    return "".join(out)


def _images(nb) -> int:
    return sum(
        "image/png" in o.get("data", {})
        for c in nb.cells
        if c.cell_type == "code"
        for o in c.outputs
    )


def _check_lesson_outputs(nb, info, tmp_path):
    runs = [
        c for c in nb.cells if c.cell_type == "code" and c.source.startswith("step_")
    ]
    assert runs, info.slug
    for cell in runs:
        text = _text(cell)
        assert TICK in text and CROSS not in text, (info.slug, cell.source, text[-500:])
    finish = next(c for c in nb.cells if c.source == "exit_code = nr.finish()")
    assert f"{TICK} {info.slug}: " in _text(finish)
    saved = sorted(p.name for p in (tmp_path / "out" / info.slug).glob("*.png"))
    return saved


def test_lesson_notebook_runs_and_a_false_claim_fails_its_cell(tmp_path):
    """Lesson 2: every step ticks its claims, figures inline, no pyplot; then
    a planted false claim makes its cell raise."""
    info = discover()[1]
    nb = notebooks.lesson_notebook(info, quick=True)
    nbf = nbformat.v4
    nb.cells += [
        nbf.new_code_cell('import sys\n\n"matplotlib.pyplot" in sys.modules'),
        nbf.new_code_cell('sandbox.plot.robot(sandbox.load_robot("ur5"), [0.0] * 6)'),
        nbf.new_code_cell(
            'nr.check(False, "a planted false claim")\nnr.raise_for_failed()'
        ),
    ]
    for i, cell in enumerate(nb.cells[-3:]):
        cell.id = f"planted-{i}"
    with pytest.raises(CellExecutionError, match="LessonCheckError") as err:
        notebooks.execute(nb, tmp_path)
    assert "1 claim did not hold: a planted false claim" in str(err.value)
    saved = _check_lesson_outputs(nb, info, tmp_path)
    pyplot, figure = nb.cells[-3], nb.cells[-2]
    assert _text(pyplot) == "False"  # the lesson and the figure left pyplot out
    assert "image/png" in figure.outputs[0].data  # _repr_png_ of sandbox.plot
    assert saved and _images(nb) == len(saved) + 1


def _exercise(spec, solution: Path):
    nb = notebooks.exercise_notebook(spec)
    template = next(
        c
        for c in nb.cells
        if c.cell_type == "code" and "NotImplementedError" in c.source
    )
    template.source = solution.read_text(encoding="utf-8")
    return nb


def _grade_cell_text(spec, solution, tmp_path) -> str:
    nb = _exercise(spec, solution)
    tmp_path.mkdir(parents=True, exist_ok=True)
    notebooks.execute(nb, tmp_path)
    grading = nb.cells[-1]
    assert grading.source.startswith("from sandbox import grading")
    return _text(grading)


def _wrong_file(spec) -> Path:
    return sorted((GRADING / "wrong" / spec.name).glob("*.py"))[0]


SPECS = {s.name: s for s in all_exercises()}


def test_exercise_notebook_with_the_reference_solution_passes(tmp_path):
    spec = SPECS["fkine"]
    text = _grade_cell_text(spec, GRADING / "right" / "fkine.py", tmp_path)
    assert text.startswith("fkine: PASSED  score 1.00"), text


def test_exercise_notebook_with_a_planted_mistake_names_it(tmp_path):
    spec = SPECS["fkine"]
    text = _grade_cell_text(
        spec, GRADING / "wrong" / "fkine" / "alpha-sign.py", tmp_path
    )
    assert text.startswith("fkine: FAILED"), text
    assert "Diagnosis [alpha-sign]" in text
    assert "First failing case (1 of 12)" in text


@pytest.mark.slow
@pytest.mark.parametrize("info", discover(), ids=lambda i: i.slug)
def test_every_lesson_notebook_runs(info, tmp_path):
    nb = notebooks.lesson_notebook(info, quick=True)
    notebooks.execute(nb, tmp_path)
    saved = _check_lesson_outputs(nb, info, tmp_path)
    assert _images(nb) == len(saved)


@pytest.mark.slow
@pytest.mark.parametrize("name", list(SPECS))
def test_every_exercise_notebook_grades(name, tmp_path):
    spec = SPECS[name]
    right = _grade_cell_text(spec, GRADING / "right" / f"{name}.py", tmp_path / "right")
    assert right.startswith(f"{name}: PASSED  score 1.00"), right
    wrong_file = _wrong_file(spec)
    wrong = _grade_cell_text(spec, wrong_file, tmp_path / "wrong")
    assert wrong.startswith(f"{name}: FAILED"), wrong
    assert f"Diagnosis [{wrong_file.stem.split('__')[0]}]" in wrong
