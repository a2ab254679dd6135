"""Figures of numbers: joint trajectories with limits, errors, path metrics.

Private module behind :mod:`sandbox.plot`.  These functions take plain arrays
so that they do not depend on the trajectory or comparison modules.
"""

from __future__ import annotations

import os
import textwrap
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import cast

import numpy as np
import numpy.typing as npt
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from sandbox.dh import DHRobot, condition_number, manipulability
from sandbox.errors import SandboxError, ShapeError
from sandbox.plot._common import (
    FONT,
    SERIES_COLOURS,
    figure_of,
    finish,
    new_figure,
    path_q,
)
from sandbox.plot._marks import mark_waypoints, waypoint_times

LIMIT_COLOUR = "#d62728"
#: Line styles of successive histogram outlines: told apart without colour
#: (printed in grey, or by a colour-blind reader).
LINE_STYLES = ("-", "--", ":", "-.", (0, (5, 1, 1, 1, 1, 1)), (0, (8, 2)))
#: Errors at or below this are drawn in the first bin of a log histogram
#: (an exact 0 has no place on a log axis).
ERROR_FLOOR = 1e-17
#: A peak counts as over its limit (drawn in red) beyond this relative excess:
#: the velocity tolerance the planner promises (sandbox.trajectory.VEL_TOL,
#: 0.1%), so a trajectory the planner accepts is not painted as a violation
#: while toppra's raw defaults (0.3% and 6.6% over, lesson 9) still are.
PEAK_RTOL = 1e-3
#: The same for jerk: the planner's jerk tolerance (sandbox.trajectory.JERK_TOL).
JERK_PEAK_RTOL = 1e-2


