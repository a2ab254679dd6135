"""The runner of ``sandbox lesson``: find, select and run lessons; the index.

Private to :mod:`sandbox.lesson` (which re-exports the public names).  It
finds the lesson modules (``lessons.lNN_*``, in number order) without
importing them or their package: the package is located with
:func:`importlib.util.find_spec` and each lesson's docstring is read from its
source with :mod:`ast`.  It runs one or all through their own ``main``,
prints a progress line and a summary table; ``_handout`` writes the index.
"""

from __future__ import annotations

import ast
import importlib
import importlib.util
import pkgutil
import re
import sys
import time
import traceback
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from sandbox._checks import check_out_dir
from sandbox.errors import SandboxError
from sandbox.lesson._docstring import parse_docstring
from sandbox.lesson._handout import read_summary
from sandbox.lesson._narrator import DEFAULT_SEED, SUMMARY_FILE

#: The package the lessons are modules of (``python -m lessons.l01_units``).
LESSONS_PACKAGE = "lessons"

_LESSON_RE = re.compile(r"^l(\d{2})_[a-z0-9_]+$")


@dataclass(frozen=True)
class LessonInfo:
    """A lesson module found by :func:`discover`."""

    number: int
    slug: str  # "l01_units"
    module: str  # "lessons.l01_units"
    title: str
    goals: tuple[str, ...]
    habit: str


def package_folders(package: str = LESSONS_PACKAGE) -> list[str]:
    """The folders of the lessons package, located without importing it.

    Raises
    ------
    SandboxError
        When the package cannot be found.
    """
    try:
        spec = importlib.util.find_spec(package)
    except (ImportError, ValueError):
        spec = None
    if spec is None or not spec.submodule_search_locations:
        raise SandboxError(
            f"the lessons package {package!r} is not installed; reinstall dh-sandbox"
        )
    return list(spec.submodule_search_locations)


def discover(package: str = LESSONS_PACKAGE) -> list[LessonInfo]:
    """The lesson modules ``<package>.lNN_*``, in number order.

    The package is located with :func:`importlib.util.find_spec` and its
    folder listed, and titles and goals are read from each source with
    :mod:`ast`, so discovering imports (or runs) neither the package nor
    any lesson.

    Raises
    ------
    SandboxError
        When the package cannot be found.
    """
    found = []
    for mod in pkgutil.iter_modules(package_folders(package)):
        m = _LESSON_RE.match(mod.name)
        if not m or mod.ispkg:
            continue
        name = f"{package}.{mod.name}"
        parsed = parse_docstring(_module_docstring(mod, name))
        found.append(
            LessonInfo(
                number=int(m.group(1)),
                slug=mod.name,
                module=name,
                title=parsed["title"] or mod.name,
                goals=tuple(parsed["goals"]),
                habit=parsed["habit"],
            )
        )
    return sorted(found, key=lambda info: (info.number, info.slug))


def _module_docstring(mod: pkgutil.ModuleInfo, name: str) -> str:
    """The docstring of a module found by pkgutil, read from its source."""
    find = getattr(mod.module_finder, "find_spec", None)
    spec = find(name) if find is not None else None
    if spec is None or not (spec.origin and spec.origin.endswith(".py")):
        return ""
    source = Path(spec.origin).read_text(encoding="utf-8")
    return ast.get_docstring(ast.parse(source)) or ""


def select(which: str, lessons: Sequence[LessonInfo]) -> list[LessonInfo]:
    """Lessons named by ``which``: ``"all"``, a number (``"3"``) or a slug."""
    if which == "all":
        return list(lessons)
    picked = [
        info
        for info in lessons
        if which in (info.slug, info.module)
        or (which.isdigit() and int(which) == info.number)
    ]
    if not picked:
        available = ", ".join(str(info.number) for info in lessons) or "none"
        raise SandboxError(
            f"no lesson {which!r}; available: {available} or 'all' "
            "(see 'sandbox lesson --list')"
        )
    return picked


@dataclass(frozen=True)
class LessonRun:
    """What one lesson run produced, for the summary table."""

    info: LessonInfo
    exit_code: int
    checks_passed: int
    checks_total: int
    images: int
    seconds: float
    error: str = ""


def run_lessons(
    lessons: Sequence[LessonInfo],
    out_root: str | Path,
    *,
    seed: int = DEFAULT_SEED,
    quiet: bool = False,
    quick: bool = False,
    stream: TextIO | None = None,
) -> list[LessonRun]:
    """Run lessons in order through their ``main``, each into ``out_root/<slug>``.

    A lesson that raises is reported (traceback on stderr) and counted as
    failed; the others still run.  :func:`iter_lessons` yields each run as
    it finishes (so an interrupted run still knows what finished).
    """
    return list(
        iter_lessons(
            lessons, out_root, seed=seed, quiet=quiet, quick=quick, stream=stream
        )
    )


def iter_lessons(
    lessons: Sequence[LessonInfo],
    out_root: str | Path,
    *,
    seed: int = DEFAULT_SEED,
    quiet: bool = False,
    quick: bool = False,
    stream: TextIO | None = None,
) -> Iterator[LessonRun]:
    """:func:`run_lessons`, one :class:`LessonRun` at a time as each finishes.

    ``KeyboardInterrupt`` is not caught: the caller sees it after the runs
    already yielded.
    """
    out_root = check_out_dir(out_root)
    stream = stream or sys.stdout
    for k, info in enumerate(lessons, start=1):
        stream.write(
            f"[{k}/{len(lessons)}] lesson {info.number}: {info.title} ({info.slug})\n"
        )
        stream.flush()
        folder = out_root / info.slug
        argv = ["--out", str(folder), "--seed", str(seed)]
        argv += ["--quiet"] * quiet + ["--quick"] * quick
        t0 = time.perf_counter()
        error = ""
        try:
            (folder / SUMMARY_FILE).unlink(missing_ok=True)
            code = int(importlib.import_module(info.module).main(argv))
        except Exception as exc:  # noqa: BLE001 - report and go on with the next
            traceback.print_exc(file=sys.stderr)
            code, error = 1, f"{type(exc).__name__}: {exc}"
        seconds = time.perf_counter() - t0
        summary = read_summary(folder) or {}
        yield LessonRun(
            info=info,
            exit_code=code if summary or code else 1,
            checks_passed=int(summary.get("checks_passed", 0)),
            checks_total=int(summary.get("checks_total", 0)),
            images=len(summary.get("images", [])),
            seconds=seconds,
            error=error or ("" if summary else "no summary written"),
        )


def format_table(runs: Sequence[LessonRun]) -> str:
    """The summary table: lesson, checks passed, images, seconds, and a total."""
    rows = [f"{'lesson':<28} {'checks':>9} {'images':>6} {'seconds':>8}  result"]
    for run in runs:
        result = "ok" if run.exit_code == 0 else (run.error or "FAILED")
        rows.append(
            f"{run.info.number:>2} {run.info.slug:<25} "
            f"{run.checks_passed:>4}/{run.checks_total:<4} {run.images:>6} "
            f"{run.seconds:>8.1f}  {result}"
        )
    passed = sum(r.checks_passed for r in runs)
    total = sum(r.checks_total for r in runs)
    failed = sum(r.exit_code != 0 for r in runs)
    rows.append(
        f"{'total':<28} {passed:>4}/{total:<4} {sum(r.images for r in runs):>6} "
        f"{sum(r.seconds for r in runs):>8.1f}  "
        + ("ok" if failed == 0 else f"{failed} lesson(s) failed")
    )
    return "\n".join(rows)
