"""The IK gallery: every closed-form solution for one target, by branch.

Private module behind :mod:`sandbox.plot`.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import numpy.typing as npt
from matplotlib.figure import Figure

from sandbox.dh import DHRobot, convert
from sandbox.errors import ShapeError
from sandbox.plot._arm import arm_panels, checked_configurations
from sandbox.plot._common import (
    FONT,
    SERIES_COLOURS,
    finish,
    labels_or_default,
    new_figure,
    reach,
)
from sandbox.plot._draw3d import (
    axes3d,
    draw_arm,
    draw_frame,
    equal_3d,
)
from sandbox.spatial import check_pose


def _solutions(robot: DHRobot, solutions: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """``solutions`` as a float (k, n) array, k >= 0."""
    Q = np.asarray(solutions, dtype=np.float64)
    if Q.ndim != 2 or Q.shape[1] != robot.n:
        raise ShapeError(
            f"solutions for {robot.name or 'the robot'!r} need shape (k, "
            f"{robot.n}), got {Q.shape}"
        )
    return Q


def branch_labels(robot: DHRobot, solutions: npt.ArrayLike) -> list[str]:
    """Name each IK solution of a 6R arm by its branch.

    ``front``/``back``: the wrist point lies ahead of or behind the shoulder
    along x of SDH frame 1; ``elbow up``/``down``: the elbow lies above or
    below the shoulder-wrist line (world z); ``wrist +``/``-``: the sign of
    sin(q5 + theta5).  Other arms get ``solution i``.
    """
    Q = _solutions(robot, solutions)
    if robot.n != 6 or robot.is_prismatic.any():
        return [f"solution {i + 1}" for i in range(len(Q))]
    sdh = convert(robot, "standard")
    F = sdh.fkine_all(Q)
    shoulder, elbow, wrist = F[:, 1, :3, 3], F[:, 2, :3, 3], F[:, 4, :3, 3]
    x1 = F[:, 1, :3, 0]
    front = np.einsum("ki,ki->k", wrist - shoulder, x1) >= 0
    line = wrist - shoulder
    t = np.einsum("ki,ki->k", elbow - shoulder, line) / np.maximum(
        np.einsum("ki,ki->k", line, line), 1e-12
    )
    on_line = shoulder + t[:, None] * line
    up = elbow[:, 2] >= on_line[:, 2]
    flip = np.sin(Q[:, 4] + sdh.links[4].theta) >= 0
    return [
        f"{i + 1}: {'front' if f else 'back'}, elbow {'up' if u else 'down'}, "
        f"wrist {'+' if w else '-'}"
        for i, (f, u, w) in enumerate(zip(front, up, flip, strict=True))
    ]


def ik_solutions(
    robot: DHRobot,
    T: npt.ArrayLike,
    solutions: npt.ArrayLike,
    *,
    labels: Sequence[str] | None = None,
    path: str | os.PathLike[str] | None = None,
) -> Figure | Path:
    """Draw every IK solution for one target, one small arm per branch.

    Parameters
    ----------
    robot : DHRobot
    T : array_like, shape (4, 4)
        Target tool pose, as ``fkine`` returns it; drawn as a faint triad
        named "target" in every panel.
    solutions : array_like, shape (k, n)
        What ``sandbox.ik.analytic(robot, T)`` returns, ``0 <= k <= 8``.  With
        ``k = 0`` the figure says the target is unreachable.
    labels : sequence of str, optional
        Panel titles; default :func:`branch_labels`.  Each title also shows
        the position error ``|dp|`` [m] of that solution, by our FK.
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
        ``T`` not one rigid transform, or ``solutions`` not (k, n), k <= 8.
    """
    T = check_pose(T)
    if T.shape != (4, 4):
        raise ShapeError(f"T needs shape (4, 4), got {T.shape}")
    Q = _solutions(robot, solutions)
    xyz = ", ".join(f"{v:.3f}" for v in T[:3, 3])
    head = f"{robot.name or 'robot'}: IK solutions for the target at [{xyz}] m"
    if len(Q) == 0:
        fig = new_figure(9.0, 8.0)
        ax = axes3d(fig, 1, 1, 1)
        pts = draw_arm(
            ax,
            robot,
            np.zeros(robot.n),
            colour=SERIES_COLOURS[6],
            label=None,
            gid="arm0",
            frames=False,
            alpha=0.5,
        )
        pts = np.concatenate(
            [pts, draw_frame(ax, T, 0.16 * reach(robot), "target", "target")]
        )
        equal_3d(ax, pts)
        ax.set_title(
            head + "\nno solution: the target is unreachable (arm shown at q = 0)",
            fontsize=FONT["title"],
        )
        return finish(fig, path)
    Q = checked_configurations(robot, Q)
    names = (
        branch_labels(robot, Q) if labels is None else labels_or_default(labels, len(Q))
    )
    err = np.linalg.norm(robot.fkine(Q)[:, :3, 3] - T[:3, 3], axis=-1)
    titles = [f"{name}\n|dp| = {e:.1e} m" for name, e in zip(names, err, strict=True)]
    fig = arm_panels(
        robot, Q, titles, f"{head}: {len(Q)} branches", target=T, panel_in=4.0
    )
    return finish(fig, path)
