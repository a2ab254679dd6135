"""Compiled FK and Jacobian kernels for large batches (optional: the ``fast`` extra).

The numpy path (:mod:`sandbox._chain` for frames, :func:`sandbox.dh.jacobian`
for the Jacobian) is the reference and the default.  When Numba is installed,
batches of at least :data:`MIN_BATCH` configurations go through the compiled
loops here:

* :func:`frames_batch` -- frames 0..n or frame n, the chain of
  ``sandbox._chain`` (pose kept as columns x, y, z, p; elementary transforms
  applied in place, the same operations in the same order);
* :func:`jacobian_batch` -- the geometric Jacobian, ``[z x (p - o); z]`` per
  revolute joint and ``[z; 0]`` per prismatic one (Spong, *Robot Modeling and
  Control*, eq. 4.61), from the same chain.

Both equal the numpy path to 1e-13 (tests/unit/test_numba_kernel.py; in
practice within about 1e-15: the two paths compute sines and cosines
differently, so they agree to an ulp or so, not to the last bit).  Set the
environment variable ``SANDBOX_NUMBA=0`` to switch them off.

**Where the time goes** (UR5, measured with ``sandbox bench``).  The chain's
arithmetic is about 40 ns per configuration; the sines and cosines were most
of the rest.  libm's ``sincos`` costs ~8 ns per angle for |x| < 0.7 but ~20 ns
on the UR5's +-2 pi (it branches on the argument's range), ~120 ns for six
joints, and a loop calling it cannot be vectorised.  :func:`_sincos_py` is the
same method written without branches -- Cody-Waite reduction by pi/2 and the
fdlibm minimax polynomials (``k_sin.c``, ``k_cos.c``) -- which LLVM compiles to
SIMD code at ~2 ns per angle.  It agrees with the C library's sin and cos to
1.1e-16 for ``|x| <= TRIG_LIMIT``; larger angles go to libm (tests check both).
No ``fastmath``: the operations run in the order written, which is what makes
the error analysis (and the agreement with the numpy path) hold.  The
compiled Jacobian never builds the (N, n+1, 4, 4) frames that the numpy
Jacobian starts from: it keeps each joint's axis and origin while walking the
chain.  Everything runs on one thread (no ``prange``).

Numba is imported on the first large batch, not with ``import sandbox``; the
compiled code is cached on disk (``cache=True``), so the compile time (a few
seconds the first time, then a fraction of a second to load; ``sandbox bench``
reports it) is paid once per machine.
"""

from __future__ import annotations

import importlib.util
import os
import time
import weakref
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from sandbox.dh import DHRobot

#: Batches of at least this many configurations use the compiled kernels (FK,
#: Jacobian, and closed-form IK in sandbox.ik._closed_form_numba).  For FK and
#: the Jacobian the compiled call is already faster at N = 9 (UR5: ~8 us
#: against ~55 us for the numpy batch, whose cost below 100 is mostly fixed
#: per-call overhead); 64 keeps small batches on the reference path that the
#: lessons read, and one threshold for all kernels.
MIN_BATCH = 64
#: Configurations whose angles go through the trig loop at once: (BLOCK, n)
#: angles, cosines and sines (3 x 12 KiB for 6 joints) stay in L1.
BLOCK = 256

#: Seconds spent compiling or loading kernels from cache (for the benchmark).
load_seconds: float | None = None
_kernels: dict[str, Any] = {}

# -- sin and cos without branches (fdlibm, Sun Microsystems 1993) -------------------
#: Above this |angle| (rad) the two-part pi/2 below is not exact enough; libm.
TRIG_LIMIT = 1e5
_TWO_OVER_PI = 6.36619772367581382433e-01
_PIO2_HI = 1.57079632673412561417e00  # first 33 bits of pi/2: n * _PIO2_HI is exact
_PIO2_LO = 6.07710050650619224932e-11  # pi/2 - _PIO2_HI
# fdlibm k_sin.c and k_cos.c: minimax on |r| <= pi/4, error below 2^-58.
_S1 = -1.66666666666666324348e-01
_S2 = 8.33333333332248946124e-03
_S3 = -1.98412698298579493134e-04
_S4 = 2.75573137070700676789e-06
_S5 = -2.50507602534068634195e-08
_S6 = 1.58969099521155010221e-10
_C1 = 4.16666666666666019037e-02
_C2 = -1.38888888888741095749e-03
_C3 = 2.48015872894767294178e-05
_C4 = -2.75573143513906633035e-07
_C5 = 2.08757232129817482790e-09
_C6 = -1.13596475577881948265e-11


