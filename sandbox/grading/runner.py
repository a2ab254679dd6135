"""Run a student file in a child process with a time limit.

Owns the process boundary: the student's file is imported by path
(``importlib.util.spec_from_file_location``) in a fresh Python started on
``_worker.py``, the cases go in and the outputs come back as JSON files in a
temporary folder, and the child is killed (with anything it started) when the
time limit passes.  The student's file is never written to; no bytecode is
cached next to it.  Does not own comparing outputs (``diagnose``).

A file that cannot be graded raises :class:`~sandbox.errors.GradingError`
with a one-line message: missing file, syntax or import error, missing
function, time limit exceeded, or a child that died without answering.  A
function that raises on a case is *not* such an error: that case failed, and
the grade says so.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sandbox.errors import GradingError

__all__ = ["DEFAULT_TIMEOUT_S", "Output", "Run", "run_student"]

#: Seconds a student file may run (import plus every case) before it is
#: stopped.  Ten seconds is far above any correct solution (well under 0.1 s
#: of work) and keeps an endless loop's verdict under 15 s.
DEFAULT_TIMEOUT_S = 10.0

_WORKER = Path(__file__).with_name("_worker.py")


@dataclass(frozen=True)
class Output:
    """What the student's function gave for one case.

    Parameters
    ----------
    value : float or nested list of float, or None
        The returned array; None when the call raised.
    error : str or None
        One-line message when the call raised or returned no numbers.
    """

    value: Any
    error: str | None


@dataclass(frozen=True)
class Run:
    """What a child process gave back.

    Parameters
    ----------
    outputs : list of Output
        One per case, in the order of the cases.
    uses_sandbox : bool
        The student's code imported the ``sandbox`` package (a teacher may
        want to know: ``sandbox.dh`` holds the reference solutions).
    """

    outputs: list[Output]
    uses_sandbox: bool


def _import_path() -> list[str]:
    """This interpreter's import path, for a child started without ``site``.

    Includes the folder holding the ``sandbox`` package, which an editable
    install puts on the path through a ``site`` hook the child does not run.
    """
    here = str(_WORKER.parent)
    path = [p for p in sys.path if p and p != here and Path(p).is_dir()]
    root = str(Path(__file__).resolve().parents[2])
    return path if root in path else [*path, root]


def _kill(proc: subprocess.Popen[bytes]) -> None:
    """Stop the child and anything it started (its own process group)."""
    killpg = getattr(os, "killpg", None)  # POSIX; elsewhere kill the child
    try:
        if killpg is None:
            proc.kill()
        else:
            killpg(proc.pid, getattr(signal, "SIGKILL", signal.SIGTERM))
    except (ProcessLookupError, PermissionError):
        proc.kill()
    proc.wait()


def run_student(
    path: str | os.PathLike[str],
    function: str,
    cases: Sequence[tuple[Any, ...]],
    *,
    timeout: float = DEFAULT_TIMEOUT_S,
) -> Run:
    """Call ``function`` from the student file at ``path`` on every case.

    Parameters
    ----------
    path : str or path-like
        The student's ``.py`` file.
    function : str
        Name of the function to call.
    cases : sequence of tuple
        Positional arguments of each call, JSON-serializable.
    timeout : float
        Seconds for the whole run (import and all cases).

    Returns
    -------
    run : Run
        The outputs, one per case, and what the code imported.

    Raises
    ------
    GradingError
        When the file cannot be graded (module docstring).
    """
    path = Path(path)
    if not path.is_file():
        raise GradingError(f"{path}: no such file")
    if path.suffix != ".py":
        raise GradingError(f"{path}: expected a Python file ending in .py")
    if not timeout > 0:
        raise GradingError(f"timeout must be positive seconds, got {timeout!r}")
    student = str(path.resolve())
    with tempfile.TemporaryDirectory(prefix="sandbox-grade-") as tmp:
        cases_file = Path(tmp, "cases.json")
        result_file = Path(tmp, "result.json")
        job = {"cases": [list(c) for c in cases], "path": _import_path()}
        cases_file.write_text(json.dumps(job), encoding="utf-8")
        env = dict(
            os.environ,
            PYTHONDONTWRITEBYTECODE="1",
            OMP_NUM_THREADS="1",
            OPENBLAS_NUM_THREADS="1",
            MPLBACKEND="Agg",
        )
        cmd = [
            sys.executable,
            "-S",
            "-B",
            str(_WORKER),
            student,
            function,
            str(cases_file),
            str(result_file),
        ]
        proc = subprocess.Popen(  # noqa: S603 - our interpreter, our worker
            cmd,
            cwd=tmp,
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
        try:
            code = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            _kill(proc)
            raise GradingError(
                f"{path.name}: stopped after {timeout:g} s (time limit); "
                "look for an endless loop"
            ) from None
        if not result_file.is_file():
            raise GradingError(
                f"{path.name}: the Python process running it exited with code "
                f"{code} before answering (did it call os._exit or crash?)"
            )
        result = json.loads(result_file.read_text(encoding="utf-8"))
    status = result["status"]
    if status == "import-error":
        raise GradingError(f"{path.name}: cannot be imported: {result['message']}")
    if status == "missing-function":
        raise GradingError(f"{path.name}: {result['message']}")
    outputs = [Output(o["value"], o["error"]) for o in result["outputs"]]
    if len(outputs) != len(cases):
        raise GradingError(
            f"{path.name}: expected {len(cases)} answers, got {len(outputs)}"
        )
    return Run(outputs, bool(result.get("uses_sandbox", False)))
