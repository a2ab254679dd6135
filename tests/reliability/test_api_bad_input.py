"""Every public function against the classic mistakes: a precise SandboxError,
or (for a verdict such as an unreachable target) a failure returned as data."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from sandbox.errors import SandboxError
from tests.reliability._api_cases import RAISES, RETURNS, Raises, Returns
from tests.reliability._bad_inputs import make_files
from tests.reliability._tally import tally


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    return make_files(tmp_path_factory.mktemp("api_bad_inputs"))


def _param(case: Raises | Returns):
    marks = [pytest.mark.xfail(strict=True, reason=case.xfail)] if case.xfail else []
    return pytest.param(case, id=case.id, marks=marks)


@pytest.mark.parametrize("case", [_param(c) for c in RAISES])
def test_api_raises_a_precise_error(case: Raises, files):
    tally("bad_input_api")
    try:
        case.call(files)
    except SandboxError as exc:
        assert isinstance(exc, case.error), f"{type(exc).__name__}: {exc}"
        message = str(exc)
        assert re.search(case.match, message), message
        assert "\n" not in message.strip(), f"more than one line: {message!r}"
        assert "nan" not in type(exc).__name__.lower()
    except Exception as exc:  # noqa: BLE001 - anything else is the bug we hunt
        pytest.fail(f"{case.id}: {type(exc).__name__} instead of a SandboxError: {exc}")
    else:
        pytest.fail(f"{case.id}: accepted without an error")
    tally("bad_input_api_ok")


@pytest.mark.parametrize("case", [_param(c) for c in RETURNS])
def test_api_returns_a_failure_as_data(case: Returns, files):
    tally("bad_input_api")
    result = case.call(files)
    assert case.ok(result), f"{case.id}: {result!r}"
    tally("bad_input_api_ok")


def test_sandbox_errors_refine_builtins():
    """Generic handlers still work: value errors are ValueErrors, and so on."""
    from sandbox import errors

    assert issubclass(errors.TableError, ValueError)
    assert issubclass(errors.ShapeError, ValueError)
    assert issubclass(errors.OutputError, OSError)
    assert np.isfinite(1.0)
