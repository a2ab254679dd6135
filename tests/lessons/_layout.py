"""Text layout check of saved figures: overlapping or clipped labels.

While installed, every ``Figure.savefig`` records the window extent of each
text matplotlib actually drew (titles, labels, tick labels, legend entries,
annotations; empty and invisible ones excluded) and reports

- an **overlap**: two texts whose boxes intersect by more than
  ``OVERLAP_PX`` pixels in x *and* in y;
- a text **outside**: a box reaching more than ``OVERLAP_PX`` pixels beyond
  the saved canvas (the label is clipped in the PNG).

Boxes are matplotlib's own (``Text.get_window_extent``), in pixels of the
saved image.  The lesson runner (``_quick_run``) installs it in the fresh
interpreter each lesson already runs in, so the check costs no extra run.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure
from matplotlib.text import Text

#: Intersection (or overhang) below which two boxes are said to touch, not
#: overlap [pixels of the saved PNG]: glyph boxes include a little padding.
OVERLAP_PX = 1.0

_drawn: list[tuple[str, tuple[float, float, float, float]]] = []


def problems_of(
    texts: list[tuple[str, tuple[float, float, float, float]]], size: tuple[int, int]
) -> list[str]:
    """The overlaps and out-of-canvas texts among ``(text, (x0, y0, x1, y1))``."""
    w, h = size
    found = []
    for i, (s, (x0, y0, x1, y1)) in enumerate(texts):
        if (
            x0 < -OVERLAP_PX
            or y0 < -OVERLAP_PX
            or x1 > w + OVERLAP_PX
            or y1 > h + OVERLAP_PX
        ):
            found.append(
                f"outside: {s!r} [{x0:.0f},{y0:.0f},{x1:.0f},{y1:.0f}] of {w}x{h}"
            )
        for s2, (a0, b0, a1, b1) in texts[i + 1 :]:
            ix, iy = min(x1, a1) - max(x0, a0), min(y1, b1) - max(y0, b0)
            if ix > OVERLAP_PX and iy > OVERLAP_PX:
                found.append(f"overlap: {s!r} x {s2!r} ({ix:.0f}x{iy:.0f} px)")
    return found


@contextmanager
def recording() -> Iterator[list[list[Any]]]:
    """Patch matplotlib; yield ``[[name or None, problems], ...]``, one per save."""
    saves: list[list[Any]] = []
    text_draw, fig_draw, savefig = Text.draw, Figure.draw, Figure.savefig

    def draw_text(self: Text, renderer: Any) -> None:
        text_draw(self, renderer)
        if self.get_visible() and self.get_text().strip():
            bb = self.get_window_extent(renderer)
            _drawn.append((self.get_text(), (bb.x0, bb.y0, bb.x1, bb.y1)))

    def draw_figure(self: Figure, renderer: Any) -> None:
        _drawn.clear()
        fig_draw(self, renderer)
        self._layout_record = (list(_drawn), (renderer.width, renderer.height))  # type: ignore[attr-defined]

    def save(self: Figure, fname: Any, *args: Any, **kwargs: Any) -> Any:
        out = savefig(self, fname, *args, **kwargs)
        texts, size = self._layout_record  # type: ignore[attr-defined]
        name = Path(fname).name if isinstance(fname, (str, Path)) else None
        saves.append([name, problems_of(texts, size)])
        return out

    Text.draw, Figure.draw, Figure.savefig = draw_text, draw_figure, save  # type: ignore[method-assign]
    try:
        yield saves
    finally:
        Text.draw, Figure.draw, Figure.savefig = text_draw, fig_draw, savefig  # type: ignore[method-assign]


def name_lesson_images(saves: list[list[Any]]) -> None:
    """Name each save after the lesson image it becomes (``Narrator.save``)."""
    from sandbox.lesson import Narrator

    original = Narrator.save

    def save(self: Any, fig: Any, name: str, **kwargs: Any) -> Any:
        before = len(saves)
        out = original(self, fig, name, **kwargs)
        unnamed = [s for s in saves if s[0] is None]
        if isinstance(fig, (str, Path)) and unnamed:  # drawn by a sandbox.plot call
            unnamed[-1][0] = name
        for s in saves[before:]:
            s[0] = name
        return out

    Narrator.save = save  # type: ignore[method-assign]
