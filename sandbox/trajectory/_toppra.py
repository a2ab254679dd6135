"""Import toppra without importing ``matplotlib.pyplot`` (see ``sandbox._nopyplot``)."""

from __future__ import annotations

from types import ModuleType

from sandbox._nopyplot import import_without_pyplot


def import_toppra() -> ModuleType:
    """Return the ``toppra`` package with its algorithm and constraint modules."""
    return import_without_pyplot("toppra", "toppra.algorithm", "toppra.constraint")
