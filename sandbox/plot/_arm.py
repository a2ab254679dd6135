"""Figures of the arm itself: frames, conventions, IK galleries, tool paths.

Private module behind :mod:`sandbox.plot` (which documents the public
functions and re-exports them).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import numpy.typing as npt
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.axes3d import Axes3D

from sandbox.dh import DHRobot, check_q, convert
from sandbox.errors import ShapeError
from sandbox.plot._common import (
    FONT,
    SERIES_COLOURS,
    convention_name,
    finish,
    format_q_deg,
    labels_or_default,
    new_figure,
    one_q,
    path_q,
    reach,
)
from sandbox.plot._draw3d import (
    axes3d,
    axis_key,
    draw_arm,
    draw_frame,
    equal_3d,
    one_view,
    same_cube,
)

#: Most configurations one figure shows (overlaid, side by side, IK branches).
MAX_CONFIGURATIONS = 8


def checked_configurations(robot: DHRobot, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """``q`` as (k, n) with 1 <= k <= :data:`MAX_CONFIGURATIONS`."""
    q = check_q(robot, q)
    if q.ndim == 1:
        q = q[None]
    if q.ndim != 2:
        raise ShapeError(
            f"q for {robot.name or 'the robot'!r} needs shape (n,) or (k, n) to "
            f"plot, got {q.shape}"
        )
    if not 1 <= len(q) <= MAX_CONFIGURATIONS:
        raise ShapeError(
            f"q for {robot.name or 'the robot'!r}: can plot 1 to "
            f"{MAX_CONFIGURATIONS} configurations, got {len(q)}"
        )
    return q


def _title(robot: DHRobot) -> str:
    return f"{robot.name or 'robot'}: {convention_name(robot)}"


def _legend(ax: Axes3D) -> None:
    ax.legend(loc="upper left", fontsize=FONT["legend"], framealpha=0.85)


def robot(
    robot: DHRobot,
    q: npt.ArrayLike,
    *,
    labels: Sequence[str] | None = None,
    frames: bool = True,
    title: str | None = None,
    ax: Axes3D | None = None,
    path: str | os.PathLike[str] | None = None,
) -> Figure | Path:
    """Draw the arm at one or more configurations overlaid in one 3D view.

    The skeleton (gid ``"arm<i>:skeleton"``) runs through the origins of
    ``robot.fkine_all(q)``: the base frame, then DH frames 1..n; a dashed
    segment joins frame n to the tool point.  Every DH frame is an x/y/z
    triad (red/green/blue) labelled 0..n; the tool (and the world, when the
    base is not the identity) get their own triads.  Coincident origins share
    one label (``"4,5,6 tool"`` for a spherical wrist).

    Parameters
    ----------
    robot : DHRobot
        The arm, drawn in its own convention (see :func:`conventions`).
    q : array_like, shape (n,) or (k, n)
        Joint values [rad or m]; up to 8 configurations are overlaid, each in
        its own colour with a legend entry (e.g. q next to the same numbers
        read as degrees, the classic pitfall).
    labels : sequence of str, optional
        One legend label per configuration.
    frames : bool
        Draw the triads (default) or only the skeleton.
    title : str, optional
        Default: robot, convention and (for one q) q in degrees.
    ax : Axes3D, optional
        Draw into this 3D axes instead of a new 900 x 800 px figure.
    path : str or os.PathLike, optional
        PNG file to write (atomically, parent folders created); by default
        the Figure is returned and nothing is written.

    Returns
    -------
    Figure or Path
        The figure, or the path written when ``path`` is given.

    Raises
    ------
    ShapeError
        ``q`` of the wrong shape, not finite, or more than 8 configurations.
    SandboxError
        ``labels`` of the wrong length, or ``path`` not a ``.png`` name.
    """
    Q = checked_configurations(robot, q)
    names = labels_or_default(labels, len(Q))
    fig, ax = one_view(ax, key=frames)
    origins = robot.fkine_all(Q)[..., :3, 3]  # (k, n+1, 3)
    points = []
    for i, (qi, name) in enumerate(zip(Q, names, strict=True)):
        entry = f"{name}: q = {format_q_deg(robot, qi)}"
        points.append(
            draw_arm(
                ax,
                robot,
                qi,
                colour=SERIES_COLOURS[i],
                label=entry,
                gid=f"arm{i}",
                frames=frames,
                frame_labels=True,
                labelled=origins[:i].reshape(-1, 3),
                alpha=1.0 if i == 0 else 0.8,
            )
        )
    equal_3d(ax, np.concatenate(points))
    if title is None:
        title = _title(robot)
        if len(Q) == 1:
            title += f"\nq = {format_q_deg(robot, Q[0])}"
    ax.set_title(title, fontsize=FONT["title"])
    if len(Q) > 1:
        _legend(ax)
    return finish(fig, path)


def _target(
    ax: Axes3D, robot: DHRobot, target: npt.NDArray[np.float64], gid: str
) -> npt.NDArray[np.float64]:
    """The IK target: a star marker (gid ``gid + ":marker"``) and its own triad."""
    p = target[:3, 3]
    (star,) = ax.plot(
        [p[0]], [p[1]], [p[2]], linestyle="none", marker="*", markersize=16,
        color="#e6ab02", markeredgecolor="#111111", zorder=5,
    )  # fmt: skip
    star.set_gid(f"{gid}:marker")
    return draw_frame(ax, target, 0.16 * reach(robot), "target", gid, linewidth=2.5)


def _grid(k: int) -> tuple[int, int]:
    return (1, k) if k <= 4 else (2, math.ceil(k / 2))


def arm_panels(
    robot: DHRobot,
    Q: npt.NDArray[np.float64],
    titles: Sequence[str],
    suptitle: str,
    *,
    target: npt.NDArray[np.float64] | None = None,
    panel_in: float = 4.4,
) -> Figure:
    """One small 3D arm per row of ``Q``, all with the same cube of limits."""
    rows, cols = _grid(len(Q))
    fig = new_figure(panel_in * cols, panel_in * rows + 0.9)
    axes, points = [], []
    for i, (qi, text) in enumerate(zip(Q, titles, strict=True)):
        ax = axes3d(fig, rows, cols, i + 1)
        points.append(
            draw_arm(
                ax,
                robot,
                qi,
                colour=SERIES_COLOURS[0],
                label=None,
                gid=f"arm{i}",
                frames=True,
                frame_labels=len(Q) <= 4,
                linewidth=3.0,
            )
        )
        if target is not None:
            points.append(_target(ax, robot, target, f"arm{i}:target"))
        ax.set_title(text, fontsize=FONT["label"] - (1 if rows > 1 else 0))
        axes.append(ax)
    same_cube(axes, points)
    fig.suptitle(suptitle, fontsize=FONT["title"])
    axis_key(fig)
    fig.subplots_adjust(
        left=0.01,
        right=0.97,
        bottom=0.6 / fig.get_figheight(),  # room for the bottom row's x labels
        top=1 - 0.9 / fig.get_figheight(),
        wspace=0.12,
        hspace=0.3,
    )
    return fig


def configurations(
    robot: DHRobot,
    q: npt.ArrayLike,
    *,
    labels: Sequence[str] | None = None,
    title: str | None = None,
    path: str | os.PathLike[str] | None = None,
) -> Figure | Path:
    """Draw up to 8 configurations side by side, each in its own panel.

    Every panel shows the same cube of space, so arms compare in size;
    titles carry the label and q in degrees.

    Parameters
    ----------
    robot : DHRobot
    q : array_like, shape (k, n)
        Joint values [rad or m], 1 <= k <= 8.
    labels : sequence of str, optional
        One title per panel.
    title : str, optional
        Figure title; default robot and convention.
    path : str or os.PathLike, optional
        PNG file to write (atomically, parent folders created); by default
        the Figure is returned and nothing is written.

    Returns
    -------
    Figure or Path
        The figure, or the path written when ``path`` is given.
    """
    Q = checked_configurations(robot, q)
    names = labels_or_default(labels, len(Q))
    titles = [
        f"{name}\nq = {format_q_deg(robot, qi, digits=0)}"
        for name, qi in zip(names, Q, strict=True)
    ]
    fig = arm_panels(
        robot, Q, titles, title or _title(robot), panel_in=6.0 if len(Q) <= 2 else 4.4
    )
    return finish(fig, path)


def conventions(
    robot: DHRobot,
    q: npt.ArrayLike,
    *,
    path: str | os.PathLike[str] | None = None,
) -> Figure | Path:
    """Draw the SDH and MDH frames of the same arm at ``q`` side by side.

    Both panels come from :func:`sandbox.dh.convert`, so the tool pose is the
    same while the intermediate frames sit in different places: in SDH joint
    i turns about z of frame i-1, in MDH about z of frame i.  Gids are
    ``"sdh:..."`` and ``"mdh:..."``.

    Parameters
    ----------
    robot : DHRobot
        Either convention.
    q : array_like, shape (n,)
        Joint values [rad or m].
    path : str or os.PathLike, optional
        PNG file to write (atomically, parent folders created); by default
        the Figure is returned and nothing is written.

    Returns
    -------
    Figure or Path
        The figure, or the path written when ``path`` is given.
    """
    q = one_q(robot, q)
    sdh, mdh = convert(robot, "standard"), convert(robot, "modified")
    fig = new_figure(15.0, 7.8)
    points, axes = [], []
    for i, (r, gid, text) in enumerate(
        (
            (sdh, "sdh", "standard DH (SDH): joint i turns about z(i-1)"),
            (mdh, "mdh", "modified DH (MDH): joint i turns about z(i)"),
        )
    ):
        ax = axes3d(fig, 1, 2, i + 1)
        points.append(draw_arm(ax, r, q, colour=SERIES_COLOURS[0], label=None, gid=gid))
        ax.set_title(text, fontsize=FONT["label"] + 1)
        axes.append(ax)
    axis_key(fig)
    same_cube(axes, points)
    fig.suptitle(
        f"{robot.name or 'robot'}: the same arm in both conventions, "
        f"q = {format_q_deg(robot, q)}\n"
        "same tool pose, different intermediate frames",
        fontsize=FONT["title"],
    )
    fig.subplots_adjust(left=0.01, right=0.97, bottom=0.02, top=0.86, wspace=0.08)
    return finish(fig, path)


def tool_path(
    robot: DHRobot,
    q: npt.ArrayLike,
    *,
    title: str | None = None,
    ax: Axes3D | None = None,
    path: str | os.PathLike[str] | None = None,
) -> Figure | Path:
    """Draw the tool-point path of a joint trajectory in 3D.

    Parameters
    ----------
    robot : DHRobot
    q : array_like, shape (m, n)
        Joint samples [rad or m], m >= 2; the path (gid ``"tool-path"``) is
        ``robot.fkine(q)[:, :3, 3]``, with the arm drawn at both ends.
    title : str, optional
        Default: robot name and path length [m].
    ax : Axes3D, optional
        Draw into this 3D axes instead of a new 900 x 800 px figure.
    path : str or os.PathLike, optional
        PNG file to write (atomically, parent folders created); by default
        the Figure is returned and nothing is written.

    Returns
    -------
    Figure or Path
        The figure, or the path written when ``path`` is given.
    """
    q = path_q(robot, q)
    fig, ax = one_view(ax, key=False)
    p = robot.fkine(q)[:, :3, 3]
    pts = [p]
    for i, (qi, name) in enumerate(((q[0], "start"), (q[-1], "end"))):
        pts.append(
            draw_arm(
                ax,
                robot,
                qi,
                colour=SERIES_COLOURS[6 if i == 0 else 0],
                label=f"arm at {name}",
                gid=f"arm{i}",
                frames=False,
                alpha=0.45 if i == 0 else 0.9,
                linewidth=3.0,
            )
        )
    (line,) = ax.plot(
        p[:, 0],
        p[:, 1],
        p[:, 2],
        color=SERIES_COLOURS[1],
        linewidth=2.5,
        label=f"tool path ({len(p)} samples)",
    )
    line.set_gid("tool-path")
    ax.plot(
        *p[0],
        marker="o",
        color="#2ca02c",
        markersize=9,
        label="start",
        linestyle="none",
    )
    ax.plot(
        *p[-1], marker="s", color="#d62728", markersize=9, label="end", linestyle="none"
    )
    equal_3d(ax, np.concatenate(pts))
    length = float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())
    ax.set_title(
        title or f"{robot.name or 'robot'}: tool path, length {length:.3f} m",
        fontsize=FONT["title"],
    )
    _legend(ax)
    return finish(fig, path)
