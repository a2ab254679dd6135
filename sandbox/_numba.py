"""Compiled FK kernel for large batches (optional: ``pip install dh-sandbox[fast]``).

The numpy path in :mod:`sandbox._chain` is the reference and the default.  When
Numba is installed, batches of at least :data:`MIN_BATCH` configurations go
through :func:`frames_batch`, a loop over configurations that applies the
same elementary operations in the same order as ``sandbox._chain`` (tests
keep the two equal to 1e-13).  Set the environment variable
``SANDBOX_NUMBA=0`` to switch it off.

Numba is imported on the first large batch, not with ``import sandbox``; the
compiled code is cached on disk (``cache=True``), so the compile time (about a
second, see ``sandbox bench``) is paid once per machine.
"""

from __future__ import annotations

import importlib.util
import os
import time
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from sandbox.dh import DHRobot

#: Below this many configurations the numpy path is as fast (no call overhead).
MIN_BATCH = 64

_kernel: Any = None
#: Seconds spent compiling or loading the kernel from cache (for the benchmark).
load_seconds: float | None = None


def available() -> bool:
    """True when Numba is installed and not switched off by SANDBOX_NUMBA=0."""
    if os.environ.get("SANDBOX_NUMBA", "1") == "0":
        return False
    return importlib.util.find_spec("numba") is not None


def _frames_py(
    q: npt.NDArray[np.float64],
    theta0: npt.NDArray[np.float64],
    d0: npt.NDArray[np.float64],
    prismatic: npt.NDArray[np.bool_],
    a: npt.NDArray[np.float64],
    ca: npt.NDArray[np.float64],
    sa: npt.NDArray[np.float64],
    twist: npt.NDArray[np.bool_],
    z_offset: npt.NDArray[np.bool_],
    base: npt.NDArray[np.float64],
    standard: bool,
    out: npt.NDArray[np.float64],
) -> None:
    """Frames of every row of q into out; see the module docstring.

    ``out`` is (N, n+1, 4, 4) for all frames 0..n, or (N, 1, 4, 4) for the
    last frame only.
    """
    N, n = q.shape
    for k in range(N):
        x0, x1, x2 = base[0, 0], base[1, 0], base[2, 0]
        y0, y1, y2 = base[0, 1], base[1, 1], base[2, 1]
        z0, z1, z2 = base[0, 2], base[1, 2], base[2, 2]
        p0, p1, p2 = base[0, 3], base[1, 3], base[2, 3]
        every = out.shape[1] > 1
        if every:
            out[k, 0] = base
        for i in range(n):
            if prismatic[i]:
                theta, d = theta0[i], q[k, i] + d0[i]
            else:
                theta, d = q[k, i] + theta0[i], d0[i]
            c, s = np.cos(theta), np.sin(theta)
            if not standard and twist[i]:
                y0, y1, y2, z0, z1, z2 = (
                    ca[i] * y0 + sa[i] * z0, ca[i] * y1 + sa[i] * z1,
                    ca[i] * y2 + sa[i] * z2, ca[i] * z0 - sa[i] * y0,
                    ca[i] * z1 - sa[i] * y1, ca[i] * z2 - sa[i] * y2,
                )  # fmt: skip
            if not standard and a[i] != 0.0:
                p0, p1, p2 = p0 + a[i] * x0, p1 + a[i] * x1, p2 + a[i] * x2
            x0, x1, x2, y0, y1, y2 = (
                c * x0 + s * y0, c * x1 + s * y1, c * x2 + s * y2,
                c * y0 - s * x0, c * y1 - s * x1, c * y2 - s * x2,
            )  # fmt: skip
            if z_offset[i]:
                p0, p1, p2 = p0 + d * z0, p1 + d * z1, p2 + d * z2
            if standard and a[i] != 0.0:
                p0, p1, p2 = p0 + a[i] * x0, p1 + a[i] * x1, p2 + a[i] * x2
            if standard and twist[i]:
                y0, y1, y2, z0, z1, z2 = (
                    ca[i] * y0 + sa[i] * z0, ca[i] * y1 + sa[i] * z1,
                    ca[i] * y2 + sa[i] * z2, ca[i] * z0 - sa[i] * y0,
                    ca[i] * z1 - sa[i] * y1, ca[i] * z2 - sa[i] * y2,
                )  # fmt: skip
            if not every and i < n - 1:
                continue
            f = out[k, i + 1 if every else 0]
            f[0, 0], f[0, 1], f[0, 2], f[0, 3] = x0, y0, z0, p0
            f[1, 0], f[1, 1], f[1, 2], f[1, 3] = x1, y1, z1, p1
            f[2, 0], f[2, 1], f[2, 2], f[2, 3] = x2, y2, z2, p2
            f[3, 3] = 1.0


def _load() -> Any:
    global _kernel, load_seconds
    if _kernel is None:
        start = time.perf_counter()
        import numba

        _kernel = numba.njit(cache=True, nogil=True)(_frames_py)
        # Compile (or load from cache) now, so the first timing is honest.
        _kernel(
            np.zeros((1, 1)), np.zeros(1), np.zeros(1), np.zeros(1, bool),
            np.zeros(1), np.ones(1), np.zeros(1), np.zeros(1, bool), np.zeros(1, bool),
            np.eye(4), True, np.zeros((1, 2, 4, 4)),
        )  # fmt: skip
        load_seconds = time.perf_counter() - start
    return _kernel


def frames_batch(
    robot: DHRobot, q: npt.NDArray[np.float64], all_frames: bool
) -> npt.NDArray[np.float64]:
    """Frames 0..n of q (..., n) as (..., n+1, 4, 4), or frame n, (..., 4, 4)."""
    kernel = _load()
    consts = robot._link_constants
    flat = np.ascontiguousarray(q.reshape(-1, robot.n))
    out = np.zeros((flat.shape[0], robot.n + 1 if all_frames else 1, 4, 4))
    kernel(
        flat,
        np.ascontiguousarray(robot._theta),
        np.ascontiguousarray(robot._d),
        np.ascontiguousarray(robot.is_prismatic),
        np.array([c[0] for c in consts]),
        np.array([c[1] for c in consts]),
        np.array([c[2] for c in consts]),
        np.array([c[3] for c in consts]),
        np.array([c[4] for c in consts]),
        np.ascontiguousarray(robot.base),
        robot.convention == "standard",
        out,
    )
    shape = (robot.n + 1, 4, 4) if all_frames else (4, 4)
    return out.reshape(q.shape[:-1] + shape)
