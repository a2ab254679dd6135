"""Planning: the path, toppra on a grid, the dense post-check, re-plans.

Private: :mod:`sandbox.trajectory` re-exports :func:`plan` and documents the
method (module docstring there).
"""

from __future__ import annotations

import contextlib
import logging
import math
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
from scipy.interpolate import CubicSpline

from sandbox._checks import check_robot
from sandbox.errors import TrajectoryError
from sandbox.limits import outside_limits
from sandbox.trajectory._common import (
    ACC_TOL,
    VEL_TOL,
    check_limits,
    check_waypoints,
    limit_usage,
)
from sandbox.trajectory._toppra import import_toppra
from sandbox.trajectory._value import Trajectory, _Piece

if TYPE_CHECKING:
    from sandbox.dh import DHRobot

__all__ = ["plan", "toppra_solves", "ToppraSolve"]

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
#: [fraction] shape points of the spline, on each chord at this fraction from
#: both ends (chosen by measurement: 0.1 to 0.5 tried, see the report).
AUX_FRACTION = 0.45
#: grid intervals per waypoint segment (waypoints are always grid points).
GRID_PER_SEGMENT = 160
#: minimum number of grid intervals on the whole path.
GRID_MIN = 200
#: grid intervals above which the per-segment count is lowered (long paths).
GRID_MAX = 6000
#: evaluations per grid interval in the post-check (both ends included).
CHECK_PER_INTERVAL = 9
#: plans tried (margin widened, grid doubled) before giving up.
MAX_ATTEMPTS = 4


def _path(
    wp: npt.NDArray[np.float64],
) -> tuple[npt.NDArray[np.float64], CubicSpline]:
    """Waypoint path positions and the spline through the waypoints.

    The path parameter is the length of the polygon through the waypoints
    (chord length).  The natural cubic spline passes through every waypoint
    and through two shape points per segment, on the chord at
    :data:`AUX_FRACTION` from each end; they keep the curve close to the
    polygon (no overshoot past the segment's ends, a path barely longer than
    the chords) while it stays C2 and never has to stop at a waypoint.

    Returns
    -------
    s_waypoints : ndarray, shape (m,)
        Path position of each waypoint.
    spline : CubicSpline
        ``q(s)``, shape (n,) per ``s``.
    """
    step = np.diff(wp, axis=0)
    length = np.linalg.norm(step, axis=1)
    s_wp = np.concatenate([[0.0], np.cumsum(length)])
    f = AUX_FRACTION
    knots = np.concatenate(
        [np.stack([s_wp[:-1], s_wp[:-1] + f * length, s_wp[:-1] + (1 - f) * length], 1)
         .reshape(-1), s_wp[-1:]]
    )  # fmt: skip
    points = np.concatenate(
        [np.stack([wp[:-1], wp[:-1] + f * step, wp[:-1] + (1 - f) * step], 1)
         .reshape(-1, wp.shape[1]), wp[-1:]]
    )  # fmt: skip
    return s_wp, CubicSpline(knots, points, bc_type="natural")


