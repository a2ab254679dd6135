"""Figures of numbers: error distributions, values along a path, path metrics.

Private module behind :mod:`sandbox.plot`.  These functions take plain arrays
so that they do not depend on the trajectory or comparison modules (nor does
the joint trajectory figure, in :mod:`sandbox.plot._trajectory`).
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
    LIMIT_COLOUR,
    SERIES_COLOURS,
    figure_of,
    finish,
    float_array,
    new_figure,
    path_q,
)

#: Line styles of successive histogram outlines: told apart without colour
#: (printed in grey, or by a colour-blind reader).
LINE_STYLES = ("-", "--", ":", "-.", (0, (5, 1, 1, 1, 1, 1)), (0, (8, 2)))
#: Errors at or below this are drawn in the first bin of a log histogram
#: (an exact 0 has no place on a log axis).
ERROR_FLOOR = 1e-17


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
        y = float_array(values, s.shape, f"series[{name!r}]")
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
        s, xlabel = float_array(t, (len(q),), "t"), "t [s]"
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
