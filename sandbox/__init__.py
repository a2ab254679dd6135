"""dh-sandbox: a teaching and trajectory sandbox for serial robot arms.

Build an arm from a Denavit-Hartenberg table (standard or modified), compute
forward and inverse kinematics by hand, check them against PyBullet, plan
time-optimal trajectories with toppra and draw everything to image files.

``import sandbox`` needs only numpy and scipy; the modules that use pybullet,
toppra or matplotlib (``bullet``, ``trajectory``, ``plot``, ...) are imported
on first attribute access.
"""

from __future__ import annotations

import importlib
import logging
from typing import Any

from sandbox import errors
from sandbox.dh import DHLink, DHRobot
from sandbox.tables import list_robots, load_robot

__version__ = "0.1.0"

__all__ = [
    "__version__",
    "DHLink",
    "DHRobot",
    "errors",
    "list_robots",
    "load_robot",
]

logging.getLogger(__name__).addHandler(logging.NullHandler())

# Submodules reachable as attributes without an explicit import (lazy, PEP 562).
_LAZY = {
    "bullet",
    "compare",
    "dh",
    "grading",
    "ik",
    "limits",
    "matlab",
    "notebooks",
    "plot",
    "spatial",
    "tables",
    "trajectory",
    "units",
    "urdf",
    "bench",
    "lesson",
    "accel",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return importlib.import_module(f"sandbox.{name}")
    raise AttributeError(f"module 'sandbox' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | _LAZY)
