"""Drawing in a 3D axes: views, frame triads and arms.

Private helpers of :mod:`sandbox.plot`.  Frame triads are pytransform3d's
frame artist (``pytransform3d.plot_utils.Frame``: x red, y green, z blue),
always added to our own axes.  Its package ``__init__`` imports
``matplotlib.pyplot``, which the artist never uses, so it is imported through
``sandbox._nopyplot``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import cast

import numpy as np
import numpy.typing as npt
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator
from mpl_toolkits.mplot3d.axes3d import Axes3D  # also registers "3d"

from sandbox._nopyplot import import_without_pyplot
from sandbox.dh import DHRobot
from sandbox.plot._common import FONT, figure_of, new_figure, reach


def axes3d(fig: Figure, *args: int) -> Axes3D:
    """A 3D axes with units on the axes and legible ticks."""
    ax = cast(Axes3D, fig.add_subplot(*args, projection="3d"))
    for set_label, name in (
        (ax.set_xlabel, "x [m]"),
        (ax.set_ylabel, "y [m]"),
        (ax.set_zlabel, "z [m]"),
    ):
        # labelpad clears the tick labels, which 3D axes place at the label
        set_label(name, fontsize=FONT["label"], labelpad=15)
    ax.tick_params(labelsize=FONT["tick"] - 1)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(nbins=5))
    return ax


def axis_key(fig: Figure) -> None:
    """A one-line key to the triad colours, top right of the figure (clear
    of the centred titles and of the axis labels at the bottom)."""
    fig.text(
        0.995,
        0.995,
        "frame axes: x red, y green, z blue",
        fontsize=FONT["tick"],
        color="#333333",
        ha="right",
        va="top",
    )


def equal_3d(
    ax: Axes3D, points: npt.ArrayLike, margin: float = 0.08, zoom: float = 1.0
) -> None:
    """Cube limits around ``points`` (k, 3) and a 1:1:1 box: equal scaling."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre = (lo + hi) / 2
    half = max(float((hi - lo).max()) / 2, 1e-3) * (1 + margin)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1), zoom=zoom)


def _frame_artist() -> type:
    """pytransform3d's ``Frame`` artist, imported without pyplot."""
    return import_without_pyplot("pytransform3d.plot_utils").Frame


def draw_frame(
    ax: Axes3D,
    T: npt.NDArray[np.float64],
    s: float,
    label: str | None,
    gid: str,
    *,
    linewidth: float = 2.0,
    alpha: float = 1.0,
    text_colour: str = "#111111",
) -> npt.NDArray[np.float64]:
    """Draw the x/y/z triad of pose ``T`` with axis length ``s``.

    The three lines get gids ``f"{gid}:x"``, ``:y``, ``:z`` so that tests can
    find them.  Returns the end points of the three axes, shape (3, 3).
    """
    p = T[:3, 3]
    ends = p + s * T[:3, :3].T  # row k: end of axis k
    frame = _frame_artist()(T, s=s, linewidth=linewidth, alpha=alpha)
    frame.add_frame(ax)  # the x, y, z Line3D artists, on our axes
    for name, line in zip(
        "xyz", (frame.x_axis, frame.y_axis, frame.z_axis), strict=True
    ):
        line.set_solid_capstyle("round")
        line.set_gid(f"{gid}:{name}")
    if label is not None:
        pos = p + 0.55 * s * T[:3, :3].sum(axis=1)
        ax.text(
            pos[0],
            pos[1],
            pos[2],
            label,
            None,
            fontsize=FONT["frame"],
            color=text_colour,
            alpha=alpha,
            ha="center",
            va="center",
            gid=f"{gid}:label",
        )
    return ends


