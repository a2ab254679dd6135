"""Shared pieces of the trajectory modules: input gates and the limit report.

Private: the public names are re-exported by :mod:`sandbox.trajectory`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from sandbox.errors import TrajectoryError
from sandbox.limits import outside_limits

if TYPE_CHECKING:
    from sandbox.dh import DHRobot

#: [fraction] allowed excess of |qd| over vmax at any sample (the brief: 0.1%).
VEL_TOL = 1e-3
#: [fraction] allowed excess of |qdd| over amax at any sample (the brief: 1%).
ACC_TOL = 1e-2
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


def _limit_vector(
    robot: DHRobot, value: npt.ArrayLike | None, which: str
) -> npt.NDArray[np.float64]:
    default = robot.vmax if which == "vmax" else robot.amax
    unit = "rad/s or m/s" if which == "vmax" else "rad/s^2 or m/s^2"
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


# -- the limit report ------------------------------------------------------------
@dataclass(frozen=True)
class LimitReport:
    """How much of each limit a trajectory uses, and where.

    Attributes
    ----------
    vel_ratio, acc_ratio : ndarray, shape (n,)
        max |qd| / vmax and max |qdd| / amax per joint over the checked samples.
    vel_time, acc_time : ndarray, shape (n,)
        Time [s] at which each maximum happens.
    samples : int
        Number of samples checked.
    margin_v, margin_a : float
        Safety margins the planner used (0 for a baseline).
    optimality : float
        Lower bound on (time-optimal duration on this path, with the exact
        limits) / (this duration); 1 for a baseline, which is not compared
        with its own optimum.
    """

    vel_ratio: npt.NDArray[np.float64]
    vel_time: npt.NDArray[np.float64]
    acc_ratio: npt.NDArray[np.float64]
    acc_time: npt.NDArray[np.float64]
    samples: int
    margin_v: float = 0.0
    margin_a: float = 0.0
    optimality: float = 1.0

    @property
    def max_vel_ratio(self) -> float:
        """Largest max |qd| / vmax over the joints."""
        return float(self.vel_ratio.max())

    @property
    def max_acc_ratio(self) -> float:
        """Largest max |qdd| / amax over the joints."""
        return float(self.acc_ratio.max())

    def within(self, vel_tol: float = VEL_TOL, acc_tol: float = ACC_TOL) -> bool:
        """True when every ratio is at most ``1 + tol``."""
        return self.max_vel_ratio <= 1 + vel_tol and self.max_acc_ratio <= 1 + acc_tol

    def lines(self) -> list[str]:
        """Human-readable rows, one per joint."""
        rows = ["joint  max|qd|/vmax  at t [s]   max|qdd|/amax  at t [s]"]
        for j in range(self.vel_ratio.size):
            rows.append(
                f"q{j + 1:<5d}{self.vel_ratio[j]:>12.4f}{self.vel_time[j]:>10.3f}"
                f"{self.acc_ratio[j]:>15.4f}{self.acc_time[j]:>10.3f}"
            )
        return rows


def limit_usage(
    t: npt.ArrayLike,
    qd: npt.ArrayLike,
    qdd: npt.ArrayLike,
    vmax: npt.ArrayLike,
    amax: npt.ArrayLike,
    **extra: float,
) -> LimitReport:
    """Limit usage of sampled velocities and accelerations.

    Parameters
    ----------
    t : array_like, shape (k,)
        Sample times [s].
    qd, qdd : array_like, shape (k, n)
        Joint velocities and accelerations (SI).
    vmax, amax : array_like, shape (n,)
        Limits (SI).
    **extra
        ``margin_v``, ``margin_a``, ``optimality`` for the report.

    Returns
    -------
    LimitReport
    """
    t = np.asarray(t, dtype=np.float64)
    limits = {}
    for name, value in (("vmax", vmax), ("amax", amax)):
        arr = np.asarray(value, dtype=np.float64)
        if not np.all(arr > 0):  # also catches NaN
            raise TrajectoryError(
                f"limit_usage {name}: expected positive limits, got {arr.tolist()!r}"
            )
        limits[name] = arr
    vr = np.abs(np.asarray(qd, dtype=np.float64)) / limits["vmax"]
    ar = np.abs(np.asarray(qdd, dtype=np.float64)) / limits["amax"]
    iv, ia = vr.argmax(axis=0), ar.argmax(axis=0)
    cols = np.arange(vr.shape[1])
    return LimitReport(
        vel_ratio=vr[iv, cols],
        vel_time=t[iv],
        acc_ratio=ar[ia, cols],
        acc_time=t[ia],
        samples=int(t.size),
        **extra,
    )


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
