"""Guided lessons: the :class:`Narrator` and the runner of ``sandbox lesson``.

A lesson (``lessons/lNN_topic.py``) is a handful of step functions that each
take a :class:`Narrator`.  The sandbox does the maths; the lesson explains it
through the narrator:

* ``nr.step(title)`` opens a numbered step;
* ``nr.say(text)`` prints a wrapped paragraph, ``nr.block(text)`` a verbatim one;
* ``nr.show_value(name, value, unit="m")`` prints a rounded value with its unit;
* ``nr.save(fig, "frames.png", caption=...)`` writes a figure atomically into
  the lesson's folder and records it for the index;
* ``nr.check(condition, claim)`` records and prints a claim with a tick or a
  cross.  It never raises: the lesson goes on, and ``nr.finish()`` returns 1.

``nr.finish()`` prints the summary, writes ``summary.json`` and
``transcript.txt`` next to the images, and returns the exit code.

The runner half of the module finds the lesson modules (``lessons.lNN_*``,
in number order), runs one or all through their own ``main``, prints a
progress line and a summary table, and writes ``index.md`` and a static
``index.html`` (images inline, relative paths) into the output folder.

This module and ``sandbox.cli`` are the only places in ``sandbox`` that print.
"""

from __future__ import annotations

import argparse
import ast
import html
import importlib
import importlib.util
import io
import json
import pkgutil
import re
import sys
import textwrap
import time
import traceback
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from sandbox._checks import check_out_dir, check_rng
from sandbox._io import atomic_write_bytes, atomic_write_text
from sandbox.errors import SandboxError

__all__ = [
    "DEFAULT_SEED",
    "Narrator",
    "LessonInfo",
    "LessonRun",
    "discover",
    "select",
    "run_lessons",
    "write_index",
    "parse_docstring",
]

#: Seed used when ``--seed`` is not given, so two runs print the same numbers.
DEFAULT_SEED = 20261214
#: Width of the printed narrative.
WIDTH = 88
#: Name of the per-lesson record read back by the runner and the index.
SUMMARY_FILE = "summary.json"
TRANSCRIPT_FILE = "transcript.txt"

_LESSON_RE = re.compile(r"^l(\d{2})_[a-z0-9_]+$")
_TITLE_PREFIX_RE = re.compile(r"^Lesson\s+\d+\s*[:.\-\u2013\u2014]\s*", re.IGNORECASE)


def _marks(stream: TextIO) -> tuple[str, str]:
    """Tick and cross, or ASCII stand-ins if the stream cannot encode them."""
    encoding = getattr(stream, "encoding", None) or "ascii"
    try:
        "\u2713\u2717".encode(encoding)
    except (UnicodeEncodeError, LookupError):
        return "[ok]", "[FAIL]"
    return "\u2713", "\u2717"


def format_value(value: Any, digits: int = 4) -> str:
    """A value for people: floats with ``digits`` significant digits, arrays rounded.

    Examples
    --------
    >>> format_value(0.000123456)
    '0.0001235'
    >>> format_value([1.0, -1e-17, 2.5])
    '[1, 0, 2.5]'
    """
    if isinstance(value, (bool, np.bool_, str)):
        return str(value)
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    arr = np.asarray(value)
    if arr.dtype.kind in "iub":
        return np.array2string(arr, separator=", ", max_line_width=WIDTH - 8)
    if arr.dtype.kind not in "fc":
        return str(value)
    if arr.ndim == 0:
        return f"{float(arr):.{digits}g}"
    scale = float(np.max(np.abs(arr[np.isfinite(arr)]), initial=0.0))
    cleaned = np.where(np.abs(arr) < 1e-12 * max(scale, 1.0), 0.0, arr) + 0.0
    return np.array2string(
        cleaned,
        separator=", ",
        max_line_width=WIDTH - 8,
        formatter={"float_kind": lambda x: f"{x:.{digits}g}"},
    )


