"""Import toppra without importing ``matplotlib.pyplot``.

toppra 0.6.10 runs ``import matplotlib.pyplot as plt`` at import time
(``toppra/algorithm/algorithm.py`` and ``toppra/parametrizer.py``) but uses
``plt`` only inside its own plotting helpers, which the sandbox never calls.
Importing pyplot selects a GUI backend and creates global figure state, which
the sandbox keeps out of the library (STYLE.md section 7).  So toppra is
imported here with a stand-in ``matplotlib.pyplot`` that loads the real
module only if toppra ever touches an attribute of it; the stand-in is
removed from ``sys.modules`` again right after, so a later
``import matplotlib.pyplot`` by the user gets the real thing.
"""

from __future__ import annotations

import importlib
import sys
import threading
from types import ModuleType
from typing import Any

_lock = threading.Lock()


class _DeferredPyplot(ModuleType):
    """Stands for ``matplotlib.pyplot``; imports the real one on first use."""

    def __getattr__(self, name: str) -> Any:
        sys.modules.pop("matplotlib.pyplot", None)
        return getattr(importlib.import_module("matplotlib.pyplot"), name)


def import_toppra() -> ModuleType:
    """Return the ``toppra`` package with its algorithm and constraint modules."""
    with _lock:
        if "toppra" not in sys.modules and "matplotlib.pyplot" not in sys.modules:
            import matplotlib

            sys.modules["matplotlib.pyplot"] = _DeferredPyplot("matplotlib.pyplot")
            try:
                importlib.import_module("toppra")
                importlib.import_module("toppra.algorithm")
                importlib.import_module("toppra.constraint")
            finally:
                if isinstance(sys.modules.get("matplotlib.pyplot"), _DeferredPyplot):
                    del sys.modules["matplotlib.pyplot"]
                if isinstance(getattr(matplotlib, "pyplot", None), _DeferredPyplot):
                    delattr(matplotlib, "pyplot")
        return importlib.import_module("toppra")
