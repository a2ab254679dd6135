"""The handout of ``sandbox lesson``: ``index.md`` and ``index.html``.

Private to :mod:`sandbox.lesson` (which re-exports :func:`write_index`).  The
page is read back from each lesson's ``summary.json`` and ``transcript.txt``:
a table of contents, then per lesson its goals, its steps (the narrative of
each step in a ``<details>`` that print CSS opens, the step's figures below
it, each linked to its full-size PNG) and the claims checked.  With
``self_contained=True`` the PNGs are embedded as ``data:`` URIs, so the one
file can be mailed or uploaded alone.
"""

from __future__ import annotations

import base64
import html
import json
import re
import struct
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from sandbox._checks import check_out_dir
from sandbox._io import atomic_write_text
from sandbox.lesson._narrator import SUMMARY_FILE, TRANSCRIPT_FILE

#: Marks the header line of a step in a transcript ("Step 2. Title" + a rule).
_STEP_RE = re.compile(r"^Step (\d+)\. (.*)$")
#: "  [image] /abs/path/name.png" lines: the folder is the reader's business.
_FILE_LINE_RE = re.compile(r"^(\s*\[(?:image|file)\] ).*?([^/\\]+)$")
_LITERAL_RE = re.compile(r"``(.+?)``")

_CSS = (
    "body{font-family:sans-serif;max-width:60em;margin:auto;padding:1em;"
    "line-height:1.4}"
    "img{max-width:100%;height:auto;border:1px solid #ccc;box-sizing:border-box}"
    "img.full{max-width:none}figure{margin:1em 0;overflow-x:auto}"
    "figcaption{font-style:italic}.fail{color:#b00}"
    "pre{white-space:pre-wrap;font-size:.85em;background:#f6f6f6;padding:.5em}"
    "nav.toc ol ol{font-size:.9em}summary{cursor:pointer;color:#345}"
    "@media print{body{max-width:none;padding:0;font-size:10pt}"
    "details::details-content{content-visibility:visible;display:block}"
    "details>summary{list-style:none;font-weight:bold;color:#000}"
    "figure,pre{break-inside:avoid}nav.toc{break-after:page}"
    "section.lesson{break-before:page}a{color:inherit;text-decoration:none}}"
)
# Older browsers ignore ::details-content: open every <details> for printing.
_SCRIPT = (
    "<script>(function(){var shut=[];"
    "addEventListener('beforeprint',function(){document.querySelectorAll("
    "'details:not([open])').forEach(function(d){d.open=true;shut.push(d)})});"
    "addEventListener('afterprint',function(){shut.forEach(function(d){"
    "d.open=false});shut=[]});"
    "document.querySelectorAll('img.zoom').forEach(function(i){"
    "i.addEventListener('click',function(){i.classList.toggle('full')})})"
    "})();</script>"
)


def _md(text: str) -> str:
    """Docstring text for Markdown: RST ``literals`` become `code`."""
    return _LITERAL_RE.sub(r"`\1`", text)


def _html(text: str) -> str:
    """Docstring text for HTML: escaped, RST ``literals`` become <code>."""
    return _LITERAL_RE.sub(r"<code>\1</code>", html.escape(text))


