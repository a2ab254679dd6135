"""One generated page rendered by headless Chromium, offline.

Chromium draws WebGL with SwiftShader (software), so no GPU or display is
needed.  ``--host-resolver-rules="MAP * ~NOTFOUND"`` makes every host name
unresolvable, so nothing can leave the machine; the net log then shows
whether the page *tried* (the browser's own background requests carry the
initiator "not an origin" and are told apart).  Skipped only where Chromium
is not installed (``.ci/run`` installs it: apt package chromium).
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from sandbox.cli import main

Q = ["0.3", "-1.2", "1.4", "-0.6", "1.57", "0.0"]

#: Fewest pixels of the skeleton's grey (#555555) and the x axes' red
#: (#d62728) that make "the arm is drawn"; measured about 1500 and 300.
MIN_SKELETON_PIXELS = 150
MIN_RED_PIXELS = 30

_FLAGS = [
    "--headless",
    "--no-sandbox",  # root in CI
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--host-resolver-rules=MAP * ~NOTFOUND",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-default-apps",
    "--disable-breakpad",
    "--window-size=900,700",
    "--virtual-time-budget=8000",
    "--enable-logging=stderr",
    "--v=0",
]


def _chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    pytest.skip("Chromium is not installed (apt-get install chromium; .ci/run does)")


def render(page: Path, out: Path) -> tuple[np.ndarray, list[str], list[str]]:
    """Screenshot, console lines, and the http(s) URLs the page requested."""
    shot, netlog = out / "shot.png", out / "net.json"
    proc = subprocess.run(
        [_chromium(), *_FLAGS, f"--user-data-dir={out / 'profile'}",
         f"--log-net-log={netlog}", f"--screenshot={shot}", page.as_uri()],
        capture_output=True, text=True, timeout=240, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-2000:]
    console = [ln for ln in proc.stderr.splitlines() if ":CONSOLE" in ln]
    log = json.loads(netlog.read_text())
    types = {v: k for k, v in log["constants"]["logEventTypes"].items()}
    asked = [
        e["params"]["url"]
        for e in log["events"]
        if types.get(e["type"]) == "URL_REQUEST_START_JOB"
        and "url" in e.get("params", {})
        and e["params"].get("initiator") != "not an origin"  # the browser's own
        and re.match(r"https?:", e["params"]["url"])
    ]
    with Image.open(shot) as image:
        pixels = np.asarray(image.convert("RGB")).astype(int)
    return pixels, console, asked


def _near(pixels: np.ndarray, rgb: tuple[int, int, int], tol: int = 30) -> int:
    return int(np.all(np.abs(pixels - np.array(rgb)) <= tol, axis=-1).sum())


def test_chromium_draws_the_page_offline(tmp_path, capsys):
    page = tmp_path / "arm.html"
    assert main(["plot", "ur5", *Q, "--html", str(page)]) == 0
    pixels, console, asked = render(page, tmp_path)
    assert asked == [], f"the page requested {asked}"
    errors = [
        ln for ln in console
        if re.search(r"error|uncaught|failed to load|net::", ln, re.IGNORECASE)
    ]  # fmt: skip
    assert errors == [], errors
    assert pixels.std() > 10, "blank page"
    assert _near(pixels, (0x55, 0x55, 0x55)) >= MIN_SKELETON_PIXELS
    assert _near(pixels, (0xD6, 0x27, 0x28)) >= MIN_RED_PIXELS


@pytest.mark.slow
def test_the_check_sees_a_page_that_fetches(tmp_path):
    """Control: a page with an external image is caught (net log, console)."""
    page = tmp_path / "fetch.html"
    page.write_text(
        '<html><body><img src="https://example.invalid/x.png">ok</body></html>'
    )
    _, console, asked = render(page, tmp_path)
    assert asked == ["https://example.invalid/x.png"]
