"""Planning: toppra on each stretch of the path, the dense post-check, re-plans.

Private: :mod:`sandbox.trajectory` re-exports :func:`plan` and documents the
method (module docstring there).  The path and its grid are built in
``_path``; toppra is called on one stretch in ``_toppra``.
"""

from __future__ import annotations

import logging
import time
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
import numpy.typing as npt

from sandbox.dh import check_robot
from sandbox.errors import TrajectoryError
from sandbox.limits import outside_limits
from sandbox.trajectory._common import (
    ACC_TOL,
    JERK_TOL,
    VEL_TOL,
    check_jerk_limit,
    check_limits,
    check_waypoints,
)
from sandbox.trajectory._jerk import _Smoothed, smooth, times_at
from sandbox.trajectory._path import Stretch, rest_waypoints, spline_path
from sandbox.trajectory._report import LimitReport, dense_report
from sandbox.trajectory._toppra import time_stretch
from sandbox.trajectory._value import Trajectory, _Piece

if TYPE_CHECKING:
    from sandbox.dh import DHRobot

__all__ = ["plan"]

logger = logging.getLogger("sandbox.trajectory")

#: [fraction] first safety margin on the velocity limits given to toppra: none,
#: the post-check decides (a margin costs duration even where not needed).
MARGIN_V = 0.0
#: [fraction] first safety margin on the acceleration limits: toppra's
#: interpolated constraint lets |qdd| reach about 1.0001 x amax between grid
#: points (measured); 0.1% keeps samples at or under the limit, costing at
#: most 0.05% of duration.
MARGIN_A = 1e-3
#: [fraction] added to the observed excess when a re-plan widens the margin.
REPLAN_MARGIN_V = 5e-4
REPLAN_MARGIN_A = 2e-3
#: [fraction] first velocity margin of a jerk-limited plan: the moving
#: average lets |qd| rise up to about 1.001 x vmax where the path bends
#: (measured on random Panda sets); 0.05% costs at most 0.05% of duration.
MARGIN_V_JERK = 5e-4
#: grid intervals per waypoint segment (waypoints are always grid points;
#: ``_path.GRID_MIN`` and ``GRID_MAX`` bound the whole grid).
GRID_PER_SEGMENT = 160
#: evaluations per grid interval in the post-check (both ends included).
CHECK_PER_INTERVAL = 9
#: plans tried (margin widened, grid doubled) before giving up.
MAX_ATTEMPTS = 4
#: [fraction] largest margin a re-plan may reach.
MAX_MARGIN = 0.4
#: the same with a jerk limit, which a path bending sharply at speed can only
#: meet by slowing down a lot (jerk scales with speed^3).
MAX_MARGIN_JERK = 0.9
#: the same with a jerk limit: a jerk the window cannot remove (the path's
#: curvature) slows the timing down step by step.
MAX_ATTEMPTS_JERK = 8
#: [fraction] with a jerk limit, the grid is refined only for an excess this
#: small (toppra's discretization); a larger one comes from the smoothing.
REFINE_BELOW = 1e-2


