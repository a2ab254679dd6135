"""The lesson summaries of this test session: module name -> its summary.json.

Filled by ``tests/lessons/conftest.py`` as the lesson tests run their lessons;
read by ``tests/lessons/test_readme_figures.py``.
"""

from __future__ import annotations

from typing import Any

SUMMARIES: dict[str, dict[str, Any]] = {}
