"""The trajectory value: rest-to-rest pieces of a spline timed by toppra.

Private: :mod:`sandbox.trajectory` re-exports :class:`Trajectory`; it is
built by :func:`sandbox.trajectory.plan`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt
from scipy.interpolate import CubicSpline

from sandbox.trajectory._common import (
    JERK_RATE,
    LimitReport,
    finite_times,
    sample_times,
)
from sandbox.trajectory._report import sampled_usage

if TYPE_CHECKING:
    from sandbox.trajectory._jerk import _Smoothed

__all__ = ["Trajectory"]


@dataclass(frozen=True, eq=False)
class _Piece:
    """One rest-to-rest stretch: a spline timed by toppra (constant sdd)."""

    spline: CubicSpline
    grid: npt.NDArray[np.float64]  # (N,) path positions, local
    sd: npt.NDArray[np.float64]  # (N,) path velocity at the grid points
    us: npt.NDArray[np.float64]  # (N-1,) path acceleration per interval
    ts: npt.NDArray[np.float64]  # (N,) local times of the grid points
    t0: float  # [s] start time in the whole trajectory

    @property
    def duration(self) -> float:
        return float(self.ts[-1])

    @property
    def breaks(self) -> npt.NDArray[np.float64]:
        """[s] local times where qdd jumps (toppra's grid times)."""
        return self.ts

    def evaluate(
        self, idx: npt.NDArray[np.intp], dt: npt.NDArray[np.float64]
    ) -> tuple[npt.NDArray[np.float64], ...]:
        """q, qd, qdd at ``dt`` seconds into grid interval ``idx``."""
        sd, us, ss = self.sd, self.us, self.grid
        s_dot = sd[idx] + us[idx] * dt
        s = np.clip(ss[idx] + sd[idx] * dt + 0.5 * us[idx] * dt**2, ss[0], ss[-1])
        dp = self.spline(s, 1)
        qd = dp * s_dot[:, None]
        qdd = self.spline(s, 2) * (s_dot**2)[:, None] + dp * us[idx][:, None]
        return self.spline(s), qd, qdd

    def at_local(
        self, t: npt.NDArray[np.float64]
    ) -> tuple[npt.NDArray[np.float64], ...]:
        idx = np.clip(
            np.searchsorted(self.ts, t, side="right") - 1, 0, self.us.size - 1
        )
        return self.evaluate(idx, t - self.ts[idx])


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A time-parameterized joint path: toppra's timing of a spline.

    Sample it with :meth:`sample` (a fixed rate) or :meth:`at` (given times).
    Built by :func:`plan`; do not construct directly.

    Attributes
    ----------
    waypoints : ndarray, shape (m, n)
        The waypoints (rad or m), passed in order.
    vmax, amax : ndarray, shape (n,)
        The limits it was planned for (SI).
    duration : float
        [s], from rest to rest.
    waypoint_times : ndarray, shape (m,)
        [s] when each waypoint is passed.
    rests : tuple of int
        Waypoints where the arm is at rest: the first, the last, and those
        where the binding joint reverses (see :func:`plan`).
    report : LimitReport
        Verified at dense samples after planning.
    attempts : int
        Plans made (more than one when the post-check widened the margin).
    grid_size : int
        toppra grid points, all pieces together.
    plan_seconds : float
        Wall time of planning, post-check included.
    toppra_seconds : float
        Wall time inside toppra (``compute_parameterization``), summed.
    jmax : ndarray, shape (n,), or None
        The jerk limits it was planned for (SI), None if none.
    windows : tuple of float
        [s] per rest-to-rest piece, the moving-average window that smoothed
        toppra's timing to respect ``jmax`` (empty without jmax).
    """

    waypoints: npt.NDArray[np.float64]
    vmax: npt.NDArray[np.float64]
    amax: npt.NDArray[np.float64]
    duration: float
    waypoint_times: npt.NDArray[np.float64]
    rests: tuple[int, ...]
    report: LimitReport
    attempts: int
    grid_size: int
    plan_seconds: float
    toppra_seconds: float
    _pieces: tuple[_Piece | _Smoothed, ...] = field(repr=False)
    # One row per plan made: (grid intervals per segment asked, margin_v,
    # margin_a, max |qd|/vmax, max |qdd|/amax found by the post-check); what
    # the benchmark replays to time toppra alone on the same grids and limits.
    _attempt_log: tuple[tuple[int, float, float, float, float], ...] = field(
        default=(), repr=False
    )
    jmax: npt.NDArray[np.float64] | None = None
    windows: tuple[float, ...] = ()

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.waypoints.shape[1])

    @property
    def grid_times(self) -> npt.NDArray[np.float64]:
        """[s] times of toppra's grid points, all pieces, shape (N,).

        Accelerations jump there (constant path acceleration in between);
        with ``jmax``, the jerk jumps there and one window later.  The jerk
        also jumps where the path passes a knot of its spline.
        """
        return np.concatenate([p.breaks + p.t0 for p in self._pieces])

    def at(self, times: npt.ArrayLike) -> tuple[npt.NDArray[np.float64], ...]:
        """Evaluate at given times.

        Parameters
        ----------
        times : array_like, shape (k,)
            [s]; clipped to ``[0, duration]``.

        Returns
        -------
        t : ndarray, shape (k,)
        q, qd, qdd : ndarray, shape (k, n)
            rad, rad/s, rad/s^2 (m, m/s, m/s^2 for prismatic joints).
        """
        t = np.clip(finite_times(times), 0, self.duration)
        starts = np.array([p.t0 for p in self._pieces])
        which = np.clip(
            np.searchsorted(starts, t, side="right") - 1, 0, starts.size - 1
        )
        q, qd, qdd = (np.empty((t.size, self.n)) for _ in range(3))
        for i, piece in enumerate(self._pieces):
            mask = which == i
            if mask.any():
                q[mask], qd[mask], qdd[mask] = piece.at_local(t[mask] - piece.t0)
        return t, q, qd, qdd

    def sample(self, rate: float = 100.0) -> tuple[npt.NDArray[np.float64], ...]:
        """Sample at a fixed rate, the final rest sample included.

        Parameters
        ----------
        rate : float
            [Hz], positive.

        Returns
        -------
        t : ndarray, shape (k,)
            ``0, 1/rate, 2/rate, ...`` and ``duration`` as the last sample.
        q, qd, qdd : ndarray, shape (k, n)
        """
        return self.at(sample_times(self.duration, rate))

    def sampled_report(self, rate: float = JERK_RATE) -> LimitReport:
        """Limit usage of the samples at ``rate`` Hz, jerk included.

        The jerk is :func:`sampled_jerk` of the sampled accelerations (what a
        controller at that rate sees); ratios against :attr:`jmax` when the
        plan had one.

        Parameters
        ----------
        rate : float
            [Hz], default 1 kHz.

        Returns
        -------
        LimitReport
        """
        return sampled_usage(self, rate, self.jmax)
