"""Keep the summary of every lesson run of this session (for the README's counts).

Every lesson test runs its lesson through :func:`tests.lessons._quick_run.run_quick`.
This wrapper, installed before the test modules import that function, records
each run's ``summary.json`` in :data:`tests.lessons._record.SUMMARIES`, so
that ``test_readme_figures.py`` can compare the README's number of checks and
images with the runs the suite already made, without running a lesson again.
"""

from __future__ import annotations

import functools
from typing import Any

from tests.lessons import _quick_run
from tests.lessons._record import SUMMARIES

_run_quick = _quick_run.run_quick


@functools.wraps(_run_quick)
def _recording_run_quick(module: str, *args: Any, **kwargs: Any) -> dict[str, Any]:
    run = _run_quick(module, *args, **kwargs)
    SUMMARIES[module] = run["summary"]
    return run


_quick_run.run_quick = _recording_run_quick  # type: ignore[assignment]
