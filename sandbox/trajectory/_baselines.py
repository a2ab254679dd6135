"""Stop-at-every-waypoint baselines: quintic (jtraj) and trapezoidal (trapveltraj).

Both move all joints in step on each segment (synchronised: every joint
starts and stops together) and rest at every waypoint, as MATLAB's
``jtraj`` / Corke's toolbox per segment and ``trapveltraj`` do.  Each segment
gets the *shortest* duration that keeps every joint within its limits, so the
comparison with toppra is fair.

For a segment with joint steps ``dq_j``, all joints follow one normalized
profile ``q_j(t) = q0_j + dq_j * s(t)`` with ``s`` going from 0 to 1, so the
binding joint is the one with the largest ``V = max_j |dq_j| / vmax_j`` (for
velocity) or ``A = max_j |dq_j| / amax_j`` (for acceleration):

* quintic ``s = 10 u^3 - 15 u^4 + 6 u^5`` with ``u = t / T``: peak velocity
  ``15/8 * dq / T``, peak acceleration ``10 / sqrt(3) * dq / T^2``, so
  ``T = max(15/8 V, sqrt(10 / sqrt(3) A))``;
* trapezoid (constant acceleration, cruise, constant deceleration; a triangle
  when the cruise speed is not reached): ``T = V + A / V`` with blend time
  ``A / V`` when ``V^2 >= A``, else ``T = 2 sqrt(A)`` (triangle).

Private: :mod:`sandbox.trajectory` re-exports :func:`quintic`,
:func:`trapezoid` and :class:`Baseline`; :class:`RestToRest` is also the base
of :class:`sandbox.trajectory.RuckigBaseline`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np
import numpy.typing as npt

from sandbox.trajectory._common import (
    SAMPLED_JERK,
    LimitReport,
    check_limits,
    check_waypoints,
    finite_times,
    limit_usage,
    sample_times,
    sampled_jerk,
)

if TYPE_CHECKING:
    from sandbox.dh import DHRobot

__all__ = ["Baseline", "quintic", "trapezoid"]

#: Peak of ds/du for the quintic 10u^3 - 15u^4 + 6u^5 (at u = 1/2).
QUINTIC_PEAK_VEL = 15.0 / 8.0
#: Peak of |d2s/du2| for the same quintic (at u = 1/2 -+ sqrt(3)/6).
QUINTIC_PEAK_ACC = 10.0 / math.sqrt(3.0)


class RestToRest:
    """The clock every stop-at-each-waypoint baseline shares.

    A subclass holds ``segment_durations`` (m - 1,) [s] and evaluates one
    segment in :meth:`at`; the segments follow each other, at rest between.
    """

    segment_durations: npt.NDArray[np.float64]

    @property
    def duration(self) -> float:
        """[s] total, the sum of the segment durations."""
        return float(self.segment_durations.sum())

    @property
    def waypoint_times(self) -> npt.NDArray[np.float64]:
        """[s] when each waypoint is reached (and rested at), shape (m,)."""
        return np.concatenate([[0.0], np.cumsum(self.segment_durations)])

    def _segment_at(
        self, times: npt.ArrayLike
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.intp], npt.NDArray[np.float64]]:
        """Times [s] clipped to the motion, each one's segment, and the time
        into that segment."""
        t = np.clip(finite_times(times), 0, self.duration)
        starts = self.waypoint_times
        seg = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, starts.size - 2)
        return t, seg, t - starts[seg]

    def at(self, times: npt.ArrayLike) -> tuple[npt.NDArray[np.float64], ...]:
        """Evaluate at times [s] (clipped): ``t (k,), q, qd, qdd (k, n)``."""
        raise NotImplementedError

    def sample(self, rate: float = 100.0) -> tuple[npt.NDArray[np.float64], ...]:
        """Sample at ``rate`` Hz, the final sample at ``duration`` included."""
        return self.at(sample_times(self.duration, rate))


@dataclass(frozen=True, eq=False)
class Baseline(RestToRest):
    """A rest-to-rest-at-every-waypoint trajectory (quintic or trapezoid).

    Attributes
    ----------
    kind : {"quintic", "trapezoid"}
    waypoints : ndarray, shape (m, n)
    vmax, amax : ndarray, shape (n,)
    segment_durations : ndarray, shape (m - 1,)
        [s], each the minimum that respects the limits.
    blend : ndarray, shape (m - 1,)
        [s] acceleration time of each trapezoid segment (0 for quintic).
    """

    kind: Literal["quintic", "trapezoid"]
    waypoints: npt.NDArray[np.float64]
    vmax: npt.NDArray[np.float64]
    amax: npt.NDArray[np.float64]
    segment_durations: npt.NDArray[np.float64]
    blend: npt.NDArray[np.float64]

    def __post_init__(self) -> None:
        for name in ("waypoints", "vmax", "amax", "segment_durations", "blend"):
            getattr(self, name).setflags(write=False)  # a frozen value

    def at(self, times: npt.ArrayLike) -> tuple[npt.NDArray[np.float64], ...]:
        """Evaluate at times [s] (clipped): ``t (k,), q, qd, qdd (k, n)``."""
        t, seg, tau = self._segment_at(times)
        T = self.segment_durations[seg]
        if self.kind == "quintic":
            s, sd, sdd = _quintic_profile(tau, T)
        else:
            s, sd, sdd = _trapezoid_profile(tau, T, self.blend[seg])
        dq = np.diff(self.waypoints, axis=0)[seg]
        q0 = self.waypoints[seg]
        return (
            t,
            q0 + dq * s[:, None],
            dq * sd[:, None],
            dq * sdd[:, None],
        )

    def report(
        self, rate: float = 1000.0, jmax: npt.ArrayLike | None = None
    ) -> LimitReport:
        """Limit usage at ``rate`` Hz samples plus the analytic peak instants.

        The jerk is :func:`sampled_jerk` of the ``rate`` Hz samples alone (a
        trapezoid's acceleration jumps, so its true jerk is unbounded); its
        ratios are taken against ``jmax`` when given.
        """
        uniform = sample_times(self.duration, rate)
        t = np.sort(np.concatenate([uniform, self._peak_times()]))
        t, _, qd, qdd = self.at(t)
        qdd_uniform = self.at(uniform)[3]
        return limit_usage(
            t, qd, qdd, self.vmax, self.amax,
            jerk=sampled_jerk(uniform, qdd_uniform), jmax=jmax,
            jerk_definition=SAMPLED_JERK.format(rate=rate),
        )  # fmt: skip

    def _peak_times(self) -> npt.NDArray[np.float64]:
        starts, T = self.waypoint_times[:-1], self.segment_durations
        if self.kind == "quintic":
            u = np.array([0.5 - math.sqrt(3) / 6, 0.5, 0.5 + math.sqrt(3) / 6])
            return (starts[:, None] + T[:, None] * u).reshape(-1)
        return np.concatenate([starts + self.blend, starts + T / 2])


def _quintic_profile(
    tau: npt.NDArray[np.float64], T: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], ...]:
    u = tau / T
    s = u**3 * (10 - 15 * u + 6 * u**2)
    sd = 30 * u**2 * (1 - u) ** 2 / T
    sdd = 60 * u * (1 - u) * (1 - 2 * u) / T**2
    return s, sd, sdd


def _trapezoid_profile(
    tau: npt.NDArray[np.float64],
    T: npt.NDArray[np.float64],
    tb: npt.NDArray[np.float64],
) -> tuple[npt.NDArray[np.float64], ...]:
    """Normalized trapezoid: s from 0 to 1 in T with blend (accel) time tb."""
    v = 1.0 / (T - tb)  # cruise speed of s
    a = v / tb
    rise, fall = tau < tb, tau > T - tb
    back = T - tau
    s = np.where(
        rise,
        0.5 * a * tau**2,
        np.where(fall, 1 - 0.5 * a * back**2, v * (tau - 0.5 * tb)),
    )
    sd = np.where(rise, a * tau, np.where(fall, a * back, v))
    sdd = np.where(rise, a, np.where(fall, -a, 0.0))
    return s, sd, sdd


def _binding(
    robot: DHRobot,
    waypoints: npt.ArrayLike,
    vmax: npt.ArrayLike | None,
    amax: npt.ArrayLike | None,
) -> tuple[npt.NDArray[np.float64], ...]:
    """The checked waypoints and limits, and per segment the binding joint's
    ``V = max_j |dq_j| / vmax_j`` and ``A = max_j |dq_j| / amax_j``."""
    wp = check_waypoints(robot, waypoints)
    vlim, alim = check_limits(robot, vmax, amax)
    dq = np.abs(np.diff(wp, axis=0))
    return wp, vlim, alim, (dq / vlim).max(axis=1), (dq / alim).max(axis=1)


def quintic(
    robot: DHRobot,
    waypoints: npt.ArrayLike,
    vmax: npt.ArrayLike | None = None,
    amax: npt.ArrayLike | None = None,
) -> Baseline:
    """Quintic polynomial per segment, synchronised, at rest at each waypoint.

    Parameters
    ----------
    robot : DHRobot
    waypoints : array_like, shape (m, n)
        rad or m.
    vmax, amax : array_like, shape () or (n,), optional
        Limits (SI); default the table's.

    Returns
    -------
    Baseline
        Each segment lasts ``max(15/8 V, sqrt(10/sqrt(3) A))`` (module doc).

    Examples
    --------
    >>> import sandbox
    >>> robot = sandbox.load_robot("ur5")
    >>> b = quintic(robot, [[0] * 6, [1, 0, 0, 0, 0, 0]], vmax=1.0, amax=10.0)
    >>> round(b.duration, 4)
    1.875
    """
    wp, vlim, alim, V, A = _binding(robot, waypoints, vmax, amax)
    T = np.maximum(QUINTIC_PEAK_VEL * V, np.sqrt(QUINTIC_PEAK_ACC * A))
    return Baseline("quintic", wp, vlim, alim, T, np.zeros_like(T))


def trapezoid(
    robot: DHRobot,
    waypoints: npt.ArrayLike,
    vmax: npt.ArrayLike | None = None,
    amax: npt.ArrayLike | None = None,
) -> Baseline:
    """Trapezoidal velocity per segment, synchronised, at rest at each waypoint.

    Parameters
    ----------
    robot : DHRobot
    waypoints : array_like, shape (m, n)
        rad or m.
    vmax, amax : array_like, shape () or (n,), optional
        Limits (SI); default the table's.

    Returns
    -------
    Baseline
        Each segment lasts ``V + A/V`` (or ``2 sqrt(A)`` as a triangle).

    Examples
    --------
    >>> import sandbox
    >>> robot = sandbox.load_robot("ur5")
    >>> b = trapezoid(robot, [[0] * 6, [1, 0, 0, 0, 0, 0]], vmax=1.0, amax=2.0)
    >>> round(b.duration, 4)
    1.5
    """
    wp, vlim, alim, V, A = _binding(robot, waypoints, vmax, amax)
    triangle = V**2 < A
    T = np.where(triangle, 2 * np.sqrt(A), V + A / V)
    tb = np.where(triangle, T / 2, A / V)
    return Baseline("trapezoid", wp, vlim, alim, T, tb)
