"""The :class:`NotebookNarrator`: a lesson's narrator inside a Jupyter notebook.

Private to :mod:`sandbox.lesson` (which re-exports it).  A lesson notebook
(written by ``sandbox notebooks``) runs the lesson's own step functions with
this narrator instead of the script's :class:`Narrator`.  It prints the same
narrative, writes the same files, and differs in two places:

* every figure a step saves is also shown inline, below the cell;
* :meth:`NotebookNarrator.raise_for_failed`, called at the end of each step's
  cell, raises :class:`~sandbox.errors.LessonCheckError` naming the claims of
  that step that did not hold, so the cell fails (and ``--execute``, or a
  test running the notebook, stops there).

IPython is imported only when a figure is shown, and only if it is already
running (``IPython`` in :data:`sys.modules`): outside a notebook this
narrator behaves like :class:`Narrator` plus :meth:`raise_for_failed`.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sandbox.errors import LessonCheckError
from sandbox.lesson._narrator import Narrator

#: Image formats a saved lesson file is shown as, by suffix.
_SHOWN = {".png": "png", ".gif": "gif", ".jpg": "jpeg", ".jpeg": "jpeg"}


def _display_image(path: Path) -> None:
    """Show an image file below the running cell, if a notebook is running."""
    fmt = _SHOWN.get(path.suffix.lower())
    if fmt is None or "IPython" not in sys.modules:
        return
    from IPython.display import Image, display

    display(Image(data=path.read_bytes(), format=fmt))


@dataclass
class NotebookNarrator(Narrator):
    """A :class:`Narrator` for notebooks: figures inline, failed claims raise.

    Takes the same parameters as :class:`Narrator`.  A notebook makes one
    with a relative ``out_dir`` (``"out/l01_units"``), so the files land next
    to the notebook.

    Examples
    --------
    >>> import io, tempfile
    >>> nr = NotebookNarrator(tempfile.mkdtemp(), stream=io.StringIO())
    >>> nr.check(1 + 1 == 2, "arithmetic works")
    True
    >>> nr.raise_for_failed()
    >>> nr.check(False, "pigs fly")
    False
    >>> nr.raise_for_failed()
    Traceback (most recent call last):
    ...
    sandbox.errors.LessonCheckError: 1 claim did not hold: pigs fly
    """

    _confirmed: int = field(default=0, init=False, repr=False)

    def save(self, fig: Any, name: str, *, caption: str = "") -> Path:
        """Write the figure as :meth:`Narrator.save` does, then show it inline."""
        target = super().save(fig, name, caption=caption)
        _display_image(target)
        return target

    def raise_for_failed(self) -> None:
        """Raise if a claim checked since the last call did not hold.

        Raises
        ------
        LessonCheckError
            Naming every such claim; the claims are still recorded, so
            :meth:`finish` counts them.
        """
        new = self.checks[self._confirmed :]
        self._confirmed = len(self.checks)
        failed = [c["claim"] for c in new if not c["passed"]]
        if failed:
            noun = "claim" if len(failed) == 1 else "claims"
            raise LessonCheckError(
                f"{len(failed)} {noun} did not hold: " + "; ".join(failed)
            )
