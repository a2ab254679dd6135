"""The lesson handout (index.html): contents, narrative, figures, print, one file.

Cheap checks parse the HTML the index writer produces from small fake
lessons; ``test_chromium_*`` renders it in headless Chromium, offline (every
host name unresolvable), and reads back the DOM after a script has counted
the images that loaded.
"""

from __future__ import annotations

import base64
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import pytest

import sandbox.cli.lesson as cli_lesson
from sandbox import lesson
from sandbox.cli import main as cli_main

_LESSON = '''"""Lesson {n}: Demo {n}.

Learning goals
--------------
1. a
"""
from matplotlib.figure import Figure

from sandbox.lesson import Narrator


def main(argv=None):
    nr = Narrator.from_argv(argv, __file__, __doc__)
    nr.step("Draw a line")
    nr.say("The narrative of step one, in the handout.")
    fig = Figure(figsize=(3, 2), dpi=100)
    fig.add_subplot().plot([0, 1], [0, {n}])
    nr.save(fig, "line.png", caption="a line")
    nr.check(True, "the line is drawn")
    nr.step("Say more")
    nr.say("Step two has no figure.")
    {extra}
    return nr.finish()
'''


def _fake_lessons(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, extra=None):
    """A lessons package of three small lessons; the CLI discovers it."""
    name = "handout_" + re.sub(r"\W", "_", tmp_path.name)  # fresh per test
    pkg = tmp_path / name
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    for n in (1, 2, 3):
        body = (extra or {}).get(n, "")
        (pkg / f"l0{n}_demo.py").write_text(_LESSON.format(n=n, extra=body))
    monkeypatch.syspath_prepend(str(tmp_path))
    infos = lesson.discover(name)
    monkeypatch.setattr(cli_lesson, "discover", lambda: infos)
    return infos


class _Page(HTMLParser):
    """The parts of the handout the tests look at."""

    def __init__(self) -> None:
        super().__init__()
        self.toc: list[str] = []
        self.imgs: list[dict[str, str]] = []
        self.links: list[str] = []
        self.ids: set[str] = set()
        self.pre: list[str] = []
        self._in_nav = self._in_pre = False

    def handle_starttag(self, tag, attrs):
        a = {k: v or "" for k, v in attrs}
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "nav":
            self._in_nav = True
        elif tag == "a":
            (self.toc if self._in_nav else self.links).append(a.get("href", ""))
        elif tag == "img":
            self.imgs.append(a)
        elif tag == "pre":
            self._in_pre = True
            self.pre.append("")

    def handle_endtag(self, tag):
        if tag == "nav":
            self._in_nav = False
        elif tag == "pre":
            self._in_pre = False

    def handle_data(self, data):
        if self._in_pre:
            self.pre[-1] += data


def _parse(path: Path) -> _Page:
    page = _Page()
    page.feed(path.read_text(encoding="utf-8"))
    return page


def test_handout_has_contents_narrative_and_linked_figures(tmp_path, monkeypatch):
    _fake_lessons(tmp_path, monkeypatch)
    out = tmp_path / "site"
    assert cli_main(["lesson", "3", "1", "--out", str(out), "--quiet"]) == 0
    text = (out / "index.html").read_text()
    page = _parse(out / "index.html")
    # contents: each lesson asked for and its steps, every entry an anchor here
    assert page.toc == [
        "#l01_demo", "#l01_demo-step-1", "#l01_demo-step-2",
        "#l03_demo", "#l03_demo-step-1", "#l03_demo-step-2",
    ]  # fmt: skip
    assert {href[1:] for href in page.toc} <= page.ids
    assert "Demo 2" not in text and "Not run yet" not in text  # not asked for
    # the narrative of each step inline, without the run's absolute folder
    assert any("The narrative of step one" in p for p in page.pre)
    assert any("[image] line.png" in p for p in page.pre)
    assert str(out) not in text
    # each figure links to its full-size PNG and states its size
    assert [img["src"] for img in page.imgs] == [
        "l01_demo/line.png",
        "l03_demo/line.png",
    ]
    assert all(img["width"] == "300" and img["height"] == "200" for img in page.imgs)
    assert "l01_demo/line.png" in page.links and "300x200 px" in text
    # printing opens every <details> (narratives and claims)
    css = text[text.index("@media print") : text.index("</style>")]
    assert "details::details-content{content-visibility:visible" in css
    assert "beforeprint" in text and "Claims checked (1/1)" in text
    md = (out / "index.md").read_text()
    assert "- [Lesson 1: Demo 1](#lesson-1-demo-1)" in md and "## Lesson 3" in md


def test_self_contained_embeds_every_image(tmp_path, monkeypatch):
    _fake_lessons(tmp_path, monkeypatch)
    out = tmp_path / "site"
    assert cli_main(["lesson", "all", "--out", str(out), "--quiet",
                     "--self-contained"]) == 0  # fmt: skip
    page = _parse(out / "index.html")
    assert len(page.imgs) == 3
    for img, n in zip(page.imgs, (1, 2, 3), strict=True):
        prefix = "data:image/png;base64,"
        assert img["src"].startswith(prefix)
        png = (out / f"l0{n}_demo" / "line.png").read_bytes()
        assert base64.b64decode(img["src"][len(prefix) :]) == png
    assert not [h for h in page.links if h and not h.startswith("#")]


