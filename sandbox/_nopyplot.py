"""Import third-party modules that ``import matplotlib.pyplot`` without needing it.

toppra 0.6.10 (``toppra/algorithm/algorithm.py``, ``toppra/parametrizer.py``)
and pytransform3d's ``plot_utils`` package (its ``__init__``) run ``import
matplotlib.pyplot as plt`` at import time but use ``plt`` only in helpers the
sandbox never calls (toppra's debug plots; pytransform3d's ``make_3d_axis``,
which we avoid by always passing our own axes).  Importing pyplot selects a
GUI backend and creates global figure state, which the sandbox keeps out of
the library.  So such modules are imported here with a
stand-in ``matplotlib.pyplot`` that loads the real module only if an attribute
of it is ever touched; the stand-in is removed from ``sys.modules`` right
after, so a later ``import matplotlib.pyplot`` by the user gets the real thing.
"""

from __future__ import annotations

import importlib
import sys
import threading
from types import ModuleType
from typing import Any

__all__ = ["import_without_pyplot"]

_lock = threading.Lock()


class _DeferredPyplot(ModuleType):
    """Stands for ``matplotlib.pyplot``; imports the real one on first use."""

    def __getattr__(self, name: str) -> Any:
        sys.modules.pop("matplotlib.pyplot", None)
        return getattr(importlib.import_module("matplotlib.pyplot"), name)


def import_without_pyplot(*names: str) -> ModuleType:
    """Import the modules ``names`` (in order); return the first one."""
    with _lock:
        if "matplotlib.pyplot" not in sys.modules and any(
            name not in sys.modules for name in names
        ):
            import matplotlib

            sys.modules["matplotlib.pyplot"] = _DeferredPyplot("matplotlib.pyplot")
            try:
                for name in names:
                    importlib.import_module(name)
            finally:
                if isinstance(sys.modules.get("matplotlib.pyplot"), _DeferredPyplot):
                    del sys.modules["matplotlib.pyplot"]
                if isinstance(getattr(matplotlib, "pyplot", None), _DeferredPyplot):
                    delattr(matplotlib, "pyplot")
        for name in names:
            importlib.import_module(name)
        return importlib.import_module(names[0])
