"""The geometric path: a spline through the waypoints, its rests, toppra's grid.

Private to :mod:`sandbox.trajectory` (its module docstring explains the
path).  ``_plan`` times it with toppra (``_toppra``) and checks the result.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt
from scipy.interpolate import CubicSpline

__all__ = [
    "AUX_FRACTION",
    "spline_path",
    "rest_waypoints",
    "Stretch",
    "make_grid",
]

#: [fraction] shape points of the spline, on each chord at this fraction from
#: both ends (chosen by measurement: 0.1 to 0.5 tried, see the report).
AUX_FRACTION = 0.45
#: minimum number of grid intervals on the whole path.
GRID_MIN = 200
#: grid intervals above which the per-segment count is lowered (long paths).
GRID_MAX = 6000


def spline_path(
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


def rest_waypoints(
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


class Stretch(NamedTuple):
    """A rest-to-rest stretch of the path, from waypoint ``first`` on.

    Attributes
    ----------
    first : int
        Index of its first waypoint in the whole waypoint list.
    s_wp : ndarray, shape (k,)
        Path position of each of its waypoints.
    spline : CubicSpline
        ``q(s)`` through its waypoints (:func:`spline_path`).
    """

    first: int
    s_wp: npt.NDArray[np.float64]
    spline: CubicSpline

    def segment(self, s: float) -> int:
        """Index i (in the whole list) of the waypoints [i, i+1] around ``s``."""
        s_wp = self.s_wp
        i = np.clip(np.searchsorted(s_wp, s, side="right") - 1, 0, s_wp.size - 2)
        return self.first + int(i)


def make_grid(
    s_wp: npt.NDArray[np.float64], per_segment: int
) -> npt.NDArray[np.float64]:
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
