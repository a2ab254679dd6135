"""Frame labels that do not sit on top of each other.

Private helper of :mod:`sandbox.plot`.  Frames whose origins coincide share
one label when they are drawn (``"4,5,6 tool"``).  Frames that are merely
*close* (a few centimetres apart on a 1 m arm) depend on the view: their
labels overlap on the screen.  :func:`merge_close_labels` measures the
labels where the renderer puts them and merges every group whose boxes
touch into one list, written at the first frame of the group; the others
are hidden (their text and gid stay, for tests and the interactive views).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d import proj3d
from mpl_toolkits.mplot3d.axes3d import Axes3D

#: Gap kept between two frame labels [pixels]; closer boxes are merged.
LABEL_GAP_PX = 2.0


def _box(ax: Axes3D, text: Any, renderer: Any) -> np.ndarray:
    """Screen box (x0, y0, x1, y1) [pixels] of a centred 3D text label."""
    x, y, z = text.get_position_3d()
    px, py, _ = proj3d.proj_transform(x, y, z, ax.get_proj())
    cx, cy = ax.transData.transform((px, py))
    w, h, _ = renderer.get_text_width_height_descent(
        text.get_text(), text.get_fontproperties(), ismath=False
    )
    return np.array([cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2])


def _joined(first: str, second: str) -> str:
    """``"4"`` and ``"6 tool"`` -> ``"4,6 tool"`` (numbers, then the tags)."""
    nums, tags = [], []
    for word in (first, second):
        head, _, tag = word.partition(" ")
        nums.append(head)
        if tag:
            tags.append(tag)
    return " ".join([",".join(nums), *tags])


def merge_close_labels(fig: Figure) -> None:
    """Merge the frame labels (gids ``...:label``) whose screen boxes touch.

    Draws the figure once (to fix the 3D projections), then merges greedily
    in drawing order until no two visible labels of an axes are closer than
    :data:`LABEL_GAP_PX`.
    """
    axes = [ax for ax in fig.axes if isinstance(ax, Axes3D)]
    if not axes:
        return
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    for ax in axes:
        labels = [
            t
            for t in ax.texts
            if t.get_visible() and str(t.get_gid() or "").endswith(":label")
        ]
        changed = True
        while changed:
            changed = False
            boxes = [_box(ax, t, renderer) for t in labels]
            for i in range(len(labels)):
                for j in range(i + 1, len(labels)):
                    a, b = boxes[i], boxes[j]
                    gap = LABEL_GAP_PX
                    if (
                        a[0] - gap < b[2]
                        and b[0] - gap < a[2]
                        and (a[1] - gap < b[3] and b[1] - gap < a[3])
                    ):
                        labels[i].set_text(
                            _joined(labels[i].get_text(), labels[j].get_text())
                        )
                        labels[j].set_visible(False)
                        del labels[j]
                        changed = True
                        break
                if changed:
                    break
