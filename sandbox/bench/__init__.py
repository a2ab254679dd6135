"""The benchmark behind ``sandbox bench``: speed measured side by side, honestly.

Every case runs in this one process, so that ratios compare like with like
on a shared and noisy machine.  Each case is timed ``repeat`` times (each time
over enough calls to last a few milliseconds), the cases of a group taking
their repeats in turns (:func:`time_interleaved`), and reported as the
**median** with the spread (min..max of the repeats).
Groups (FK single, FK batch, IK, trajectories) name a reference case and print
the ratio of every case to it.

Owns the cases and the timing; prints nothing (the CLI and lesson 11 render
the :class:`BenchResult` rows).  Optional peers (roboticstoolbox-python,
Numba) are measured when installed and reported as absent otherwise.
"""

from __future__ import annotations

import importlib.metadata
import os
import platform
from collections.abc import Callable
from contextlib import ExitStack
from typing import Any

import numpy as np

from sandbox.bench._fk import fk_batch_cases, fk_single_cases, naive_fkine
from sandbox.bench._ik import ik_cases
from sandbox.bench._timing import MIN_REPEAT_SECONDS as MIN_REPEAT_SECONDS
from sandbox.bench._timing import (
    BenchCase,
    BenchResult,
    peak_bytes,
    time_call,
    time_interleaved,
)
from sandbox.bench._trajectory import trajectory_cases
from sandbox.dh import _numba

__all__ = [
    "BenchCase",
    "BenchResult",
    "time_call",
    "time_interleaved",
    "machine_info",
    "fk_single_cases",
    "fk_batch_cases",
    "ik_cases",
    "trajectory_cases",
    "run",
    "naive_fkine",
    "peak_bytes",
]


def _version(dist: str) -> str:
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine_info() -> dict[str, Any]:
    """The machine and library versions the figures were measured on."""
    blas = "unknown"
    try:
        config = np.show_config(mode="dicts")
        blas_info = config.get("Build Dependencies", {}).get("blas", {})
        blas = f"{blas_info.get('name', '?')} {blas_info.get('version', '')}".strip()
    except (TypeError, AttributeError):  # older numpy without mode="dicts"
        pass
    return {
        "cpu": _cpu_model(),
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "blas": blas,
        "scipy": _version("scipy"),
        "pybullet": _version("pybullet"),
        "toppra": _version("toppra"),
        "numba": _version("numba"),
        "roboticstoolbox-python": _version("roboticstoolbox-python"),
        "numba_kernel": "on" if _numba.available() else "off",
    }


# -- running -------------------------------------------------------------------------
def _evaluate_extra(case: BenchCase) -> dict[str, Any]:
    return {k: v() if callable(v) else v for k, v in case.extra.items()}


def _measure(
    cases: list[BenchCase], repeat: int, progress: Callable[[str], None] | None
) -> list[tuple[BenchCase, float, tuple[float, float], dict[str, Any]]]:
    """Time a group's cases in turns; per case (case, per unit, spread, extra)."""
    timings = time_interleaved([c.fn for c in cases], repeat=repeat)
    measured = []
    for case, (med, lo, hi) in zip(cases, timings, strict=True):
        if progress:
            progress(f"{case.group}: {case.name}")
        extra = _evaluate_extra(case)
        if case.unit == "configuration" and case.extra.get("N", 0) >= 10_000:
            extra["peak_MiB"] = round(peak_bytes(case.fn) / 2**20, 1)
        measured.append(
            (case, med / case.units, (lo / case.units, hi / case.units), extra)
        )
    return measured


def run(
    quick: bool = False,
    progress: Callable[[str], None] | None = None,
    groups: tuple[str, ...] = ("fk single", "fk batch", "ik", "trajectory"),
) -> tuple[dict[str, Any], list[BenchResult]]:
    """Run the benchmark; return (machine info, results in group order).

    ``quick`` uses fewer repeats, drops N = 1 000 000 and uses fewer IK targets
    (under 30 s here); the full run takes a few minutes.  The PyBullet
    sessions a group needs are open while that group runs and closed after
    it, also when it fails.
    """
    repeat = 3 if quick else 7
    builders: dict[str, Callable[[ExitStack], list[BenchCase]]] = {
        "fk single": lambda s: fk_single_cases(sessions=s),
        "fk batch": lambda s: fk_batch_cases(
            sizes=(100, 10_000) if quick else (100, 10_000, 1_000_000)
        ),
        "ik": lambda s: ik_cases(targets=50 if quick else 200, sessions=s),
        "trajectory": lambda s: trajectory_cases(quick=quick),
    }
    info = machine_info()
    results: list[BenchResult] = []
    for group in groups:
        with ExitStack() as sessions:
            cases = builders[group](sessions)
            if progress:
                progress(f"{group}: {len(cases)} cases, {repeat} rounds in turns")
            measured = _measure(cases, repeat, progress)
        ref = next((m for c, m, _, _ in measured if c.reference), measured[0][1])
        for case, per_unit, spread, extra in measured:
            results.append(
                BenchResult(
                    group, case.name, per_unit, spread, case.unit, per_unit / ref, extra
                )
            )
    kernels = numba_kernels()
    if kernels:
        info["numba_kernels"] = kernels
    return info, results


def numba_kernels() -> str:
    """The compiled kernels loaded so far: seconds to load each family, and
    whether it came from Numba's on-disk cache or was compiled now (the first
    run on a machine, or after the source changed).  The first family's time
    includes importing Numba itself.  "" without Numba."""
    from sandbox.ik import _closed_form_numba, _lm_numba, numerical

    families = (
        ("FK+Jacobian", list(_numba._kernels.values()), _numba.load_seconds),
        (
            "closed-form IK",
            [_closed_form_numba._kernel],
            _closed_form_numba.load_seconds,
        ),
        (
            "numeric IK",
            [_lm_numba._NB_KERNEL, _lm_numba._nb_eval],
            numerical.load_seconds,
        ),
    )
    parts = []
    for name, dispatchers, seconds in families:
        loaded = [d for d in dispatchers if d is not None]
        if not loaded or seconds is None:
            continue
        compiled = any(sum(d.stats.cache_misses.values()) for d in loaded)
        how = "compiled now" if compiled else "from cache"
        parts.append(f"{name} {seconds:.2f} s {how}")
    return "; ".join(parts)
