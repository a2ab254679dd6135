"""Run lessons in quick mode in a fresh interpreter (shared by the lesson tests).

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

#: Runs lessons one after the other in this fresh interpreter. argv: a JSON
#: list of [module, out folder], and the folder of ``_layout``.  Each
#: lesson's writes to file descriptor 2 (C-level ones included) are its own.
_RUNNER = """
import json, os, sys, importlib, tempfile, traceback
sys.path.insert(0, sys.argv[2])
import _layout
results = {}
for module_name, out in json.loads(sys.argv[1]):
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
        "code": code, "crash": crash,
        "pyplot": "matplotlib.pyplot" in sys.modules,
        "layout": [[name or "(unnamed)", found] for name, found in saves if found],
        "figures": len(saves), "noise": err.read().decode(errors="replace"),
    }
    err.close()
print(json.dumps(results))
"""


def _run(jobs: list[tuple[str, Path]], timeout: float) -> dict[str, dict[str, Any]]:
    """Run each ``(module, out)`` in order in ONE fresh interpreter.

    Returns ``{module: run}``; a run is a dict with ``proc`` (the
    CompletedProcess), ``code`` (what ``main`` returned), ``pyplot`` (whether
    pyplot had been imported by then), ``summary`` (its summary.json),
    ``out``, ``noise`` (stderr lines: the lesson's own and the interpreter's;
    PyBullet's build-time banner counts, the sandbox imports it silenced),
    ``layout`` (``[image, problems]`` per figure with overlapping or clipped
    text, see ``_layout``) and ``figures`` (how many were saved).
    """
    argv = [json.dumps([[module, str(out)] for module, out in jobs])]
    here = str(Path(__file__).parent)
    proc = subprocess.run(
        [sys.executable, "-W", "error", "-c", _RUNNER, *argv, here],
        capture_output=True, text=True, timeout=timeout, cwd=jobs[0][1].parent,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stdout + proc.stderr
    results = json.loads(proc.stdout.strip().splitlines()[-1])
    runs = {}
    for module, out in jobs:
        r = results[module]
        assert r["crash"] is None, f"{module} raised:\n{r['crash']}"
        runs[module] = {
            "proc": proc,
            "code": r["code"],
            "pyplot": r["pyplot"],
            "layout": r["layout"],
            "figures": r["figures"],
            "summary": json.loads((out / "summary.json").read_text()),
            "out": out,
            "noise": r["noise"].splitlines() + proc.stderr.splitlines(),
        }
    return runs


def run_quick(module: str, out: Path, timeout: float) -> dict[str, Any]:
    """Run ``module``'s ``main`` alone into ``out``; return its run (see ``_run``)."""
    return _run([(module, out)], timeout)[module]


def run_quick_all(modules: list[str], out_root: Path, timeout: float) -> dict[str, Any]:
    """Run every module's ``main`` in one fresh interpreter, as ``sandbox lesson
    all`` does, each into ``out_root/<its last name part>``: ``{module: run}``.

    One interpreter pays the imports once (the default run checks every
    lesson's claims this way).
    """
    out_root.mkdir(parents=True, exist_ok=True)
    jobs = [(m, out_root / m.rsplit(".", 1)[-1]) for m in modules]
    return _run(jobs, timeout)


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
