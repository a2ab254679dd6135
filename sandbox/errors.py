"""The exception tree of the sandbox.

Every error a caller can trigger is a :class:`SandboxError`; the ones about bad
values also subclass :class:`ValueError` so that generic handlers still work.
The CLI turns any ``SandboxError`` into one line on stderr and exit code 2.

Failures that are *results* (an unreachable IK target, a trajectory that
violates its limits) are returned as data, not raised.
"""

from __future__ import annotations

__all__ = [
    "SandboxError",
    "TableError",
    "ShapeError",
    "NoClosedForm",
    "BulletError",
    "TrajectoryError",
    "MatlabError",
    "GradingError",
    "OutputError",
    "UnitError",
    "UnitWarning",
    "UrdfError",
    "NoDisplay",
    "MissingExtra",
    "LessonCheckError",
]


class SandboxError(Exception):
    """Base class of every error raised on purpose by the sandbox."""


class TableError(SandboxError, ValueError):
    """A DH table (file or in-memory) is malformed: names file, link, field."""


class ShapeError(SandboxError, ValueError):
    """An array has the wrong shape, dtype or non-finite values."""


class NoClosedForm(SandboxError):
    """The arm's geometry has no closed-form IK implemented here."""


class BulletError(SandboxError, RuntimeError):
    """PyBullet refused a model or a session could not be used."""


class TrajectoryError(SandboxError, ValueError):
    """Waypoints or limits are invalid, or the path cannot be parameterized."""


class MatlabError(SandboxError, ValueError):
    """A MATLAB definition uses a construct outside the supported subset."""


class GradingError(SandboxError):
    """A student file cannot be graded (missing, syntax error, timeout)."""


class OutputError(SandboxError, OSError):
    """An output file cannot be written (its folder is a file, it is a folder)."""


class UnitError(SandboxError, ValueError):
    """A unit name, a pi expression or an encoder setting is not valid."""


class UnitWarning(SandboxError, UserWarning):
    """A value that looks like it is in the wrong unit (degrees in a radian
    field, millimetres in a metre field).

    A warning by default; ``strict=True`` (``--strict`` on the command line)
    turns it into an error.  Being a :class:`SandboxError` too, it then stops
    the CLI with one line and exit code 2.  The policy is
    :mod:`sandbox.units` (``ANGLE_PLAUSIBLE_RAD`` and its siblings).
    """


class UrdfError(SandboxError, ValueError):
    """A URDF cannot be read as a serial chain: names file, joint or link."""


class NoDisplay(SandboxError, RuntimeError):
    """PyBullet's GUI cannot open a window (no X display to connect to)."""


class MissingExtra(SandboxError, ImportError):
    """An optional extra (``pip install "dh-sandbox[extra]"``) is not installed."""


class LessonCheckError(SandboxError, AssertionError):
    """A claim a lesson checked did not hold (raised in a lesson notebook).

    The script form of a lesson records failed claims and exits 1; in a
    notebook :meth:`sandbox.lesson.NotebookNarrator.raise_for_failed` raises
    this, so the cell that ran the step fails and names the claims.
    """