def test_interrupted_run_writes_the_index_of_what_finished(tmp_path, monkeypatch):
    _fake_lessons(tmp_path, monkeypatch, extra={2: "raise KeyboardInterrupt"})
    out = tmp_path / "site"
    assert cli_main(["lesson", "all", "--out", str(out), "--quiet"]) == 130
    html = (out / "index.html").read_text()
    assert "Lesson 1: Demo 1" in html and "Demo 2" not in html and "Demo 3" not in html
    assert (out / "index.md").is_file()
    assert not list(out.glob(".*.tmp")) and not list(out.glob("*.tmp"))


# -- in a browser ----------------------------------------------------------------
#: Appended to a copy of the page: the <body> carries "loaded/total" images
#: once the page has loaded, for --dump-dom to show.
_COUNT_IMAGES = (
    "<script>addEventListener('load',function(){var i=[].slice.call("
    "document.images);document.body.setAttribute('data-images',i.filter("
    "function(m){return m.complete&&m.naturalWidth>0}).length+'/'+i.length);"
    "var p=[].slice.call(document.querySelectorAll('details ul, details pre'));"
    "document.body.setAttribute('data-shown',p.filter(function(e){"
    "return e.checkVisibility()}).length+'/'+p.length)})</script>"
)
_FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu",
    "--host-resolver-rules=MAP * ~NOTFOUND",
    "--disable-background-networking", "--disable-component-update",
    "--no-first-run", "--disable-default-apps", "--disable-breakpad",
    "--virtual-time-budget=5000", "--dump-dom",
]  # fmt: skip


def _chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    pytest.skip("Chromium is not installed (apt-get install chromium; .ci/run does)")


def _rendered(page: Path, profile: Path, media: str = "print") -> tuple[str, str]:
    """The DOM Chromium builds from a copy of ``page`` (beside it) and the
    'loaded/total' image count; ``media="all"`` applies the print CSS on
    screen."""
    probe = page.with_name("probe_" + page.name)
    text = page.read_text().replace("@media print", f"@media {media}")
    probe.write_text(text.replace("</body>", _COUNT_IMAGES + "</body>"))
    proc = subprocess.run(
        [_chromium(), *_FLAGS, f"--user-data-dir={profile}", probe.as_uri()],
        capture_output=True, text=True, timeout=240, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-2000:]
    found = re.search(r'<body[^>]*data-images="(\d+/\d+)"', proc.stdout)
    assert found, proc.stdout[:2000]
    return proc.stdout, found.group(1)


def test_chromium_shows_the_self_contained_page_copied_alone(tmp_path, monkeypatch):
    _fake_lessons(tmp_path, monkeypatch)
    out, alone = tmp_path / "site", tmp_path / "mailed"
    assert cli_main(["lesson", "1", "2", "--out", str(out), "--quiet",
                     "--self-contained"]) == 0  # fmt: skip
    alone.mkdir()
    shutil.copy(out / "index.html", alone / "index.html")  # no lesson folders
    dom, images = _rendered(alone / "index.html", tmp_path / "profile")
    assert images == "2/2"
    assert '<nav class="toc"><h2>Contents</h2>' in dom and 'href="#l02_demo"' in dom


@pytest.mark.slow
def test_chromium_loads_the_linked_page_and_sees_it_lose_images_alone(
    tmp_path, monkeypatch
):
    _fake_lessons(tmp_path, monkeypatch)
    out, alone = tmp_path / "site", tmp_path / "mailed"
    assert cli_main(["lesson", "1", "2", "--out", str(out), "--quiet"]) == 0
    dom, images = _rendered(out / "index.html", tmp_path / "profile")
    assert images == "2/2" and '<nav class="toc">' in dom
    # control: the linked page copied alone loses its pictures, and the
    # count says so
    alone.mkdir()
    shutil.copy(out / "index.html", alone / "index.html")
    assert _rendered(alone / "index.html", tmp_path / "profile")[1] == "0/2"


@pytest.mark.slow
def test_chromium_print_css_opens_every_narrative_and_claims_list(
    tmp_path, monkeypatch
):
    _fake_lessons(tmp_path, monkeypatch)
    out = tmp_path / "site"
    assert cli_main(["lesson", "1", "--out", str(out), "--quiet"]) == 0
    # 2 step narratives + 1 claims list, all collapsed on screen ...
    dom, _ = _rendered(out / "index.html", tmp_path / "profile")
    assert 'data-shown="0/3"' in dom
    # ... and all shown with the print rules applied (closed <details> kept)
    dom, _ = _rendered(out / "index.html", tmp_path / "profile", media="all")
    assert 'data-shown="3/3"' in dom and "<details open" not in dom
