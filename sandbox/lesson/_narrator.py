"""The :class:`Narrator`: how a lesson speaks, shows, saves and checks.

Private to :mod:`sandbox.lesson` (which re-exports :class:`Narrator`).  A
lesson (``lessons/lNN_topic.py``) is a handful of step functions that each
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
"""

from __future__ import annotations

import argparse
import io
import json
import sys
import textwrap
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from sandbox._checks import check_out_dir, check_rng
from sandbox._io import atomic_write_bytes, atomic_write_text
from sandbox.errors import SandboxError
from sandbox.lesson._docstring import parse_docstring

#: Seed used when ``--seed`` is not given, so two runs print the same numbers.
DEFAULT_SEED = 20261214
#: Width of the printed narrative.
WIDTH = 88
#: Name of the per-lesson record read back by the runner and the index.
SUMMARY_FILE = "summary.json"
TRANSCRIPT_FILE = "transcript.txt"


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
        self.images.append(
            {"file": name, "caption": caption or self._step_title, "step": self._step}
        )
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
