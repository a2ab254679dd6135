"""The layering of ``sandbox/``: no import circle, private modules stay private.

The rules (``docs/architecture.md``, "The layering rule"):

(a) the module-level imports of ``sandbox/`` form no circle (imports inside a
    function and under ``if TYPE_CHECKING:`` run later, so they cannot make a
    module see another half-initialised; they are left out of (a));
(b) a private module ``sandbox/P/_m.py`` (or ``sandbox/P/Q/_m.py``, or any
    module below a private package ``sandbox/P/_q/``) is imported, at any level,
    only from inside ``sandbox/P/``; a top-level ``sandbox/_m.py`` may be
    imported from anywhere in ``sandbox/``.

The graph is read with :mod:`ast`, nothing is imported: ``import a.b``,
``from a import b`` where ``b`` is a submodule, ``from a.b import name``, and
relative imports, at module level and inside functions.  The checker is
tested on small synthetic package trees, so that it can fail.
"""

from __future__ import annotations

import ast
import textwrap
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Edge:
    """``src`` imports ``dst`` (dotted module names) at ``path:line``."""

    src: str
    dst: str
    path: str
    line: int
    module_level: bool

    def __str__(self) -> str:
        where = "module level" if self.module_level else "inside a function"
        return f"{self.src} -> {self.dst}  ({self.path}:{self.line}, {where})"


def modules_of(package_dir: Path) -> dict[str, Path]:
    """Every module below ``package_dir`` by dotted name (packages by name)."""
    top = package_dir.name
    found: dict[str, Path] = {}
    for path in sorted(package_dir.rglob("*.py")):
        parts = [top, *path.relative_to(package_dir).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts = parts[:-1]
        found[".".join(parts)] = path
    return found


def _is_package(name: str, path: Path) -> bool:
    return path.name == "__init__.py"


def _resolve_base(src: str, is_pkg: bool, module: str | None, level: int) -> str:
    """The absolute module a ``from ... import`` names."""
    if level == 0:
        return module or ""
    package = src.split(".") if is_pkg else src.split(".")[:-1]
    base = package[: len(package) - (level - 1)]
    return ".".join([*base, module] if module else base)


class _Collector(ast.NodeVisitor):
    def __init__(self, src: str, is_pkg: bool, path: str, modules: set[str]):
        self.src, self.is_pkg, self.path, self.modules = src, is_pkg, path, modules
        self.edges: list[Edge] = []
        self.depth = 0  # functions and TYPE_CHECKING blocks entered

    def _add(self, dst: str, node: ast.stmt) -> None:
        edge = Edge(self.src, dst, self.path, node.lineno, self.depth == 0)
        if dst in self.modules and dst != self.src and edge not in self.edges:
            self.edges.append(edge)

    def _later(self, node: ast.AST) -> None:
        self.depth += 1
        self.generic_visit(node)
        self.depth -= 1

    visit_FunctionDef = visit_AsyncFunctionDef = visit_Lambda = _later

    def visit_If(self, node: ast.If) -> None:
        test = node.test
        name = test.attr if isinstance(test, ast.Attribute) else None
        name = test.id if isinstance(test, ast.Name) else name
        if name == "TYPE_CHECKING":
            self.depth += 1
            for child in node.body:
                self.visit(child)
            self.depth -= 1
            for child in node.orelse:
                self.visit(child)
        else:
            self.generic_visit(node)

    def visit_Import(self, node: ast.Import) -> None:
        for alias in node.names:
            self._add(alias.name, node)

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        base = _resolve_base(self.src, self.is_pkg, node.module, node.level)
        for alias in node.names:
            sub = f"{base}.{alias.name}"
            self._add(sub if sub in self.modules else base, node)


def import_edges(package_dir: Path) -> list[Edge]:
    """All imports between modules of the package at ``package_dir``."""
    modules = modules_of(package_dir)
    names = set(modules)
    edges: list[Edge] = []
    for name, path in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        rel = path.relative_to(package_dir.parent).as_posix()
        collector = _Collector(name, _is_package(name, path), rel, names)
        collector.visit(tree)
        edges += collector.edges
    return edges


def circles(edges: list[Edge]) -> list[list[Edge]]:
    """The module-level edges inside each strongly connected component."""
    graph: dict[str, set[str]] = {}
    for e in edges:
        if e.module_level:
            graph.setdefault(e.src, set()).add(e.dst)
            graph.setdefault(e.dst, set())
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components: list[set[str]] = []

    def connect(v: str) -> None:  # Tarjan (1972); the graph is small
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.add(w)
                if w == v:
                    break
            if len(comp) > 1:
                components.append(comp)

    for v in sorted(graph):
        if v not in index:
            connect(v)
    return [
        [e for e in edges if e.module_level and e.src in c and e.dst in c]
        for c in components
    ]


def private_owner(module: str) -> str | None:
    """The package a private module belongs to, or None when it may go anywhere.

    ``top.P._m`` and ``top.P.Q._m`` belong to ``top.P``; ``top._m`` (and a
    public module) may be imported from anywhere in ``top``.
    """
    parts = module.split(".")
    private = [i for i, p in enumerate(parts) if i > 0 and p.startswith("_")]
    if not private or private[0] == 1:
        return None
    return ".".join(parts[:2])


def private_violations(edges: list[Edge]) -> list[Edge]:
    """Imports of a private module from outside the package that owns it."""
    bad = []
    for e in edges:
        owner = private_owner(e.dst)
        if owner is not None and not (e.src == owner or e.src.startswith(owner + ".")):
            bad.append(e)
    return bad


def layering_problems(package_dir: Path) -> list[str]:
    """One readable line per offending edge; empty when the layering holds."""
    edges = import_edges(package_dir)
    lines = []
    for comp in circles(edges):
        members = sorted({e.src for e in comp})
        lines.append(f"import circle among {', '.join(members)}:")
        lines += [f"    {e}" for e in comp]
    bad = private_violations(edges)
    if bad:
        lines.append("private modules imported from another package:")
        lines += [f"    {e}" for e in bad]
    return lines


# -- the checker on synthetic trees ------------------------------------------------


def write_tree(root: Path, files: dict[str, str]) -> Path:
    for rel, text in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text), encoding="utf-8")
    return root / "pkg"


