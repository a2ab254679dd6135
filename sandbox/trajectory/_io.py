"""Trajectory files: waypoint CSV in, sampled trajectory CSV out (``docs/contract.md``).

Waypoints: a header row ``q1,...,qn`` then one waypoint per row, in rad and m,
or degrees for revolute joints with ``deg=True``.  Output: a header row
``t,q1..qn,qd1..qdn,qdd1..qddn`` in SI units (s, rad, rad/s, rad/s^2; m for
prismatic joints); ``deg=True`` writes revolute columns in deg, deg/s,
deg/s^2 instead, and an encoder converter appends integer-count columns
``enc1..encn`` of the joint positions.

Private: :mod:`sandbox.trajectory` re-exports :func:`read_waypoints` and
:func:`write_csv`.
"""

from __future__ import annotations

import csv
import io
import math
import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from sandbox._io import atomic_write_text
from sandbox.errors import TrajectoryError
from sandbox.units import (
    ANGLE_PLAUSIBLE_RAD,
    LENGTH_PLAUSIBLE_M,
    EncoderConverter,
    check_plausible_angle,
    check_plausible_length,
    deg_from_rad,
    rad_from_deg,
)

if TYPE_CHECKING:
    from sandbox.dh import DHRobot

__all__ = ["read_waypoints", "write_csv", "csv_header"]


def csv_header(n: int) -> list[str]:
    """The contract's column names ``t, q1..qn, qd1..qdn, qdd1..qddn``."""
    return (
        ["t"]
        + [f"q{j}" for j in range(1, n + 1)]
        + [f"qd{j}" for j in range(1, n + 1)]
        + [f"qdd{j}" for j in range(1, n + 1)]
    )


def read_waypoints(
    path: str | os.PathLike[str], robot: DHRobot, deg: bool = False
) -> npt.NDArray[np.float64]:
    """Read a waypoint CSV (header ``q1..qn``) into SI joint values.

    Parameters
    ----------
    path : str or path-like
    robot : DHRobot
        Gives n and which joints are revolute.
    deg : bool
        Revolute columns are in degrees (prismatic ones stay in metres).

    Returns
    -------
    waypoints : ndarray, shape (m, n)
        rad or m.  Not yet checked against the limits
        (:func:`sandbox.trajectory.check_waypoints` does that).

    Raises
    ------
    TrajectoryError
        The file cannot be read, the header is not ``q1..qn``, a row has the
        wrong number of fields, or a field is not a finite number (naming the
        file, the line and the column).
    """
    name = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
        raise TrajectoryError(
            f"cannot read waypoints file {name!r}: {reason}"
        ) from None
    rows = [
        (lineno, row)
        for lineno, row in enumerate(csv.reader(io.StringIO(text)), start=1)
        if row and any(cell.strip() for cell in row)
    ]
    want = [f"q{j}" for j in range(1, robot.n + 1)]
    if not rows:
        raise TrajectoryError(
            f"{name}: empty file; expected a header row {','.join(want)}"
        )
    header_line, header = rows[0]
    header = [h.strip() for h in header]
    if header != want:
        raise TrajectoryError(
            f"{name}, line {header_line}: expected the header "
            f"{','.join(want)} for {robot.name or 'the robot'!r}, "
            f"got {','.join(header)!r}"
        )
    values = np.empty((len(rows) - 1, robot.n))
    for k, (lineno, row) in enumerate(rows[1:]):
        if len(row) != robot.n:
            raise TrajectoryError(
                f"{name}, line {lineno}: expected {robot.n} values, got {len(row)}"
            )
        for j, cell in enumerate(row):
            try:
                v = float(cell)
            except ValueError:
                v = math.nan
            if not math.isfinite(v):
                raise TrajectoryError(
                    f"{name}, line {lineno}, column q{j + 1}: expected a finite "
                    f"number, got {cell.strip()!r}"
                )
            values[k, j] = v
    if deg:
        values = np.where(~robot.is_prismatic, rad_from_deg(values), values)
    else:
        _check_units(name, rows, values, robot)
    return values


def _check_units(name: str, rows: list, values: np.ndarray, robot: DHRobot) -> None:
    """The units policy (:mod:`sandbox.units`): the first value that looks like
    degrees (or millimetres) is named with its line and column.  A value
    outside the joint limits is left to the limits check, whose one error
    line carries the same hint."""
    bound = np.where(robot.is_prismatic, LENGTH_PLAUSIBLE_M, ANGLE_PLAUSIBLE_RAD)
    qlim = robot.qlim
    inside = (values >= qlim[:, 0]) & (values <= qlim[:, 1])
    suspect = np.argwhere(inside & (np.abs(values) > bound))
    if not suspect.size:
        return
    k, j = (int(v) for v in suspect[0])
    where = f"{name}, line {rows[k + 1][0]}, column q{j + 1}"
    if robot.is_prismatic[j]:
        check_plausible_length(values[k, j], where, "give metres")
    else:
        check_plausible_angle(values[k, j], where, "add --deg")


def write_csv(
    path: str | os.PathLike[str],
    robot: DHRobot,
    t: npt.ArrayLike,
    q: npt.ArrayLike,
    qd: npt.ArrayLike,
    qdd: npt.ArrayLike,
    *,
    deg: bool = False,
    encoder: EncoderConverter | None = None,
) -> Path:
    """Write samples as the contract's trajectory CSV (atomically).

    Parameters
    ----------
    path : str or path-like
    robot : DHRobot
    t : array_like, shape (k,)
        [s].
    q, qd, qdd : array_like, shape (k, n)
        SI joint positions, velocities, accelerations.
    deg : bool
        Write revolute columns in deg, deg/s, deg/s^2 (same column names).
    encoder : EncoderConverter, optional
        Append columns ``enc1..encn``: joint positions in integer counts
        (rounded to the nearest count).

    Returns
    -------
    Path
        The file written.
    """
    t = np.asarray(t, dtype=np.float64).reshape(-1, 1)
    blocks = [np.asarray(a, dtype=np.float64) for a in (q, qd, qdd)]
    for name, b in zip(("q", "qd", "qdd"), blocks, strict=True):
        if b.shape != (t.shape[0], robot.n):
            raise TrajectoryError(
                f"{name} needs shape ({t.shape[0]}, {robot.n}), got {b.shape}"
            )
    for name, b in zip(("t", "q", "qd", "qdd"), [t, *blocks], strict=True):
        if not np.all(np.isfinite(b)):
            raise TrajectoryError(
                f"write_csv {name}: samples must be finite, got NaN or inf; "
                "nothing was written"
            )
    counts = None if encoder is None else encoder.counts_from_q(blocks[0])
    if deg:
        revolute = ~robot.is_prismatic
        blocks = [np.where(revolute, deg_from_rad(b), b) for b in blocks]
    header = csv_header(robot.n)
    if counts is not None:
        header += [f"enc{j}" for j in range(1, robot.n + 1)]
    data = np.hstack([t, *blocks])
    out = io.StringIO()
    out.write(",".join(header) + "\n")
    for i, row in enumerate(data):
        line = ",".join(repr(float(v)) for v in row)
        if counts is not None:
            line += "," + ",".join(str(int(c)) for c in counts[i])
        out.write(line + "\n")
    return atomic_write_text(path, out.getvalue())
