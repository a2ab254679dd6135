"""Timing for ``sandbox bench``: cases, results, interleaved repeats, memory.

Private to :mod:`sandbox.bench` (which re-exports the public names).
"""

from __future__ import annotations

import os
import statistics
import time
import tracemalloc
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from typing import Any

#: Seconds one timed repeat should last at least (amortises timer overhead).
MIN_REPEAT_SECONDS = 0.005


@dataclass(frozen=True)
class BenchResult:
    """One measured case.

    Attributes
    ----------
    group, name : str
        Where it belongs and what it is.
    seconds : float
        Median time per unit of work (one call, one configuration, one target).
    spread : tuple of float
        (fastest, slowest) repeat, per unit of work [s].
    unit : str
        What one unit of work is ("call", "configuration", "target").
    ratio : float
        ``seconds`` divided by the group's reference case (1.0 for it).
    extra : dict
        Case-specific figures: success rate, peak memory, compile time, ...
    """

    group: str
    name: str
    seconds: float
    spread: tuple[float, float]
    unit: str
    ratio: float = 1.0
    extra: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class BenchCase:
    """A callable to time: ``fn()`` does ``units`` units of work."""

    group: str
    name: str
    fn: Callable[[], Any]
    units: int = 1
    unit: str = "call"
    reference: bool = False
    extra: dict[str, Any] = field(default_factory=dict)


def time_call(fn: Callable[[], Any], repeat: int = 7) -> tuple[float, float, float]:
    """Median, fastest and slowest time of one call of ``fn`` [s].

    Calls are grouped so that one repeat lasts at least
    :data:`MIN_REPEAT_SECONDS`; the first call (warm-up: caches, lazy imports,
    JIT) is not timed.
    """
    fn()
    start = time.perf_counter()
    fn()
    once = max(time.perf_counter() - start, 1e-9)
    number = max(1, int(MIN_REPEAT_SECONDS / once))
    samples = []
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        samples.append((time.perf_counter() - start) / number)
    return statistics.median(samples), min(samples), max(samples)


def time_interleaved(
    fns: list[Callable[[], Any]], repeat: int = 7
) -> list[tuple[float, float, float]]:
    """:func:`time_call` for several functions, their repeats taken in turns.

    Round r times repeat r of every function before repeat r + 1 of any, so a
    swing in the machine's load falls on all of them alike and the ratios
    between them stay fair (one block per function would give the whole
    swing to one of them).
    """
    numbers = []
    for fn in fns:
        fn()  # warm-up, not timed
        start = time.perf_counter()
        fn()
        once = max(time.perf_counter() - start, 1e-9)
        numbers.append(max(1, int(MIN_REPEAT_SECONDS / once)))
    samples: list[list[float]] = [[] for _ in fns]
    for _ in range(repeat):
        for fn, number, out in zip(fns, numbers, samples, strict=True):
            start = time.perf_counter()
            for _ in range(number):
                fn()
            out.append((time.perf_counter() - start) / number)
    return [(statistics.median(x), min(x), max(x)) for x in samples]


def peak_bytes(fn: Callable[[], Any]) -> int:
    """Peak memory [bytes] allocated (and seen by tracemalloc) while ``fn`` runs."""
    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


@contextmanager
def _numba_switched(on: bool) -> Iterator[None]:
    old = os.environ.get("SANDBOX_NUMBA")
    os.environ["SANDBOX_NUMBA"] = "1" if on else "0"
    try:
        yield
    finally:
        if old is None:
            del os.environ["SANDBOX_NUMBA"]
        else:
            os.environ["SANDBOX_NUMBA"] = old
