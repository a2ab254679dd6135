"""Compiled FK and Jacobian kernels for large batches (optional: the ``fast`` extra).

The numpy path (:mod:`sandbox.dh._chain` for frames, :func:`sandbox.dh.jacobian`
for the Jacobian) is the reference and the default.  When Numba is installed,
batches of at least :data:`sandbox.accel.MIN_BATCH` configurations go
through the compiled loops here (``sandbox.dh`` decides, with
:func:`sandbox.accel.wanted`):

* :func:`frames_batch` -- frames 0..n or frame n, the chain of
  ``sandbox.dh._chain`` (pose kept as columns x, y, z, p; elementary transforms
  applied in place, the same operations in the same order);
* :func:`jacobian_batch` -- the geometric Jacobian, ``[z x (p - o); z]`` per
  revolute joint and ``[z; 0]`` per prismatic one (Spong, *Robot Modeling and
  Control*, eq. 4.61), from the same chain.

Both equal the numpy path **bit for bit**, so a batch equals the loop over
its configurations whatever path it takes (tests/unit/test_numba_kernel.py;
the issue asks for 1e-13).  Two things make that hold: the cosines and sines
of the joint angles are not computed in the kernels but by numpy, with the
same :func:`sandbox.dh._chain.cos_sin` as the numpy path (one SIMD tangent of
the half angle, ~25 ns per 6-joint configuration; libm's ``sin`` and ``cos``
would cost ~120 ns on the UR5's +-2 pi range, because they branch on the
argument's range and a loop calling them cannot be vectorised); and the
kernels do the chain's arithmetic in the order of ``sandbox.dh._chain``, with
no ``fastmath`` (which would let LLVM reorder and contract it).  Set the
environment variable ``SANDBOX_NUMBA=0`` to switch them off.

**Where the time goes** (UR5, ``sandbox bench``): the chain's arithmetic is
about 40 ns per configuration and the trig about 25; the rest is memory.
The compiled Jacobian never builds the (N, n+1, 4, 4) frames that the numpy
Jacobian starts from: it keeps each joint's axis and origin while walking the
chain.  Everything runs on one thread (no ``prange``).  Batches are cut into
chunks of ``sandbox.dh._chain.CHUNK`` rows, so that the angle arrays stay small
whatever N is.

Numba is imported on the first large batch, not with ``import sandbox``; the
compiled code is cached on disk (``cache=True``), so the compile time (a few
seconds the first time, then a fraction of a second to load; ``sandbox bench``
reports it) is paid once per machine.
"""

from __future__ import annotations

import weakref
from collections.abc import Iterator
from typing import Any

import numpy as np
import numpy.typing as npt

from sandbox import accel
from sandbox._jit import njit_cached
from sandbox.dh import _chain
from sandbox.dh._links import LinkTable