def _sincos_py(
    x: npt.NDArray[np.float64], c: npt.NDArray[np.float64], s: npt.NDArray[np.float64]
) -> None:
    """``c[i], s[i] = cos(x[i]), sin(x[i])``; see the module docstring.

    x = n pi/2 + r with |r| <= pi/4; sin and cos of r by polynomials, then
    the quarter turn n picks which one is sin(x) and the signs.  Every step
    is a select, not a branch, so the loop vectorises.
    """
    for i in range(x.shape[0]):
        n = np.rint(x[i] * _TWO_OVER_PI)
        r = (x[i] - n * _PIO2_HI) - n * _PIO2_LO  # first difference is exact
        z = r * r
        poly_s = _S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6))))
        sin_r = r + (z * r) * poly_s
        poly_c = _C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6))))
        half = 0.5 * z
        w = 1.0 - half  # (1 - w) - half recovers the rounding error of w
        cos_r = w + (((1.0 - w) - half) + (z * z) * poly_c)
        quarter = np.int64(n) & 3
        odd = (quarter & 1) == 1
        sin_x = cos_r if odd else sin_r
        cos_x = sin_r if odd else cos_r
        s[i] = -sin_x if quarter & 2 else sin_x
        c[i] = -cos_x if (quarter + 1) & 2 else cos_x
    for i in range(x.shape[0]):  # rare: a separate loop keeps the first one SIMD
        if not abs(x[i]) <= TRIG_LIMIT:
            c[i], s[i] = np.cos(x[i]), np.sin(x[i])


def _block_trig_py(q, start, m, theta0, prismatic, th, c, s):
    """cos and sin of the joint angles of rows start..start+m of q, flat (m*n)."""
    n = q.shape[1]
    for k in range(m):
        for i in range(n):
            th[k * n + i] = theta0[i] if prismatic[i] else q[start + k, i] + theta0[i]
    _sincos(th[: m * n], c, s)


# -- the chain, one link at a time (same steps as sandbox._chain) --------------------
def _link_py(T, c, s, d, a, ca, sa, twist, z_offset, standard):
    """Pose T (x0 x1 x2 y0 y1 y2 z0 z1 z2 p0 p1 p2) times the link transform.

    SDH: Rz(theta) Tz(d) Tx(a) Rx(alpha); MDH: Rx(alpha) Tx(a) Rz(theta)
    Tz(d).  Steps with an exactly zero a, d or alpha are skipped, as in
    ``sandbox._chain``, so both paths do the same arithmetic.
    """
    x0, x1, x2, y0, y1, y2, z0, z1, z2, p0, p1, p2 = T
    if not standard and twist:  # MDH: Rx(alpha) Tx(a) first
        y0, y1, y2, z0, z1, z2 = (
            ca * y0 + sa * z0, ca * y1 + sa * z1, ca * y2 + sa * z2,
            ca * z0 - sa * y0, ca * z1 - sa * y1, ca * z2 - sa * y2,
        )  # fmt: skip
    if not standard and a != 0.0:
        p0, p1, p2 = p0 + a * x0, p1 + a * x1, p2 + a * x2
    x0, x1, x2, y0, y1, y2 = (  # Rz(theta)
        c * x0 + s * y0, c * x1 + s * y1, c * x2 + s * y2,
        c * y0 - s * x0, c * y1 - s * x1, c * y2 - s * x2,
    )  # fmt: skip
    if z_offset:  # Tz(d)
        p0, p1, p2 = p0 + d * z0, p1 + d * z1, p2 + d * z2
    if standard and a != 0.0:  # SDH: Tx(a) Rx(alpha) last
        p0, p1, p2 = p0 + a * x0, p1 + a * x1, p2 + a * x2
    if standard and twist:
        y0, y1, y2, z0, z1, z2 = (
            ca * y0 + sa * z0, ca * y1 + sa * z1, ca * y2 + sa * z2,
            ca * z0 - sa * y0, ca * z1 - sa * y1, ca * z2 - sa * y2,
        )  # fmt: skip
    return (x0, x1, x2, y0, y1, y2, z0, z1, z2, p0, p1, p2)


def _base_pose_py(base):
    """The 4x4 base as the 12-tuple pose of :func:`_link_py`."""
    return (
        base[0, 0], base[1, 0], base[2, 0], base[0, 1], base[1, 1], base[2, 1],
        base[0, 2], base[1, 2], base[2, 2], base[0, 3], base[1, 3], base[2, 3],
    )  # fmt: skip


