"""Hygiene: ruff clean, mypy clean on ``sandbox/``, warnings are errors, time bounds.

The linters are run as the CI runs them (installed by the ``test`` extra);
without them installed the tests skip, saying so.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[2]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))


def _tool(name: str) -> list[str]:
    exe = shutil.which(name)
    if exe is not None:
        return [exe]
    probe = subprocess.run(
        [sys.executable, "-m", name, "--version"],
        capture_output=True,
        check=False,
        timeout=180,
    )
    if probe.returncode != 0:
        pytest.fail(f"{name} is in the test extra: pip install -e '.[test]'")
    return [sys.executable, "-m", name]


def test_ruff_clean():
    proc = subprocess.run(
        [*_tool("ruff"), "check", "--output-format", "concise", "sandbox", "lessons",
         "tests"],
        capture_output=True, text=True, cwd=ROOT, timeout=120, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_mypy_clean_on_sandbox():
    proc = subprocess.run(
        [*_tool("mypy"), "sandbox"],
        capture_output=True, text=True, cwd=ROOT, timeout=300, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_suite_runs_with_warnings_as_errors_and_a_timeout():
    options = PYPROJECT["tool"]["pytest"]["ini_options"]
    assert "error" in options["filterwarnings"]
    assert 0 < options["timeout"] <= 300
    assert '-m "not slow"' in options["addopts"], "slow fuzzing must stay opt-in"
    assert "--cov" not in options["addopts"], "coverage is not part of the default run"


def test_coverage_tool_is_in_the_test_extra():
    extra = PYPROJECT["project"]["optional-dependencies"]["test"]
    assert any(req.startswith("pytest-cov") for req in extra)


def test_no_reliability_file_shadows_another_test_module():
    """Test modules are imported by basename (no __init__.py): keep them unique."""
    ours = {p.name for p in Path(__file__).parent.glob("test_*.py")}
    others = {
        p.name
        for p in (ROOT / "tests").rglob("test_*.py")
        if p.parent != Path(__file__).parent
    }
    assert not ours & others


FAILING_PROPERTY = """
from hypothesis import given, strategies as st


@given(st.integers())
def test_fails(i):
    assert i < 5
"""


def test_a_failing_property_is_reported_not_an_internal_error(tmp_path):
    """Under the project's warnings-as-errors, a failing hypothesis test must show
    its falsifying example (exit 1), not crash the whole run (INTERNALERROR,
    exit 3): hypothesis' patch writer imports libcst, which warns through
    mypy_extensions."""
    (tmp_path / "test_failing_property.py").write_text(FAILING_PROPERTY, "utf-8")
    proc = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
         "-c", str(ROOT / "pyproject.toml"), "--rootdir", str(tmp_path),
         str(tmp_path / "test_failing_property.py")],
        capture_output=True, text=True, cwd=tmp_path, timeout=120, check=False,
    )  # fmt: skip
    assert "INTERNALERROR" not in proc.stdout + proc.stderr, proc.stdout[-2000:]
    assert proc.returncode == 1, proc.stdout[-2000:]
    # The shrunk example is shown ("Falsifying example: ... i=5" in hypothesis
    # 6.15x, "Failing test case: test_fails(i=5,)" in 6.17x).
    assert "i=5" in proc.stdout, proc.stdout[-2000:]