@dataclass
class Narrator:
    """The voice of a lesson: numbered steps, values with units, images, checks.

    Parameters
    ----------
    out_dir : str or Path
        Folder for this lesson's images and records (created if needed).
    lesson : str
        Module name, such as ``"l01_units"``.
    title : str
        Lesson title, printed as the header.
    seed : int
        Seed of :attr:`rng`, the lesson's only source of randomness.
    quiet : bool
        Print only failed checks and the final line.
    quick : bool
        Ask the lesson for smaller sample sizes (tests); lessons read it.
    stream : text stream, optional
        Where to print; default ``sys.stdout`` at the time of printing.
    """

    out_dir: Path | str
    lesson: str = "lesson"
    title: str = ""
    seed: int = DEFAULT_SEED
    quiet: bool = False
    quick: bool = False
    stream: TextIO | None = None
    checks: list[dict[str, Any]] = field(default_factory=list, init=False)
    images: list[dict[str, Any]] = field(default_factory=list, init=False)
    files: list[str] = field(default_factory=list, init=False)
    _lines: list[str] = field(default_factory=list, init=False, repr=False)
    _step: int = field(default=0, init=False, repr=False)
    _step_title: str = field(default="", init=False, repr=False)
    _t0: float = field(default_factory=time.perf_counter, init=False, repr=False)

    def __post_init__(self) -> None:
        self.out_dir = check_out_dir(self.out_dir)
        self.rng = check_rng(self.seed)
        if self.title:
            self._emit(self.title, rule="=")
            self._emit(f"(seed {self.seed}{', quick mode' if self.quick else ''})")

    # -- building blocks --------------------------------------------------------
    def _emit(self, text: str, *, rule: str = "", force: bool = False) -> None:
        lines = text.split("\n")
        if rule:
            lines.append(rule * min(WIDTH, max(len(line) for line in lines)))
        self._lines.extend(lines)
        if self.quiet and not force:
            return
        stream = self.stream or sys.stdout
        stream.write("\n".join(lines) + "\n")
        stream.flush()

    def step(self, title: str) -> None:
        """Open the next numbered step."""
        self._step += 1
        self._step_title = title
        self._emit("")
        self._emit(f"Step {self._step}. {title}", rule="-")

    def say(self, text: str) -> None:
        """Print a paragraph (dedented, re-wrapped; blank lines split paragraphs)."""
        paragraphs = textwrap.dedent(text).strip().split("\n\n")
        wrapped = [
            textwrap.fill(" ".join(p.split()), width=WIDTH, break_on_hyphens=False)
            for p in paragraphs
        ]
        self._emit("\n\n".join(wrapped))

    def block(self, text: str) -> None:
        """Print preformatted text (formulas, tables) as it is, indented."""
        body = textwrap.dedent(text).strip("\n")
        self._emit(textwrap.indent(body, "    "))

    def show_value(
        self, name: str, value: Any, unit: str = "", *, digits: int = 4
    ) -> str:
        """Print ``name = value unit`` rounded to ``digits`` significant digits.

        Arrays are printed below the name.  Returns the text printed.
        """
        text = format_value(value, digits)
        suffix = f" {unit}" if unit else ""
        if "\n" in text:
            line = f"  {name}{' [' + unit + ']' if unit else ''} =\n" + textwrap.indent(
                text, "      "
            )
        else:
            line = f"  {name} = {text}{suffix}"
        self._emit(line)
        return line

    def path(self, name: str) -> Path:
        """Path of a file in this lesson's folder (for functions that write one)."""
        # "..", "." and "" pass the Path(name).name test but leave the folder.
        if Path(name).name != name or name in ("", ".", ".."):
            raise SandboxError(
                f"lesson file names must be plain names such as 'frames.png', "
                f"got {name!r}"
            )
        return Path(self.out_dir) / name

    def save(self, fig: Any, name: str, *, caption: str = "") -> Path:
        """Write a figure (or record a file already written) into the lesson folder.

        Parameters
        ----------
        fig : matplotlib.figure.Figure or path
            A figure is rendered to PNG in memory and written atomically; a
            path (as returned by a ``sandbox.plot`` function given
            :meth:`path`) is recorded as it is.
        name : str
            File name, such as ``"frames.png"`` (figures are written as PNG).
        caption : str
            One sentence for the index; default: the current step's title.

        Returns
        -------
        path : Path
        """
        target = self.path(name)
        if isinstance(fig, (str, Path)):
            source = Path(fig)
            if not source.is_file():
                raise SandboxError(f"no image at {str(source)!r} to record")
            if source.resolve() != target.resolve():
                atomic_write_bytes(target, source.read_bytes())
        else:
            buffer = io.BytesIO()
            # The figure's own dpi (sandbox.plot fixes it), no time stamp or
            # software version: the same figure gives the same bytes.
            fig.savefig(buffer, format="png", dpi="figure", metadata={"Software": None})
            atomic_write_bytes(target, buffer.getvalue())
        image: dict[str, Any] = {
            "file": name,
            "caption": caption or self._step_title,
            "step": self._step,
        }
        if not isinstance(fig, (str, Path)):
            image.update(_interactive_view(fig, target))
        self.images.append(image)
        self._record_file(name)
        self._emit(f"  [image] {target}")
        return target

    def write_text(self, name: str, text: str) -> Path:
        """Write a text file (CSV, TOML, ...) atomically into the lesson folder."""
        target = atomic_write_text(self.path(name), text)
        self._record_file(name)
        self._emit(f"  [file] {target}")
        return target

    def _record_file(self, name: str) -> None:
        if name not in self.files:
            self.files.append(name)

    def check(self, condition: Any, claim: str) -> bool:
        """Record a claim and whether it holds; print a tick or a cross line.

        ``condition`` may be a bool or an array (all elements must hold).
        Never raises, so one false claim does not hide the others.
        """
        try:
            ok = bool(np.all(condition))
        except Exception as exc:  # noqa: BLE001 - a broken check is a failed claim
            ok, claim = False, f"{claim} (check raised {type(exc).__name__}: {exc})"
        self.checks.append({"claim": claim, "passed": ok, "step": self._step})
        tick, cross = _marks(self.stream or sys.stdout)
        if ok:
            self._emit(f"  {tick} {claim}")
        else:
            self._emit(f"  {cross} FAILED: {claim}", force=True)
        return ok

    # -- the end ----------------------------------------------------------------
    @property
    def passed(self) -> int:
        """Number of claims that held so far."""
        return sum(c["passed"] for c in self.checks)

    @property
    def failed(self) -> int:
        """Number of claims that did not hold so far."""
        return len(self.checks) - self.passed

    def summary(self) -> dict[str, Any]:
        """What the lesson did, as a JSON-ready dict (also ``summary.json``)."""
        return {
            "lesson": self.lesson,
            "title": self.title,
            "seed": self.seed,
            "quick": self.quick,
            "checks_passed": self.passed,
            "checks_total": len(self.checks),
            "checks": self.checks,
            "images": self.images,
            "files": self.files,
            "seconds": round(time.perf_counter() - self._t0, 3),
        }

    def finish(self) -> int:
        """Print the final line and the files written, save the records, return 0/1."""
        info = self.summary()
        tick, cross = _marks(self.stream or sys.stdout)
        verdict = tick if self.failed == 0 else cross
        self._emit("")
        self._emit(
            f"{verdict} {self.lesson}: {self.passed}/{len(self.checks)} checks passed, "
            f"{len(self.images)} image(s), {info['seconds']:.1f} s",
            force=True,
        )
        if self.files:
            self._emit("files written in " + str(self.out_dir) + ":")
            for name in self.files:
                self._emit(f"  {name}")
        atomic_write_text(
            Path(self.out_dir) / TRANSCRIPT_FILE, "\n".join(self._lines) + "\n"
        )
        atomic_write_text(
            Path(self.out_dir) / SUMMARY_FILE, json.dumps(info, indent=2) + "\n"
        )
        return 0 if self.failed == 0 else 1

    # -- the command line of one lesson ------------------------------------------
    @classmethod
    def from_argv(
        cls, argv: Sequence[str] | None, lesson_file: str, doc: str | None
    ) -> Narrator:
        """Parse a lesson's ``--out --seed --quiet --quick``; make its narrator.

        ``lesson_file`` is the module's ``__file__``: its stem names the lesson
        and the default folder ``out/<lesson>/``.
        """
        lesson = Path(lesson_file).stem
        parsed = parse_docstring(doc or "")
        parser = argparse.ArgumentParser(
            prog=f"python -m lessons.{lesson}",
            description=parsed["title"] or lesson,
        )
        parser.add_argument(
            "--out", default=str(Path("out") / lesson), help="folder for the images"
        )
        parser.add_argument("--seed", type=int, default=DEFAULT_SEED)
        parser.add_argument("--quiet", action="store_true", help="only the verdict")
        parser.add_argument(
            "--quick", action="store_true", help="smaller samples (for tests)"
        )
        args = parser.parse_args(argv)
        return cls(
            args.out,
            lesson=lesson,
            title=parsed["title"] or lesson,
            seed=args.seed,
            quiet=args.quiet,
            quick=args.quick,
        )