def _array(value: npt.ArrayLike, shape: tuple[int, ...], name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != shape:
        raise ShapeError(f"{name} needs shape {shape}, got {arr.shape}")
    return arr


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
    t = _array(t, (m,), "t")
    qd = _array(qd, (m, n), "qd")
    qdd = _array(qdd, (m, n), "qdd")
    for name, arr in (("t", t), ("q", q), ("qd", qd), ("qdd", qdd)):
        if not np.all(np.isfinite(arr)):
            raise ShapeError(f"{name} must be finite, got NaN or inf")
    lim = np.full((n, 2), np.nan) if qlim is None else _array(qlim, (n, 2), "qlim")
    v = np.full(n, np.inf) if vmax is None else _array(vmax, (n,), "vmax")
    a = np.full(n, np.inf) if amax is None else _array(amax, (n,), "amax")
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
        jk = _array(jk, (tj.size, n), "jerk")
        if not np.all(np.isfinite(jk)):
            raise ShapeError("jerk must be finite, got NaN or inf")
        jl = np.full(n, np.inf) if jmax is None else _array(jmax, (n,), "jmax")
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


def error_histograms(
    errors: Mapping[str, npt.ArrayLike],
    *,
    xlabel: str = "error [m]",
    title: str = "error distribution",
    bins: int = 40,
    ax: Axes | None = None,
    path: str | os.PathLike[str] | None = None,
) -> Figure | Path:
    """Histograms of non-negative errors on a log axis, one outline per label.

    Bins are log-spaced over whole decades covering every series, so errors
    of 1e-16 (double precision) and 1e-8 (PyBullet's float32 link fields)
    show on one axis.  Values at or below :data:`ERROR_FLOOR` (exact zeros)
    are counted in the first bin and the legend says how many.

    Parameters
    ----------
    errors : mapping of str to array_like
        Label -> error magnitudes (any shape, flattened), e.g.
        ``{"handwritten vs PyBullet": ..., "numeric IK": ...}``.
    xlabel : str
        Quantity and unit, e.g. ``"position error [m]"``.
    title : str
    bins : int
        Number of log bins, 2 to 400.
    ax : Axes, optional
        Draw into this axes instead of a new 1000 x 750 px figure.
    path : str or os.PathLike, optional
        PNG file to write; by default the Figure is returned.

    Returns
    -------
    Figure or Path

    Raises
    ------
    ShapeError
        An empty series, or a negative or non-finite error.
    SandboxError
        No series at all, or ``bins`` out of range.
    """
    if not errors:
        raise SandboxError("errors: expected at least one label -> errors array")
    if isinstance(bins, bool) or not isinstance(bins, int) or not 2 <= bins <= 400:
        raise SandboxError(f"bins: expected a whole number from 2 to 400, got {bins!r}")
    data = {}
    for label, values in errors.items():
        arr = np.asarray(values, dtype=np.float64).ravel()
        if arr.size == 0:
            raise ShapeError(f"errors[{label!r}] is empty")
        if not np.all(np.isfinite(arr)) or np.any(arr < 0):
            raise ShapeError(
                f"errors[{label!r}] must be finite and >= 0 (magnitudes), got "
                f"min {np.nanmin(arr)!r}"
            )
        data[str(label)] = arr
    clipped = {k: np.maximum(v, ERROR_FLOOR) for k, v in data.items()}
    lo = min(float(v.min()) for v in clipped.values())
    hi = max(float(v.max()) for v in clipped.values())
    lo_e, hi_e = np.floor(np.log10(lo)), np.ceil(np.log10(hi))
    if hi_e <= lo_e:
        hi_e = lo_e + 1
    edges = np.logspace(lo_e, hi_e, bins + 1)
    fig = new_figure(10.0, 7.5) if ax is None else figure_of(ax)
    if ax is None:
        ax = fig.add_subplot(1, 1, 1)
        fig.subplots_adjust(
            left=0.1, right=0.97, bottom=0.1 + 0.045 * len(data), top=0.93
        )
    for i, (label, arr) in enumerate(data.items()):
        zeros = int(np.count_nonzero(arr <= ERROR_FLOOR))
        note = f", {zeros} at or below {ERROR_FLOOR:.0e} (first bin)" if zeros else ""
        _, _, patches = ax.hist(
            clipped[label],
            bins=edges.tolist(),
            histtype="step",
            linewidth=2.2,
            color=SERIES_COLOURS[(i + 1) % len(SERIES_COLOURS)],
            linestyle=LINE_STYLES[i % len(LINE_STYLES)],  # told apart in grey too
            label=(
                f"{label}: N={arr.size}, median {np.median(arr):.1e}, "
                f"max {arr.max():.1e}{note}"
            ),
        )
        for patch in cast(list[Polygon], patches):
            patch.set_gid(f"hist:{label}")
    ax.set_xscale("log")
    ax.set_xlabel(xlabel + " (log scale)", fontsize=FONT["label"])
    ax.set_ylabel("count", fontsize=FONT["label"])
    ax.tick_params(labelsize=FONT["tick"])
    ax.grid(True, which="major", alpha=0.3)
    ax.set_title(title, fontsize=FONT["title"])
    ax.legend(
        fontsize=FONT["legend"],
        loc="upper center",
        bbox_to_anchor=(0.5, -0.1),
        frameon=False,
    )
    return finish(fig, path)


def along_path(
    s: npt.ArrayLike,
    series: Mapping[str, npt.ArrayLike],
    *,
    xlabel: str = "path parameter s [-]",
    logy: Iterable[str] = (),
    title: str = "along the path",
    path: str | os.PathLike[str] | None = None,
) -> Figure | Path:
    """One panel per named series against ``s``; inf samples marked.

    Parameters
    ----------
    s : array_like, shape (m,)
        Path parameter or time.
    series : mapping of str to array_like, shape (m,)
        Name (the panel's y label, with its unit) -> values.  Infinite
        values (a condition number at a singularity) are left out of the line
        and marked with red vertical lines.
    xlabel : str
        Name and unit of ``s``.
    logy : iterable of str
        Names of the series drawn on a log axis.
    title : str
    path : str or os.PathLike, optional
        PNG file to write; by default the Figure is returned.

    Returns
    -------
    Figure or Path
    """
    s = np.asarray(s, dtype=np.float64)
    if s.ndim != 1 or len(s) < 2 or not np.all(np.isfinite(s)):
        raise ShapeError(f"s needs shape (m,) with m >= 2 finite values, got {s.shape}")
    if not series:
        raise SandboxError("series: expected at least one name -> values array")
    logy = set(logy)
    unknown = logy - set(series)
    if unknown:
        raise SandboxError(
            f"logy names {sorted(unknown)!r}, which are not series; "
            f"series are {sorted(series)!r}"
        )
    k = len(series)
    fig = new_figure(10.0, 1.2 + 2.6 * k)
    axes = fig.subplots(k, 1, sharex=True, squeeze=False)[:, 0]
    for i, (ax, (name, values)) in enumerate(zip(axes, series.items(), strict=True)):
        y = _array(values, s.shape, f"series[{name!r}]")
        finite = np.isfinite(y)
        (line,) = ax.plot(
            s, np.where(finite, y, np.nan), color=SERIES_COLOURS[i + 1], linewidth=2
        )
        line.set_gid(f"series:{name}")
        if not finite.all():
            for x in s[~finite]:
                ax.axvline(x, color=LIMIT_COLOUR, alpha=0.5, linewidth=1)
            ax.text(
                0.01,
                0.95,
                f"{np.count_nonzero(~finite)} samples infinite (singular): red lines",
                transform=ax.transAxes,
                va="top",
                fontsize=FONT["tick"],
                color=LIMIT_COLOUR,
            )
        if name in logy:
            ax.set_yscale("log")
        # a long name wraps: a stacked panel is shorter than one line of it
        ax.set_ylabel(textwrap.fill(name, 24), fontsize=FONT["label"])
        ax.tick_params(labelsize=FONT["tick"])
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel(xlabel, fontsize=FONT["label"])
    fig.suptitle(title, fontsize=FONT["title"])
    fig.subplots_adjust(
        left=0.13,
        right=0.97,
        bottom=0.9 / fig.get_figheight(),
        top=1 - 0.6 / fig.get_figheight(),
        hspace=0.12,
    )
    return finish(fig, path)


def path_metrics(
    robot: DHRobot,
    q: npt.ArrayLike,
    *,
    t: npt.ArrayLike | None = None,
    path: str | os.PathLike[str] | None = None,
) -> Figure | Path:
    """Manipulability and Jacobian condition number along a joint path.

    Parameters
    ----------
    robot : DHRobot
    q : array_like, shape (m, n)
        Joint samples [rad or m], m >= 2.
    t : array_like, shape (m,), optional
        Sample times [s]; default a path parameter s from 0 to 1.
    path : str or os.PathLike, optional
        PNG file to write; by default the Figure is returned.

    Returns
    -------
    Figure or Path

    See Also
    --------
    sandbox.dh.manipulability, sandbox.dh.condition_number
    """
    q = path_q(robot, q)
    if t is None:
        s, xlabel = np.linspace(0.0, 1.0, len(q)), "path parameter s [-]"
    else:
        s, xlabel = _array(t, (len(q),), "t"), "t [s]"
    series: dict[str, Sequence[float] | np.ndarray] = {
        "manipulability\nsqrt(det(J J^T))": manipulability(robot, q),
        "condition number\nof J (log)": condition_number(robot, q),
    }
    return along_path(
        s,
        series,
        xlabel=xlabel,
        logy=["condition number\nof J (log)"],
        title=f"{robot.name or 'robot'}: distance from singularity along the path",
        path=path,
    )
