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

if TYPE_CHECKING:
    from sandbox.dh import DHRobot

#: [fraction] allowed excess of |qd| over vmax at any sample (the brief: 0.1%).
VEL_TOL = 1e-3
#: [fraction] allowed excess of |qdd| over amax at any sample (the brief: 1%).
ACC_TOL = 1e-2
#: [fraction] allowed excess of |jerk| over jmax at any sample (the brief: 1%).
JERK_TOL = 1e-2
#: [Hz] default rate of the sampled-jerk check: a 1 kHz controller (Franka's FCI).
JERK_RATE = 1000.0
#: [rad or m] consecutive waypoints closer than this are duplicates.
DUPLICATE_TOL = 1e-9
#: [rad or m] slack on the joint-limit check of the waypoints and the spline.
QLIM_TOL = 1e-9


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
    outside = (wp < qlim[:, 0] - QLIM_TOL) | (wp > qlim[:, 1] + QLIM_TOL)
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


# -- the limit report ------------------------------------------------------------
#: What the jerk of a sampled report is (``{rate}``: its sample rate in Hz).
SAMPLED_JERK = (
    "jerk = (qdd[k] - qdd[k-1]) / (t[k] - t[k-1]) between consecutive samples "
    "at {rate:g} Hz"
)
#: What the jerk of a planner's dense report is.
ANALYTIC_JERK = (
    "jerk = d3q/dt3 of the smoothed timing, at the dense check samples "
    "(both sides of every jump)"
)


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
    jerk_peak, jerk_time : ndarray, shape (n,), or None
        Peak |jerk| per joint [rad/s^3 or m/s^3] and when [s]; None when the
        report has no jerk (toppra's own dense check: its jerk is unbounded).
    jmax : ndarray, shape (n,), or None
        The jerk limits the ratios are taken against (None: none known).
    jerk_definition : str
        How ``jerk_peak`` was obtained (:data:`SAMPLED_JERK` or
        :data:`ANALYTIC_JERK`).
    """

    vel_ratio: npt.NDArray[np.float64]
    vel_time: npt.NDArray[np.float64]
    acc_ratio: npt.NDArray[np.float64]
    acc_time: npt.NDArray[np.float64]
    samples: int
    margin_v: float = 0.0
    margin_a: float = 0.0
    optimality: float = 1.0
    jerk_peak: npt.NDArray[np.float64] | None = None
    jerk_time: npt.NDArray[np.float64] | None = None
    jmax: npt.NDArray[np.float64] | None = None
    jerk_definition: str = ""

    @property
    def max_vel_ratio(self) -> float:
        """Largest max |qd| / vmax over the joints."""
        return float(self.vel_ratio.max())

    @property
    def max_acc_ratio(self) -> float:
        """Largest max |qdd| / amax over the joints."""
        return float(self.acc_ratio.max())

    @property
    def jerk_ratio(self) -> npt.NDArray[np.float64] | None:
        """Peak |jerk| / jmax per joint, shape (n,); None without both."""
        if self.jerk_peak is None or self.jmax is None:
            return None
        return self.jerk_peak / self.jmax

    @property
    def max_jerk_ratio(self) -> float:
        """Largest peak |jerk| / jmax over the joints (NaN without both)."""
        ratio = self.jerk_ratio
        return math.nan if ratio is None else float(ratio.max())

    def within(
        self,
        vel_tol: float = VEL_TOL,
        acc_tol: float = ACC_TOL,
        jerk_tol: float = JERK_TOL,
    ) -> bool:
        """True when every ratio is at most ``1 + tol`` (jerk: if a jmax is known)."""
        ok = self.max_vel_ratio <= 1 + vel_tol and self.max_acc_ratio <= 1 + acc_tol
        ratio = self.jerk_ratio
        return ok and (ratio is None or bool(ratio.max() <= 1 + jerk_tol))

    def lines(self) -> list[str]:
        """Human-readable rows, one per joint (a jerk column when there is jerk)."""
        head = "joint  max|qd|/vmax  at t [s]   max|qdd|/amax  at t [s]"
        ratio = self.jerk_ratio
        if ratio is not None:
            head += "   max|jerk|/jmax  at t [s]"
        elif self.jerk_peak is not None:
            head += "   max|jerk| [/s^3]  at t [s]"
        rows = [head]
        for j in range(self.vel_ratio.size):
            row = (
                f"q{j + 1:<5d}{self.vel_ratio[j]:>12.4f}{self.vel_time[j]:>10.3f}"
                f"{self.acc_ratio[j]:>15.4f}{self.acc_time[j]:>10.3f}"
            )
            if self.jerk_peak is not None and self.jerk_time is not None:
                value = ratio[j] if ratio is not None else self.jerk_peak[j]
                fmt = ">17.4f" if ratio is not None else ">19.5g"
                row += f"{value:{fmt}}{self.jerk_time[j]:>10.3f}"
            rows.append(row)
        return rows


def _positive(name: str, value: npt.ArrayLike) -> npt.NDArray[np.float64]:
    arr = np.asarray(value, dtype=np.float64)
    if not np.all(arr > 0):  # also catches NaN
        raise TrajectoryError(
            f"limit_usage {name}: expected positive limits, got {arr.tolist()!r}"
        )
    return arr


def sampled_jerk(
    t: npt.ArrayLike, qdd: npt.ArrayLike
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Jerk of sampled accelerations: finite differences between samples.

    ``jerk[k] = (qdd[k+1] - qdd[k]) / (t[k+1] - t[k])``, the mean jerk over
    each sample interval, which is what a controller receiving the samples
    sees (a jump in qdd between two 1 kHz samples reads as jump / 1 ms).
    It never exceeds the true peak jerk (mean value theorem).

    Parameters
    ----------
    t : array_like, shape (k,)
        Increasing sample times [s].
    qdd : array_like, shape (k, n)
        Accelerations at the samples (SI).

    Returns
    -------
    t_jerk : ndarray, shape (k - 1,)
        [s] the end of each interval.
    jerk : ndarray, shape (k - 1, n)
        rad/s^3 or m/s^3.

    Examples
    --------
    >>> _, j = sampled_jerk([0.0, 0.001, 0.002], [[0.0], [0.0], [15.0]])
    >>> j[:, 0].tolist()
    [0.0, 15000.0]
    """
    t = np.asarray(t, dtype=np.float64).reshape(-1)
    qdd = np.asarray(qdd, dtype=np.float64)
    dt = np.diff(t)
    if not np.all(dt > 0):
        raise TrajectoryError("sampled_jerk: sample times must increase strictly")
    return t[1:], np.diff(qdd, axis=0) / dt[:, None]


def limit_usage(
    t: npt.ArrayLike,
    qd: npt.ArrayLike,
    qdd: npt.ArrayLike,
    vmax: npt.ArrayLike,
    amax: npt.ArrayLike,
    *,
    jerk: tuple[npt.ArrayLike, npt.ArrayLike] | None = None,
    jmax: npt.ArrayLike | None = None,
    jerk_definition: str = "",
    margin_v: float = 0.0,
    margin_a: float = 0.0,
    optimality: float = 1.0,
) -> LimitReport:
    """Limit usage of sampled velocities, accelerations and (optionally) jerk.

    Parameters
    ----------
    t : array_like, shape (k,)
        Sample times [s].
    qd, qdd : array_like, shape (k, n)
        Joint velocities and accelerations (SI).
    vmax, amax : array_like, shape (n,)
        Limits (SI).
    jerk : (array_like, array_like), optional
        ``(t_jerk (k2,), jerk (k2, n))``, e.g. from :func:`sampled_jerk`.
    jmax : array_like, shape (n,), optional
        Jerk limits (SI) for the ratios.
    jerk_definition : str
        How the jerk was obtained, for the report.
    margin_v, margin_a, optimality : float
        For the report (see :class:`LimitReport`).

    Returns
    -------
    LimitReport
    """
    t = np.asarray(t, dtype=np.float64)
    vr = np.abs(np.asarray(qd, dtype=np.float64)) / _positive("vmax", vmax)
    ar = np.abs(np.asarray(qdd, dtype=np.float64)) / _positive("amax", amax)
    iv, ia = vr.argmax(axis=0), ar.argmax(axis=0)
    cols = np.arange(vr.shape[1])
    peak = when = None
    if jerk is not None:
        tj = np.asarray(jerk[0], dtype=np.float64)
        jabs = np.abs(np.asarray(jerk[1], dtype=np.float64))
        ij = jabs.argmax(axis=0)
        peak, when = jabs[ij, cols], tj[ij]
    return LimitReport(
        vel_ratio=vr[iv, cols],
        vel_time=t[iv],
        acc_ratio=ar[ia, cols],
        acc_time=t[ia],
        samples=int(t.size),
        margin_v=margin_v,
        margin_a=margin_a,
        optimality=optimality,
        jerk_peak=peak,
        jerk_time=when,
        jmax=None if jmax is None else _positive("jmax", jmax),
        jerk_definition=jerk_definition if jerk is not None else "",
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
