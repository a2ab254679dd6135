"""The limit report: how much of each limit sampled motion uses, and where.

Private: the public names are re-exported by :mod:`sandbox.trajectory`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import numpy.typing as npt

from sandbox.errors import TrajectoryError

__all__ = [
    "ACC_TOL",
    "ANALYTIC_JERK",
    "JERK_RATE",
    "JERK_TOL",
    "SAMPLED_JERK",
    "VEL_TOL",
    "LimitReport",
    "dense_report",
    "limit_usage",
    "sampled_jerk",
    "sampled_usage",
]

#: [fraction] allowed excess of |qd| over vmax at any sample (the brief: 0.1%).
VEL_TOL = 1e-3
#: [fraction] allowed excess of |qdd| over amax at any sample (the brief: 1%).
ACC_TOL = 1e-2
#: [fraction] allowed excess of |jerk| over jmax at any sample (the brief: 1%).
JERK_TOL = 1e-2
#: [Hz] default rate of the sampled-jerk check: a 1 kHz controller (Franka's FCI).
JERK_RATE = 1000.0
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


class _Sampled(Protocol):
    """A timed motion: ``sample(rate)`` gives ``t, q, qd, qdd``; its limits."""

    @property
    def vmax(self) -> npt.NDArray[np.float64]: ...
    @property
    def amax(self) -> npt.NDArray[np.float64]: ...
    def sample(self, rate: float) -> tuple[npt.NDArray[np.float64], ...]: ...


def sampled_usage(
    motion: _Sampled, rate: float, jmax: npt.ArrayLike | None
) -> LimitReport:
    """Limit usage of ``motion`` sampled at ``rate`` Hz, with its sampled jerk.

    What a controller at that rate sees: the velocities and accelerations of
    the samples against ``motion``'s own vmax and amax, and
    :func:`sampled_jerk` of the sampled accelerations against ``jmax``.
    """
    t, _, qd, qdd = motion.sample(rate)
    return limit_usage(
        t, qd, qdd, motion.vmax, motion.amax,
        jerk=sampled_jerk(t, qdd), jmax=jmax,
        jerk_definition=SAMPLED_JERK.format(rate=rate),
    )  # fmt: skip


def dense_report(
    checked: Sequence[tuple[npt.NDArray[np.float64], ...]],
    vlim: npt.NDArray[np.float64],
    alim: npt.NDArray[np.float64],
    jlim: npt.NDArray[np.float64] | None,
    margin_v: float,
    margin_a: float,
) -> LimitReport:
    """The limit report of the dense checks of all pieces."""
    cols = (
        checked[0]
        if len(checked) == 1  # one piece: no copy
        else tuple(np.concatenate(col) for col in zip(*checked, strict=True))
    )
    optimality = min(1 - margin_v, math.sqrt(1 - margin_a))
    return limit_usage(
        cols[0], cols[1], cols[2], vlim, alim,
        jerk=None if jlim is None else (cols[0], cols[3]), jmax=jlim,
        jerk_definition=ANALYTIC_JERK,
        margin_v=margin_v, margin_a=margin_a, optimality=optimality,
    )  # fmt: skip
