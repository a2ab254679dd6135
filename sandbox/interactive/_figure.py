"""A 3D ``sandbox.plot`` figure as an offline page: the lesson index's views.

Owns the translation of a matplotlib figure's 3D panels into plotly traces:
every ``Line3D`` (skeletons, triads, tool links, paths, with their colours
and ``gid``) and every 3D text label; one slider step per panel (the SDH and
MDH panels of one arm, the eight IK branches of one target).  Nothing is
recomputed, so the page shows exactly the picture's data, turnable.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from sandbox.interactive._page import (
    COORD_DECIMALS,
    PLOTLY_JS,
    plotly_available,
    require_plotly,
    scene_layout,
    slider,
    write_page,
)


def _panels(fig: Any) -> list[Any]:
    return [ax for ax in fig.axes if getattr(ax, "name", "") == "3d"]


def _hex(colour: Any) -> str:
    from matplotlib.colors import to_hex

    return to_hex(colour)


def _coords(values: Any) -> list[float | None]:
    arr = np.round(np.asarray(values, dtype=np.float64), COORD_DECIMALS)
    return [None if not np.isfinite(v) else float(v) for v in arr]


def _panel_traces(ax: Any) -> list[dict[str, Any]]:
    traces = []
    for line in ax.get_lines():
        xs, ys, zs = line.get_data_3d()
        gid = line.get_gid() or ""
        label = line.get_label()
        shown = not label.startswith("_")
        marker = line.get_marker() not in (None, "", "None", " ")
        traces.append(
            {
                "type": "scatter3d",
                "x": _coords(xs), "y": _coords(ys), "z": _coords(zs),
                "mode": "lines+markers" if marker else "lines",
                "line": {"color": _hex(line.get_color()),
                         "width": max(2.0, 1.6 * line.get_linewidth())},
                "marker": {"size": 3, "color": _hex(line.get_color())},
                "opacity": float(line.get_alpha() or 1.0),
                "name": label if shown else gid,
                "showlegend": shown,
                "hovertemplate": f"{gid or label}<br>x %{{x:.4f}} m<br>"
                "y %{y:.4f} m<br>z %{z:.4f} m<extra></extra>",
            }
        )  # fmt: skip
    # labels merged away on screen (sandbox.plot) stay hidden here too
    texts = [t for t in ax.texts if hasattr(t, "get_position_3d") and t.get_visible()]
    if texts:
        points = np.array([t.get_position_3d() for t in texts], dtype=np.float64)
        traces.append(
            {
                "type": "scatter3d",
                "x": _coords(points[:, 0]), "y": _coords(points[:, 1]),
                "z": _coords(points[:, 2]),
                "mode": "text",
                "text": [t.get_text() for t in texts],
                "textfont": {"color": [_hex(t.get_color()) for t in texts]},
                "showlegend": False,
                "hoverinfo": "skip",
            }
        )  # fmt: skip
    return traces


def _blank() -> dict[str, Any]:
    return {"type": "scatter3d", "x": [], "y": [], "z": [], "showlegend": False}


def figure_page(
    fig: Any,
    path: str | os.PathLike[str],
    *,
    title: str | None = None,
    plotly_js: bool | str = True,
) -> Path | None:
    """Write the 3D panels of a matplotlib figure as one page with a slider.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        A figure from :mod:`sandbox.plot` (or any with 3D axes).
    path : str or Path
        HTML file to write.
    title : str, optional
        Default: the figure's suptitle, else the first panel's title.
    plotly_js : bool or str
        As for :func:`~sandbox.interactive.arm_page`.

    Returns
    -------
    path : Path or None
        None when the figure has no 3D panel (nothing is written).
    """
    require_plotly()
    panels = _panels(fig)
    if not panels:
        return None
    per_panel = [_panel_traces(ax) for ax in panels]
    width = max(len(t) for t in per_panel)
    per_panel = [t + [_blank() for _ in range(width - len(t))] for t in per_panel]
    labels = [ax.get_title() or f"panel {k + 1}" for k, ax in enumerate(panels)]
    labels = [f"{k + 1}: {lb}" for k, lb in enumerate(labels)]
    points = np.array(
        [
            [v for v in tr[key] if v is not None]
            for traces in per_panel
            for tr in traces
            for key in ("x", "y", "z")
        ],
        dtype=object,
    )
    flat = np.concatenate([np.asarray(p, dtype=float) for p in points if len(p)])
    half = 1.05 * float(np.max(np.abs(flat))) if flat.size else 1.0
    suptitle = getattr(fig, "_suptitle", None)
    title = title or (suptitle.get_text() if suptitle is not None else labels[0])
    layout = scene_layout(title.replace("\n", "<br>"), half)
    frames = []
    if len(panels) > 1:
        idx = list(range(width))
        frames = [
            {"name": lb, "data": tr, "traces": idx}
            for lb, tr in zip(labels, per_panel, strict=True)
        ]
        layout["sliders"] = [slider(labels)]
    return write_page(
        {"data": per_panel[0], "frames": frames, "layout": layout}, path, plotly_js
    )


def lesson_page(fig: Any, png: str | os.PathLike[str]) -> str | None:
    """The interactive view beside a lesson's 3D arm picture, if possible.

    Writes ``<png stem>.html`` next to ``png``, loading the one shared
    ``plotly.min.js`` of the folder above (the ``sandbox lesson`` output
    folder, where the index writer puts it with :func:`write_plotly_js`;
    nothing is written outside the lesson's own folder here), and returns
    the page's file name.  Returns None, writing nothing, when plotly is not
    installed or the figure shows no arm (no skeleton line).
    """
    if not plotly_available() or not any(
        (line.get_gid() or "").endswith(":skeleton")
        for ax in _panels(fig)
        for line in ax.get_lines()
    ):
        return None
    png = Path(png)
    page = figure_page(fig, png.with_suffix(".html"), plotly_js=f"../{PLOTLY_JS}")
    return None if page is None else page.name