def _store_py(f, T):
    """Write pose T into the 4x4 f, every element: out comes from np.empty."""
    f[0, 0], f[1, 0], f[2, 0], f[3, 0] = T[0], T[1], T[2], 0.0
    f[0, 1], f[1, 1], f[2, 1], f[3, 1] = T[3], T[4], T[5], 0.0
    f[0, 2], f[1, 2], f[2, 2], f[3, 2] = T[6], T[7], T[8], 0.0
    f[0, 3], f[1, 3], f[2, 3], f[3, 3] = T[9], T[10], T[11], 1.0


# -- the kernels ---------------------------------------------------------------------
def _frames_py(q, links, base, standard, out):
    """Frames of every row of q into out; see the module docstring.

    ``links`` is the table of :func:`_link_table`; ``out`` is (N, n+1, 4, 4)
    for all frames 0..n, or (N, 1, 4, 4) for the last frame only.
    """
    N, n = q.shape
    theta0, d0, prismatic = links[_THETA], links[_D], links[_PRISMATIC]
    a, ca, sa = links[_A], links[_CA], links[_SA]
    twist, z_offset = links[_TWIST], links[_Z_OFFSET]
    every = out.shape[1] > 1
    th, c, s = np.empty(BLOCK * n), np.empty(BLOCK * n), np.empty(BLOCK * n)
    B = _base_pose(base)
    for start in range(0, N, BLOCK):
        m = min(BLOCK, N - start)
        _block_trig(q, start, m, theta0, prismatic, th, c, s)
        for k in range(m):
            row, T = start + k, B
            if every:
                _store(out[row, 0], T)
            for i in range(n):
                d = q[row, i] + d0[i] if prismatic[i] else d0[i]
                T = _link(T, c[k * n + i], s[k * n + i], d, a[i], ca[i], sa[i],
                          twist[i], z_offset[i], standard)  # fmt: skip
                if every:
                    _store(out[row, i + 1], T)
            if not every:
                _store(out[row, 0], T)


def _jacobian_py(q, links, base, tool, standard, out):
    """Geometric Jacobian (N, 6, n) of every row of q into out (Spong eq. 4.61).

    Joint i turns about (or slides along) z of frame i-1 in SDH, of frame i
    in MDH: the axis z and origin o are taken before or after link i.
    """
    N, n = q.shape
    theta0, d0, prismatic = links[_THETA], links[_D], links[_PRISMATIC]
    a, ca, sa = links[_A], links[_CA], links[_SA]
    twist, z_offset = links[_TWIST], links[_Z_OFFSET]
    th, c, s = np.empty(BLOCK * n), np.empty(BLOCK * n), np.empty(BLOCK * n)
    zo = np.empty((n, 6))  # axis z and origin o of every joint
    B = _base_pose(base)
    for start in range(0, N, BLOCK):
        m = min(BLOCK, N - start)
        _block_trig(q, start, m, theta0, prismatic, th, c, s)
        for k in range(m):
            row, T = start + k, B
            for i in range(n):
                if standard:
                    zo[i, 0], zo[i, 1], zo[i, 2] = T[6], T[7], T[8]
                    zo[i, 3], zo[i, 4], zo[i, 5] = T[9], T[10], T[11]
                d = q[row, i] + d0[i] if prismatic[i] else d0[i]
                T = _link(T, c[k * n + i], s[k * n + i], d, a[i], ca[i], sa[i],
                          twist[i], z_offset[i], standard)  # fmt: skip
                if not standard:
                    zo[i, 0], zo[i, 1], zo[i, 2] = T[6], T[7], T[8]
                    zo[i, 3], zo[i, 4], zo[i, 5] = T[9], T[10], T[11]
            # tool point p = [x y z] t_tool + p_n (the order of _chain.tool_batch)
            px = T[0] * tool[0, 3] + T[3] * tool[1, 3] + T[6] * tool[2, 3] + T[9]
            py = T[1] * tool[0, 3] + T[4] * tool[1, 3] + T[7] * tool[2, 3] + T[10]
            pz = T[2] * tool[0, 3] + T[5] * tool[1, 3] + T[8] * tool[2, 3] + T[11]
            J = out[row]
            for i in range(n):
                zx, zy, zz = zo[i, 0], zo[i, 1], zo[i, 2]
                if prismatic[i]:  # [z; 0]
                    J[0, i], J[1, i], J[2, i] = zx, zy, zz
                    J[3, i], J[4, i], J[5, i] = 0.0, 0.0, 0.0
                else:  # [z x (p - o); z]
                    rx, ry, rz = px - zo[i, 3], py - zo[i, 4], pz - zo[i, 5]
                    J[0, i] = zy * rz - zz * ry
                    J[1, i] = zz * rx - zx * rz
                    J[2, i] = zx * ry - zy * rx
                    J[3, i], J[4, i], J[5, i] = zx, zy, zz