def read_summary(folder: Path) -> dict[str, Any] | None:
    """A lesson folder's ``summary.json``, or None if it has none (not run)."""
    try:
        return json.loads((folder / SUMMARY_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def split_steps(transcript: str, lesson: str) -> list[tuple[int, str, str]]:
    """``(number, title, text)`` per step of a transcript; step 0 is the header.

    The final verdict line and the list of files after it are dropped (the
    handout shows the verdict itself); ``[image]``/``[file]`` lines keep only
    the file name.
    """
    lines = transcript.splitlines()
    for k in range(len(lines) - 1, -1, -1):  # the verdict line of finish()
        if re.match(rf"^\S+ {re.escape(lesson)}: \d+/\d+ checks passed", lines[k]):
            lines = lines[:k]
            break
    steps: list[tuple[int, str, list[str]]] = [(0, "", [])]
    k = 0
    while k < len(lines):
        m = _STEP_RE.match(lines[k])
        if m and k + 1 < len(lines) and set(lines[k + 1]) == {"-"}:
            steps.append((int(m.group(1)), m.group(2), []))
            k += 2
            continue
        steps[-1][2].append(_FILE_LINE_RE.sub(r"\1\2", lines[k]))
        k += 1
    return [(n, title, "\n".join(body).strip("\n")) for n, title, body in steps]


def _png_size(path: Path) -> tuple[int, int] | None:
    """Width and height [pixels] from a PNG's IHDR chunk (None if not a PNG)."""
    try:
        with path.open("rb") as f:
            head = f.read(24)
    except OSError:
        return None
    if head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        return None
    width, height = struct.unpack(">II", head[16:24])
    return int(width), int(height)


def _figure(
    out_root: Path, slug: str, image: dict[str, Any], self_contained: bool
) -> str:
    rel = f"{slug}/{image['file']}"
    path = out_root / rel
    size = _png_size(path)
    dims = f' width="{size[0]}" height="{size[1]}"' if size else ""
    caption = html.escape(image["caption"])
    alt = f'alt="{caption}"'
    if self_contained and path.is_file():
        data = base64.b64encode(path.read_bytes()).decode("ascii")
        img = f'<img class="zoom" src="data:image/png;base64,{data}"{dims} {alt}>'
        note = " (click to enlarge)"
    else:
        href = html.escape(rel)
        img = f'<a href="{href}"><img src="{href}"{dims} {alt}></a>'
        px = f", {size[0]}x{size[1]} px" if size else ""
        note = f' (<a href="{href}">full size</a>{px})'
    if image.get("interactive") and not self_contained:
        view = html.escape(f"{slug}/{image['interactive']}")
        note += f' (<a href="{view}">interactive 3D view</a>)'
    return f"<figure>{img}<figcaption>{caption}{note}</figcaption></figure>"


def _lesson_html(
    out_root: Path, info: Any, summary: dict[str, Any] | None, self_contained: bool
) -> tuple[str, list[tuple[str, str]]]:
    """One lesson's ``<section>`` and its table-of-contents entries (id, text)."""
    slug, heading = info.slug, f"Lesson {info.number}: {info.title}"
    body = [f'<section class="lesson" id="{slug}"><h2>{html.escape(heading)}</h2>']
    if info.goals:
        items = "".join(f"<li>{_html(g)}</li>" for g in info.goals)
        body.append(f"<p>Learning goals:</p><ul>{items}</ul>")
    if info.habit:
        body.append(f"<p><em>MATLAB habit unlearned:</em> {_html(info.habit)}</p>")
    if summary is None:
        command = f"sandbox lesson {info.number}"
        body.append(f"<p>Not run yet: <code>{command}</code>.</p></section>")
        return "\n".join(body), []
    transcript = f"{slug}/{TRANSCRIPT_FILE}"
    body.append(f"<p>{html.escape(_verdict(summary))}.</p>")
    try:
        text = (out_root / transcript).read_text(encoding="utf-8")
    except OSError:
        text = ""
    steps = [s for s in split_steps(text, slug) if s[0] > 0]
    toc = []
    shown: set[int] = set()
    for number, title, narrative in steps:
        anchor = f"{slug}-step-{number}"
        toc.append((anchor, f"Step {number}. {title}"))
        body.append(
            f'<section class="step" id="{anchor}">'
            f"<h3>Step {number}. {html.escape(title)}</h3>"
            "<details><summary>Narrative</summary>"
            f"<pre>{html.escape(narrative)}</pre></details>"
        )
        for k, image in enumerate(summary["images"]):
            if image.get("step") == number:
                shown.add(k)
                body.append(_figure(out_root, slug, image, self_contained))
        body.append("</section>")
    rest = [im for k, im in enumerate(summary["images"]) if k not in shown]
    body += [_figure(out_root, slug, image, self_contained) for image in rest]
    if not self_contained:
        body.append(
            f'<p>Transcript: <a href="{html.escape(transcript)}">'
            f"{TRANSCRIPT_FILE}</a>.</p>"
        )
    claims = "".join(
        f'<li class="{"pass" if c["passed"] else "fail"}">'
        f"[{'pass' if c['passed'] else 'FAIL'}] {html.escape(c['claim'])}</li>"
        for c in summary["checks"]
    )
    body.append(
        f'<details class="claims"><summary>Claims checked '
        f"({summary['checks_passed']}/{summary['checks_total']})</summary>"
        f"<ul>{claims}</ul></details></section>"
    )
    return "\n".join(body), toc


def _verdict(summary: dict[str, Any]) -> str:
    return (
        f"{summary['checks_passed']}/{summary['checks_total']} checks passed, "
        f"{len(summary['images'])} image(s), {summary['seconds']:.1f} s, "
        f"seed {summary['seed']}{' (quick)' if summary.get('quick') else ''}"
    )


def _md_anchor(heading: str) -> str:
    """The anchor a Markdown viewer (GitHub's rule) gives a heading."""
    kept = re.sub(r"[^\w\- ]", "", heading.lower())
    return kept.replace(" ", "-")


def _lesson_md(info: Any, summary: dict[str, Any] | None) -> list[str]:
    md = ["", f"## Lesson {info.number}: {info.title}", ""]
    if info.goals:
        md += [f"- {_md(g)}" for g in info.goals] + [""]
    if info.habit:
        md += [f"*MATLAB habit unlearned:* {_md(info.habit)}", ""]
    if summary is None:
        return [*md, f"Not run yet: `sandbox lesson {info.number}`."]
    transcript = f"{info.slug}/{TRANSCRIPT_FILE}"
    md.append(f"{_verdict(summary)}. Narrative: [{TRANSCRIPT_FILE}]({transcript}).")
    for image in summary["images"]:
        rel = f"{info.slug}/{image['file']}"
        md += ["", f"[![{image['caption']}]({rel})]({rel})", f"*{image['caption']}*"]
        if image.get("interactive"):
            page = f"{info.slug}/{image['interactive']}"
            md[-1] += f" ([interactive 3D view]({page}))"
    md += ["", "Claims checked:", ""]
    for c in summary["checks"]:
        md.append(f"- [{'pass' if c['passed'] else 'FAIL'}] {c['claim']}")
    return md


def write_index(
    out_root: str | Path, lessons: Sequence[Any], *, self_contained: bool = False
) -> tuple[Path, Path]:
    """Write ``index.md`` and ``index.html``, the handout of ``lessons``.

    Lessons are listed in the order given, with a table of contents, their
    goals, the MATLAB habit, each step's narrative and figures (each linked
    to its full-size PNG) and the claims checked, read back from each
    lesson's ``summary.json`` and ``transcript.txt``; a lesson given but not
    run there is listed as such.  ``self_contained=True`` embeds the PNGs in
    ``index.html`` as ``data:`` URIs (the interactive views, separate pages,
    are then not linked).  Both files are written atomically.
    """
    out_root = check_out_dir(out_root)
    md = ["# dh-sandbox lessons", ""]
    md.append("Run them all with `sandbox lesson all --out DIR`; one with ")
    md.append("`sandbox lesson N`. Every number below was computed during the run.")
    md += ["", "Contents:", ""]
    sections, toc = [], []
    for info in lessons:
        summary = read_summary(out_root / info.slug)
        heading = f"Lesson {info.number}: {info.title}"
        md.append(f"- [{heading}](#{_md_anchor(heading)})")
        section, steps = _lesson_html(out_root, info, summary, self_contained)
        sections.append(section)
        entries = "".join(
            f'<li><a href="#{a}">{html.escape(t)}</a></li>' for a, t in steps
        )
        toc.append(
            f'<li><a href="#{info.slug}">Lesson {info.number}: '
            f"{html.escape(info.title)}</a>"
            + (f"<ol>{entries}</ol>" if entries else "")
            + "</li>"
        )
    for info in lessons:
        md += _lesson_md(info, read_summary(out_root / info.slug))
    page = (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>dh-sandbox lessons</title><style>{_CSS}</style></head><body>"
        "<h1>dh-sandbox lessons</h1>"
        "<p>Run them all with <code>sandbox lesson all --out DIR</code>. Every "
        "number was computed during the run.</p>\n"
        f'<nav class="toc"><h2>Contents</h2><ol>{"".join(toc)}</ol></nav>\n'
        + "\n".join(sections)
        + f"\n{_SCRIPT}\n</body></html>\n"
    )
    if "interactive 3D view" in page:  # the views beside the PNGs share one
        from sandbox.interactive import write_plotly_js

        write_plotly_js(out_root)
    md_path = atomic_write_text(out_root / "index.md", "\n".join(md) + "\n")
    html_path = atomic_write_text(out_root / "index.html", page)
    return md_path, html_path
