"""No reference in the repository points at a file or module that does not exist.

Two kinds of reference are read from the code (``sandbox/``, ``tests/``,
``lessons/``), the documentation (``docs/*.md``, ``README.md``) and
``pyproject.toml``:

* dotted names ``sandbox.x.y``: each must resolve, as a module import followed
  by attribute look-ups (``sandbox.plot.robot``: the module ``sandbox.plot``,
  then its attribute ``robot``);
* document and file paths: ``NAME.md`` (at the top of the repository or in
  ``docs/``) and paths below ``docs/``, ``tests/``, ``lessons/``, ``urdf/`` and
  ``sandbox/``: each must exist.  A path with a placeholder
  (``lessons/exercises/exNN_<topic>.py``, ``{name}``, ``*``) is checked up to
  the placeholder.

Deliberate exceptions are listed in :data:`ALLOWED`, each with its reason.
"""

from __future__ import annotations

import dataclasses
import importlib
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: References that are meant not to resolve, with the reason.
ALLOWED = {
    # Not a document: the notebook builder's method cells.md(...).
    "cells.md": "sandbox/notebooks/_build.py: the _Cells.md method",
    # Illustrative names in the statement of the layering rule.
    "sandbox/P/_m.py": "layering rule: P stands for any package",
    "sandbox/P/Q/_m.py": "layering rule: P, Q stand for any packages",
    "sandbox/_m.py": "layering rule: any top-level private module",
    "sandbox/P/": "layering rule: P stands for any package",
    "sandbox/P/_q/": "layering rule: a private sub-package of P",
    "sandbox.grading._x.y": "tests/test_layering.py: a made-up private module",
    "lessons/lNN_topic.py": "the naming pattern of the lesson files",
    "sandbox/cli/NAME.py": "where a new CLI command goes",
    # Written by `sandbox lesson all --out DIR` into DIR, not part of the tree.
    "index.md": "lesson index written into the output folder",
}

#: Files whose text is scanned.  This file is left out: it names references
#: that do not exist on purpose (in ALLOWED and in its own docstring).
SCANNED = sorted(
    p
    for pattern in (
        "sandbox/**/*.py",
        "tests/**/*.py",
        "lessons/**/*.py",
        "docs/*.md",
        "README.md",
        "pyproject.toml",
    )
    for p in ROOT.glob(pattern)
    if p != Path(__file__).resolve()
)

DOTTED = re.compile(r"(?<![\w./-])sandbox(?:\.[A-Za-z_]\w*)+")
PATH = re.compile(
    r"(?<![\w./<{-])"
    r"((?:docs|tests|lessons|urdf|sandbox)/[\w./-]*[\w/]|[\w-]+\.md)"
    r"(?![\w<{*])"
)


def references(pattern: re.Pattern[str]) -> dict[str, list[str]]:
    """Each reference found, with the places (``file:line``) it occurs."""
    found: dict[str, list[str]] = {}
    for path in SCANNED:
        rel = path.relative_to(ROOT).as_posix()
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            for m in pattern.finditer(line):
                ref = m.group(1) if m.groups() else m.group(0)
                found.setdefault(ref.rstrip("."), []).append(f"{rel}:{n}")
    return found


def resolves(dotted: str) -> bool:
    """Whether ``dotted`` is a module, or a module followed by attributes."""
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        name = ".".join(parts[:i])
        try:
            obj = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name is not None and name.startswith(exc.name):
                continue  # ``name`` (or its parent) is not a module: try shorter
            raise
        where = getattr(obj, "__file__", None)
        if where is not None and not Path(where).resolve().is_relative_to(ROOT):
            return False  # found in another checkout (an editable install): not here
        for attr in parts[i:]:
            fields = (
                {f.name for f in dataclasses.fields(obj)}
                if isinstance(obj, type) and dataclasses.is_dataclass(obj)
                else set()
            )
            if attr in fields:
                return True  # a dataclass field (an instance attribute)
            if not hasattr(obj, attr):
                return False
            obj = getattr(obj, attr)
        return True
    return False


def exists(ref: str) -> bool:
    if "/" in ref:
        return (ROOT / ref).exists()
    return (ROOT / ref).is_file() or (ROOT / "docs" / ref).is_file()


def _report(bad: dict[str, list[str]]) -> str:
    return "\n".join(f"{ref}  ({', '.join(where[:3])})" for ref, where in bad.items())


def test_scanned_files_and_references_are_found():
    """A guard against scanning nothing (a wrong glob or regular expression)."""
    assert {"README.md", "docs/conventions.md"} <= {
        p.relative_to(ROOT).as_posix() for p in SCANNED
    }
    assert "sandbox.dh.convert" in references(DOTTED)
    assert "docs/architecture.md" in references(PATH)


@pytest.mark.parametrize(
    ("ref", "ok"),
    [
        ("sandbox.dh", True),
        ("sandbox.plot.robot", True),
        ("sandbox.ik.IKResult.success", True),  # a dataclass field
        ("sandbox.lesson.Narrator", True),
        ("sandbox.nosuchmodule", False),
        ("sandbox.dh.nosuchname", False),
    ],
)
def test_resolver(ref, ok):
    assert resolves(ref) is ok


def test_path_pattern():
    text = (
        "see docs/contract.md, tests/grading/wrong/{name}.py and "
        "lessons/exercises/exNN_<topic>.py, not dh-sandbox/tests/x nor out/index.md"
    )
    assert [m.group(1) for m in PATH.finditer(text)] == [
        "docs/contract.md",
        "tests/grading/wrong",  # checked up to the placeholder
        "lessons/exercises",
    ]


def test_every_dotted_sandbox_name_resolves():
    bad = {
        ref: where
        for ref, where in references(DOTTED).items()
        if ref not in ALLOWED and not resolves(ref)
    }
    assert not bad, "names that do not resolve:\n" + _report(bad)


def test_every_referenced_path_exists():
    bad = {
        ref: where
        for ref, where in references(PATH).items()
        if ref not in ALLOWED and not exists(ref)
    }
    assert not bad, "paths that do not exist:\n" + _report(bad)


def test_allowlist_has_no_stale_entries():
    """An exception that now resolves (or is no longer cited) is removed."""
    dotted, paths = references(DOTTED), references(PATH)
    cited = set(dotted) | set(paths)
    stale = [r for r in ALLOWED if r not in cited]
    resolved = [r for r in ALLOWED if r in dotted and resolves(r)]
    resolved += [r for r in ALLOWED if r in paths and exists(r)]
    assert not stale and not resolved, (stale, resolved)
