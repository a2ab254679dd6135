"""Waypoint marks on time plots.  Private helper of :mod:`sandbox.plot`."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from matplotlib.axes import Axes

from sandbox.errors import ShapeError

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
