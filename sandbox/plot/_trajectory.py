"""The joint trajectory figure: q, qd, qdd (and jerk) against time, per joint.

Private module behind :mod:`sandbox.plot`.  It takes plain arrays, so any
trajectory (toppra, a baseline, a CSV read back) can be drawn: limits dashed,
each peak as a percentage of its limit, waypoints marked where they are
passed.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import numpy.typing as npt
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from sandbox.errors import ShapeError
from sandbox.plot._common import (
    FONT,
    LIMIT_COLOUR,
    SERIES_COLOURS,
    finish,
    float_array,
    new_figure,
)

#: A peak counts as over its limit (drawn in red) beyond this relative excess:
#: the velocity tolerance the planner promises (sandbox.trajectory.VEL_TOL,
#: 0.1%), so a trajectory the planner accepts is not painted as a violation
#: while toppra's raw defaults (0.3% and 6.6% over, lesson 9) still are.
PEAK_RTOL = 1e-3
#: The same for jerk: the planner's jerk tolerance (sandbox.trajectory.JERK_TOL).
JERK_PEAK_RTOL = 1e-2
#: Colour of the waypoint marks.
WAYPOINT_COLOUR = "#1b7837"


def waypoint_times(
    t: npt.NDArray[np.float64],
    q: npt.NDArray[np.float64],
    waypoints: npt.ArrayLike,
) -> npt.NDArray[np.float64]:
    """When the trajectory passes each waypoint: for waypoint k, the sample
    nearest to it (joint-space distance) at or after the one of waypoint
    k-1, so a path that comes back to a point is read in order."""
    W = np.asarray(waypoints, dtype=np.float64)
    if W.ndim != 2 or W.shape[1] != q.shape[1] or not np.all(np.isfinite(W)):
        raise ShapeError(
            f"waypoints need shape (k, {q.shape[1]}) and finite values, got {W.shape}"
        )
    times, start = [], 0
    for w in W:
        rest = np.linalg.norm(q[start:] - w, axis=1)
        start += int(np.argmin(rest))
        times.append(t[start])
    return np.array(times)


def mark_waypoints(
    axes: npt.NDArray[np.object_],
    times: npt.NDArray[np.float64],
    waypoints: npt.NDArray[np.float64],
) -> None:
    """A diamond at each waypoint on the q row (gid ``"waypoint:<joint>"``)
    and a dotted vertical line at its time in every panel."""
    for j in range(axes.shape[1]):
        for r in range(axes.shape[0]):
            ax: Axes = axes[r, j]
            for x in times:
                ax.axvline(x, color=WAYPOINT_COLOUR, linestyle=":", linewidth=1.0)
        (dots,) = axes[0, j].plot(
            times, waypoints[:, j], linestyle="none", marker="D", markersize=6,
            color=WAYPOINT_COLOUR, markeredgecolor="white", zorder=4,
        )  # fmt: skip
        dots.set_gid(f"waypoint:{j + 1}")


def _limit_line(ax: Axes, y: float, gid: str) -> None:
    if np.isfinite(y):
        line = ax.axhline(
            y, color=LIMIT_COLOUR, linestyle="--", linewidth=1.6, zorder=1
        )
        line.set_gid(gid)


def trajectory(
    t: npt.ArrayLike,
    q: npt.ArrayLike,
    qd: npt.ArrayLike,
    qdd: npt.ArrayLike,
    *,
    qlim: npt.ArrayLike | None = None,
    vmax: npt.ArrayLike | None = None,
    amax: npt.ArrayLike | None = None,
    prismatic: npt.ArrayLike | None = None,
    waypoints: npt.ArrayLike | None = None,
    title: str = "joint trajectory",
    path: str | os.PathLike[str] | None = None,
    jerk: npt.ArrayLike | None = None,
    jmax: npt.ArrayLike | None = None,
) -> Figure | Path:
    """Draw q, qd, qdd (and jerk) against time, one column per joint.

    Takes plain arrays, so any trajectory (toppra, a baseline, a CSV read
    back) can be drawn.  Limits are dashed red lines (gids
    ``"limit:<q|qd|qdd>:<joint>:<low|high>"``); each velocity and
    acceleration panel notes its peak as a percentage of the limit, in red
    when the limit is exceeded.

    Parameters
    ----------
    t : array_like, shape (m,)
        Sample times [s].
    q, qd, qdd : array_like, shape (m, n)
        Joint positions, velocities and accelerations [rad, rad/s, rad/s^2;
        m, m/s, m/s^2 for prismatic joints].
    qlim : array_like, shape (n, 2), optional
        Joint limits (``robot.qlim``).
    vmax, amax : array_like, shape (n,), optional
        Symmetric velocity and acceleration limits; ``inf`` entries are not
        drawn.
    prismatic : array_like of bool, shape (n,), optional
        Which joints are prismatic (``robot.is_prismatic``), for the units.
    waypoints : array_like, shape (k, n), optional
        Joint waypoints the trajectory passes, in order: a green diamond on
        the q panels (gids ``"waypoint:<joint>"``) and a dotted line at each
        one's time (the nearest sample) in every panel.
    title : str
        Figure title.
    path : str or os.PathLike, optional
        PNG file to write; by default the Figure is returned.
    jerk : array_like, shape (m - 1, n) or (m, n), optional
        Jerk [rad/s^3 or m/s^3], drawn in a fourth row; (m - 1, n) is
        ``sandbox.trajectory.sampled_jerk(t, qdd)``, drawn at ``t[1:]``.
    jmax : array_like, shape (n,), optional
        Jerk limits, drawn like the others.

    Returns
    -------
    Figure or Path
        The figure (width 2.7 in per joint, at least 10 in; height 8 in, 10.5
        in with jerk), or the path written.
    """
    q = np.asarray(q, dtype=np.float64)
    if q.ndim != 2 or q.shape[0] < 2:
        raise ShapeError(f"q needs shape (m, n) with m >= 2, got {q.shape}")
    m, n = q.shape
    t = float_array(t, (m,), "t")
    qd = float_array(qd, (m, n), "qd")
    qdd = float_array(qdd, (m, n), "qdd")
    for name, arr in (("t", t), ("q", q), ("qd", qd), ("qdd", qdd)):
        if not np.all(np.isfinite(arr)):
            raise ShapeError(f"{name} must be finite, got NaN or inf")
    lim = np.full((n, 2), np.nan) if qlim is None else float_array(qlim, (n, 2), "qlim")
    v = np.full(n, np.inf) if vmax is None else float_array(vmax, (n,), "vmax")
    a = np.full(n, np.inf) if amax is None else float_array(amax, (n,), "amax")
    pri = (
        np.zeros(n, dtype=bool)
        if prismatic is None
        else np.asarray(prismatic, dtype=bool).reshape(n)
    )
    rows: list[tuple[str, np.ndarray, np.ndarray, str, np.ndarray | None, float]] = [
        ("q", t, q, "", None, PEAK_RTOL),
        ("qd", t, qd, "/s", v, PEAK_RTOL),
        ("qdd", t, qdd, "/s^2", a, PEAK_RTOL),
    ]
    if jerk is not None:
        jk = np.asarray(jerk, dtype=np.float64)
        tj = t[1:] if jk.shape == (m - 1, n) else t
        jk = float_array(jk, (tj.size, n), "jerk")
        if not np.all(np.isfinite(jk)):
            raise ShapeError("jerk must be finite, got NaN or inf")
        jl = np.full(n, np.inf) if jmax is None else float_array(jmax, (n,), "jmax")
        rows.append(("jerk", tj, jk, "/s^3", jl, JERK_PEAK_RTOL))
    fig = new_figure(max(10.0, 2.7 * n), 8.0 if len(rows) == 3 else 10.5)
    axes = fig.subplots(len(rows), n, sharex=True, squeeze=False)
    for j in range(n):
        unit = "m" if pri[j] else "rad"
        for r, (name, tt, data, per, bound, rtol) in enumerate(rows):
            ax = axes[r, j]
            (line,) = ax.plot(tt, data[:, j], color=SERIES_COLOURS[0], linewidth=1.8)
            line.set_gid(f"{name}:{j + 1}")
            if bound is None:
                _limit_line(ax, lim[j, 0], f"limit:q:{j + 1}:low")
                _limit_line(ax, lim[j, 1], f"limit:q:{j + 1}:high")
            else:
                _limit_line(ax, -bound[j], f"limit:{name}:{j + 1}:low")
                _limit_line(ax, bound[j], f"limit:{name}:{j + 1}:high")
                if np.isfinite(bound[j]):
                    peak = float(np.abs(data[:, j]).max() / bound[j])
                    ax.text(
                        1.0,
                        1.015,
                        f"peak {100 * peak:.1f}%",
                        transform=ax.transAxes,
                        ha="right",
                        va="bottom",
                        fontsize=FONT["tick"],
                        color=LIMIT_COLOUR if peak > 1 + rtol else "#444444",
                        gid=f"peak:{name}:{j + 1}",
                    )
            ax.set_ylabel(f"{name}{j + 1} [{unit}{per}]", fontsize=FONT["tick"] + 1)
            ax.tick_params(labelsize=FONT["tick"] - 1)
            ax.grid(True, alpha=0.3)
        axes[0, j].set_title(f"joint {j + 1}", fontsize=FONT["label"])
        axes[-1, j].set_xlabel("t [s]", fontsize=FONT["label"])
    key = ""
    if waypoints is not None:
        W = np.asarray(waypoints, dtype=np.float64)
        mark_waypoints(axes, waypoint_times(t, q, W), W)
        key = f"; green diamonds: {len(W)} waypoints"
    fig.suptitle(
        f"{title}  (dashed red: limits{key}; duration {t[-1] - t[0]:.2f} s)",
        fontsize=FONT["title"],
    )
    fig.subplots_adjust(
        left=0.06, right=0.99, bottom=0.08, top=0.9, wspace=0.55, hspace=0.22
    )
    return finish(fig, path)
