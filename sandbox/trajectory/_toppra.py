"""toppra on one grid: import it, time one rest-to-rest stretch, say where it failed.

Private to :mod:`sandbox.trajectory`; ``_path`` builds the path and ``_plan``
runs the plan-check-replan loop around :func:`time_stretch`.  toppra is
imported without ``matplotlib.pyplot`` (see ``sandbox._nopyplot``).
:func:`toppra_solves` runs a plan's bare toppra calls again (``sandbox bench``).
"""

from __future__ import annotations

import contextlib
import logging
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
from scipy.interpolate import CubicSpline

from sandbox._nopyplot import import_without_pyplot
from sandbox.errors import TrajectoryError
from sandbox.trajectory._path import Stretch, make_grid, spline_path
from sandbox.trajectory._value import _Piece

if TYPE_CHECKING:
    from sandbox.trajectory._value import Trajectory

__all__ = [
    "import_toppra",
    "solve",
    "time_stretch",
    "toppra_failure",
    "ToppraSolve",
    "toppra_solves",
]


def import_toppra() -> ModuleType:
    """Return the ``toppra`` package with its algorithm and constraint modules."""
    return import_without_pyplot("toppra", "toppra.algorithm", "toppra.constraint")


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


def solve(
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


def time_stretch(
    stretch: Stretch,
    limits: tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]],
    per_seg: int,
    t0: float,
) -> tuple[_Piece, float]:
    """toppra on one rest-to-rest stretch; returns its piece and the toppra time.

    ``limits`` is ``(vlim, alim)`` as toppra should keep them (shrunk by the
    plan's margins); the piece starts at time ``t0`` of the whole trajectory.
    """
    vlim, alim = limits
    grid = make_grid(stretch.s_wp, per_seg)
    tic = time.perf_counter()
    sd, data = solve(stretch.spline, grid, vlim, alim)
    toc = time.perf_counter() - tic
    if sd is None:
        raise toppra_failure(data, grid, stretch)
    sd = np.maximum(sd, 0.0)
    stall = np.flatnonzero(sd[1:-1] <= 0.0)
    if stall.size:
        raise _stalled(int(stall[0]) + 1, grid, stretch, limits)
    ds = np.diff(grid)
    us = 0.5 * (sd[1:] ** 2 - sd[:-1] ** 2) / ds
    ts = np.concatenate([[0.0], np.cumsum(2 * ds / (sd[:-1] + sd[1:]))])
    return _Piece(stretch.spline, grid, sd, us, ts, t0), toc


def toppra_failure(
    data: Any, grid: npt.NDArray[np.float64], stretch: Stretch
) -> TrajectoryError:
    """Say where toppra found the path infeasible."""
    K = getattr(data, "K", None)
    where = ""
    if K is not None:
        K = np.asarray(K)
        bad = np.flatnonzero(np.isnan(K).any(axis=1) | (K[:, 1] < K[:, 0]))
        if bad.size:
            i = int(bad[-1])
            seg = stretch.segment(grid[i])
            where = (
                f" at grid point {i} of {grid.size} (path position {grid[i]:.4g}, "
                f"between waypoints {seg} and {seg + 1})"
            )
    return TrajectoryError(
        f"toppra could not parameterize the path ({data.return_code}): no "
        f"path velocity satisfies the velocity and acceleration limits{where}"
    )


def _stalled(
    i: int,
    grid: npt.NDArray[np.float64],
    stretch: Stretch,
    limits: tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]],
) -> TrajectoryError:
    """Say where toppra's path velocity is zero inside the stretch."""
    vlim, alim = limits
    seg = stretch.segment(grid[i])
    return TrajectoryError(
        f"toppra returned a zero path velocity at grid point {i} of {grid.size} "
        f"(between waypoints {seg} and {seg + 1}), so the arm would never "
        f"arrive; the limits (smallest vmax {vlim.min():.3g}, amax "
        f"{alim.min():.3g}) are too small for toppra's numerics at this path scale"
    )


@dataclass(frozen=True)
class ToppraSolve:
    """One toppra solve a plan made, ready to run again (:func:`toppra_solves`).

    Attributes
    ----------
    grid : ndarray, shape (k,)
        The path positions of toppra's grid.
    per_segment : int
        Grid intervals per segment the plan asked for (before ``make_grid``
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
        return solve(self._spline, self.grid, self._vlim, self._alim)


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
    s_wp, spline = spline_path(np.asarray(traj.waypoints))
    return [
        ToppraSolve(
            grid=make_grid(s_wp, k),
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
