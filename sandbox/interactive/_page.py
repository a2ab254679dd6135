"""Interactive 3D pages of the arm, written with plotly, that work offline.

Owns the pages: the arm's skeleton (through the origins of ``fkine_all`` and
the tool), every DH frame as an x/y/z triad, hover values (frame, position,
joint values), and a slider over configurations or trajectory time, with
play/pause for trajectories.  A page either inlines plotly.js (one file,
about 4.9 MB) or points at a shared ``plotly.min.js`` beside it; it makes no
network request either way (no CDN, no MathJax, no web fonts).

plotly is imported only when a page is written; without it the functions
raise :class:`~sandbox.errors.MissingExtra` naming the extra to install.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import numpy.typing as npt

from sandbox._io import atomic_write_text
from sandbox.dh import DHRobot, check_q
from sandbox.errors import MissingExtra, ShapeError
from sandbox.tables import xyz_rpy_from_pose
from sandbox.units import deg_from_rad

#: File name of the shared plotly.js that pages of one folder load.
PLOTLY_JS = "plotly.min.js"

#: Most animation frames one page holds (a trajectory is subsampled to it).
MAX_FRAMES = 200

#: Colours of the x, y, z axes of a triad (as sandbox.plot draws them).
AXIS_COLOURS = ("#d62728", "#2ca02c", "#1f4fd6")

#: Decimals of the coordinates drawn [m]: 10 um, far below what a page shows,
#: and a third of the page's data size of full float64 digits.
COORD_DECIMALS = 5

#: plotly's page options: no logo link, no "edit in chart studio".
CONFIG = {"displaylogo": False, "responsive": True}


def plotly_available() -> bool:
    """True when plotly (the ``interactive`` extra) can be imported."""
    try:
        import plotly  # noqa: F401
    except ImportError:
        return False
    return True


def require_plotly(what: str = "an interactive page") -> ModuleType:
    """Return ``plotly.graph_objects``, or raise :class:`MissingExtra`."""
    try:
        import plotly.graph_objects as go
    except ImportError:
        raise MissingExtra(
            f"{what} needs plotly, which is not installed. Install the extra: "
            'pip install "dh-sandbox[interactive]"'
        ) from None
    return go


def write_plotly_js(folder: str | os.PathLike[str]) -> Path:
    """Write plotly.js as ``folder/plotly.min.js`` (once) and return its path."""
    require_plotly("plotly.min.js")
    from plotly.offline import get_plotlyjs

    text = get_plotlyjs()
    path = Path(folder) / PLOTLY_JS
    if path.is_file() and path.stat().st_size == len(text.encode()):
        return path
    return atomic_write_text(path, text)


def _fmt(values: npt.ArrayLike, digits: int = 4) -> str:
    return "[" + ", ".join(f"{v:.{digits}f}" for v in np.ravel(values)) + "]"


def _q_text(robot: DHRobot, q: npt.NDArray[np.float64]) -> str:
    parts = [
        f"{v:.4f} m" if p else f"{float(deg_from_rad(v)):.2f}°"
        for v, p in zip(q, robot.is_prismatic, strict=True)
    ]
    return "q = [" + ", ".join(parts) + "]"


def arm_traces(
    robot: DHRobot, q: npt.NDArray[np.float64], scale: float
) -> list[dict[str, Any]]:
    """plotly traces (as dicts) of the arm at one ``q``: skeleton and triads."""
    frames = np.concatenate([robot.fkine_all(q), robot.fkine(q)[None]])
    origins = frames[:, :3, 3].round(COORD_DECIMALS)
    names = ["base (0)"] + [f"frame {i}" for i in range(1, robot.n + 1)] + ["tool"]
    q_line = _q_text(robot, q)
    hover = []
    for name, T in zip(names, frames, strict=True):
        xyz, rpy = xyz_rpy_from_pose(T)
        hover.append(
            f"<b>{name}</b><br>xyz = {_fmt(xyz)} m<br>rpy = "
            f"{_fmt(deg_from_rad(rpy), 1)}°<br>{q_line}"
        )
    traces: list[dict[str, Any]] = [
        {
            "type": "scatter3d",
            "x": origins[:, 0], "y": origins[:, 1], "z": origins[:, 2],
            "mode": "lines+markers",
            "line": {"color": "#555555", "width": 7},
            "marker": {"size": 4, "color": "#ef8c1a"},
            "name": "skeleton",
            "text": hover,
            "hovertemplate": "%{text}<extra></extra>",
        }
    ]  # fmt: skip
    length = 0.12 * scale
    for axis, (colour, label) in enumerate(zip(AXIS_COLOURS, "xyz", strict=True)):
        tips = (origins + length * frames[:, :3, axis]).round(COORD_DECIMALS)
        seg = np.full((len(frames) * 3, 3), np.nan)
        seg[0::3], seg[1::3] = origins, tips
        traces.append(
            {
                "type": "scatter3d",
                "x": seg[:, 0], "y": seg[:, 1], "z": seg[:, 2],
                "mode": "lines",
                "line": {"color": colour, "width": 5},
                "name": f"{label} axes",
                "hoverinfo": "skip",
            }
        )  # fmt: skip
    return traces


def scene_layout(title: str, half: float) -> dict[str, Any]:
    """A page's layout: its title and one cube scene of +-``half`` [m]."""
    axis = {"range": [-half, half], "autorange": False}
    return {
        "title": {"text": title},
        "scene": {
            "xaxis": {**axis, "title": {"text": "x [m]"}},
            "yaxis": {**axis, "title": {"text": "y [m]"}},
            "zaxis": {**axis, "title": {"text": "z [m]"}},
            "aspectmode": "cube",
        },
        "margin": {"l": 0, "r": 0, "t": 40, "b": 0},
    }


