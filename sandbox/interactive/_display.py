"""Is there a display for PyBullet's GUI?  Asked in a child process.

Without an X display, ``pybullet.connect(pybullet.GUI)`` prints "cannot
connect to X server" and ends the whole interpreter (exit 1, no Python
exception), so the question cannot be asked in the process that needs the
answer.  :func:`require_display` asks a short-lived child instead.
"""

from __future__ import annotations

import os
import subprocess
import sys

from sandbox.errors import NoDisplay

#: How long the child may take to open and close a window [s]; a loaded
#: machine needs about 1 s (measured under Xvfb with Mesa's llvmpipe).
PROBE_TIMEOUT_S = 30.0

_PROBE = (
    "import os, sys\n"
    "os.dup2(os.open(os.devnull, os.O_WRONLY), 1)\n"
    "import pybullet as p\n"
    "c = p.connect(p.GUI)\n"
    "sys.exit(0 if c >= 0 else 3)\n"
)


def _hint(command: str) -> str:
    return (
        f"Run it under a virtual display ('xvfb-run -a sandbox {command} ...', "
        "apt package xvfb) or draw a still picture ('sandbox plot ROBOT Q1..Qn "
        "-o arm.png', or '--html FILE.html' for a page to turn)"
    )


def require_display(command: str = "teach") -> None:
    """Return if PyBullet's GUI can open a window here, else raise.

    Parameters
    ----------
    command : str
        The sub-command asking, named in the hint of the message.

    Raises
    ------
    NoDisplay
        When ``DISPLAY`` is unset (on Linux) or a child process could not
        connect PyBullet's GUI; one sentence with the fix.
    """
    if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
        raise NoDisplay(
            f"PyBullet's GUI needs a display and DISPLAY is not set. {_hint(command)}"
        )
    try:
        done = subprocess.run(
            [sys.executable, "-c", _PROBE],
            capture_output=True,
            timeout=PROBE_TIMEOUT_S,
            check=False,
        )
    except subprocess.TimeoutExpired:
        raise NoDisplay(
            f"PyBullet's GUI did not open a window within {PROBE_TIMEOUT_S:g} s on "
            f"DISPLAY={os.environ.get('DISPLAY')!r}. {_hint(command)}"
        ) from None
    if done.returncode != 0:
        said = done.stderr.decode(errors="replace").strip().splitlines()
        why = said[-1].strip() if said else f"exit {done.returncode}"
        raise NoDisplay(
            f"PyBullet's GUI cannot open a window on "
            f"DISPLAY={os.environ.get('DISPLAY')!r} ({why}). {_hint(command)}"
        )
