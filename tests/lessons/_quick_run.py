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
    ``summary`` (its summary.json), ``out`` and ``noise`` (stderr lines other
    than PyBullet's build-time banner).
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
        "noise": [
            ln for ln in proc.stderr.splitlines() if "pybullet build time" not in ln
        ],
    }
