"""Run a student's function on the grading cases, inside a child process.

This file is executed by path (``python -S -B _worker.py ...``) by
``sandbox.grading.runner``: it needs only the standard library and numpy, so
the child starts fast and the student's code cannot reach the grader's state.
``sandbox.grading.inprocess`` imports its two converters (:func:`describe`,
:func:`as_lists`), so that a notebook's grade turns a returned value and an
exception into the same text as the child does.  Usage::

    python -S -B _worker.py STUDENT_FILE FUNCTION JOB.json RESULT.json

JOB.json holds ``{"cases": [[arg, ...], ...], "path": [dir, ...]}``: the
arguments of each call and the import path (the grader's, since ``-S`` skips
the ``site`` module, which costs more start-up time than numpy).

It writes one JSON object to RESULT.json:

* ``{"status": "ok", "outputs": [{"value": ..., "error": ...}, ...],
  "uses_sandbox": bool}``: one entry per case; ``value`` is the returned
  array as nested lists (or null), ``error`` a one-line message when the
  call raised or returned no numbers;
* ``{"status": "import-error" | "missing-function", "message": ...}``.

The student's file is only read: bytecode writing is off (``-B``).
"""

import importlib.util
import json
import os
import sys
import traceback

#: Address space the student's code may use [bytes]: far above any solution,
#: low enough that a runaway allocation fails in the child with MemoryError
#: instead of pressing the machine.
MEMORY_LIMIT = 2 * 1024**3

#: Longest error text kept [characters]; a longer one ends in "...".
MAX_MESSAGE = 200


def _one_line(exc: BaseException, path: str) -> str:
    """``ExcType: message (line N)``, the line taken in the student's file."""
    if isinstance(exc, SyntaxError) and exc.filename == path:
        return f"SyntaxError: {exc.msg} (line {exc.lineno})"
    return describe(exc, path)


def describe(exc: BaseException, path: str | None) -> str:
    """``ExcType: message (line N)``: the first line of the message, and N the
    last line of the traceback in the file ``path`` (none when None)."""
    line = None
    for frame in traceback.extract_tb(exc.__traceback__):
        if frame.filename == path:
            line = frame.lineno
    where = f" (line {line})" if line is not None else ""
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    if len(text) > MAX_MESSAGE:
        text = text[: MAX_MESSAGE - 3] + "..."
    return (
        f"{type(exc).__name__}: {text}{where}"
        if text
        else (f"{type(exc).__name__}{where}")
    )


def _write(path: str, obj: dict) -> None:
    """Write RESULT.json atomically: the grader sees all of it or none of it,
    even when the student's code ends the process (``os._exit`` in a thread)."""
    part = path + ".part"
    with open(part, "w", encoding="utf-8") as fh:
        json.dump(obj, fh)
    os.replace(part, path)


def as_lists(result, np):
    """The returned object as nested float lists, or raise TypeError."""
    if result is None:
        raise TypeError("returned None: is a 'return' statement missing?")
    try:
        arr = np.asarray(result, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(
            f"returned a {type(result).__name__} that is not an array of numbers"
        ) from None
    return arr.tolist() if arr.ndim else float(arr)


def _limit_memory() -> None:
    try:
        import resource
    except ImportError:  # not on POSIX: the time limit still applies
        return
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    if hard == resource.RLIM_INFINITY or hard > MEMORY_LIMIT:
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, hard))


def main(argv: list[str]) -> int:
    student, function, cases_path, result_path = argv
    _limit_memory()
    with open(cases_path, encoding="utf-8") as fh:
        job = json.load(fh)
    cases = job["cases"]
    # Started with -S (no site: faster), so the import path comes from the
    # grader; the student's folder, not the grader's, comes first.
    folder = os.path.dirname(student) or "."
    sys.path[:] = [folder, *job["path"]]
    try:
        spec = importlib.util.spec_from_file_location("student_solution", student)
        if spec is None or spec.loader is None:
            raise ImportError("not a Python source file (expected a .py file)")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    except BaseException as exc:  # a SystemExit at import is a verdict too
        _write(
            result_path, {"status": "import-error", "message": _one_line(exc, student)}
        )
        return 0
    fn = getattr(module, function, None)
    if not callable(fn):
        names = sorted(
            n
            for n, v in vars(module).items()
            if callable(v)
            and not n.startswith("_")
            and getattr(v, "__module__", None) == "student_solution"
        )
        _write(
            result_path,
            {
                "status": "missing-function",
                "message": (
                    f"no function {function!r} in the file"
                    + (f" (it defines {', '.join(names)})" if names else "")
                ),
            },
        )
        return 0
    import numpy as np

    outputs = []
    for args in cases:
        try:
            value = as_lists(fn(*args), np)
            outputs.append({"value": value, "error": None})
        except Exception as exc:
            outputs.append({"value": None, "error": _one_line(exc, student)})
    uses_sandbox = "sandbox" in sys.modules  # this worker never imports it
    _write(
        result_path,
        {"status": "ok", "outputs": outputs, "uses_sandbox": uses_sandbox},
    )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
