"""sandbox.notebooks: the notebooks written from the lessons and exercises.

No kernel here (tests/lessons/test_notebooks_run.py executes them): the cells
come from the lesson files, every step is there with its source, the install
cell does nothing when the sandbox is installed, there are no outputs and no
absolute paths, the files are valid nbformat and convert to HTML, and the
command exits 2 naming the extra when nbformat is missing.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import nbformat
import pytest

import sandbox
from sandbox import notebooks
from sandbox.cli import main
from sandbox.grading import all_exercises
from sandbox.lesson import discover

ROOT = Path(sandbox.__file__).resolve().parents[1]
LESSONS = discover()
BOOKS = notebooks.all_notebooks()
#: The last line of the cell that runs a step.
RUN_LINE = "nr.raise_for_failed()  # fails this cell if a claim above did not hold"


def _code(nb) -> list[str]:
    return [c.source for c in nb.cells if c.cell_type == "code"]


def test_eleven_lessons_and_seven_exercises():
    assert len(LESSONS) == 11 and len(all_exercises()) == 7
    assert list(BOOKS) == [f"{i.slug}.ipynb" for i in LESSONS] + [
        f"{Path(s.template).stem}.ipynb" for s in all_exercises()
    ]


@pytest.mark.parametrize("name", list(BOOKS))
def test_valid_without_outputs_and_starts_with_the_install_cell(name):
    nb = BOOKS[name]
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code[0].source == notebooks.INSTALL_CELL
    assert all(c.outputs == [] and c.execution_count is None for c in code)
    assert nb.metadata.kernelspec.name == "python3"
    ids = [c.id for c in nb.cells]
    assert len(set(ids)) == len(ids)


def test_no_absolute_paths():
    text = "\n".join(nbformat.writes(nb) for nb in BOOKS.values())
    for where in {str(ROOT), str(Path.home()), sys.prefix, tempfile.gettempdir()}:
        assert where not in text, where
    # "/word/" after a quote or a space: how an absolute POSIX path starts
    assert not re.findall(r"""(?:^|[\s"'(])/(?:work|tmp|home|usr|opt|root)\b""", text)
    assert not re.findall(r"[A-Za-z]:\\\\", text)


def test_the_same_sources_give_the_same_bytes():
    again = notebooks.all_notebooks()
    for name, nb in BOOKS.items():
        assert nbformat.writes(again[name]) == nbformat.writes(nb), name


@pytest.mark.parametrize("info", LESSONS, ids=[i.slug for i in LESSONS])
def test_every_step_is_shown_and_run_in_mains_order(info):
    """Each step_K function main calls: words, its source, a cell running it."""
    source = (ROOT / "lessons" / f"{info.slug}.py").read_text(encoding="utf-8")
    tree = ast.parse(source)
    main_fn = next(n for n in tree.body if getattr(n, "name", "") == "main")
    called = [
        n.func.id
        for n in ast.walk(main_fn)
        if isinstance(n, ast.Call)
        and isinstance(n.func, ast.Name)
        and n.func.id.startswith("step_")
    ]
    defined = [
        n.name
        for n in tree.body
        if isinstance(n, ast.FunctionDef) and n.name.startswith("step_")
    ]
    assert sorted(called) == sorted(defined) and called
    code = _code(BOOKS[f"{info.slug}.ipynb"])
    runs = [c.split("(")[0] for c in code if c.endswith(RUN_LINE)]
    assert runs == called
    headings = [
        c.source.splitlines()[0]
        for c in BOOKS[f"{info.slug}.ipynb"].cells
        if c.cell_type == "markdown" and c.source.startswith("## Step")
    ]
    assert [h.split(".")[0] for h in headings] == [
        f"## Step {k}" for k in range(1, len(called) + 1)
    ]
    for name in called:
        assert any(c.startswith(f"def {name}(") for c in code), name


def test_the_step_cells_are_the_lesson_functions_source():
    """One source of truth: a step's cell is inspect.getsource of the function."""
    lesson = importlib.import_module("lessons.l01_units")
    code = _code(BOOKS["l01_units.ipynb"])
    steps = [v for k, v in vars(lesson).items() if k.startswith("step_")]
    assert len(steps) == 5
    for fn in steps:
        assert inspect.getsource(fn).strip("\n") in code
    # the constants cell carries the constants and their comments
    assert any("#: An encoder of 4096 counts" in c and "N_ANGLES = " in c for c in code)


def test_step_markdown_uses_the_steps_words():
    nb = BOOKS["l01_units.ipynb"]
    md = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
    assert md.startswith("# Lesson 1: Radians everywhere")
    assert "## Step 5. Why int() truncation is a bias, and rounding is not" in md
    # an f-string's value appears as the expression computing it
    assert "about `abs(q_deg[1]) / (2 * np.pi)` turns" in md
    assert "- rounding has no bias (|mean| < 0.01 count)" in md
    assert "`sandbox lesson 1`" in md and "`python -m lessons.l01_units`" in md


def test_the_narrator_cell():
    code = _code(notebooks.lesson_notebook(3, quick=True))
    cell = next(c for c in code if "NotebookNarrator(" in c)
    assert '"out/l03_fk_vs_pybullet"' in cell and "quick=True" in cell
    assert "quick=False" in next(
        c for c in _code(BOOKS["l03_fk_vs_pybullet.ipynb"]) if "NotebookNarrator(" in c
    )


@pytest.mark.parametrize("spec", all_exercises(), ids=lambda s: s.name)
def test_exercise_notebook_task_template_and_grading_cell(spec):
    nb = BOOKS[f"{Path(spec.template).stem}.ipynb"]
    code = _code(nb)
    template = (ROOT / "lessons" / "exercises" / spec.template).read_text()
    body = template.split('"""', 2)[2].strip("\n")  # the template without its docstring
    assert code[1] == body
    assert code[-1] == (
        f'from sandbox import grading\n\ngrading.check("{spec.name}", {spec.function})'
    )
    task = nb.cells[0].source
    first = ast.get_docstring(ast.parse(template)).splitlines()[0]
    assert task.startswith("# " + first.replace("``", "`").rstrip("."))
    assert "sandbox grade" not in task.split("Fill in")[0]  # the cell replaces it


def _exec_install_cell(monkeypatch, *, installed: bool) -> list:
    calls = []
    real = sys.modules["sandbox"]

    def fake_run(cmd, check):
        calls.append(cmd)
        sys.modules["sandbox"] = real  # "installed" now

    monkeypatch.setattr(subprocess, "run", fake_run)
    if not installed:
        monkeypatch.setitem(sys.modules, "sandbox", None)  # import raises
    exec(compile(notebooks.INSTALL_CELL, "<install cell>", "exec"), {})  # noqa: S102
    return calls


def test_install_cell_does_nothing_when_installed(monkeypatch):
    assert _exec_install_cell(monkeypatch, installed=True) == []


def test_install_cell_installs_when_missing(monkeypatch):
    calls = _exec_install_cell(monkeypatch, installed=False)
    assert calls == [[sys.executable, "-m", "pip", "install", "--quiet", "dh-sandbox"]]


def test_cli_writes_eighteen_notebooks(tmp_path, capsys):
    assert main(["notebooks", "--out", str(tmp_path / "nb")]) == 0
    written = sorted(p.name for p in (tmp_path / "nb").iterdir())
    assert written == sorted(BOOKS)
    assert "18 notebooks in" in capsys.readouterr().out
    data = json.loads((tmp_path / "nb" / "ex03_fkine.ipynb").read_text())
    assert data["nbformat"] == 4


@pytest.mark.parametrize("missing", ["nbformat", "nbclient"])
def test_cli_without_the_extra_names_it_and_exits_2(
    tmp_path, capsys, monkeypatch, missing
):
    monkeypatch.setitem(sys.modules, missing, None)
    argv = ["notebooks", "--out", str(tmp_path / "nb"), "--execute"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"{missing} is missing" in err
    assert 'pip install "dh-sandbox[notebooks]"' in err
    assert not (tmp_path / "nb").exists()


def _to_html(tmp_path, names):
    folder = tmp_path / "nb"
    folder.mkdir()
    for name in names:
        (folder / name).write_text(nbformat.writes(BOOKS[name]), encoding="utf-8")
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "nbconvert",
            "--to",
            "html",
            "--output-dir",
            str(tmp_path / "html"),
            *(str(folder / n) for n in names),
        ],
        capture_output=True,
        text=True,
        timeout=300,
        env=dict(os.environ, PYTHONWARNINGS="ignore"),
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    html = sorted(p.name for p in (tmp_path / "html").glob("*.html"))
    assert html == sorted(n.replace(".ipynb", ".html") for n in names)
    return tmp_path / "html"


def test_they_convert_to_html(tmp_path):
    """``jupyter nbconvert --to html`` loads a lesson and an exercise notebook."""
    html = _to_html(tmp_path, ["l01_units.ipynb", "ex03_fkine.ipynb"])
    page = (html / "l01_units.html").read_text(encoding="utf-8")
    assert "Radians everywhere" in page and "step_1_units_at_the_boundary" in page
    assert "Grade it" in (html / "ex03_fkine.html").read_text(encoding="utf-8")


@pytest.mark.slow
def test_all_convert_to_html(tmp_path):
    _to_html(tmp_path, list(BOOKS))