LEGAL = {
    "pkg/__init__.py": "from pkg import errors\n",
    "pkg/errors.py": "",
    "pkg/_io.py": "import os\n",
    "pkg/a/__init__.py": "from pkg.a._impl import f\nfrom . import _more\n",
    "pkg/a/_impl.py": "from pkg._io import os\nfrom pkg.errors import *  # noqa\n",
    "pkg/a/_more.py": "from ._impl import f\n",
    "pkg/a/sub/__init__.py": "from pkg.a import _impl\n",
    "pkg/b/__init__.py": """
        from typing import TYPE_CHECKING
        from pkg.a import f
        from pkg import _io
        if TYPE_CHECKING:
            from pkg.b import user
        """,
    "pkg/b/user.py": "import pkg.b\n\ndef g():\n    import pkg.a\n",
}


def test_checker_accepts_a_legal_tree(tmp_path):
    pkg = write_tree(tmp_path, LEGAL)
    assert layering_problems(pkg) == []
    edges = {(e.src, e.dst, e.module_level) for e in import_edges(pkg)}
    # What the parser must see for the rules to mean anything:
    assert ("pkg.a", "pkg.a._more", True) in edges  # from . import submodule
    assert ("pkg.a._more", "pkg.a._impl", True) in edges  # relative from-import
    assert ("pkg.a.sub", "pkg.a._impl", True) in edges  # from a package's child
    assert ("pkg.b.user", "pkg.a", False) in edges  # inside a function
    assert ("pkg.b", "pkg.b.user", False) in edges  # under TYPE_CHECKING


def test_checker_finds_a_circle(tmp_path):
    files = dict(LEGAL)
    files["pkg/errors.py"] = "from pkg.b.user import g\n"
    pkg = write_tree(tmp_path, files)
    problems = layering_problems(pkg)
    text = "\n".join(problems)
    assert problems and problems[0].startswith("import circle among"), text
    assert "pkg.errors -> pkg.b.user  (pkg/errors.py:1, module level)" in text
    assert "pkg.b.user -> pkg.b " in text and "pkg.b -> pkg.a " in text


def test_checker_ignores_a_circle_closed_inside_a_function(tmp_path):
    files = dict(LEGAL)
    files["pkg/errors.py"] = "def late():\n    from pkg.b.user import g\n"
    assert layering_problems(write_tree(tmp_path, files)) == []


@pytest.mark.parametrize(
    ("importer", "text", "edge"),
    [
        ("pkg/b/user.py", "from pkg.a._impl import f\n", "pkg.b.user -> pkg.a._impl"),
        ("pkg/b/user.py", "from pkg.a import _more\n", "pkg.b.user -> pkg.a._more"),
        ("pkg/b/user.py", "import pkg.a._impl as i\n", "pkg.b.user -> pkg.a._impl"),
        ("pkg/b/user.py", "def h():\n    from ..a import _impl\n", "-> pkg.a._impl"),
        ("pkg/errors.py", "from pkg.a.sub import _deep\n", "errors -> pkg.a.sub._deep"),
    ],
)
def test_checker_finds_a_private_import_across_packages(tmp_path, importer, text, edge):
    files = dict(LEGAL, **{"pkg/a/sub/_deep.py": ""})
    files[importer] = text
    problems = layering_problems(write_tree(tmp_path, files))
    assert "private modules imported from another package:" in problems, problems
    assert any(edge in line for line in problems), problems


def test_private_owner():
    assert private_owner("sandbox._io") is None
    assert private_owner("sandbox.units") is None
    assert private_owner("sandbox.dh._chain") == "sandbox.dh"
    assert private_owner("sandbox.grading.exercises._common") == "sandbox.grading"
    assert private_owner("sandbox.grading._x.y") == "sandbox.grading"


# -- the real tree -----------------------------------------------------------------


def test_sandbox_sees_its_modules():
    """The parser reads the real tree (a guard against testing nothing)."""
    edges = import_edges(ROOT / "sandbox")
    assert len(modules_of(ROOT / "sandbox")) > 60
    assert any(e.dst == "sandbox.dh" and e.src.startswith("sandbox.ik") for e in edges)


def test_sandbox_layering():
    problems = layering_problems(ROOT / "sandbox")
    print("\n".join(problems))
    assert not problems, "\n" + "\n".join(problems)
