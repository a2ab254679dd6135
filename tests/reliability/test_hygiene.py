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
        timeout=60,
    )
    if probe.returncode != 0:
        pytest.skip(f"{name} is not installed (pip install -e '.[test]')")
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
