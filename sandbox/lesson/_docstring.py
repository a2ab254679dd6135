"""Reading a lesson's module docstring: title, learning goals, MATLAB habit.

Private to :mod:`sandbox.lesson` (which re-exports :func:`parse_docstring`).
"""

from __future__ import annotations

import re
import textwrap
from typing import Any

_TITLE_PREFIX_RE = re.compile(r"^Lesson\s+\d+\s*[:.\-\u2013\u2014]\s*", re.IGNORECASE)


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
