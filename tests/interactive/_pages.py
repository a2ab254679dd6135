"""Reading back a plotly page: its figure JSON and what it would fetch."""

from __future__ import annotations

import json
import re
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

_NEWPLOT = re.compile(r"Plotly\.newPlot\(\s*\"[^\"]+\",\s*")


def figure_of(page: Path) -> dict[str, Any]:
    """The data, layout and frames that the page hands to ``Plotly.newPlot``."""
    text = page.read_text(encoding="utf-8")
    match = _NEWPLOT.search(text)
    assert match, f"{page}: no Plotly.newPlot call"
    decoder = json.JSONDecoder()
    data, end = decoder.raw_decode(text, match.end())
    rest = text[end:].lstrip(", \n")
    layout, end = decoder.raw_decode(rest)
    rest = rest[end:].lstrip(", \n")
    config, end = decoder.raw_decode(rest)
    frames_at = rest.find(".addFrames(")
    frames = []
    if frames_at >= 0:
        frames_text = rest[frames_at + len(".addFrames(") :]
        frames_text = frames_text[frames_text.index(",") + 1 :].lstrip()
        frames, _ = decoder.raw_decode(frames_text)
    return {"data": data, "layout": layout, "config": config, "frames": frames}


class _Sources(HTMLParser):
    """Every URL an element would load: script/img/iframe src, link href, ..."""

    LOADING = {"script": "src", "img": "src", "iframe": "src", "link": "href",
               "source": "src", "embed": "src", "object": "data", "audio": "src",
               "video": "src"}  # fmt: skip

    def __init__(self) -> None:
        super().__init__()
        self.urls: list[str] = []
        self.inline_scripts = 0

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        found = dict(attrs)
        key = self.LOADING.get(tag)
        if key and found.get(key):
            self.urls.append(str(found[key]))
        elif tag == "script":
            self.inline_scripts += 1


def loaded_urls(page: Path) -> tuple[list[str], int]:
    """(URLs the page's elements load, number of inline scripts)."""
    parser = _Sources()
    parser.feed(page.read_text(encoding="utf-8"))
    return parser.urls, parser.inline_scripts


def external(urls: list[str]) -> list[str]:
    """The URLs that would leave the machine (http, https, protocol-relative)."""
    return [u for u in urls if re.match(r"^\s*(https?:)?//", u, re.IGNORECASE)]
