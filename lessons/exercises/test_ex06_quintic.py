"""Grade exercise 6 (quintic) with pytest.

    pytest lessons/exercises/test_ex06_quintic.py
        grades ex06_quintic.py next to this file (edit it in place), or
    SANDBOX_SOLUTION=path/to/mine.py pytest lessons/exercises/test_ex06_quintic.py
        grades your own copy.

The failure message is the grader's report: the mistake, the first failing
case and the lesson to read.  Same verdict as 'sandbox grade quintic FILE'.
"""

import pytest

from sandbox.errors import GradingError
from sandbox.grading import grade
from sandbox.grading.student import solution_path


def test_quintic():
    path = solution_path(__file__, "ex06_quintic.py")
    try:
        report = grade("quintic", path)
    except GradingError as exc:
        pytest.fail(f"cannot grade: {exc}", pytrace=False)
    if not report.passed:
        pytest.fail(report.render(), pytrace=False)
