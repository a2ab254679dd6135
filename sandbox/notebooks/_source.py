"""Reading a lesson file or an exercise template into the parts of a notebook.

Private to :mod:`sandbox.notebooks`.  Pure :mod:`ast` and text: nothing is
imported or run, and no notebook package is needed.  A lesson module is read
as its top-level statements, each with the comment lines above it:

* the module docstring (title, goals, habit: the first markdown cell);
* imports, constants and helper functions (code cells, in file order; a
  helper a step needs but defined later is moved up before that step);
* each ``step_K_*`` function, in the order ``main`` calls them: a markdown
  cell from the step's own words (the ``nr.step`` title, its ``nr.say``
  paragraphs with each computed value shown as the expression that computes
  it, and the claims its ``nr.check`` calls make), then its source;
* ``main`` and the ``__main__`` guard are left out: the notebook is the main.
"""

from __future__ import annotations

import ast
import re
import textwrap
from dataclasses import dataclass, field
from typing import cast

_STEP_RE = re.compile(r"^step_(\d+)_\w+$")


@dataclass(frozen=True)
class Step:
    """One ``step_K_*`` function: its words and its source."""

    name: str
    title: str
    paragraphs: tuple[str, ...]
    claims: tuple[str, ...]
    source: str


@dataclass(frozen=True)
class LessonParts:
    """A lesson module, cut into what the notebook shows, in notebook order.

    ``parts`` holds ``Step`` objects and code strings (helpers, constants).
    """

    docstring: str
    imports: str
    parts: tuple[Step | str, ...] = field(default_factory=tuple)

    @property
    def steps(self) -> list[Step]:
        return [p for p in self.parts if isinstance(p, Step)]


@dataclass(frozen=True)
class _Chunk:
    node: ast.stmt
    source: str
    defines: frozenset[str]
    uses: frozenset[str]


def rst_to_markdown(text: str) -> str:
    """Docstring text as Markdown: ``code`` to `code`, ``::`` blocks fenced."""
    out: list[str] = []
    lines = textwrap.dedent(text).strip("\n").splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.rstrip().endswith("::"):
            head = line.rstrip()[:-2].rstrip().replace("``", "`")
            out.append(head + ":" if head else "")
            i += 1
            block: list[str] = []
            while i < len(lines) and (not lines[i].strip() or lines[i][:1] == " "):
                block.append(lines[i])
                i += 1
            body = textwrap.dedent("\n".join(block)).strip("\n")
            out += ["", "```", body, "```", ""]
            continue
        out.append(line.replace("``", "`"))
        i += 1
    return "\n".join(out).strip() + "\n"


def _text(node: ast.expr | None, source: str) -> str | None:
    """A string argument as text; an f-string's values as `expression`."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value
    if not isinstance(node, ast.JoinedStr):
        return None
    pieces = []
    for value in node.values:
        if isinstance(value, ast.Constant):
            pieces.append(str(value.value))
        elif isinstance(value, ast.FormattedValue):
            expr = ast.get_source_segment(source, value.value) or "..."
            pieces.append(f"`{' '.join(expr.split())}`")
    return "".join(pieces)


def _paragraphs(text: str) -> list[str]:
    """Narrator.say's paragraphs (blank lines split them), one line each."""
    blocks = textwrap.dedent(text).strip().split("\n\n")
    return [" ".join(b.split()).replace("``", "`") for b in blocks if b.strip()]


def _narrator_calls(fn: ast.FunctionDef) -> list[ast.Call]:
    calls = [
        node
        for node in ast.walk(fn)
        if isinstance(node, ast.Call)
        and isinstance(node.func, ast.Attribute)
        and isinstance(node.func.value, ast.Name)
        and node.func.value.id == "nr"
    ]
    return sorted(calls, key=lambda c: (c.lineno, c.col_offset))


def _step(fn: ast.FunctionDef, source: str, text: str) -> Step:
    title, paragraphs, claims = fn.name, [], []
    doc = ast.get_docstring(fn)
    if doc:
        paragraphs += _paragraphs(doc)
    for call in _narrator_calls(fn):
        what = call.func.attr  # type: ignore[attr-defined]
        if what == "step" and call.args:
            title = _text(call.args[0], source) or title
        elif what == "say" and call.args:
            said = _text(call.args[0], source)
            paragraphs += _paragraphs(said) if said else []
        elif what == "block" and call.args:
            block = _text(call.args[0], source)
            if block and isinstance(call.args[0], ast.Constant):
                paragraphs.append("```\n" + textwrap.dedent(block).strip() + "\n```")
        elif what == "check" and len(call.args) >= 2:
            claim = _text(call.args[1], source)
            claims += [" ".join(claim.split())] if claim else []
    return Step(fn.name, title, tuple(paragraphs), tuple(claims), text)


