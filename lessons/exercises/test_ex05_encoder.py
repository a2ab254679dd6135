"""Grade exercise 5 (encoder) with pytest.

    pytest lessons/exercises/test_ex05_encoder.py
        grades ex05_encoder.py next to this file (edit it in place), or
    SANDBOX_SOLUTION=path/to/mine.py pytest lessons/exercises/test_ex05_encoder.py
        grades your own copy.

The failure message is the grader's report: the mistake, the first failing
case and the lesson to read.  Same verdict as 'sandbox grade encoder FILE'.
"""

import pytest

from sandbox.errors import GradingError
from sandbox.grading import grade
from sandbox.grading.student import solution_path


def test_encoder():
    path = solution_path(__file__, "ex05_encoder.py")
    try:
        report = grade("encoder", path)
    except GradingError as exc:
        pytest.fail(f"cannot grade: {exc}", pytrace=False)
    if not report.passed:
        pytest.fail(report.render(), pytrace=False)
