"""Grade exercise 1 (link-sdh) with pytest.

    pytest lessons/exercises/test_ex01_link_sdh.py
        grades ex01_link_sdh.py next to this file (edit it in place), or
    SANDBOX_SOLUTION=path/to/mine.py pytest lessons/exercises/test_ex01_link_sdh.py
        grades your own copy.

The failure message is the grader's report: the mistake, the first failing
case and the lesson to read.  Same verdict as 'sandbox grade link-sdh FILE'.
"""

import pytest

from sandbox.errors import GradingError
from sandbox.grading import grade
from sandbox.grading.student import solution_path


def test_link_sdh():
    path = solution_path(__file__, "ex01_link_sdh.py")
    try:
        report = grade("link-sdh", path)
    except GradingError as exc:
        pytest.fail(f"cannot grade: {exc}", pytrace=False)
    if not report.passed:
        pytest.fail(report.render(), pytrace=False)
