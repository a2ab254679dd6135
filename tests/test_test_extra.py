"""The packages of the ``test`` extra are importable.

The tests import required packages directly (no ``pytest.importorskip``), so a
missing one fails the run where it is used; this test names every missing
package at once, with the command that installs them.
"""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

PYPROJECT = Path(__file__).resolve().parents[1] / "pyproject.toml"
#: distribution name -> module name, where the two differ.
MODULE_OF = {
    "pytest-timeout": "pytest_timeout",
    "pytest-cov": "pytest_cov",
    "pytest-xdist": "xdist",
    "roboticstoolbox-python": "roboticstoolbox",
}


def _requirements(extra: str) -> list[str]:
    data = tomllib.loads(PYPROJECT.read_text(encoding="utf-8"))
    return data["project"]["optional-dependencies"][extra]


def _module(requirement: str) -> str:
    name = re.match(r"[A-Za-z0-9._-]+", requirement).group(0)  # type: ignore[union-attr]
    return MODULE_OF.get(name, name.replace("-", "_"))


def test_every_test_requirement_is_importable() -> None:
    requirements = _requirements("test")
    assert requirements, "the test extra is empty"
    missing = [r for r in requirements if importlib.util.find_spec(_module(r)) is None]
    assert not missing, f"missing test packages {missing}: run pip install -e '.[test]'"