def slider(labels: Sequence[str], **place: float) -> dict[str, Any]:
    """A slider with one step per frame label (at ``place``: x, len)."""
    step = {"mode": "immediate", "frame": {"duration": 0, "redraw": True},
            "transition": {"duration": 0}}  # fmt: skip
    return {
        "active": 0,
        "currentvalue": {"prefix": ""},
        **place,
        "steps": [
            {"label": label, "method": "animate", "args": [[label], step]}
            for label in labels
        ],
    }


def write_page(
    figure: dict[str, Any], path: str | os.PathLike[str], plotly_js: bool | str
) -> Path:
    """Write a plotly figure dict as one HTML page, atomically."""
    import plotly.io as pio

    page = pio.to_html(
        figure,
        include_plotlyjs=plotly_js,
        full_html=True,
        include_mathjax=False,
        auto_play=False,
        config=CONFIG,
        validate=False,
    )
    return atomic_write_text(path, page)


def _layout(title: str, scale: float, n_steps: int, labels: list[str]) -> dict:
    layout = scene_layout(title, 1.05 * scale)
    layout["legend"] = {"x": 0, "y": 1}
    if n_steps > 1:
        layout["sliders"] = [slider(labels, x=0.12, len=0.88)]
    return layout


def _page(
    robot: DHRobot,
    qs: npt.NDArray[np.float64],
    labels: list[str],
    path: str | os.PathLike[str],
    *,
    title: str,
    plotly_js: bool | str,
    frame_ms: float | None,
    extra: list[dict[str, Any]] | None = None,
) -> Path:
    require_plotly()
    from sandbox.interactive._gui import reach

    scale = reach(robot)
    extra = extra or []
    first = arm_traces(robot, qs[0], scale)
    arm_idx = list(range(len(first)))
    # Frames replace the arm's traces only; extra traces (the tool path)
    # stay as drawn.  Plain dicts, not validated objects: a 200-frame page
    # is written in well under a second instead of about 20 s.
    frames = [
        {"name": label, "data": arm_traces(robot, q, scale), "traces": arm_idx}
        for q, label in zip(qs, labels, strict=True)
    ]
    layout = _layout(title, scale, len(qs), labels)
    if frame_ms is not None and len(qs) > 1:
        play = {
            "frame": {"duration": frame_ms, "redraw": True},
            "transition": {"duration": 0},
            "fromcurrent": True,
        }
        pause = {"frame": {"duration": 0, "redraw": False}, "mode": "immediate"}
        layout["updatemenus"] = [
            {"type": "buttons", "x": 0.0, "y": 0.0, "xanchor": "left",
             "yanchor": "top", "direction": "down", "pad": {"t": 40},
             "buttons": [
                 {"label": "play", "method": "animate", "args": [None, play]},
                 {"label": "pause", "method": "animate", "args": [[None], pause]},
             ]}
        ]  # fmt: skip
    fig = {"data": first + extra, "frames": frames if len(qs) > 1 else [],
           "layout": layout}  # fmt: skip
    return write_page(fig, path, plotly_js)


