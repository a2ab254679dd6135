"""Shared pieces of the trajectory modules: input gates and sample times.

The limit report and the tolerances live in ``_report`` (re-exported here).

Private: the public names are re-exported by :mod:`sandbox.trajectory`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from sandbox.errors import TrajectoryError
from sandbox.limits import outside_limits
from sandbox.trajectory._report import (
    ACC_TOL,
    ANALYTIC_JERK,
    JERK_RATE,
    JERK_TOL,
    SAMPLED_JERK,
    VEL_TOL,
    LimitReport,
    limit_usage,
    sampled_jerk,
)

if TYPE_CHECKING:
    from sandbox.dh import DHRobot

# The report lives in _report; these names are re-exported for the package.
__all__ = [
    "ACC_TOL",
    "ANALYTIC_JERK",
    "DUPLICATE_TOL",
    "JERK_RATE",
    "JERK_TOL",
    "SAMPLED_JERK",
    "VEL_TOL",
    "LimitReport",
    "check_jerk_limit",
    "check_limits",
    "check_waypoints",
    "finite_times",
    "limit_usage",
    "sample_times",
    "sampled_jerk",
]

#: [rad or m] consecutive waypoints closer than this are duplicates.
DUPLICATE_TOL = 1e-9


# -- input gates ---------------------------------------------------------------
def check_waypoints(
    robot: DHRobot, waypoints: npt.ArrayLike
) -> npt.NDArray[np.float64]:
    """Return waypoints as float64, shape (m, n), checked against the robot.

    Parameters
    ----------
    robot : DHRobot
    waypoints : array_like, shape (m, n)
        Joint values, rad or m, ``m >= 2``.

    Returns
    -------
    waypoints : ndarray, shape (m, n)

    Raises
    ------
    TrajectoryError
        Wrong shape, fewer than two waypoints, a value not finite or outside
        the joint limits (naming waypoint and joint), or two consecutive
        waypoints equal.
    """
    name = robot.name or "the robot"
    try:
        wp = np.array(waypoints, dtype=np.float64)
    except (TypeError, ValueError):
        raise TrajectoryError(
            f"waypoints for {name!r} must be numbers, got {waypoints!r}"
        ) from None
    if wp.ndim != 2 or wp.shape[1] != robot.n:
        raise TrajectoryError(
            f"waypoints for {name!r} need shape (m, {robot.n}), got {wp.shape}"
        )
    if wp.shape[0] < 2:
        raise TrajectoryError(
            f"a trajectory needs at least 2 waypoints, got {wp.shape[0]}"
        )
    bad = np.argwhere(~np.isfinite(wp))
    if bad.size:
        i, j = (int(v) for v in bad[0])
        raise TrajectoryError(
            f"waypoint {i}, joint {j + 1} (q{j + 1}) must be finite, got {wp[i, j]!r}"
        )
    qlim = robot.qlim
    outside = outside_limits(robot, wp)  # to sandbox.limits.LIMIT_ATOL
    if outside.any():
        i, j = (int(v) for v in np.argwhere(outside)[0])
        raise TrajectoryError(
            f"waypoint {i}, joint {j + 1} (q{j + 1}) = {float(wp[i, j]):.6g} is "
            f"outside its limits [{qlim[j, 0]:.6g}, {qlim[j, 1]:.6g}]"
            + (
                "; degrees given as radians? (use --deg or units.rad_from_deg)"
                if not robot.is_prismatic[j] and abs(wp[i, j]) > 2 * math.pi
                else ""
            )
        )
    steps = np.abs(np.diff(wp, axis=0)).max(axis=1)
    dup = np.flatnonzero(steps <= DUPLICATE_TOL)
    if dup.size:
        i = int(dup[0])
        raise TrajectoryError(
            f"waypoints {i} and {i + 1} are equal (within {DUPLICATE_TOL:g}); "
            "remove the duplicate"
        )
    return wp


_UNITS = {
    "vmax": "rad/s or m/s",
    "amax": "rad/s^2 or m/s^2",
    "jmax": "rad/s^3 or m/s^3",
}


def _limit_vector(
    robot: DHRobot, value: npt.ArrayLike | None, which: str
) -> npt.NDArray[np.float64]:
    default = getattr(robot, which)
    unit = _UNITS[which]
    if value is None:
        if not np.all(np.isfinite(default)):
            missing = [int(j) + 1 for j in np.flatnonzero(~np.isfinite(default))]
            raise TrajectoryError(
                f"{robot.name or 'the robot'!r} has no {which} in its table for "
                f"joint(s) {missing}; give {which} ({unit}; on the command line "
                f"--{which}), one value or {robot.n}"
            )
        return np.array(default, dtype=np.float64)
    try:
        arr = np.array(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise TrajectoryError(f"{which} must be numbers, got {value!r}") from None
    if arr.size == 1:
        arr = np.full(robot.n, arr[0])
    if arr.size != robot.n:
        raise TrajectoryError(
            f"{which} needs 1 or {robot.n} values for {robot.name or 'the robot'!r}, "
            f"got {arr.size}"
        )
    bad = np.flatnonzero(~(np.isfinite(arr) & (arr > 0)))
    if bad.size:
        j = int(bad[0])
        raise TrajectoryError(
            f"{which} of joint {j + 1} must be positive and finite ({unit}), "
            f"got {float(arr[j])!r}"
        )
    return arr


def check_limits(
    robot: DHRobot,
    vmax: npt.ArrayLike | None = None,
    amax: npt.ArrayLike | None = None,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Return per-joint velocity and acceleration limits, each shape (n,).

    Parameters
    ----------
    robot : DHRobot
    vmax, amax : array_like, shape () or (n,), optional
        rad/s (m/s) and rad/s^2 (m/s^2); default the table's limits.

    Raises
    ------
    TrajectoryError
        A limit is missing from the table and not given, has the wrong
        length, or is not positive and finite.
    """
    return _limit_vector(robot, vmax, "vmax"), _limit_vector(robot, amax, "amax")