def draw_arm(
    ax: Axes3D,
    robot: DHRobot,
    q: npt.NDArray[np.float64],
    *,
    colour: str,
    label: str | None,
    gid: str,
    frames: bool = True,
    frame_labels: bool = True,
    labelled: npt.NDArray[np.float64] | None = None,
    scale: float | None = None,
    linewidth: float = 4.0,
    alpha: float = 1.0,
) -> npt.NDArray[np.float64]:
    """Draw one configuration: skeleton, joints, DH frames, base and tool.

    The skeleton (gid ``f"{gid}:skeleton"``) runs through the origins of
    ``robot.fkine_all(q)``, exactly; the tool link (``f"{gid}:tool-link"``)
    joins frame n to the tool point.  Frame labels are left out at origins
    listed in ``labelled`` (k, 3), where an earlier arm already put one.
    Returns every point drawn, (k, 3), for the axis limits.
    """
    frames_T = robot.fkine_all(q)
    T_tool = robot.fkine(q)
    origins = frames_T[:, :3, 3]
    s = 0.09 * reach(robot) if scale is None else scale
    (skel,) = ax.plot(
        origins[:, 0],
        origins[:, 1],
        origins[:, 2],
        color=colour,
        linewidth=linewidth,
        alpha=0.85 * alpha,
        marker="o",
        markersize=6,
        label=label,
        solid_capstyle="round",
    )
    skel.set_gid(f"{gid}:skeleton")
    tool_p = T_tool[:3, 3]
    (tool_line,) = ax.plot(
        [origins[-1, 0], tool_p[0]],
        [origins[-1, 1], tool_p[1]],
        [origins[-1, 2], tool_p[2]],
        color=colour,
        linewidth=linewidth / 2,
        alpha=0.85 * alpha,
        linestyle=(0, (2, 1)),
    )
    tool_line.set_gid(f"{gid}:tool-link")
    points = [origins, tool_p[None]]
    if frames:
        n = robot.n
        tool_is_n = np.allclose(robot.tool, np.eye(4))
        names = ["0 base"] + [str(i) for i in range(1, n + 1)]
        if tool_is_n:
            names[n] = f"{n} tool"
        texts = _merged_labels(origins, names) if frame_labels else [None] * (n + 1)
        if labelled is not None and len(labelled):
            # an origin already labelled by an earlier arm (the base) stays clean
            for i in range(n + 1):
                gap = np.linalg.norm(labelled - origins[i], axis=1).min()
                if gap <= 1e-6:
                    texts[i] = None
        for i in range(n + 1):
            ends = draw_frame(
                ax,
                frames_T[i],
                s,
                texts[i],
                f"{gid}:frame{i}",
                alpha=alpha,
                text_colour=colour,
            )
            points.append(ends)
        if not tool_is_n:
            ends = draw_frame(
                ax,
                T_tool,
                0.8 * s,
                "tool" if frame_labels else None,
                f"{gid}:tool",
                linewidth=2.5,
                alpha=alpha,
                text_colour=colour,
            )
            points.append(ends)
        if not np.allclose(robot.base, np.eye(4)):
            ends = draw_frame(
                ax,
                np.eye(4),
                s,
                "world" if frame_labels else None,
                f"{gid}:world",
                alpha=alpha,
            )
            points.append(ends)
    return np.concatenate(points, axis=0)


def _merged_labels(
    origins: npt.NDArray[np.float64], names: list[str], tol: float = 1e-6
) -> list[str | None]:
    """One label per group of coincident origins (``"4,5,6 tool"``)."""
    out: list[str | None] = [None] * len(names)
    taken = np.zeros(len(names), dtype=bool)
    for i in range(len(names)):
        if taken[i]:
            continue
        same = np.flatnonzero(
            ~taken & (np.linalg.norm(origins - origins[i], axis=1) <= tol)
        )
        taken[same] = True
        words = [names[j] for j in same]
        nums = ",".join(w.split()[0] for w in words)
        tags = " ".join(w.split(" ", 1)[1] for w in words if " " in w)
        out[i] = f"{nums} {tags}".strip()
    return out


def one_view(ax: Axes3D | None, key: bool) -> tuple[Figure, Axes3D]:
    """The caller's 3D axes and its figure, or a new 900 x 800 px figure with
    one 3D view (and the triad colour key when ``key``)."""
    if ax is not None:
        return figure_of(ax), ax
    fig = new_figure(9.0, 8.0)
    ax = axes3d(fig, 1, 1, 1)
    fig.subplots_adjust(left=0.0, right=0.95, bottom=0.03, top=0.9)
    if key:
        axis_key(fig)
    return fig, ax


def same_cube(axes: Sequence[Axes3D], points: Sequence[npt.ArrayLike]) -> None:
    """Give every panel the same cube around all ``points``: arms compare in size."""
    allpts = np.concatenate(points)
    for ax in axes:
        equal_3d(ax, allpts)