def arm_page(
    robot: DHRobot,
    q: npt.ArrayLike,
    path: str | os.PathLike[str],
    *,
    labels: Sequence[str] | None = None,
    title: str | None = None,
    plotly_js: bool | str = True,
) -> Path:
    """Write a page of the arm at one or k configurations, with a slider.

    Parameters
    ----------
    robot : DHRobot
        The arm.
    q : array_like, shape (n,) or (k, n)
        Configurations [rad, m]; a slider steps through them when k > 1.
    path : str or Path
        HTML file to write (atomically).
    labels : sequence of str, optional
        One slider label per configuration; default ``"1".."k"``.
    title : str, optional
        Page title; default the robot's name and convention.
    plotly_js : bool or str
        True: inline plotly.js (a self-contained page); a relative path such
        as ``"../plotly.min.js"``: load that file instead
        (:func:`write_plotly_js` writes it).

    Returns
    -------
    path : Path

    Raises
    ------
    MissingExtra
        Without plotly.
    """
    qs = check_q(robot, q)
    qs = qs[None] if qs.ndim == 1 else qs
    if qs.ndim != 2 or not len(qs):
        raise ShapeError(f"q needs shape (n,) or (k, n) with k >= 1, got {qs.shape}")
    labels = (
        list(labels) if labels is not None else [str(k + 1) for k in range(len(qs))]
    )
    if len(labels) != len(qs):
        raise ShapeError(f"{len(qs)} configurations but {len(labels)} labels")
    title = title or f"{robot.name or 'robot'} ({robot.convention} DH)"
    return _page(
        robot, qs, labels, path, title=title, plotly_js=plotly_js, frame_ms=None
    )


def trajectory_page(
    robot: DHRobot,
    t: npt.ArrayLike,
    q: npt.ArrayLike,
    path: str | os.PathLike[str],
    *,
    title: str | None = None,
    plotly_js: bool | str = True,
    max_frames: int = MAX_FRAMES,
) -> Path:
    """Write a page of the arm along a trajectory: time slider, play/pause.

    ``t`` (m,) [s] and ``q`` (m, n) [rad, m] are subsampled evenly to at most
    ``max_frames`` frames (first and last kept); play runs at real time, and
    the whole tool path is drawn in every frame.
    """
    t = np.asarray(t, dtype=np.float64)
    q = check_q(robot, q)
    if t.ndim != 1 or q.shape != (t.size, robot.n) or t.size < 1:
        raise ShapeError(
            f"trajectory_page needs t (m,) and q (m, {robot.n}), got {t.shape} "
            f"and {q.shape}"
        )
    keep = np.unique(np.linspace(0, t.size - 1, min(t.size, max_frames)).round())
    keep = keep.astype(int)
    tool = robot.fkine(q)[:, :3, 3].round(COORD_DECIMALS)
    path_trace = {
        "type": "scatter3d",
        "x": tool[:, 0], "y": tool[:, 1], "z": tool[:, 2],
        "mode": "lines",
        "line": {"color": "#9467bd", "width": 3, "dash": "dot"},
        "name": "tool path",
        "hoverinfo": "skip",
    }  # fmt: skip
    step_ms = 1000.0 * float(np.mean(np.diff(t[keep]))) if keep.size > 1 else None
    title = title or f"{robot.name or 'robot'}: trajectory, {t[-1] - t[0]:.2f} s"
    labels = [f"t = {t[k]:.2f} s" for k in keep]
    return _page(
        robot, q[keep], labels, path,
        title=title, plotly_js=plotly_js, frame_ms=step_ms, extra=[path_trace],
    )  # fmt: skip