def check_jerk_limit(
    robot: DHRobot, jmax: npt.ArrayLike | str | None
) -> npt.NDArray[np.float64] | None:
    """Return per-joint jerk limits, shape (n,), or None for no jerk limit.

    Parameters
    ----------
    robot : DHRobot
    jmax : array_like, shape () or (n,), ``"table"`` or None
        rad/s^3 (m/s^3); ``"table"``: the table's ``jmax``; None: no limit.

    Raises
    ------
    TrajectoryError
        ``"table"`` for a table without jmax on every joint, a wrong length,
        or a value not positive and finite.
    """
    if jmax is None:
        return None
    if isinstance(jmax, str):
        if jmax != "table":
            raise TrajectoryError(
                f"jmax must be numbers, 'table' or None, got {jmax!r}"
            )
        return _limit_vector(robot, None, "jmax")
    return _limit_vector(robot, jmax, "jmax")


def finite_times(times: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Sample times as a flat float64 array; NaN or inf is a TrajectoryError."""
    try:
        t = np.asarray(times, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise TrajectoryError(f"times must be numbers [s], got {times!r}") from None
    if not np.all(np.isfinite(t)):
        raise TrajectoryError(
            f"times must be finite numbers [s], got {t[~np.isfinite(t)][0]!r}"
        )
    return t


def sample_times(duration: float, rate: float) -> npt.NDArray[np.float64]:
    """Times ``0, 1/rate, ...`` up to ``duration``, which is always included."""
    if not (isinstance(rate, (int, float)) and math.isfinite(rate) and rate > 0):
        raise TrajectoryError(f"rate must be a positive number of Hz, got {rate!r}")
    if not (math.isfinite(duration) and duration >= 0):
        raise TrajectoryError(
            f"duration must be a finite number of seconds >= 0, got {duration!r}"
        )
    k = int(math.floor(duration * rate + 1e-9))
    t = np.arange(k + 1) / rate
    if duration - t[-1] > 1e-12:
        t = np.append(t, duration)
    else:
        t[-1] = duration
    return t