def plan(
    robot: DHRobot,
    waypoints: npt.ArrayLike,
    vmax: npt.ArrayLike | None = None,
    amax: npt.ArrayLike | None = None,
    *,
    jmax: npt.ArrayLike | str | None = None,
    grid_per_segment: int = GRID_PER_SEGMENT,
    margin_v: float = MARGIN_V,
    margin_a: float = MARGIN_A,
    rest_at_reversals: bool = True,
    check_qlim: bool = True,
) -> Trajectory:
    """Time-optimal rest-to-rest trajectory through every waypoint.

    A natural cubic spline through the waypoints (and two shape points per
    segment, see ``_path.spline_path``), parameterized by chord length, is
    timed by toppra with ``ParametrizeConstAccel`` under per-joint limits
    (shrunk by a margin if asked); the result is then checked at dense samples and
    re-planned with a wider margin and a finer grid until within
    ``VEL_TOL`` / ``ACC_TOL``.

    Parameters
    ----------
    robot : DHRobot
    waypoints : array_like, shape (m, n)
        rad or m, ``m >= 2``, within ``robot.qlim``.
    vmax, amax : array_like, shape () or (n,), optional
        rad/s and rad/s^2 (m/s, m/s^2); default the table's.
    jmax : array_like, shape () or (n,), ``"table"`` or None
        Jerk limits, rad/s^3 (m/s^3); ``"table"``: the table's; None (the
        default): no jerk limit, toppra's bang-bang timing as it is.  With a
        limit, each rest-to-rest piece of toppra's timing is smoothed by a
        moving average of the path position (``_jerk``) and the jerk is
        checked with velocity and acceleration at the dense samples.
    grid_per_segment : int
        toppra grid intervals per waypoint segment.
    margin_v, margin_a : float
        First safety margins (fractions of the limits), default 0: widened
        only when the post-check finds an excess.
    rest_at_reversals : bool
        Rest at the waypoints where the binding joint reverses
        (``_path.rest_waypoints``), planning each stretch between rests
        separately; False: one spline.
    check_qlim : bool
        Raise when the spline leaves the joint limits between waypoints.

    Returns
    -------
    Trajectory

    Raises
    ------
    TrajectoryError
        Bad waypoints or limits (see :func:`check_waypoints`,
        :func:`check_limits`), a spline leaving the joint limits, a toppra
        failure (naming where), or limits still exceeded after
        ``MAX_ATTEMPTS`` plans.

    Examples
    --------
    >>> import sandbox
    >>> robot = sandbox.load_robot("ur5")
    >>> traj = plan(robot, [[0, 0, 0, 0, 0, 0], [1, -1, 1, 0, 0.5, 0]],
    ...             vmax=1.0, amax=2.0)
    >>> round(traj.duration, 2), traj.report.within()
    (1.5, True)
    """
    t_start = time.perf_counter()
    robot = check_robot(robot)
    wp = check_waypoints(robot, waypoints)
    vlim, alim = check_limits(robot, vmax, amax)
    jlim = check_jerk_limit(robot, jmax)
    if jlim is not None:
        margin_v = max(margin_v, MARGIN_V_JERK)
    _check_options(grid_per_segment, margin_v, margin_a)
    rests = (
        rest_waypoints(wp, vlim, alim) if rest_at_reversals else (0, wp.shape[0] - 1)
    )
    stretches = [
        Stretch(a, *spline_path(wp[a : b + 1]))
        for a, b in zip(rests[:-1], rests[1:], strict=True)
    ]
    toppra_seconds = 0.0
    per_seg = grid_per_segment
    attempt_log: list[tuple[int, float, float, float, float]] = []
    attempts = MAX_ATTEMPTS if jlim is None else MAX_ATTEMPTS_JERK
    for attempt in range(1, attempts + 1):
        timed = _time_stretches(
            robot, stretches, (vlim * (1 - margin_v), alim * (1 - margin_a)),
            jlim, per_seg, check_qlim=check_qlim,
        )  # fmt: skip
        toppra_seconds += timed.toppra_seconds
        report = dense_report(timed.checked, vlim, alim, jlim, margin_v, margin_a)
        attempt_log.append(
            (per_seg, margin_v, margin_a, report.max_vel_ratio, report.max_acc_ratio)
        )
        if report.within():
            break
        logger.debug(
            "attempt %d: vel %.5f acc %.5f; re-planning",
            attempt, report.max_vel_ratio, report.max_acc_ratio,
        )  # fmt: skip
        margin_v, margin_a = _widened_margins(report, margin_v, margin_a, jlim)
        worst = max(report.max_vel_ratio, report.max_acc_ratio, report.max_jerk_ratio)
        if jlim is None or worst <= 1 + REFINE_BELOW:
            per_seg *= 2
    else:
        raise _still_exceeded(attempts, report, jlim)
    pieces = timed.pieces
    wp_times = _waypoint_times(stretches, pieces)
    for arr in (wp, vlim, alim, wp_times, *(() if jlim is None else (jlim,))):
        arr.setflags(write=False)  # a frozen value: its arrays are read-only
    return Trajectory(
        waypoints=wp,
        vmax=vlim,
        amax=alim,
        duration=timed.duration,
        waypoint_times=wp_times,
        rests=rests,
        report=report,
        attempts=attempt,
        grid_size=sum(p.grid.size for p in pieces),
        plan_seconds=time.perf_counter() - t_start,
        toppra_seconds=toppra_seconds,
        _pieces=tuple(pieces),
        _attempt_log=tuple(attempt_log),
        jmax=jlim,
        windows=tuple(p.tau for p in pieces if isinstance(p, _Smoothed)),
    )


def _check_options(grid_per_segment: Any, margin_v: float, margin_a: float) -> None:
    """The grid and margin options of :func:`plan`, or a TrajectoryError."""
    if not (isinstance(grid_per_segment, int) and grid_per_segment >= 1):
        raise TrajectoryError(
            f"grid_per_segment must be a positive integer, got {grid_per_segment!r}"
        )
    for name, m in (("margin_v", margin_v), ("margin_a", margin_a)):
        if not (0 <= m < 0.5):
            raise TrajectoryError(f"{name} must be in [0, 0.5), got {m!r}")


class _Timed(NamedTuple):
    """One plan of every stretch: its pieces and what the post-check needs."""

    pieces: list[_Piece | _Smoothed]
    checked: list[tuple[npt.NDArray[np.float64], ...]]
    duration: float
    toppra_seconds: float