# -- the chain, one link at a time (same steps as sandbox.dh._chain) ----------------
# A deliberate twin of the loop body of sandbox.dh._chain.frames_single: this
# one must be a function Numba can compile and inline into the kernels' loops
# (pose as a 12-tuple in column order); that one is the plain-Python reference
# of the single-configuration path, keeping the pose as 12 local floats and
# emitting rows for as_matrix, and _chain cannot import this module (this
# module imports _chain).  Both do the same operations in the same order;
# tests/unit/test_numba_kernel.py::test_the_link_step_twins_give_the_same_bits
# pins that (no Numba needed), and the compiled tests pin the kernels.
def _link_py(T, c, s, d, link, standard):
    """Pose T (x0 x1 x2 y0 y1 y2 z0 z1 z2 p0 p1 p2) times the link transform.

    ``c, s`` are cos and sin of the joint angle theta, ``d`` the link offset
    (joint value included), ``link`` the link's constants ``(a, cos alpha,
    sin alpha, twist, z_offset)`` as in ``LinkTable.constants``.  SDH:
    Rz(theta) Tz(d) Tx(a) Rx(alpha); MDH: Rx(alpha) Tx(a) Rz(theta) Tz(d).
    Steps with an exactly zero a, d or alpha are skipped, as in
    ``sandbox.dh._chain``, so both paths do the same arithmetic.
    """
    a, ca, sa, twist, z_offset = link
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
def _frames_py(q, c, s, links, base, standard, out):
    """Frames of every row of q into out; see the module docstring.

    ``c`` and ``s`` (N, n) are the cosines and sines of the joint angles
    (:func:`sandbox.dh._chain.cos_sin`); ``links`` is the table of
    :func:`_kernel_table`; ``out`` is (N, n+1, 4, 4) for all frames 0..n, or
    (N, 1, 4, 4) for the last frame only.
    """
    N, n = q.shape
    d0, prismatic, sign = links[_D], links[_PRISMATIC], links[_SIGN]
    a, ca, sa = links[_A], links[_CA], links[_SA]
    twist, z_offset = links[_TWIST], links[_Z_OFFSET]
    every = out.shape[1] > 1
    B = _base_pose(base)
    for row in range(N):
        T = B
        if every:
            _store(out[row, 0], T)
        for i in range(n):
            d = sign[i] * q[row, i] + d0[i] if prismatic[i] else d0[i]
            link = (a[i], ca[i], sa[i], twist[i], z_offset[i])
            T = _link(T, c[row, i], s[row, i], d, link, standard)
            if every:
                _store(out[row, i + 1], T)
        if not every:
            _store(out[row, 0], T)


def _jacobian_py(q, c, s, links, base, tool, standard, out):
    """Geometric Jacobian (N, 6, n) of every row of q into out (Spong eq. 4.61).

    Joint i turns about (or slides along) z of frame i-1 in SDH, of frame i
    in MDH: the axis z and origin o are taken before or after link i.  ``c``
    and ``s`` as in :func:`_frames_py`.
    """
    N, n = q.shape
    d0, prismatic, sign = links[_D], links[_PRISMATIC], links[_SIGN]
    a, ca, sa = links[_A], links[_CA], links[_SA]
    twist, z_offset = links[_TWIST], links[_Z_OFFSET]
    zo = np.empty((n, 6))  # axis z and origin o of every joint
    B = _base_pose(base)
    for row in range(N):
        T = B
        for i in range(n):
            if standard:
                zo[i, 0], zo[i, 1], zo[i, 2] = T[6], T[7], T[8]
                zo[i, 3], zo[i, 4], zo[i, 5] = T[9], T[10], T[11]
            d = sign[i] * q[row, i] + d0[i] if prismatic[i] else d0[i]
            link = (a[i], ca[i], sa[i], twist[i], z_offset[i])
            T = _link(T, c[row, i], s[row, i], d, link, standard)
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
            if sign[i] < 0.0:  # a flipped joint: d(joint value)/dq = -1
                for k in range(6):
                    J[k, i] = -J[k, i]


# Compiled versions of the helpers (``_link`` is ``_link_py`` compiled, ...),
# set by _load(): the kernels call these names, so they must exist first.
_HELPERS = ("_link", "_base_pose", "_store")
_link: Any = None
_base_pose: Any = None
_store: Any = None


def _build(name: str) -> tuple[Any, list[Any]]:
    """Compile (or load from Numba's cache) the kernel ``name``, and warm it up."""
    import numba

    # Helpers are inlined into the kernels' loops (Numba IR level): called
    # as functions, passing the pose tuple cost ~40 ns per configuration.
    inline = numba.njit(inline="always")
    for helper in _HELPERS:
        if globals()[helper] is None:
            globals()[helper] = inline(globals()[helper + "_py"])
    kernel = njit_cached(_frames_py if name == "frames" else _jacobian_py, nogil=True)
    # Compile (or load from cache) now, so the first timing is honest.
    q, links, pose = np.zeros((1, 1)), np.zeros((8, 1)), np.eye(4)
    c, s = np.ones((1, 1)), np.zeros((1, 1))
    if name == "frames":
        kernel(q, c, s, links, pose, True, np.empty((1, 2, 4, 4)))
    else:
        kernel(q, c, s, links, pose, pose, True, np.empty((1, 6, 1)))
    return kernel, [kernel]


