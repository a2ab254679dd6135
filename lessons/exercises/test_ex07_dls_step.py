"""Grade exercise 7 (dls-step) with pytest.

    pytest lessons/exercises/test_ex07_dls_step.py
        grades ex07_dls_step.py next to this file (edit it in place), or
    SANDBOX_SOLUTION=path/to/mine.py pytest lessons/exercises/test_ex07_dls_step.py
        grades your own copy.

The failure message is the grader's report: the mistake, the first failing
case and the lesson to read.  Same verdict as 'sandbox grade dls-step FILE'.
"""

import pytest

from sandbox.errors import GradingError
from sandbox.grading import grade
from sandbox.grading.student import solution_path


def test_dls_step():
    path = solution_path(__file__, "ex07_dls_step.py")
    try:
        report = grade("dls-step", path)
    except GradingError as exc:
        pytest.fail(f"cannot grade: {exc}", pytrace=False)
    if not report.passed:
        pytest.fail(report.render(), pytrace=False)
