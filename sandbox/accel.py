"""The one switch for the optional compiled (Numba) paths, and what they loaded.

The numpy code is the reference everywhere; with Numba installed (``pip
install "dh-sandbox[fast]"``) large batches of FK, Jacobians, closed-form IK
and numeric IK run compiled twins of it.  This module owns what decides that:

* the environment variable :data:`ENV_VAR` (``SANDBOX_NUMBA``): ``0`` switches
  every compiled path off; unset, ``1`` or any other value leaves them on when
  Numba is installed.  It is read through :func:`enabled` on every decision
  (one parser, so a test or ``sandbox bench`` may change it at run time);
* one batch threshold, :data:`MIN_BATCH`, for every kernel;
* a registry of compiled kernels: :func:`load` builds one on first use and
  records how long that took and whether Numba's on-disk cache served it;
  :func:`kernels` and :func:`report` say what loaded.

A call's path depends only on its input and the switch, never on what ran
before: a kernel that is wanted and not loaded yet is loaded (Numba is
imported then, not with ``import sandbox``).  This module imports nothing
from the sandbox (a leaf).

Examples
--------
>>> from sandbox import accel
>>> accel.MIN_BATCH
64
>>> isinstance(accel.report(), str)
True
"""

from __future__ import annotations

import importlib.util
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "ENV_VAR",
    "MIN_BATCH",
    "KernelInfo",
    "enabled",
    "available",
    "wanted",
    "load",
    "kernels",
    "report",
]

#: The environment variable of the switch: ``0`` turns the compiled paths off.
ENV_VAR = "SANDBOX_NUMBA"

#: Batches of at least this many configurations (or targets) take a compiled
#: kernel: FK, Jacobian, closed-form and numeric IK.  For FK and the Jacobian
#: the compiled call is already about 5x faster at N = 9 (UR5 FK: 17 against
#: 94 us, timeit minimum on a busy machine; the numpy batch's cost below 100
#: is mostly fixed per-call overhead); 64 keeps small batches on the
#: reference path that the lessons read, with one threshold for all kernels.
MIN_BATCH = 64

_numba_installed: bool | None = None


def enabled() -> bool:
    """False when ``SANDBOX_NUMBA=0`` switches the compiled paths off."""
    return os.environ.get(ENV_VAR, "1").strip() != "0"


def available() -> bool:
    """True when Numba is installed and the switch is on."""
    global _numba_installed
    if not enabled():
        return False
    if _numba_installed is None:  # find_spec costs ~10 us: ask once
        _numba_installed = importlib.util.find_spec("numba") is not None
    return _numba_installed


def wanted(batch: int) -> bool:
    """True when a batch of ``batch`` configurations takes a compiled kernel."""
    return batch >= MIN_BATCH and available()


@dataclass
class KernelInfo:
    """One compiled kernel of the registry.

    Attributes
    ----------
    name : str
        Which kernel (``"dh.frames"``, ``"ik.closed_form"``, ...).
    family : str
        What it computes, as :func:`report` groups them ("FK+Jacobian",
        "closed-form IK", "numeric IK").
    seconds : float
        Time to build it: importing Numba (for the first kernel), compiling
        or loading it from Numba's cache, and its warm-up call.
    dispatchers : list
        The Numba dispatchers behind it (their statistics tell whether the
        on-disk cache was used).
    """

    name: str
    family: str
    seconds: float
    value: Any = field(repr=False)
    dispatchers: Sequence[Any] = field(default_factory=list, repr=False)

    @property
    def compiled_now(self) -> bool:
        """True if some dispatcher compiled rather than loading from cache."""
        return any(sum(d.stats.cache_misses.values()) for d in self.dispatchers)


_REGISTRY: dict[str, KernelInfo] = {}
#: The order :func:`report` lists families in (others follow as they loaded).
FAMILY_ORDER = ("FK+Jacobian", "closed-form IK", "numeric IK")


def load(name: str, family: str, build: Callable[[], tuple[Any, Sequence[Any]]]) -> Any:
    """The kernel ``name``, built by ``build()`` on first use and registered.

    ``build`` returns ``(kernel, dispatchers)`` and should compile (or load
    from cache) now, with a warm-up call, so that the first timing of the
    kernel is honest.  Callers decide with :func:`available` first.
    """
    info = _REGISTRY.get(name)
    if info is None:
        start = time.perf_counter()
        value, dispatchers = build()
        info = KernelInfo(
            name, family, time.perf_counter() - start, value, list(dispatchers)
        )
        _REGISTRY[name] = info
    return info.value


def kernels() -> list[KernelInfo]:
    """The kernels loaded so far in this process, in the order they loaded."""
    return list(_REGISTRY.values())


def report() -> str:
    """What loaded, per family: seconds and "from cache" or "compiled now".

    For example ``"FK+Jacobian 0.61 s from cache; numeric IK 0.40 s from
    cache"``; the first family's time includes importing Numba itself.
    ``""`` when nothing compiled has run (no Numba, ``SANDBOX_NUMBA=0``, or
    only small batches).
    """
    families: dict[str, list[KernelInfo]] = {f: [] for f in FAMILY_ORDER}
    for info in _REGISTRY.values():
        families.setdefault(info.family, []).append(info)
    parts = []
    for family, infos in families.items():
        if not infos:
            continue
        seconds = sum(i.seconds for i in infos)
        how = "compiled now" if any(i.compiled_now for i in infos) else "from cache"
        parts.append(f"{family} {seconds:.2f} s {how}")
    return "; ".join(parts)