def _time_stretches(
    robot: DHRobot,
    stretches: list[Stretch],
    shrunk: tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]],
    jlim: npt.NDArray[np.float64] | None,
    per_seg: int,
    *,
    check_qlim: bool,
) -> _Timed:
    """toppra (then the jerk smoothing, with ``jlim``) on each stretch in turn.

    ``shrunk`` is ``(vlim, alim)``, the limits shrunk by the margins.  Each
    piece is sampled densely: every grid interval at ``CHECK_PER_INTERVAL``
    points, both ends, so both sides of each jump in qdd are seen.
    """
    frac = np.linspace(0.0, 1.0, CHECK_PER_INTERVAL)
    pieces: list[_Piece | _Smoothed] = []
    checked: list[tuple[npt.NDArray[np.float64], ...]] = []
    t0, toppra_seconds = 0.0, 0.0
    for stretch in stretches:
        piece, toc = time_stretch(stretch, shrunk, per_seg, t0)
        toppra_seconds += toc
        idx = np.repeat(np.arange(piece.us.size), frac.size)
        dt = (np.diff(piece.ts)[:, None] * frac[None, :]).reshape(-1)
        q, qd, qdd = piece.evaluate(idx, dt)
        t_check = piece.ts[idx] + dt
        if check_qlim:  # the smoothed timing keeps this path
            _check_spline_qlim(robot, stretch, piece, (t_check, q))
        if jlim is None:
            checked.append((t_check + t0, qd, qdd))
            pieces.append(piece)
        else:
            smoothed, dense = smooth(piece, jlim, t0, CHECK_PER_INTERVAL)
            checked.append((dense[0], dense[2], dense[3], dense[4]))
            pieces.append(smoothed)
        t0 += pieces[-1].duration
    return _Timed(pieces, checked, t0, toppra_seconds)


def _widened_margins(
    report: LimitReport,
    margin_v: float,
    margin_a: float,
    jlim: npt.NDArray[np.float64] | None,
) -> tuple[float, float]:
    """The margins of the next plan, widened to the excess the report observed.

    Each margin grows to the observed excess (plus a little); a jerk the
    window could not remove (the path's curvature) slows the timing down:
    jerk scales with speed^3.
    """
    rv, ra, rj = report.max_vel_ratio, report.max_acc_ratio, report.max_jerk_ratio
    cap = MAX_MARGIN if jlim is None else MAX_MARGIN_JERK
    if rv > 1 + VEL_TOL:
        margin_v = min(cap, 1 - (1 - margin_v) / rv + REPLAN_MARGIN_V)
    if ra > 1 + ACC_TOL:
        margin_a = min(cap, 1 - (1 - margin_a) / ra + REPLAN_MARGIN_A)
    if rj > 1 + JERK_TOL:
        margin_v = min(cap, 1 - (1 - margin_v) / rj ** (1 / 3) + REPLAN_MARGIN_V)
        margin_a = min(cap, 1 - (1 - margin_a) / rj ** (2 / 3) + REPLAN_MARGIN_A)
    return margin_v, margin_a


def _still_exceeded(
    attempts: int, report: LimitReport, jlim: npt.NDArray[np.float64] | None
) -> TrajectoryError:
    """The error when the last of ``attempts`` plans still exceeds a limit."""
    return TrajectoryError(
        f"limits still exceeded after {attempts} plans (max |qd|/vmax "
        f"= {report.max_vel_ratio:.4f}, max |qdd|/amax = "
        f"{report.max_acc_ratio:.4f}"
        + ("" if jlim is None else f", max |jerk|/jmax = {report.max_jerk_ratio:.4f}")
        + "); add waypoints where the path bends sharply"
    )


def _waypoint_times(
    stretches: list[Stretch], pieces: list[_Piece | _Smoothed]
) -> npt.NDArray[np.float64]:
    """The time of each waypoint: each stretch's, its last one shared with the next."""
    last = len(pieces) - 1
    return np.concatenate(
        [
            (times_at(p, stretch.s_wp) + p.t0)[: -1 if k < last else None]
            for k, (stretch, p) in enumerate(zip(stretches, pieces, strict=True))
        ]
    )


def _check_spline_qlim(
    robot: DHRobot,
    stretch: Stretch,
    piece: _Piece,
    dense: tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]],
) -> None:
    """Raise when the piece's dense samples ``(t, q)`` leave the joint limits."""
    t, q = dense
    over = outside_limits(robot, q)  # to sandbox.limits.LIMIT_ATOL
    if not over.any():
        return
    qlim = robot.qlim
    k, j = (int(v) for v in np.argwhere(over)[0])
    seg = stretch.segment(float(np.interp(t[k], piece.ts, piece.grid)))
    raise TrajectoryError(
        f"the spline through the waypoints leaves the limits of joint {j + 1} "
        f"between waypoints {seg} and {seg + 1} (q{j + 1} = {q[k, j]:.6g}, limits "
        f"[{qlim[j, 0]:.6g}, {qlim[j, 1]:.6g}]); add a waypoint there or move "
        "the waypoints away from the limit"
    )
