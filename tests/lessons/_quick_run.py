"""Run one lesson in quick mode in a fresh interpreter (shared by the lesson tests).

A fresh interpreter with ``-W error``: a lesson that warns, imports
``matplotlib.pyplot`` or crashes is seen as it would be by a student.  The
same interpreter records the text layout of every figure saved (``_layout``:
overlapping or clipped labels).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

_RUNNER = """
import json, sys, importlib
sys.path.insert(0, sys.argv[3])
import _layout
with _layout.recording() as saves:
    _layout.name_lesson_images(saves)
    module = importlib.import_module(sys.argv[1])
    code = module.main(["--out", sys.argv[2], "--quick", "--quiet", "--seed", "3"])
layout = [[name or "(unnamed)", found] for name, found in saves if found]
print(json.dumps({"code": code, "pyplot": "matplotlib.pyplot" in sys.modules,
                  "layout": layout, "figures": len(saves)}))
"""


def run_quick(module: str, out: Path, timeout: float) -> dict[str, Any]:
    """Run ``module``'s ``main`` into ``out``; return its result and records.

    Returns a dict with ``proc`` (the CompletedProcess), ``code`` (what
    ``main`` returned), ``pyplot`` (whether pyplot got imported),
    ``summary`` (its summary.json), ``out``, ``noise`` (stderr lines;
    PyBullet's build-time banner counts: the sandbox imports it silenced),
    ``layout`` (``[image, problems]`` per figure with overlapping or clipped
    text, see ``_layout``) and ``figures`` (how many were saved).
    """
    proc = subprocess.run(
        [
            sys.executable,
            "-W",
            "error",
            "-c",
            _RUNNER,
            module,
            str(out),
            str(Path(__file__).parent),
        ],  # fmt: skip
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
        "layout": result["layout"],
        "figures": result["figures"],
        "summary": json.loads((out / "summary.json").read_text()),
        "out": out,
        "noise": proc.stderr.splitlines(),
    }


_RUNNER_ALL = """
import json, os, sys, importlib, tempfile, traceback
sys.path.insert(0, sys.argv[3])
import _layout
results = {}
for module_name in sys.argv[1].split(","):
    out = os.path.join(sys.argv[2], module_name.rsplit(".", 1)[-1])
    err = tempfile.TemporaryFile()
    sys.stderr.flush()
    saved = os.dup(2)
    os.dup2(err.fileno(), 2)
    try:
        with _layout.recording() as saves:
            _layout.name_lesson_images(saves)
            try:
                module = importlib.import_module(module_name)
                code = module.main(["--out", out, "--quick", "--quiet", "--seed", "3"])
                crash = None
            except BaseException:
                code, crash = None, traceback.format_exc()
    finally:
        sys.stderr.flush()
        os.dup2(saved, 2)
        os.close(saved)
    err.seek(0)
    results[module_name] = {
        "code": code, "crash": crash, "out": out,
        "pyplot": "matplotlib.pyplot" in sys.modules,
        "layout": [[name or "(unnamed)", found] for name, found in saves if found],
        "figures": len(saves), "noise": err.read().decode(errors="replace"),
    }
print(json.dumps(results))
"""


def run_quick_all(modules: list[str], out_root: Path, timeout: float) -> dict[str, Any]:
    """Run every module's ``main`` in ONE fresh interpreter, as ``sandbox lesson
    all`` does; return ``{module: run}`` with the keys of :func:`run_quick`.

    One interpreter pays the imports once (the default run checks every
    lesson's claims this way); ``noise`` is what each lesson wrote to file
    descriptor 2 (C-level writes included), ``pyplot`` whether
    ``matplotlib.pyplot`` was imported by then.
    """
    out_root.mkdir(parents=True, exist_ok=True)
    proc = subprocess.run(
        [sys.executable, "-W", "error", "-c", _RUNNER_ALL, ",".join(modules),
         str(out_root), str(Path(__file__).parent)],
        capture_output=True, text=True, timeout=timeout, cwd=out_root,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stdout + proc.stderr
    results = json.loads(proc.stdout.strip().splitlines()[-1])
    runs = {}
    for module, r in results.items():
        assert r["crash"] is None, f"{module} raised:\n{r['crash']}"
        out = Path(r["out"])
        runs[module] = {
            "proc": proc,
            "code": r["code"],
            "pyplot": r["pyplot"],
            "layout": r["layout"],
            "figures": r["figures"],
            "summary": json.loads((out / "summary.json").read_text()),
            "out": out,
            "noise": r["noise"].splitlines(),
        }
    return runs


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


def assert_no_text_overlaps(run: dict[str, Any]) -> None:
    """No figure has two texts overlapping by more than ``_layout.OVERLAP_PX``
    in x and y, or a text beyond the canvas (see ``_layout``)."""
    assert run["figures"] >= 1, "no figure was saved"
    report = "\n".join(f"{name}: " + "; ".join(found) for name, found in run["layout"])
    assert not run["layout"], "text overlaps or is clipped:\n" + report
