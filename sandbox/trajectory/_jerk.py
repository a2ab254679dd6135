"""Jerk-limited timing: toppra's s(t) smoothed by a moving average.

Private: :func:`sandbox.trajectory.plan` uses it when given ``jmax``; the
method is documented in :mod:`sandbox.trajectory` (module docstring).

toppra's ``ParametrizeConstAccel`` timing has a piecewise-constant path
acceleration, so joint accelerations jump at its grid points: the jerk is
unbounded.  Here the path position is averaged over a window of ``tau``
seconds (a box FIR filter, Biagiotti & Melchiorri, "Trajectory Planning for
Automatic Machines and Robots", Springer 2008, section 4.6):

    s_f(t) = (1 / tau) * integral of s(u) du over [t - tau, t],

with ``s = 0`` before the start and ``s = S`` after the end.  Then
``sd_f(t) = (s(t) - s(t - tau)) / tau``, ``sdd_f = (sd(t) - sd(t - tau)) /
tau`` (continuous) and ``sddd_f = (sdd(t) - sdd(t - tau)) / tau`` (bounded),
the motion still starts and ends at rest and lasts ``tau`` longer, and the
geometric path, hence every waypoint and the joint-limit check of the
spline, is the one toppra timed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from sandbox.trajectory._value import _Piece

__all__ = ["smooth", "times_at"]

#: tau iterations (window widened to the observed jerk excess) per piece.
MAX_TAU_STEPS = 8
#: [fraction] added to the observed jerk excess when the window is widened.
REPLAN_MARGIN_J = 2e-3
#: The dense check splits the duration into at least this many intervals.
MIN_INTERVALS = 2000
#: [s] smallest window (a path with no jump at all still gets one).
MIN_WINDOW = 1e-6


@dataclass(frozen=True, eq=False)
class _Smoothed:
    """A toppra piece whose path position is averaged over ``tau`` seconds."""

    base: _Piece
    tau: float  # [s] window of the moving average
    # (N,) integral of s(t) up to each ts, as hi + lo (compensated): the
    # window's integral is a difference of two such sums, and a plain cumsum
    # would lose eps * integral / tau (1e-9 rad on a long plan) to rounding.
    hi: npt.NDArray[np.float64]
    lo: npt.NDArray[np.float64]
    t0: float  # [s] start time in the whole trajectory

    @classmethod
    def of(cls, base: _Piece, tau: float, t0: float) -> _Smoothed:
        dt = np.diff(base.ts)
        s, sd, u = base.grid[:-1], base.sd[:-1], base.us
        part = s * dt + sd * dt**2 / 2 + u * dt**3 / 6
        hi, lo = _compensated_cumsum(part)
        return cls(base, float(tau), hi, lo, float(t0))

    @property
    def grid(self) -> npt.NDArray[np.float64]:
        return self.base.grid

    @property
    def duration(self) -> float:
        return float(self.base.ts[-1]) + self.tau

    @property
    def breaks(self) -> npt.NDArray[np.float64]:
        """[s] local times where sddd_f jumps: toppra's grid times, and tau later."""
        ts = self.base.ts
        return np.unique(np.concatenate([ts, ts + self.tau]))

    def _raw(
        self, x: npt.NDArray[np.float64], idx: npt.NDArray[np.intp] | None = None
    ) -> tuple[npt.NDArray[np.float64], ...]:
        """Grid index, partial integral, s, sd, sdd at local times x (extended).

        The integral of toppra's s(t) from 0 to x is ``hi[i] + lo[i] +
        partial``.  ``idx`` forces the grid interval (one-sided values at a
        break).
        """
        b = self.base
        ts, T = b.ts, float(b.ts[-1])
        if idx is None:
            idx = np.clip(np.searchsorted(ts, x, side="right") - 1, 0, b.us.size - 1)
        xc = np.clip(x, 0.0, T)
        dt = xc - ts[idx]
        u = b.us[idx]
        s = b.grid[idx] + b.sd[idx] * dt + 0.5 * u * dt**2
        sd = b.sd[idx] + u * dt
        partial = b.grid[idx] * dt + b.sd[idx] * dt**2 / 2 + u * dt**3 / 6
        before, after = x < 0.0, x > T
        S = float(b.grid[-1])
        partial = np.where(before, 0.0, np.where(after, partial + S * (x - T), partial))
        s = np.where(before, 0.0, s)
        sd = np.where(before | after, 0.0, sd)
        u = np.where(before | after, 0.0, u)
        return np.where(before, 0, idx), partial, s, sd, u

    def path_state(
        self,
        t: npt.NDArray[np.float64],
        sides: tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]] | None = None,
    ) -> tuple[npt.NDArray[np.float64], ...]:
        """s_f, sd_f, sdd_f, sddd_f at local times t (s, 1/s, 1/s^2, 1/s^3)."""
        i_now, *now = self._raw(t, None if sides is None else sides[0])
        i_then, *then = self._raw(t - self.tau, None if sides is None else sides[1])
        window = (self.hi[i_now] - self.hi[i_then]) + (self.lo[i_now] - self.lo[i_then])
        now[0] = now[0] + window  # integral over the window, less the partials
        pairs = zip(now, then, strict=True)
        s_f, sd_f, sdd_f, sddd_f = ((a - b) / self.tau for a, b in pairs)
        S = float(self.base.grid[-1])
        return np.clip(s_f, 0.0, S), sd_f, sdd_f, sddd_f

    def evaluate_state(
        self,
        t: npt.NDArray[np.float64],
        sides: tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]] | None = None,
    ) -> tuple[npt.NDArray[np.float64], ...]:
        """q, qd, qdd, jerk at local times t."""
        s, sd, sdd, sddd = self.path_state(t, sides)
        sp = self.base.spline
        d1, d2, d3 = sp(s, 1), sp(s, 2), sp(s, 3)
        qd = d1 * sd[:, None]
        qdd = d2 * (sd**2)[:, None] + d1 * sdd[:, None]
        jerk = d3 * (sd**3)[:, None] + 3 * d2 * (sd * sdd)[:, None] + d1 * sddd[:, None]
        return sp(s), qd, qdd, jerk

    def at_local(
        self, t: npt.NDArray[np.float64]
    ) -> tuple[npt.NDArray[np.float64], ...]:
        q, qd, qdd, _ = self.evaluate_state(t)
        return q, qd, qdd

    def dense(self, per_interval: int) -> tuple[npt.NDArray[np.float64], ...]:
        """t, q, qd, qdd, jerk on every interval between breaks, both ends.

        Each interval is evaluated with its own grid intervals (one-sided at
        the ends), so both sides of every jump in the jerk are seen.  A
        window longer than toppra's grid steps leaves long stretches between
        breaks: they are split to :data:`MIN_INTERVALS` over the duration.
        """
        even = np.linspace(0.0, self.duration, MIN_INTERVALS + 1)
        br = np.unique(np.concatenate([self.breaks, even]))
        br = br[br <= self.duration]
        mid = 0.5 * (br[:-1] + br[1:])
        ts, last = self.base.ts, self.base.us.size - 1
        now = np.clip(np.searchsorted(ts, mid, side="right") - 1, 0, last)
        then = np.clip(np.searchsorted(ts, mid - self.tau, side="right") - 1, 0, last)
        frac = np.linspace(0.0, 1.0, per_interval)
        t = (br[:-1, None] + np.diff(br)[:, None] * frac[None, :]).reshape(-1)
        k = frac.size
        sides = (np.repeat(now, k), np.repeat(then, k))
        return (t, *self.evaluate_state(t, sides))

    def time_at(self, s: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """[s] local times at which s_f reaches the path positions s."""
        t = self.breaks  # brackets for the bisection
        t = np.append(t[t < self.duration], self.duration)
        sf = np.maximum.accumulate(self.path_state(t)[0])
        lo = np.clip(np.searchsorted(sf, s, side="left") - 1, 0, t.size - 2)
        a, b = t[lo], t[lo + 1]
        for _ in range(48):  # bisection on the monotone s_f
            m = 0.5 * (a + b)
            below = self.path_state(m)[0] < s
            a, b = np.where(below, m, a), np.where(below, b, m)
        # At the ends s_f is flat (rest), so bisection is poor there: exact ends.
        out = np.where(s <= self.base.grid[0], 0.0, 0.5 * (a + b))
        return np.where(s >= self.base.grid[-1], self.duration, out)


def _compensated_cumsum(
    part: npt.NDArray[np.float64],
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Prefix sums ``[0, p0, p0 + p1, ...]`` as hi + lo (Neumaier's summation)."""
    hi, lo = np.zeros(part.size + 1), np.zeros(part.size + 1)
    total = comp = 0.0
    for k, x in enumerate(part.tolist(), start=1):
        t = total + x
        comp += (total - t) + x if abs(total) >= abs(x) else (x - t) + total
        total = t
        hi[k], lo[k] = total, comp
    return hi, lo


def first_window(piece: _Piece, jlim: npt.NDArray[np.float64]) -> float:
    """[s] the window that spreads toppra's largest qdd jump at jmax.

    Jumps are taken at every grid point, and at both rests (from and to 0).
    """
    idx = np.arange(piece.us.size)
    _, _, start = piece.evaluate(idx, np.zeros(idx.size))
    _, _, end = piece.evaluate(idx, np.diff(piece.ts))
    jump = np.abs(start[1:] - end[:-1]).max(axis=0, initial=0.0)
    jump = np.maximum(jump, np.maximum(np.abs(start[0]), np.abs(end[-1])))
    return float(np.max(jump / jlim))


def smooth(
    piece: _Piece,
    jlim: npt.NDArray[np.float64],
    t0: float,
    per_interval: int,
) -> tuple[_Smoothed, tuple[npt.NDArray[np.float64], ...]]:
    """Smooth one toppra piece until its jerk is within ``jlim`` (if it can).

    The window starts at :func:`first_window` and is widened by the observed
    peak ratio (plus :data:`REPLAN_MARGIN_J`) up to :data:`MAX_TAU_STEPS`
    times; the caller checks the result (velocity, acceleration, jerk).

    Returns
    -------
    smoothed : _Smoothed
    dense : tuple of ndarray
        ``t`` (global, shape (k,)), ``q, qd, qdd, jerk`` (shape (k, n)) at
        the dense check samples (:meth:`_Smoothed.dense`).
    """
    tau = max(first_window(piece, jlim), MIN_WINDOW)
    best: tuple[float, _Smoothed, tuple[npt.NDArray[np.float64], ...]] | None = None
    for _ in range(MAX_TAU_STEPS):
        sm = _Smoothed.of(piece, tau, t0)
        t, q, qd, qdd, jerk = sm.dense(per_interval)
        ratio = float((np.abs(jerk) / jlim).max())
        if best is not None and ratio >= best[0] * (1 - 1e-3):
            break  # a wider window no longer helps: the caller slows down
        best = (ratio, sm, (t + t0, q, qd, qdd, jerk))
        if ratio <= 1.0:
            break
        # A wider window lowers the window's term q_s * sddd_f and, by
        # averaging sd where the path bends, the curvature terms too.
        tau *= ratio * (1 + REPLAN_MARGIN_J)
    if best is None:  # pragma: no cover - the loop runs at least once
        raise RuntimeError("smooth: no window tried")
    return best[1], best[2]


def times_at(
    piece: _Piece | _Smoothed, s: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """[s] local times at which a piece passes the path positions s."""
    if isinstance(piece, _Piece):
        return np.interp(s, piece.grid, piece.ts)
    return piece.time_at(s)
