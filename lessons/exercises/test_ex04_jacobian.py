"""Grade exercise 4 (jacobian) with pytest.

    pytest lessons/exercises/test_ex04_jacobian.py
        grades ex04_jacobian.py next to this file (edit it in place), or
    SANDBOX_SOLUTION=path/to/mine.py pytest lessons/exercises/test_ex04_jacobian.py
        grades your own copy.

The failure message is the grader's report: the mistake, the first failing
case and the lesson to read.  Same verdict as 'sandbox grade jacobian FILE'.
"""

import pytest

from sandbox.errors import GradingError
from sandbox.grading import grade
from sandbox.grading.student import solution_path


def test_jacobian():
    path = solution_path(__file__, "ex04_jacobian.py")
    try:
        report = grade("jacobian", path)
    except GradingError as exc:
        pytest.fail(f"cannot grade: {exc}", pytrace=False)
    if not report.passed:
        pytest.fail(report.render(), pytrace=False)
