"""Notebook cells for a lesson or an exercise (nbformat).

Private to :mod:`sandbox.notebooks`.  Every notebook starts with the same
install cell (dh-sandbox from the package index when ``import sandbox``
fails, as on Colab; nothing otherwise).  Cell ids are derived from the file
name and the cell's position, so the same sources give the same bytes.
No path in a notebook is absolute: lesson files are written under
``out/<lesson>/`` relative to the notebook's folder.
"""

from __future__ import annotations

import json
from typing import Any

from sandbox.errors import SandboxError
from sandbox.lesson import DEFAULT_SEED, LessonInfo
from sandbox.notebooks._source import LessonParts, Step, rst_to_markdown

#: What a command or function that needs the notebook packages says.
MISSING_EXTRA = (
    "notebooks need the 'notebooks' extra (nbformat, nbclient, ipykernel): "
    'pip install "dh-sandbox[notebooks]"'
)

#: The first code cell of every notebook.  It must do nothing when the
#: sandbox is installed: only a failing import reaches pip.
INSTALL_CELL = """\
# Colab (or any Python without dh-sandbox): install it. Installed: nothing happens.
try:
    import sandbox
except ImportError:
    import importlib
    import subprocess
    import sys

    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "dh-sandbox"], check=True
    )
    importlib.invalidate_caches()
    import sandbox"""

KERNELSPEC = {"name": "python3", "display_name": "Python 3", "language": "python"}


def nbformat_module() -> Any:
    """:mod:`nbformat`, or a :class:`SandboxError` naming the extra."""
    try:
        import nbformat
    except ImportError:
        raise SandboxError(MISSING_EXTRA) from None
    return nbformat


class _Cells:
    """Collects cells with ids ``<stem>-NN``."""

    def __init__(self, stem: str) -> None:
        self.nbf = nbformat_module().v4
        self.stem = stem
        self.cells: list[Any] = []

    def _add(self, cell: Any) -> None:
        cell["id"] = f"{self.stem}-{len(self.cells):02d}"[-64:]
        self.cells.append(cell)

    def md(self, text: str) -> None:
        self._add(self.nbf.new_markdown_cell(text.strip()))

    def code(self, source: str) -> None:
        self._add(self.nbf.new_code_cell(source.strip("\n")))

    def notebook(self, source_file: str) -> Any:
        nb = self.nbf.new_notebook(cells=self.cells)
        nb.metadata["kernelspec"] = dict(KERNELSPEC)
        nb.metadata["language_info"] = {"name": "python"}
        nb.metadata["dh_sandbox"] = {
            "source": source_file,
            "generated_by": "sandbox notebooks",
        }
        return nb


def _literal(text: str) -> str:
    """A Python string literal in double quotes (as ruff format writes it)."""
    return json.dumps(text, ensure_ascii=False)


def _lesson_intro(info: LessonInfo) -> str:
    goals = "\n".join(
        f"{i}. {g.replace('``', '`')}" for i, g in enumerate(info.goals, start=1)
    )
    habit = info.habit.replace("``", "`")
    return (
        f"# Lesson {info.number}: {info.title}\n\n"
        + (f"**Learning goals**\n\n{goals}\n\n" if goals else "")
        + (f"**The MATLAB habit being unlearned:** {habit}\n\n" if habit else "")
        + f"This notebook is written from `lessons/{info.slug}.py` by "
        "`sandbox notebooks`; the same steps run as a script with "
        f"`sandbox lesson {info.number}` or `python -m {info.module}`. "
        "Each step is three cells: what it explains (the values it computes "
        "appear as the `expressions` that compute them), the step's code, "
        "and a cell that runs it. Running it prints the narrative with the "
        "numbers, shows the figures, and ticks every claim the step makes; "
        "a claim that does not hold fails that cell."
    )


def _step_markdown(number: int, step: Step) -> str:
    text = f"## Step {number}. {step.title}\n\n" + "\n\n".join(step.paragraphs)
    if step.claims:
        text += "\n\n**Checked in this step:**\n\n" + "\n".join(
            f"- {claim}" for claim in step.claims
        )
    return text


def lesson_cells(info: LessonInfo, parts: LessonParts, *, quick: bool) -> Any:
    """The notebook of one lesson (an ``nbformat`` NotebookNode)."""
    out = f"out/{info.slug}"
    cells = _Cells(info.slug)
    cells.md(_lesson_intro(info))
    cells.code(INSTALL_CELL)
    cells.md("The lesson's imports, then its constants and helpers.")
    cells.code(parts.imports)
    rest = list(parts.parts)
    first = rest[0] if rest else None
    if isinstance(first, str):
        cells.code(first)
        rest = rest[1:]
    cells.md(
        "The narrator: each step prints below its cell and ticks its claims; "
        f"figures show inline and are written to `{out}/` next to this "
        "notebook. `quick=True` runs smaller samples (as the tests do)."
    )
    cells.code(
        "from sandbox.lesson import NotebookNarrator\n\n"
        f"nr = NotebookNarrator(\n    {_literal(out)},\n"
        f"    lesson={_literal(info.slug)},\n"
        f"    title={_literal(info.title)},\n    seed={DEFAULT_SEED},\n"
        f"    quick={quick},\n)"
    )
    number = 0
    for part in rest:
        if isinstance(part, str):
            cells.code(part)
            continue
        number += 1
        cells.md(_step_markdown(number, part))
        cells.code(part.source)
        cells.code(
            f"{part.name}(nr)\n"
            "nr.raise_for_failed()  # fails this cell if a claim above did not hold"
        )
    cells.md(
        "## The end\n\nThe summary line, as `sandbox lesson` prints it; "
        f"`summary.json` and `transcript.txt` are written to `{out}/`."
    )
    cells.code("exit_code = nr.finish()")
    return cells.notebook(f"lessons/{info.slug}.py")


def exercise_cells(spec: Any, stem: str, number: int, task: str, template: str) -> Any:
    """The notebook of one exercise: task, template cell, grading cell."""
    cells = _Cells(stem)
    first, _, rest = task.strip().partition("\n")
    heading = (
        first.rstrip(".")
        if first.startswith("Exercise")
        else (f"Exercise {number}: `{spec.name}`")
    )
    body = rest.strip() if first.startswith("Exercise") else task.strip()
    cells.md(
        f"# {heading}\n\n{body}\n\n"
        f"Fill in `{spec.function}` in the template cell below (replace the "
        "`raise NotImplementedError`), run it, then run the grading cell."
    )
    cells.code(INSTALL_CELL)
    cells.md(f"## Your solution\n\nThe template `lessons/exercises/{stem}.py`.")
    cells.code(template)
    cells.md(
        rst_to_markdown(
            f"""## Grade it

The cell below grades the function ``{spec.function}`` defined above with
the same cases and the same diagnosis as ``sandbox grade {spec.name} FILE``:
the verdict, the mistake it recognises (and the lesson that explains it) and
the first failing case.  It runs in this notebook's kernel, with no time
limit: an endless loop needs *Interrupt*.  For the grade that counts, save
the function to a file and run ``sandbox grade {spec.name} FILE``."""
        )
    )
    cells.code(
        "from sandbox import grading\n\n"
        f"grading.check({_literal(spec.name)}, {spec.function})"
    )
    return cells.notebook(f"lessons/exercises/{stem}.py")