# Compiled versions of the helpers (``_link`` is ``_link_py`` compiled, ...),
# set by _load(): the kernels call these names, so they must exist first.
_HELPERS = ("_sincos", "_block_trig", "_link", "_base_pose", "_store")
_sincos: Any = None
_block_trig: Any = None
_link: Any = None
_base_pose: Any = None
_store: Any = None


def available() -> bool:
    """True when Numba is installed and not switched off by SANDBOX_NUMBA=0."""
    if os.environ.get("SANDBOX_NUMBA", "1") == "0":
        return False
    return importlib.util.find_spec("numba") is not None


def wanted(q: npt.NDArray[np.float64]) -> bool:
    """True when a batch q (..., n) should take the compiled path."""
    return q.ndim > 1 and q.size >= MIN_BATCH * q.shape[-1] and available()


def _load(name: str) -> Any:
    """The compiled kernel ``name`` ("frames" or "jacobian"), compiling once."""
    global load_seconds
    if name not in _kernels:
        start = time.perf_counter()
        import numba

        jit = numba.njit(cache=True, nogil=True)
        # Helpers are inlined into the kernels' loops (Numba IR level): called
        # as functions, passing the pose tuple cost ~40 ns per configuration.
        inline = numba.njit(inline="always")
        for helper in _HELPERS:
            if globals()[helper] is None:
                globals()[helper] = inline(globals()[helper + "_py"])
        kernel = jit(_frames_py if name == "frames" else _jacobian_py)
        # Compile (or load from cache) now, so the first timing is honest.
        q, links, pose = np.zeros((1, 1)), np.zeros((8, 1)), np.eye(4)
        if name == "frames":
            kernel(q, links, pose, True, np.empty((1, 2, 4, 4)))
        else:
            kernel(q, links, pose, pose, True, np.empty((1, 6, 1)))
        _kernels[name] = kernel
        load_seconds = (load_seconds or 0.0) + time.perf_counter() - start
    return _kernels[name]


# Rows of the link table handed to the kernels (flags as 0.0 / 1.0).
_THETA, _D, _PRISMATIC, _A, _CA, _SA, _TWIST, _Z_OFFSET = range(8)
_tables: dict[int, tuple[Any, tuple]] = {}


def _link_table(robot: DHRobot) -> tuple:
    """(links (8, n), base, tool) of robot as writable float64 arrays, cached.

    Building them costs ~4 us, as much as the kernel on 70 configurations, and
    a DHRobot never changes, so they are kept until the robot is collected.
    Writable copies: Numba compiles one version per array type, and the
    robot's read-only arrays are a different type.
    """
    key = id(robot)
    hit = _tables.get(key)
    if hit is not None and hit[0]() is robot:
        return hit[1]
    columns = zip(*robot._link_constants, strict=True)  # a, ca, sa, twist, z_offset
    links = np.array(
        [robot._theta, robot._d, robot.is_prismatic, *columns], dtype=np.float64
    )
    base, tool = np.array(robot.base, dtype=float), np.array(robot.tool, dtype=float)
    arrays = (links, base, tool)
    _tables[key] = (weakref.ref(robot, lambda _: _tables.pop(key, None)), arrays)
    return arrays


def frames_batch(
    robot: DHRobot, q: npt.NDArray[np.float64], all_frames: bool
) -> npt.NDArray[np.float64]:
    """Frames 0..n of q (..., n) as (..., n+1, 4, 4), or frame n, (..., 4, 4)."""
    kernel = _load("frames")
    links, base, _ = _link_table(robot)
    flat = np.ascontiguousarray(q.reshape(-1, robot.n), dtype=np.float64)
    # np.empty, not np.zeros: the kernel writes every element, and zeroing
    # 128 MB first (N = 1e6) would cost as much as a third of the FK.
    out = np.empty((flat.shape[0], robot.n + 1 if all_frames else 1, 4, 4))
    kernel(flat, links, base, robot.convention == "standard", out)
    shape = (robot.n + 1, 4, 4) if all_frames else (4, 4)
    return out.reshape(q.shape[:-1] + shape)


def jacobian_batch(
    robot: DHRobot, q: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """Geometric Jacobian of q (..., n) at the tool point, (..., 6, n)."""
    kernel = _load("jacobian")
    links, base, tool = _link_table(robot)
    flat = np.ascontiguousarray(q.reshape(-1, robot.n), dtype=np.float64)
    out = np.empty((flat.shape[0], 6, robot.n))
    kernel(flat, links, base, tool, robot.convention == "standard", out)
    return out.reshape(q.shape[:-1] + (6, robot.n))
