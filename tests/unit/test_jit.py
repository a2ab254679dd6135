"""sandbox._jit: a kernel compiles even where Numba has no cache folder."""

from __future__ import annotations

# Numba is the optional ``fast`` extra of the package but part of the test
# extra: without it this file fails, as tests/test_test_extra.py says.
import numba
import pytest

from sandbox import _jit


def _defined_without_a_file(name: str):
    # A function whose source file does not exist: Numba finds no cache
    # locator for it, as for a read-only install run with an unwritable HOME.
    namespace: dict = {}
    code = f"def {name}(x):\n    return 2.0 * x + 1.0\n"
    exec(compile(code, "<no file>", "exec"), namespace)  # noqa: S102
    return namespace[name]


def test_no_cache_locator_compiles_in_memory(monkeypatch):
    monkeypatch.setattr(_jit, "uncached", [])
    fn = _defined_without_a_file("twice_plus_one")
    with pytest.raises(RuntimeError, match="no locator available"):
        numba.njit(cache=True)(fn)  # what Numba alone does
    kernel = _jit.njit_cached(fn, nogil=True)
    assert kernel(3.0) == 7.0
    assert _jit.uncached == ["twice_plus_one"]


def test_a_module_function_keeps_its_disk_cache(monkeypatch):
    monkeypatch.setattr(_jit, "uncached", [])
    kernel = _jit.njit_cached(_plus_one)
    assert kernel(1.0) == 2.0 and _jit.uncached == []
    assert kernel._cache.__class__.__name__ == "FunctionCache"


def _plus_one(x):
    return x + 1.0
