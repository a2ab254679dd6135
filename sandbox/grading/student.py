"""What the per-exercise pytest files in ``lessons/exercises/`` need.

A student runs ``pytest lessons/exercises/test_ex01_link_sdh.py``: the test
grades the file named by the environment variable ``SANDBOX_SOLUTION`` or,
when it is unset, the template next to the test (the file the student edits
in place).  This module finds that file; the test renders the report.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["SOLUTION_ENV", "solution_path"]

#: Environment variable naming the solution file to grade.
SOLUTION_ENV = "SANDBOX_SOLUTION"


def solution_path(test_file: str | os.PathLike[str], template: str) -> Path:
    """The file a per-exercise test grades.

    Parameters
    ----------
    test_file : str or path-like
        ``__file__`` of the calling test.
    template : str
        File name of the exercise template, e.g. ``"ex01_link_sdh.py"``.

    Returns
    -------
    path : Path
        ``$SANDBOX_SOLUTION`` if set (relative to the working directory),
        else ``template`` in the folder of ``test_file``.
    """
    chosen = os.environ.get(SOLUTION_ENV, "").strip()
    if chosen:
        return Path(chosen)
    return Path(test_file).resolve().parent / template
