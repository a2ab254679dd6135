"""Compile a Numba kernel with its on-disk cache when there is one.

Numba caches compiled code next to the source (``__pycache__``) or, when that
folder is read-only, under the user's cache folder (``~/.cache/numba``, or
``NUMBA_CACHE_DIR``).  When neither is writable (a read-only install run with
an unwritable ``HOME``, as in some CI containers), ``numba.njit(cache=True)``
raises ``RuntimeError: cannot cache function ...: no locator available``.
That is no reason to refuse the compiled path: the kernel is then compiled in
memory, once per process, and :data:`uncached` says which ones were.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from typing import Any

__all__ = ["njit_cached", "uncached"]

_log = logging.getLogger(__name__)

#: Names of the kernels compiled without a disk cache in this process.
uncached: list[str] = []


def njit_cached(fn: Callable[..., Any], **options: Any) -> Any:
    """``numba.njit(cache=True, **options)(fn)``, uncached when it must be."""
    import numba

    try:
        return numba.njit(cache=True, **options)(fn)
    except RuntimeError as exc:
        if "no locator available" not in str(exc):
            raise
        _log.info("%s; compiling %s in memory (set NUMBA_CACHE_DIR)", exc, fn.__name__)
        uncached.append(fn.__name__)
        return numba.njit(**options)(fn)
