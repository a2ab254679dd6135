"""Ruckig baseline: jerk-limited rest-to-rest segments, one per waypoint pair.

Ruckig (L. Berscheid and T. Kroeger, "Jerk-limited Real-time Trajectory
Generation with Arbitrary Target States", RSS 2021; MIT licence, the optional
extra ``jerk``) computes the time-optimal jerk-limited motion between two
states, all joints synchronised in time.  Chaining one rest-to-rest problem
per segment gives the jerk-limited version of "stop at every waypoint".

Ruckig's traps, and what this module does about them:

* waypoints (``InputParameter.intermediate_positions``) are a feature of
  Ruckig Pro; the PyPI wheel sends such a problem over plain HTTP to a cloud
  service.  This module never sets them: every segment is its own two-state
  problem (a test scans ``sandbox/`` for the name and runs the baseline with
  socket connections blocked);
* position limits are silently ignored (its documentation: they are a
  feature of Ruckig Pro), so the joint limits are checked here on the
  extrema Ruckig reports for each segment;
* the joints are synchronised in time, not in phase, so a multi-joint
  segment is not the straight line between its waypoints in joint space.

Private: :mod:`sandbox.trajectory` re-exports :func:`ruckig_stops` and
:class:`RuckigBaseline`.
"""

from __future__ import annotations

import importlib
import time
from dataclasses import dataclass, field
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from sandbox.errors import TrajectoryError
from sandbox.limits import LIMIT_ATOL
from sandbox.trajectory._baselines import RestToRest
from sandbox.trajectory._common import (
    JERK_RATE,
    LimitReport,
    check_jerk_limit,
    check_limits,
    check_waypoints,
)
from sandbox.trajectory._report import sampled_usage

if TYPE_CHECKING:
    from sandbox.dh import DHRobot

__all__ = ["RuckigBaseline", "ruckig_stops", "import_ruckig"]

#: How to get the optional dependency.
INSTALL_HINT = 'pip install "dh-sandbox[jerk]"'


def import_ruckig() -> ModuleType:
    """Return the ``ruckig`` module, or raise naming the extra to install."""
    try:
        return importlib.import_module("ruckig")
    except ImportError:
        raise TrajectoryError(
            f"the Ruckig baseline needs the optional package ruckig: {INSTALL_HINT}"
        ) from None


@dataclass(frozen=True, eq=False)
class RuckigBaseline(RestToRest):
    """Ruckig's rest-to-rest motions chained: at rest at every waypoint.

    Attributes
    ----------
    waypoints : ndarray, shape (m, n)
    vmax, amax, jmax : ndarray, shape (n,)
        The limits (SI).
    segment_durations : ndarray, shape (m - 1,)
        [s] Ruckig's time-optimal duration of each segment.
    compute_seconds : float
        Wall time of Ruckig's calculations, all segments.
    """

    waypoints: npt.NDArray[np.float64]
    vmax: npt.NDArray[np.float64]
    amax: npt.NDArray[np.float64]
    jmax: npt.NDArray[np.float64]
    segment_durations: npt.NDArray[np.float64]
    compute_seconds: float
    _segments: tuple[Any, ...] = field(repr=False)

    kind = "ruckig"

    def at(self, times: npt.ArrayLike) -> tuple[npt.NDArray[np.float64], ...]:
        """Evaluate at times [s] (clipped): ``t (k,), q, qd, qdd (k, n)``."""
        t, seg, tau = self._segment_at(times)
        out = np.empty((3, t.size, self.waypoints.shape[1]))
        for k, (i, tk) in enumerate(zip(seg, tau, strict=True)):
            out[:, k] = self._segments[i].at_time(float(tk))
        return t, out[0], out[1], out[2]

    def report(self, rate: float = JERK_RATE) -> LimitReport:
        """Limit usage of the samples at ``rate`` Hz, sampled jerk included."""
        return sampled_usage(self, rate, self.jmax)


def _segment(
    rk: ModuleType,
    q0: npt.NDArray[np.float64],
    q1: npt.NDArray[np.float64],
    limits: tuple[npt.NDArray[np.float64], ...],
) -> Any:
    """One rest-to-rest Ruckig problem (no intermediate waypoints, ever)."""
    n = q0.size
    inp = rk.InputParameter(n)
    inp.current_position, inp.target_position = q0.tolist(), q1.tolist()
    inp.current_velocity = inp.current_acceleration = [0.0] * n
    inp.target_velocity = inp.target_acceleration = [0.0] * n
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = (
        lim.tolist() for lim in limits
    )
    traj = rk.Trajectory(n)
    result = rk.Ruckig(n).calculate(inp, traj)
    if result not in (rk.Result.Working, rk.Result.Finished):
        raise TrajectoryError(f"Ruckig could not compute the segment: {result}")
    return traj


def ruckig_stops(
    robot: DHRobot,
    waypoints: npt.ArrayLike,
    vmax: npt.ArrayLike | None = None,
    amax: npt.ArrayLike | None = None,
    jmax: npt.ArrayLike | str = "table",
) -> RuckigBaseline:
    """Jerk-limited stop-at-every-waypoint baseline: Ruckig per segment.

    Parameters
    ----------
    robot : DHRobot
    waypoints : array_like, shape (m, n)
        rad or m, within ``robot.qlim``.
    vmax, amax : array_like, shape () or (n,), optional
        Limits (SI); default the table's.
    jmax : array_like, shape () or (n,), or ``"table"``
        Jerk limits [rad/s^3 or m/s^3]; default the table's.

    Returns
    -------
    RuckigBaseline

    Raises
    ------
    TrajectoryError
        ruckig not installed (naming the extra), bad waypoints or limits,
        Ruckig failing on a segment, or a segment leaving the joint limits
        (Ruckig does not enforce them; checked here on its extrema).

    Examples
    --------
    >>> import sandbox
    >>> panda = sandbox.load_robot("panda")
    >>> b = ruckig_stops(panda, [[0, 0, 0, -1, 0, 1, 0], [1, 0, 0, -1, 0, 1, 0]])
    >>> round(b.duration, 3)
    0.607
    """
    rk = import_ruckig()
    wp = check_waypoints(robot, waypoints)
    vlim, alim = check_limits(robot, vmax, amax)
    jlim = check_jerk_limit(robot, jmax)
    if jlim is None:
        raise TrajectoryError("ruckig_stops needs jerk limits, got jmax=None")
    qlim = robot.qlim
    segments = []
    tic = time.perf_counter()
    for i in range(wp.shape[0] - 1):
        traj = _segment(rk, wp[i], wp[i + 1], (vlim, alim, jlim))
        segments.append(traj)
    seconds = time.perf_counter() - tic
    for i, traj in enumerate(segments):
        for j, bound in enumerate(traj.position_extrema):
            if (
                bound.min < qlim[j, 0] - LIMIT_ATOL
                or bound.max > qlim[j, 1] + LIMIT_ATOL
            ):
                raise TrajectoryError(
                    f"Ruckig's segment from waypoint {i} to {i + 1} takes joint "
                    f"{j + 1} to [{bound.min:.6g}, {bound.max:.6g}], outside its "
                    f"limits [{qlim[j, 0]:.6g}, {qlim[j, 1]:.6g}] (Ruckig ignores "
                    "position limits); add a waypoint there"
                )
    durations = np.array([traj.duration for traj in segments])
    for arr in (wp, vlim, alim, jlim, durations):
        arr.setflags(write=False)
    return RuckigBaseline(wp, vlim, alim, jlim, durations, seconds, tuple(segments))