def _load(name: str) -> Any:
    """The compiled kernel ``name`` ("frames" or "jacobian"), built once."""
    return accel.load(f"dh.{name}", "FK+Jacobian", lambda: _build(name))


# Rows of the link table handed to the kernels (flags as 0.0 / 1.0).
_D, _PRISMATIC, _A, _CA, _SA, _TWIST, _Z_OFFSET, _SIGN = range(8)
_tables: dict[int, tuple[Any, tuple]] = {}


def _kernel_table(table: LinkTable) -> tuple:
    """(links (8, n), base, tool) of a link table as writable float64 arrays.

    Building them costs ~4 us, as much as the kernel on 70 configurations, and
    a LinkTable never changes, so they are kept until the table is collected.
    Writable copies: Numba compiles one version per array type, and the
    table's read-only arrays are a different type.
    """
    key = id(table)
    hit = _tables.get(key)
    if hit is not None and hit[0]() is table:
        return hit[1]
    links = np.array(
        [table.d, table.prismatic, table.a, table.cos_alpha, table.sin_alpha,
         table.twist, table.z_offset, table.sign],
        dtype=np.float64,
    )  # fmt: skip
    base, tool = np.array(table.base, dtype=float), np.array(table.tool, dtype=float)
    arrays = (links, base, tool)
    _tables[key] = (weakref.ref(table, lambda _: _tables.pop(key, None)), arrays)
    return arrays


def _chunks(table: LinkTable, flat: npt.NDArray[np.float64]) -> Iterator[tuple]:
    """(rows, q, cos, sin) per chunk of ``sandbox.dh._chain.CHUNK`` rows of flat.

    The cosines and sines are numpy's, from the same
    :func:`sandbox.dh._chain.cos_sin` as the numpy path: that is what makes the
    two paths agree to the last bit.
    """
    for start in range(0, flat.shape[0], _chain.CHUNK):
        rows = slice(start, start + _chain.CHUNK)
        q = flat[rows]
        theta, _ = _chain.joint_values(table, q)
        c, s = _chain.cos_sin(np.ascontiguousarray(theta))
        yield rows, q, c, s


def frames_batch(
    table: LinkTable, q: npt.NDArray[np.float64], all_frames: bool
) -> npt.NDArray[np.float64]:
    """Frames 0..n of q (..., n) as (..., n+1, 4, 4), or frame n, (..., 4, 4)."""
    kernel = _load("frames")
    links, base, _ = _kernel_table(table)
    n = table.n
    flat = np.ascontiguousarray(q.reshape(-1, n), dtype=np.float64)
    # np.empty, not np.zeros: the kernel writes every element, and zeroing
    # 128 MB first (N = 1e6) would cost as much as a third of the FK.
    out = np.empty((flat.shape[0], n + 1 if all_frames else 1, 4, 4))
    for rows, q_rows, c, s in _chunks(table, flat):
        kernel(q_rows, c, s, links, base, table.standard, out[rows])
    shape = (n + 1, 4, 4) if all_frames else (4, 4)
    return out.reshape(q.shape[:-1] + shape)


def jacobian_batch(
    table: LinkTable, q: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """Geometric Jacobian of q (..., n) at the tool point, (..., 6, n)."""
    kernel = _load("jacobian")
    links, base, tool = _kernel_table(table)
    n = table.n
    flat = np.ascontiguousarray(q.reshape(-1, n), dtype=np.float64)
    out = np.empty((flat.shape[0], 6, n))
    for rows, q_rows, c, s in _chunks(table, flat):
        kernel(q_rows, c, s, links, base, tool, table.standard, out[rows])
    return out.reshape(q.shape[:-1] + (6, n))