# -- lesson docstrings ------------------------------------------------------------
def parse_docstring(doc: str) -> dict[str, Any]:
    """Split a lesson's module docstring into title, goals and the MATLAB habit.

    The layout is numpydoc-like: a title line, then sections whose header is
    underlined with dashes (``Learning goals``, ``MATLAB habit ...``, ``Run``).

    Examples
    --------
    >>> text = "Lesson 1: Radians.\\n\\nLearning goals\\n---\\n1. a\\n2. b\\n"
    >>> d = parse_docstring(text)
    >>> d["title"], d["goals"]
    ('Radians', ['a', 'b'])
    """
    lines = textwrap.dedent(doc).strip().splitlines()
    title = _TITLE_PREFIX_RE.sub("", lines[0].strip()).rstrip(".") if lines else ""
    sections: dict[str, list[str]] = {}
    current = None
    for i, line in enumerate(lines[1:], start=1):
        nxt = lines[i + 1] if i + 1 < len(lines) else ""
        if line.strip() and re.fullmatch(r"\s*-{3,}\s*", nxt):
            current = line.strip().lower()
            sections[current] = []
            continue
        if re.fullmatch(r"\s*-{3,}\s*", line):
            continue
        if current is not None:
            sections[current].append(line)
    goals: list[str] = []
    for name, body in sections.items():
        if name.startswith("learning goal"):
            for line in body:
                m = re.match(r"\s*(?:\d+[.)]|[-*])\s+(.*)", line)
                if m:
                    goals.append(m.group(1).strip())
                elif line.strip() and goals:
                    goals[-1] += " " + line.strip()
    habit = next(
        (
            " ".join(" ".join(body).split())
            for name, body in sections.items()
            if name.startswith("matlab")
        ),
        "",
    )
    return {"title": title, "goals": goals, "habit": habit}