def _grid(s_wp: npt.NDArray[np.float64], per_segment: int) -> npt.NDArray[np.float64]:
    """Grid holding every waypoint: ``per_segment`` equal intervals per segment.

    ``per_segment`` is lowered to keep at most about ``GRID_MAX`` intervals,
    raised to at least ``GRID_MIN`` in all, and rounded up to a multiple of
    20 so that the shape points at 0.45 and 0.55 of each segment are grid
    points too.
    """
    m = s_wp.size - 1
    k = max(min(per_segment, GRID_MAX // m), math.ceil(GRID_MIN / m))
    k = 20 * math.ceil(k / 20)
    parts = [np.linspace(s_wp[i], s_wp[i + 1], k + 1)[:-1] for i in range(m)]
    return np.concatenate([*parts, s_wp[-1:]])


class _DropToppraFailure(logging.Filter):
    """Drop toppra's "Fail to parametrize" warning: it becomes our exception."""

    def filter(self, record: logging.LogRecord) -> bool:
        return record.levelno > logging.WARNING


@contextlib.contextmanager
def _quiet_toppra() -> Iterator[None]:
    names = (
        "toppra.algorithm.algorithm",
        "toppra.algorithm.reachabilitybased.reachability_algorithm",
    )
    loggers = [logging.getLogger(n) for n in names]
    flt = _DropToppraFailure()
    for lg in loggers:
        lg.addFilter(flt)
    try:
        yield
    finally:
        for lg in loggers:
            lg.removeFilter(flt)


def _solve(
    spline: CubicSpline,
    grid: npt.NDArray[np.float64],
    vlim: npt.NDArray[np.float64],
    alim: npt.NDArray[np.float64],
) -> tuple[npt.NDArray[np.float64] | None, Any]:
    """Path velocities sd at the grid points from toppra (None on failure)."""
    toppra = import_toppra()
    path = toppra.SplineInterpolator(spline.x, spline(spline.x))
    # Use our own spline object (same knots, same data, same boundary type).
    path.cspl, path.cspld, path.cspldd = (
        spline,
        spline.derivative(),
        spline.derivative(2),
    )
    constraints = [
        toppra.constraint.JointVelocityConstraint(np.c_[-vlim, vlim]),
        toppra.constraint.JointAccelerationConstraint(np.c_[-alim, alim]),
    ]
    inst = toppra.algorithm.TOPPRA(
        constraints, path, gridpoints=grid, parametrizer="ParametrizeConstAccel"
    )
    with _quiet_toppra():
        inst.compute_parameterization(0.0, 0.0)
    data = inst.problem_data
    ok = data.return_code == toppra.algorithm.ParameterizationReturnCode.Ok
    return (np.asarray(data.sd_vec, dtype=np.float64) if ok else None), data


def _failure(
    data: Any,
    grid: npt.NDArray[np.float64],
    ss: npt.NDArray[np.float64],
    first: int = 0,
) -> TrajectoryError:
    """Say where toppra found the path infeasible."""
    K = getattr(data, "K", None)
    where = ""
    if K is not None:
        K = np.asarray(K)
        bad = np.flatnonzero(np.isnan(K).any(axis=1) | (K[:, 1] < K[:, 0]))
        if bad.size:
            i = int(bad[-1])
            seg = first + _segment(grid[i], ss)
            where = (
                f" at grid point {i} of {grid.size} (path position {grid[i]:.4g}, "
                f"between waypoints {seg} and {seg + 1})"
            )
    return TrajectoryError(
        f"toppra could not parameterize the path ({data.return_code}): no "
        f"path velocity satisfies the velocity and acceleration limits{where}"
    )


def _rests(
    wp: npt.NDArray[np.float64],
    vlim: npt.NDArray[np.float64],
    alim: npt.NDArray[np.float64],
) -> tuple[int, ...]:
    """Waypoints where the binding joint reverses: resting there costs nothing.

    The binding joint of a segment is the one whose own rest-to-rest
    (trapezoid) time is longest.  When the same joint binds both segments at a
    waypoint and reverses there, it must stop at that waypoint anyway, and a
    rest is optimal for it; a smooth spline would carry it past its extreme
    value and lose time (measured: up to 1% against the trapezoid baseline).
    """
    step = np.abs(np.diff(wp, axis=0))
    cruise = (step / vlim) ** 2 >= step / alim
    t1 = np.where(cruise, step / vlim + vlim / alim, 2 * np.sqrt(step / alim))
    binding = t1.argmax(axis=1)
    signed = np.diff(wp, axis=0)
    inner = [
        k
        for k in range(1, wp.shape[0] - 1)
        if binding[k - 1] == binding[k]
        and signed[k - 1, binding[k]] * signed[k, binding[k]] < 0
    ]
    return (0, *inner, wp.shape[0] - 1)


def _segment(s: float, s_wp: npt.NDArray[np.float64]) -> int:
    """Index i of the waypoint segment [i, i+1] holding path position s."""
    return int(np.clip(np.searchsorted(s_wp, s, side="right") - 1, 0, s_wp.size - 2))


def _stalled(
    i: int,
    grid: npt.NDArray[np.float64],
    s_wp: npt.NDArray[np.float64],
    first: int,
    vlim: npt.NDArray[np.float64],
    alim: npt.NDArray[np.float64],
) -> TrajectoryError:
    seg = first + _segment(grid[i], s_wp)
    return TrajectoryError(
        f"toppra returned a zero path velocity at grid point {i} of {grid.size} "
        f"(between waypoints {seg} and {seg + 1}), so the arm would never "
        f"arrive; the limits (smallest vmax {vlim.min():.3g}, amax "
        f"{alim.min():.3g}) are too small for toppra's numerics at this path scale"
    )


def _plan_piece(
    spline: CubicSpline,
    s_wp: npt.NDArray[np.float64],
    first: int,
    vlim: npt.NDArray[np.float64],
    alim: npt.NDArray[np.float64],
    per_seg: int,
    t0: float,
) -> tuple[_Piece, float]:
    """toppra on one rest-to-rest piece; returns it and the toppra time."""
    grid = _grid(s_wp, per_seg)
    tic = time.perf_counter()
    sd, data = _solve(spline, grid, vlim, alim)
    toc = time.perf_counter() - tic
    if sd is None:
        raise _failure(data, grid, s_wp, first)
    sd = np.maximum(sd, 0.0)
    stall = np.flatnonzero(sd[1:-1] <= 0.0)
    if stall.size:
        raise _stalled(int(stall[0]) + 1, grid, s_wp, first, vlim, alim)
    ds = np.diff(grid)
    us = 0.5 * (sd[1:] ** 2 - sd[:-1] ** 2) / ds
    ts = np.concatenate([[0.0], np.cumsum(2 * ds / (sd[:-1] + sd[1:]))])
    return _Piece(spline, grid, sd, us, ts, t0), toc


def plan(
    robot: DHRobot,
    waypoints: npt.ArrayLike,
    vmax: npt.ArrayLike | None = None,
    amax: npt.ArrayLike | None = None,
    *,
    grid_per_segment: int = GRID_PER_SEGMENT,
    margin_v: float = MARGIN_V,
    margin_a: float = MARGIN_A,
    rest_at_reversals: bool = True,
    check_qlim: bool = True,
) -> Trajectory:
    """Time-optimal rest-to-rest trajectory through every waypoint.

    A natural cubic spline through the waypoints (and two shape points per
    segment, see ``_path``), parameterized by chord length, is timed by
    toppra with ``ParametrizeConstAccel`` under per-joint limits (shrunk by
    a margin if asked); the result is then checked at dense samples and
    re-planned with a wider margin and a finer grid until within
    ``VEL_TOL`` / ``ACC_TOL``.

    Parameters
    ----------
    robot : DHRobot
    waypoints : array_like, shape (m, n)
        rad or m, ``m >= 2``, within ``robot.qlim``.
    vmax, amax : array_like, shape () or (n,), optional
        rad/s and rad/s^2 (m/s, m/s^2); default the table's.
    grid_per_segment : int
        toppra grid intervals per waypoint segment.
    margin_v, margin_a : float
        First safety margins (fractions of the limits), default 0: widened
        only when the post-check finds an excess.
    rest_at_reversals : bool
        Rest at the waypoints where the binding joint reverses (``_rests``),
        planning each stretch between rests separately; False: one spline.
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
    if not (isinstance(grid_per_segment, int) and grid_per_segment >= 1):
        raise TrajectoryError(
            f"grid_per_segment must be a positive integer, got {grid_per_segment!r}"
        )
    for name, m in (("margin_v", margin_v), ("margin_a", margin_a)):
        if not (0 <= m < 0.5):
            raise TrajectoryError(f"{name} must be in [0, 0.5), got {m!r}")
    rests = _rests(wp, vlim, alim) if rest_at_reversals else (0, wp.shape[0] - 1)
    paths = [
        (a, *_path(wp[a : b + 1])) for a, b in zip(rests[:-1], rests[1:], strict=True)
    ]
    toppra_seconds = 0.0
    per_seg = grid_per_segment
    attempt_log: list[tuple[int, float, float, float, float]] = []
    frac = np.linspace(0.0, 1.0, CHECK_PER_INTERVAL)
    for attempt in range(1, MAX_ATTEMPTS + 1):
        pieces: list[_Piece] = []
        checked = []
        t0 = 0.0
        for first, s_wp, spline in paths:
            piece, toc = _plan_piece(
                spline, s_wp, first, vlim * (1 - margin_v), alim * (1 - margin_a),
                per_seg, t0,
            )  # fmt: skip
            toppra_seconds += toc
            # Dense post-check: every interval at CHECK_PER_INTERVAL points,
            # both ends, so both sides of each jump in qdd are seen.
            idx = np.repeat(np.arange(piece.us.size), frac.size)
            dt = (np.diff(piece.ts)[:, None] * frac[None, :]).reshape(-1)
            q, qd, qdd = piece.evaluate(idx, dt)
            t_check = piece.ts[idx] + dt
            if check_qlim:
                _check_spline_qlim(robot, q, t_check, piece, s_wp, first)
            checked.append((t_check + t0, qd, qdd))
            pieces.append(piece)
            t0 += float(piece.ts[-1])
        optimality = min(1 - margin_v, math.sqrt(1 - margin_a))
        t_all, qd_all, qdd_all = (
            checked[0]
            if len(checked) == 1  # one piece: no copy
            else (np.concatenate([c[i] for c in checked]) for i in range(3))
        )
        report = limit_usage(
            t_all, qd_all, qdd_all, vlim, alim,
            margin_v=margin_v, margin_a=margin_a, optimality=optimality,
        )  # fmt: skip
        attempt_log.append(
            (per_seg, margin_v, margin_a, report.max_vel_ratio, report.max_acc_ratio)
        )
        if report.within():
            break
        # Widen each margin to the observed excess (plus a little) and refine
        # the grid.
        rv, ra = report.max_vel_ratio, report.max_acc_ratio
        logger.debug("attempt %d: vel %.5f acc %.5f; re-planning", attempt, rv, ra)
        if rv > 1 + VEL_TOL:
            margin_v = min(0.4, 1 - (1 - margin_v) / rv + REPLAN_MARGIN_V)
        if ra > 1 + ACC_TOL:
            margin_a = min(0.4, 1 - (1 - margin_a) / ra + REPLAN_MARGIN_A)
        per_seg *= 2
    else:
        raise TrajectoryError(
            f"limits still exceeded after {MAX_ATTEMPTS} plans (max |qd|/vmax "
            f"= {report.max_vel_ratio:.4f}, max |qdd|/amax = "
            f"{report.max_acc_ratio:.4f}); "
            "add waypoints where the path bends sharply"
        )
    wp_times = np.concatenate(
        [
            (np.interp(s_wp, p.grid, p.ts) + p.t0)[
                : -1 if k < len(pieces) - 1 else None
            ]
            for k, ((_, s_wp, _), p) in enumerate(zip(paths, pieces, strict=True))
        ]
    )
    for arr in (wp, vlim, alim, wp_times):
        arr.setflags(write=False)  # a frozen value: its arrays are read-only
    return Trajectory(
        waypoints=wp,
        vmax=vlim,
        amax=alim,
        duration=t0,
        waypoint_times=wp_times,
        rests=rests,
        report=report,
        attempts=attempt,
        grid_size=sum(p.grid.size for p in pieces),
        plan_seconds=time.perf_counter() - t_start,
        toppra_seconds=toppra_seconds,
        _pieces=tuple(pieces),
        _attempt_log=tuple(attempt_log),
    )


def _check_spline_qlim(
    robot: DHRobot,
    q: npt.NDArray[np.float64],
    t: npt.NDArray[np.float64],
    piece: _Piece,
    s_wp: npt.NDArray[np.float64],
    first: int,
) -> None:
    over = outside_limits(robot, q)  # to sandbox.limits.LIMIT_ATOL
    if not over.any():
        return
    qlim = robot.qlim
    k, j = (int(v) for v in np.argwhere(over)[0])
    seg = first + _segment(float(np.interp(t[k], piece.ts, piece.grid)), s_wp)
    raise TrajectoryError(
        f"the spline through the waypoints leaves the limits of joint {j + 1} "
        f"between waypoints {seg} and {seg + 1} (q{j + 1} = {q[k, j]:.6g}, limits "
        f"[{qlim[j, 0]:.6g}, {qlim[j, 1]:.6g}]); add a waypoint there or move "
        "the waypoints away from the limit"
    )


@dataclass(frozen=True)
class ToppraSolve:
    """One toppra solve a plan made, ready to run again (:func:`toppra_solves`).

    Attributes
    ----------
    grid : ndarray, shape (k,)
        The path positions of toppra's grid.
    per_segment : int
        Grid intervals per segment the plan asked for (before ``_grid``
        raised it to its minimum and a multiple of 20).
    margin_v, margin_a : float
        The safety margins of that plan (fractions of the limits).
    vel_ratio, acc_ratio : float
        What the post-check found: max |qd|/vmax and max |qdd|/amax.
    """

    grid: npt.NDArray[np.float64]
    per_segment: int
    margin_v: float
    margin_a: float
    vel_ratio: float
    acc_ratio: float
    _spline: CubicSpline = field(repr=False)
    _vlim: npt.NDArray[np.float64] = field(repr=False)
    _alim: npt.NDArray[np.float64] = field(repr=False)

    def __call__(self) -> tuple[npt.NDArray[np.float64] | None, Any]:
        """The bare toppra calls again: ``(sd at the grid points or None,
        toppra's problem data)``."""
        return _solve(self._spline, self.grid, self._vlim, self._alim)


def toppra_solves(traj: Trajectory) -> list[ToppraSolve]:
    """The toppra solves :func:`plan` made for ``traj``, one per plan, in order.

    Each runs only toppra (interpolator, constraints, ``TOPPRA``,
    ``compute_parameterization``) on the same spline, grid and shrunk limits
    as that plan: the like-for-like reference for what :func:`plan` costs
    beyond toppra (``sandbox bench``).

    Parameters
    ----------
    traj : Trajectory
        Planned as one piece (``rest_at_reversals=False``, or no rest
        between its ends).

    Returns
    -------
    list of ToppraSolve

    Raises
    ------
    TrajectoryError
        For a trajectory that rests between its ends (several pieces).
    """
    if len(traj.rests) != 2:
        raise TrajectoryError(
            f"toppra_solves: expected a trajectory planned as one piece, got "
            f"rests at waypoints {traj.rests}; plan with rest_at_reversals=False"
        )
    s_wp, spline = _path(np.asarray(traj.waypoints))
    return [
        ToppraSolve(
            grid=_grid(s_wp, k),
            per_segment=k,
            margin_v=mv,
            margin_a=ma,
            vel_ratio=rv,
            acc_ratio=ra,
            _spline=spline,
            _vlim=traj.vmax * (1 - mv),
            _alim=traj.amax * (1 - ma),
        )
        for k, mv, ma, rv, ra in traj._attempt_log
    ]
