"""The runner of ``sandbox lesson``: find, select and run lessons; the index.

Private to :mod:`sandbox.lesson` (which re-exports the public names).  It
finds the lesson modules (``lessons.lNN_*``, in number order) without
importing them or their package: the package is located with
:func:`importlib.util.find_spec` and each lesson's docstring is read from its
source with :mod:`ast`.  It runs one or all through their own ``main``,
prints a progress line and a summary table, and writes ``index.md`` and a
static ``index.html`` (images inline, relative paths) into the output folder.
"""

from __future__ import annotations

import ast
import html
import importlib
import importlib.util
import json
import pkgutil
import re
import sys
import time
import traceback
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from sandbox._checks import check_out_dir
from sandbox._io import atomic_write_text
from sandbox.errors import SandboxError
from sandbox.lesson._docstring import parse_docstring
from sandbox.lesson._narrator import DEFAULT_SEED, SUMMARY_FILE, TRANSCRIPT_FILE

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
    try:
        spec = importlib.util.find_spec(package)
    except (ImportError, ValueError):
        spec = None
    if spec is None or not spec.submodule_search_locations:
        raise SandboxError(
            f"the lessons package {package!r} is not installed; reinstall dh-sandbox"
        )
    found = []
    for mod in pkgutil.iter_modules(spec.submodule_search_locations):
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


def _read_summary(folder: Path) -> dict[str, Any] | None:
    try:
        return json.loads((folder / SUMMARY_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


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
    failed; the others still run.
    """
    out_root = check_out_dir(out_root)
    stream = stream or sys.stdout
    runs = []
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
        summary = _read_summary(folder) or {}
        runs.append(
            LessonRun(
                info=info,
                exit_code=code if summary or code else 1,
                checks_passed=int(summary.get("checks_passed", 0)),
                checks_total=int(summary.get("checks_total", 0)),
                images=len(summary.get("images", [])),
                seconds=seconds,
                error=error or ("" if summary else "no summary written"),
            )
        )
    return runs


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


# -- the index --------------------------------------------------------------------
_LITERAL_RE = re.compile(r"``(.+?)``")


def _md(text: str) -> str:
    """Docstring text for Markdown: RST ``literals`` become `code`."""
    return _LITERAL_RE.sub(r"`\1`", text)


def _html(text: str) -> str:
    """Docstring text for HTML: escaped, RST ``literals`` become <code>."""
    return _LITERAL_RE.sub(r"<code>\1</code>", html.escape(text))


def write_index(
    out_root: str | Path, lessons: Sequence[LessonInfo]
) -> tuple[Path, Path]:
    """Write ``index.md`` and ``index.html`` for every lesson that has run there.

    Lessons are listed in order with their goals, the MATLAB habit, the checks
    and the images (inline in the HTML, relative paths), read back from each
    lesson's ``summary.json``; a lesson not run yet is listed as such.
    """
    out_root = check_out_dir(out_root)
    md = ["# dh-sandbox lessons", ""]
    md.append("Run them all with `sandbox lesson all --out DIR`; one with ")
    md.append("`sandbox lesson N`. Every number below was computed during the run.")
    body = []
    for info in lessons:
        summary = _read_summary(out_root / info.slug)
        heading = f"Lesson {info.number}: {info.title}"
        md += ["", f"## {heading}", ""]
        body.append(f'<section id="{info.slug}"><h2>{html.escape(heading)}</h2>')
        if info.goals:
            md += [f"- {_md(g)}" for g in info.goals] + [""]
            items = "".join(f"<li>{_html(g)}</li>" for g in info.goals)
            body.append(f"<p>Learning goals:</p><ul>{items}</ul>")
        if info.habit:
            md += [f"*MATLAB habit unlearned:* {_md(info.habit)}", ""]
            body.append(f"<p><em>MATLAB habit unlearned:</em> {_html(info.habit)}</p>")
        command = f"sandbox lesson {info.number}"
        if summary is None:
            md.append(f"Not run yet: `{command}`.")
            body.append(f"<p>Not run yet: <code>{command}</code>.</p></section>")
            continue
        verdict = (
            f"{summary['checks_passed']}/{summary['checks_total']} checks passed, "
            f"{len(summary['images'])} image(s), {summary['seconds']:.1f} s, "
            f"seed {summary['seed']}{' (quick)' if summary.get('quick') else ''}"
        )
        transcript = f"{info.slug}/{TRANSCRIPT_FILE}"
        md.append(f"{verdict}. Narrative: [{TRANSCRIPT_FILE}]({transcript}).")
        body.append(
            f"<p>{html.escape(verdict)}. Narrative: "
            f'<a href="{html.escape(transcript)}">{TRANSCRIPT_FILE}</a>.</p>'
        )
        for image in summary["images"]:
            rel = f"{info.slug}/{image['file']}"
            md += ["", f"![{image['caption']}]({rel})", f"*{image['caption']}*"]
            body.append(
                f'<figure><img src="{html.escape(rel)}" '
                f'alt="{html.escape(image["caption"])}">'
                f"<figcaption>{html.escape(image['caption'])}</figcaption></figure>"
            )
        md += ["", "Claims checked:", ""]
        claim_items = []
        for c in summary["checks"]:
            mark = "pass" if c["passed"] else "FAIL"
            md.append(f"- [{mark}] {c['claim']}")
            claim_items.append(
                f'<li class="{mark.lower()}">[{mark}] {html.escape(c["claim"])}</li>'
            )
        body.append(
            "<details><summary>Claims checked</summary><ul>" + "".join(claim_items)
        )
        body.append("</ul></details></section>")
    page = (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        "<title>dh-sandbox lessons</title><style>"
        "body{font-family:sans-serif;max-width:60em;margin:auto;padding:1em}"
        "img{max-width:100%;border:1px solid #ccc}figure{margin:1em 0}"
        "figcaption{font-style:italic}.fail{color:#b00}"
        "</style></head><body><h1>dh-sandbox lessons</h1>"
        "<p>Run them all with <code>sandbox lesson all --out DIR</code>. Every "
        "number was computed during the run.</p>\n"
        + "\n".join(body)
        + "\n</body></html>\n"
    )
    md_path = atomic_write_text(out_root / "index.md", "\n".join(md) + "\n")
    html_path = atomic_write_text(out_root / "index.html", page)
    return md_path, html_path
