"""Run one lesson in quick mode in a fresh interpreter (shared by the lesson tests).

A fresh interpreter with ``-W error``: a lesson that warns, imports
``matplotlib.pyplot`` or crashes is seen as it would be by a student.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

_RUNNER = """
import json, sys, importlib
module = importlib.import_module(sys.argv[1])
code = module.main(["--out", sys.argv[2], "--quick", "--quiet", "--seed", "3"])
print(json.dumps({"code": code, "pyplot": "matplotlib.pyplot" in sys.modules}))
"""


def run_quick(module: str, out: Path, timeout: float) -> dict[str, Any]:
    """Run ``module``'s ``main`` into ``out``; return its result and records.

    Returns a dict with ``proc`` (the CompletedProcess), ``code`` (what
    ``main`` returned), ``pyplot`` (whether pyplot got imported),
    ``summary`` (its summary.json), ``out`` and ``noise`` (stderr lines;
    PyBullet's build-time banner counts: the sandbox imports it silenced).
    """
    proc = subprocess.run(
        [sys.executable, "-W", "error", "-c", _RUNNER, module, str(out)],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=out.parent,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    return {
        "proc": proc,
        "code": result["code"],
        "pyplot": result["pyplot"],
        "summary": json.loads((out / "summary.json").read_text()),
        "out": out,
        "noise": proc.stderr.splitlines(),
    }


def claims(run: dict[str, Any]) -> dict[str, bool]:
    """Each check of the run's summary: claim text -> passed."""
    return {c["claim"]: c["passed"] for c in run["summary"]["checks"]}


def assert_every_claim_holds(run: dict[str, Any], at_least: int) -> None:
    failed = [c for c, ok in claims(run).items() if not ok]
    assert run["code"] == 0 and not failed, (
        f"failed claims: {failed}\n{run['proc'].stdout}"
    )
    assert run["summary"]["checks_total"] >= at_least


def assert_no_pyplot_and_no_noise(run: dict[str, Any]) -> None:
    assert not run["pyplot"], "the lesson imported matplotlib.pyplot"
    # nothing may appear, PyBullet's "build time" banner included
    assert not run["noise"], run["proc"].stderr


def assert_real_pngs(run: dict[str, Any], expected: set[str] | None = None) -> None:
    """The summary lists exactly ``expected`` (or at least one image), each a
    PNG of over 5 kB."""
    files = {image["file"] for image in run["summary"]["images"]}
    if expected is None:
        assert files, "no image"
    else:
        assert files == expected
    for name in files:
        data = (run["out"] / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000, name
