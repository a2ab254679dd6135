"""Shared pieces of the figures: sizes, colours, saving, input gates, text.

Private helpers of :mod:`sandbox.plot`.  Everything is built on
``matplotlib.figure.Figure`` with an explicit ``FigureCanvasAgg``; nothing
here imports ``matplotlib.pyplot``.  Drawing in a 3D axes (frames, arms,
views) is in :mod:`sandbox.plot._draw3d`.
"""

from __future__ import annotations

import io
import os
from collections.abc import Sequence
from pathlib import Path
from typing import cast

import numpy as np
import numpy.typing as npt
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from sandbox._io import atomic_write_bytes
from sandbox.dh import DHRobot, check_q
from sandbox.errors import SandboxError, ShapeError
from sandbox.limits import reach_bound
from sandbox.plot._labels import merge_close_labels
from sandbox.units import deg_from_rad

#: Dots per inch of every figure (size in pixels = size in inches * DPI).
DPI = 100
#: Font sizes chosen to stay legible on a classroom projector.
FONT = {"title": 15, "label": 13, "tick": 11, "legend": 11, "frame": 11}
#: Colours of successive configurations / series.
SERIES_COLOURS = (
    "#222222",
    "#ff7f0e",
    "#9467bd",
    "#17becf",
    "#8c564b",
    "#e377c2",
    "#7f7f7f",
    "#bcbd22",
)
#: Colour of limits and of what breaks them.
LIMIT_COLOUR = "#d62728"
#: PNG metadata: no software version, no time stamp, so bytes are repeatable.
PNG_METADATA = {"Software": None}


class NotebookFigure(Figure):
    """A :class:`~matplotlib.figure.Figure` that shows itself in a notebook.

    Jupyter displays a figure made without ``pyplot`` only as its text repr;
    IPython calls ``_repr_png_`` when it finds one, so every figure of
    :mod:`sandbox.plot` shows inline as the same PNG :func:`save` writes.
    Nothing else differs from a plain Figure.
    """

    def _repr_png_(self) -> bytes:
        return png_bytes(self)


def new_figure(width_in: float, height_in: float) -> Figure:
    """A Figure of a fixed size with an Agg canvas attached (no pyplot)."""
    fig = NotebookFigure(figsize=(width_in, height_in), dpi=DPI, layout=None)
    FigureCanvasAgg(fig)
    return fig


def png_bytes(fig: Figure) -> bytes:
    """Render ``fig`` to PNG bytes at its own size and :data:`DPI`.

    No ``bbox_inches="tight"``: the image is exactly the figure's size in
    pixels.  The metadata carries no software version or time, so the same
    figure gives the same bytes.
    """
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI, metadata=PNG_METADATA)
    return buf.getvalue()


def save(fig: Figure, path: str | os.PathLike[str]) -> Path:
    """Write ``fig`` as a PNG to ``path`` atomically; return the path.

    Parameters
    ----------
    fig : Figure
    path : str or os.PathLike
        A ``.png`` name; parent folders are created.

    Returns
    -------
    Path

    Raises
    ------
    SandboxError
        When ``path`` does not end in ``.png``.
    """
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise SandboxError(
            f"figure file {str(path)!r}: expected a .png name, got {path.suffix!r}"
        )
    return atomic_write_bytes(path, png_bytes(fig))


def one_q(robot: DHRobot, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """``q`` checked to be one configuration, shape (n,)."""
    q = check_q(robot, q)
    if q.ndim != 1:
        raise ShapeError(
            f"q for {robot.name or 'the robot'!r} needs shape ({robot.n},) here, "
            f"got {q.shape}"
        )
    return q


def float_array(
    value: npt.ArrayLike, shape: tuple[int, ...], name: str
) -> npt.NDArray[np.float64]:
    """``value`` as a float64 array of exactly ``shape``, or a ShapeError."""
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != shape:
        raise ShapeError(f"{name} needs shape {shape}, got {arr.shape}")
    return arr


def path_q(robot: DHRobot, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """``q`` checked to be a joint path, shape (m, n) with m >= 2."""
    q = check_q(robot, q)
    if q.ndim != 2 or len(q) < 2:
        raise ShapeError(
            f"q for {robot.name or 'the robot'!r} needs shape (m, {robot.n}) with "
            f"m >= 2 samples, got {q.shape}"
        )
    return q


def figure_of(ax: Axes) -> Figure:
    """The (root) Figure an axes belongs to."""
    return cast(Figure, ax.get_figure(root=True))


def finish(fig: Figure, path: str | os.PathLike[str] | None) -> Figure | Path:
    """Return the figure, or write it and return the path.

    Frame labels that would overlap on screen are merged first
    (:func:`sandbox.plot._labels.merge_close_labels`).
    """
    merge_close_labels(fig)
    if path is None:
        return fig
    return save(fig, path)


def format_q_deg(robot: DHRobot, q: npt.ArrayLike, digits: int = 1) -> str:
    """``[0, 90, -45] deg`` for revolute joints, metres for prismatic ones."""
    q = np.asarray(q, dtype=np.float64)
    parts = [
        f"{v:.{digits + 2}f} m" if p else f"{float(deg_from_rad(v)):.{digits}f}"
        for v, p in zip(q, robot.is_prismatic, strict=True)
    ]
    unit = " deg" if not robot.is_prismatic.all() else ""
    return "[" + ", ".join(parts) + "]" + unit


def convention_name(robot: DHRobot) -> str:
    return (
        "standard DH (SDH)" if robot.convention == "standard" else "modified DH (MDH)"
    )


def reach(robot: DHRobot) -> float:
    """A length scale of the arm [m]: :func:`sandbox.limits.reach_bound`.

    At least 1 mm, so that an arm of zero size still gets visible axes.
    """
    return max(reach_bound(robot), 1e-3)


def labels_or_default(
    labels: Sequence[str] | None, k: int, stem: str = "q"
) -> list[str]:
    """``labels`` checked to be ``k`` long, or ``["q 1", "q 2", ...]``."""
    if labels is None:
        return [f"{stem} {i + 1}" for i in range(k)] if k > 1 else [stem]
    labels = [str(v) for v in labels]
    if len(labels) != k:
        raise SandboxError(
            f"labels: expected {k} (one per configuration), got {len(labels)}"
        )
    return labels