def _chunks(tree: ast.Module, source: str) -> list[_Chunk]:
    """Top-level statements with the comment lines above each, in file order."""
    lines = source.splitlines()
    chunks = []
    start = 1
    for node in tree.body:
        end = node.end_lineno or node.lineno
        # Blank lines above kept: joining neighbours with "\n" gives the file.
        text = "\n".join(lines[start - 1 : end]).rstrip()
        start = end + 1
        defines = {
            n.id
            for n in ast.walk(node)
            if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)
        }
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            defines = {node.name}
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            defines = {(a.asname or a.name).split(".")[0] for a in node.names}
        uses = {
            n.id
            for n in ast.walk(node)
            if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)
        }
        chunks.append(_Chunk(node, text, frozenset(defines), frozenset(uses)))
    return chunks


def _is_skipped(node: ast.stmt) -> bool:
    if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant):
        return True  # the module docstring
    if isinstance(node, ast.FunctionDef) and node.name == "main":
        return True
    return isinstance(node, ast.If) and "__main__" in ast.dump(node.test)


def _main_order(tree: ast.Module) -> list[str]:
    """Names of the step functions ``main`` calls, in its order."""
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and node.name == "main":
            return [
                n.func.id
                for n in ast.walk(node)
                if isinstance(n, ast.Call)
                and isinstance(n.func, ast.Name)
                and _STEP_RE.match(n.func.id)
            ]
    return []


def lesson_parts(source: str) -> LessonParts:
    """Cut a lesson module's source into docstring, imports, helpers and steps.

    Examples
    --------
    >>> src = '''\"\"\"Lesson 9: Demo.\"\"\"
    ... import math
    ... N = 3
    ... def step_1_count(nr):
    ...     nr.step("Count to N")
    ...     nr.check(N == 3, f"N is {N}")
    ... def main(argv=None):
    ...     step_1_count(nr)
    ... '''
    >>> parts = lesson_parts(src)
    >>> parts.imports, parts.parts[0]
    ('import math', 'N = 3')
    >>> step = parts.steps[0]
    >>> step.title, step.claims
    ('Count to N', ('N is `N`',))
    """
    tree = ast.parse(source)
    chunks = [c for c in _chunks(tree, source) if not _is_skipped(c.node)]
    imports = [c for c in chunks if isinstance(c.node, (ast.Import, ast.ImportFrom))]
    rest = [c for c in chunks if c not in imports]
    steps = {
        c.node.name: c
        for c in rest
        if isinstance(c.node, ast.FunctionDef) and _STEP_RE.match(c.node.name)
    }
    order = [n for n in _main_order(tree) if n in steps] or sorted(
        steps,
        key=lambda n: int(_STEP_RE.match(n).group(1)),  # type: ignore[union-attr]
    )
    helpers = [c for c in rest if c not in steps.values()]
    done: set[int] = set()
    parts: list[Step | str] = []

    def emit_helpers(upto: int, needed: set[str]) -> None:
        """Helpers before source line ``upto``, and any later ones needed."""
        batch = [
            c
            for c in helpers
            if id(c) not in done and (c.node.lineno < upto or c.defines & needed)
        ]
        for c in batch:
            done.add(id(c))
        if batch:
            parts.append("\n".join(c.source for c in batch).strip("\n"))

    for name in order:
        chunk = steps[name]
        emit_helpers(chunk.node.lineno, _closure(chunk, helpers))
        fn = cast(ast.FunctionDef, chunk.node)
        parts.append(_step(fn, source, chunk.source.strip("\n")))
    emit_helpers(10**9, set())
    return LessonParts(
        docstring=ast.get_docstring(tree) or "",
        imports="\n".join(c.source for c in imports).strip("\n"),
        parts=tuple(parts),
    )


def _closure(chunk: _Chunk, helpers: list[_Chunk]) -> set[str]:
    """Every top-level name ``chunk`` needs, through the helpers it calls."""
    needed, todo = set(), set(chunk.uses)
    while todo:
        name = todo.pop()
        needed.add(name)
        for h in helpers:
            if name in h.defines:
                todo |= h.uses - needed
    return needed


def template_parts(source: str) -> tuple[str, str]:
    """An exercise template as (task in Markdown, code without the docstring).

    The docstring's "Grade it" paragraph (a ``sandbox grade`` command) is
    dropped: the notebook's grading cell replaces it.
    """
    tree = ast.parse(source)
    doc = ast.get_docstring(tree) or ""
    doc = re.split(r"\n\s*Grade it\b", doc, maxsplit=1)[0]
    first = tree.body[0]
    has_doc = isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant)
    lines = source.splitlines()
    start = (first.end_lineno or 0) if has_doc else 0
    return rst_to_markdown(doc), "\n".join(lines[start:]).strip("\n")
