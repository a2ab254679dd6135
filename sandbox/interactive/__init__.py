"""See it move: PyBullet's GUI with joint sliders, and offline 3D pages.

Everything here is optional at run time and kept out of the import path of
the rest of the sandbox: ``import sandbox``, ``sandbox.plot`` and
``sandbox.bullet`` never import this package, PyBullet's GUI or plotly.
Importing this package itself imports neither: names resolve lazily, the GUI
connects only when a session opens, and plotly is imported only when a page
is written.

The catalogue:

===========================  ================================================
:func:`require_display`      probe ``connect(GUI)`` in a child process (it
                             ends the interpreter when there is no display)
                             and raise :class:`~sandbox.errors.NoDisplay`
:class:`GuiArm`              a :class:`~sandbox.bullet.BulletArm` in a GUI
                             window: DH-frame triads, text, screenshots
:class:`TeachSession`        one slider per joint within its limits, live tool
                             pose, a pasteable ``sandbox fk`` line, IK cycling
:func:`play`                 a trajectory at real time in the GUI
:func:`video`                a GIF of a trajectory (DIRECT, TinyRenderer: no
                             display needed)
:func:`arm_page`             an HTML page (plotly) of the arm at k
                             configurations, with a slider over them
:func:`trajectory_page`      the same over trajectory time, with play/pause
:func:`figure_page`          a page from a 3D ``sandbox.plot`` figure
:func:`lesson_page`          the view beside a lesson's 3D picture (a
                             shared ``plotly.min.js`` one folder up)
:func:`write_plotly_js`      one shared ``plotly.min.js`` for a folder
:func:`require_plotly`       import plotly or raise
                             :class:`~sandbox.errors.MissingExtra`
===========================  ================================================

plotly comes with the ``interactive`` extra
(``pip install "dh-sandbox[interactive]"``).
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = [
    "GuiArm",
    "TeachSession",
    "arm_page",
    "figure_page",
    "lesson_page",
    "play",
    "plotly_available",
    "require_display",
    "require_plotly",
    "trajectory_page",
    "video",
    "write_plotly_js",
]

# public name -> private module that defines it
_WHERE = {
    "require_display": "_display",
    "GuiArm": "_gui",
    "TeachSession": "_teach",
    "play": "_play",
    "video": "_play",
    "arm_page": "_page",
    "trajectory_page": "_page",
    "figure_page": "_figure",
    "lesson_page": "_figure",
    "write_plotly_js": "_page",
    "require_plotly": "_page",
    "plotly_available": "_page",
}


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        module = importlib.import_module(f"sandbox.interactive.{_WHERE[name]}")
        value = getattr(module, name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'sandbox.interactive' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_WHERE))
