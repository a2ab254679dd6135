"""A private X server (Xvfb) for the GUI tests."""

from __future__ import annotations

import os
import shutil
import subprocess
from collections.abc import Iterator

import pytest

from tests.interactive._helpers import sandbox_env

#: Screen of the private X server [pixels x depth]; the window is 1024x768.
SCREEN = "1280x800x24"


@pytest.fixture(scope="session")
def xvfb() -> Iterator[dict[str, str]]:
    """Start Xvfb on a free display; yield the environment naming it."""
    if shutil.which("Xvfb") is None:
        pytest.skip("Xvfb is not installed (apt-get install xvfb; .ci/run installs it)")
    read, write = os.pipe()
    server = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write), "-screen", "0", SCREEN, "-nolisten",
         "tcp"],
        pass_fds=(write,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    os.close(write)
    with os.fdopen(read) as pipe:
        number = pipe.readline().strip()
    if not number:
        server.kill()
        pytest.fail("Xvfb started but did not name its display")
    try:
        yield sandbox_env(DISPLAY=f":{number}")
    finally:
        server.terminate()
        server.wait(timeout=30)
