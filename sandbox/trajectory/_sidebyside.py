"""Jerk-limited planning side by side with its baselines, at one sample rate.

Private: :mod:`sandbox.trajectory` re-exports :func:`jerk_baselines` and
:class:`Timed`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy.typing as npt

from sandbox.errors import TrajectoryError
from sandbox.trajectory._common import JERK_RATE, LimitReport, check_jerk_limit
from sandbox.trajectory._plan import plan
from sandbox.trajectory._report import sampled_usage
from sandbox.trajectory._ruckig import ruckig_stops

if TYPE_CHECKING:
    from sandbox.dh import DHRobot
    from sandbox.trajectory._value import Trajectory

__all__ = ["Timed", "jerk_baselines"]


@dataclass(frozen=True)
class Timed:
    """One way of timing the waypoints, measured at one sample rate.

    Attributes
    ----------
    name : str
    duration : float
        [s].
    report : LimitReport or None
        Usage of v, a and sampled jerk at the rate (None if it could not run).
    compute_seconds : float
        Wall time to compute the timing (planning, or Ruckig's calculation).
    note : str
        Why it did not run, or what it is.
    """

    name: str
    duration: float
    report: LimitReport | None
    compute_seconds: float
    note: str = ""


def jerk_baselines(
    robot: DHRobot,
    waypoints: npt.ArrayLike,
    vmax: npt.ArrayLike | None = None,
    amax: npt.ArrayLike | None = None,
    jmax: npt.ArrayLike | str = "table",
    *,
    rate: float = JERK_RATE,
    rest_at_reversals: bool = True,
    unlimited: Trajectory | None = None,
    limited: Trajectory | None = None,
) -> list[Timed]:
    """toppra unlimited, toppra jerk-limited and Ruckig stopping, side by side.

    Every row is sampled at ``rate`` Hz and its jerk taken as
    :func:`sampled_jerk` of the samples, against the same limits.

    Parameters
    ----------
    robot : DHRobot
    waypoints : array_like, shape (m, n)
    vmax, amax : array_like, optional
        Limits (SI); default the table's.
    jmax : array_like or ``"table"``
        Jerk limits [rad/s^3 or m/s^3].  The arguments after it are
        keyword-only.
    rate : float
        [Hz] the sample rate of the check (a 1 kHz controller by default).
    rest_at_reversals : bool
        Passed to :func:`plan`.
    unlimited, limited : Trajectory, optional
        The plans without and with ``jmax`` of these waypoints and limits, if
        already made (then not planned again).

    Returns
    -------
    list of Timed
        ``toppra`` (no jerk limit), ``toppra + jerk limit`` (this package's
        method) and ``ruckig, stop at each waypoint`` (its report None and
        a note when ruckig is missing or fails).
    """
    jlim = check_jerk_limit(robot, jmax)
    if jlim is None:
        raise TrajectoryError("jerk_baselines needs jerk limits, got jmax=None")
    rows = []
    made = (("toppra", None, unlimited), ("toppra + jerk limit", jlim, limited))
    for name, limit, traj in made:
        if traj is None:
            traj = plan(
                robot, waypoints, vmax, amax, jmax=limit,
                rest_at_reversals=rest_at_reversals,
            )  # fmt: skip
        report = sampled_usage(traj, rate, jlim)
        rows.append(Timed(name, traj.duration, report, traj.plan_seconds))
    name = "ruckig, stop at each waypoint"
    tic = time.perf_counter()
    try:
        base = ruckig_stops(robot, waypoints, vmax, amax, jlim)
    except TrajectoryError as exc:
        spent = time.perf_counter() - tic
        rows.append(Timed(name, float("nan"), None, spent, str(exc)))
    else:
        rows.append(Timed(name, base.duration, base.report(rate), base.compute_seconds))
    return rows
