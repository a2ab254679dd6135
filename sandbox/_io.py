"""Atomic file output: a reader never sees a half-written file.

Everything the sandbox writes (tables, URDF, CSV, PNG, GIF, reports) goes
through here: the data is written to a temporary file in the same folder and
moved into place with :func:`os.replace`, which is atomic on POSIX and Windows.
An interrupted run leaves either the old file or the new one, never a stub.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from sandbox.errors import OutputError

__all__ = ["atomic_write_bytes", "atomic_write_text"]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _cannot_write(path: Path, exc: OSError) -> OutputError:
    """One sentence: which file, and why (the OS reason in words)."""
    if path.is_dir():
        reason = "it is a folder; give a file name"
    elif isinstance(exc, (FileExistsError, NotADirectoryError)):
        reason = f"{str(exc.filename or path.parent)!r} is a file, not a folder"
    else:
        reason = exc.strerror or str(exc)
    return OutputError(f"cannot write {str(path)!r}: {reason}")


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (parent folders created).

    Raises
    ------
    OutputError
        (also an ``OSError``) the file cannot be written: a parent is a file,
        the path is a folder, no permission, disk full.
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(
            dir=path.parent, prefix=f".{path.name}.", suffix=".tmp"
        )
    except OSError as exc:
        raise _cannot_write(path, exc) from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give normal rights
        os.replace(tmp, path)
    except BaseException as exc:
        # Also on KeyboardInterrupt: leave no temporary behind.
        if os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise _cannot_write(path, exc) from None
        raise
    return path


def atomic_write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))