# -- the registry -----------------------------------------------------------------
@dataclass(frozen=True)
class LessonInfo:
    """A lesson module found by :func:`discover`."""

    number: int
    slug: str  # "l01_units"
    module: str  # "lessons.l01_units"
    title: str
    goals: tuple[str, ...]
    habit: str


def discover(package: str = "lessons") -> list[LessonInfo]:
    """The lesson modules ``<package>.lNN_*``, in number order.

    Titles and goals are read from the source with :mod:`ast`, so discovering
    does not import (or run) any lesson.
    """
    try:
        pkg = importlib.import_module(package)
    except ModuleNotFoundError:
        raise SandboxError(
            f"the lessons package {package!r} is not installed; reinstall dh-sandbox"
        ) from None
    found = []
    for mod in pkgutil.iter_modules(pkg.__path__):
        m = _LESSON_RE.match(mod.name)
        if not m or mod.ispkg:
            continue
        name = f"{package}.{mod.name}"
        spec = importlib.util.find_spec(name)
        doc = ""
        if spec is not None and spec.origin and spec.origin.endswith(".py"):
            source = Path(spec.origin).read_text(encoding="utf-8")
            doc = ast.get_docstring(ast.parse(source)) or ""
        parsed = parse_docstring(doc)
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


def _interactive_view(fig: Any, png: Path) -> dict[str, str]:
    """``{"interactive": "name.html"}`` for a 3D arm picture when plotly is
    installed (an offline page beside the PNG; see sandbox.interactive)."""
    from sandbox.interactive import lesson_page

    page = lesson_page(fig, png)
    return {"interactive": page} if page else {}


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
            view = ""
            if image.get("interactive"):
                page = html.escape(f"{info.slug}/{image['interactive']}")
                md[-1] += (
                    f" ([interactive 3D view]({info.slug}/{image['interactive']}))"
                )
                view = f' (<a href="{page}">interactive 3D view</a>)'
            body.append(
                f'<figure><img src="{html.escape(rel)}" '
                f'alt="{html.escape(image["caption"])}">'
                f"<figcaption>{html.escape(image['caption'])}{view}</figcaption>"
                "</figure>"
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
    if "interactive 3D view" in page:  # the views beside the PNGs share one
        from sandbox.interactive import write_plotly_js

        write_plotly_js(out_root)
    md_path = atomic_write_text(out_root / "index.md", "\n".join(md) + "\n")
    html_path = atomic_write_text(out_root / "index.html", page)
    return md_path, html_path
