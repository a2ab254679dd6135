"""The FK chain, computed fast: elementary transforms applied to frame columns.

``sandbox.dh`` defines the chain as a product of 4x4 link matrices, which is
how the textbook writes it and how :func:`sandbox.dh.link_transforms` builds
them.  Multiplying 4x4 matrices wastes most of its work on the zeros and ones
of rigid transforms, so this module evaluates the same product differently:
a pose is kept as its three axis columns ``x, y, z`` and origin ``p``, and
post-multiplying by an elementary transform changes only what it must:

* ``T @ Rz(theta)``:  ``x, y <- c x + s y,  c y - s x``  (z and p unchanged)
* ``T @ Tz(d)``:      ``p <- p + d z``
* ``T @ Tx(a)``:      ``p <- p + a x``
* ``T @ Rx(alpha)``:  ``y, z <- ca y + sa z,  ca z - sa y``

SDH applies Rz, Tz, Tx, Rx in that order; MDH applies Rx, Tx, Rz, Tz.  Terms
with an exactly zero ``a``, ``d`` or ``alpha`` are skipped.

Two code paths share the same operations in the same order, so a batch and
the loop over its elements agree to the last bit: Python floats for one
configuration (numpy's per-call overhead would dominate), and ``(3, N)``
arrays for batches, processed in chunks of :data:`CHUNK` rows so that the
temporaries stay in cache (measured: one-shot N = 1e6 is 3x slower per
configuration than 8192-row chunks).  With Numba installed, ``sandbox.dh``
sends large batches to the compiled loop in ``sandbox.dh._numba`` instead,
which repeats the same operations.

Every function takes the arm's :class:`~sandbox.dh.LinkTable` (not the
robot): this module imports only ``sandbox.dh._links``.

Cosines and sines of the joint angles come from :func:`cos_sin` in every
path, one tangent of the half angle per joint.  numpy evaluates ``tan`` with
SIMD instructions (SVML, on AVX-512 machines) but ``sin`` and ``cos`` with one
C library call per element: here that is about 24 ns per 6-joint
configuration instead of about 180 ns, most of the cost of a numpy FK batch
(lesson 11 measures it).  The identity is exact; the rounding stays within a few
1e-16 of ``np.cos`` and ``np.sin`` (tested).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from sandbox.dh._links import LinkTable

#: Batches up to this size run the one-configuration path row by row.
SMALL_BATCH = 8
#: Rows per chunk for batches: 4 state arrays of 8192 x 3 doubles (768 KiB)
#: plus temporaries stay within a typical L2/L3 cache.
CHUNK = 8192


def joint_values(
    table: LinkTable, q: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """(theta, d) of every link at q: the joint variable adds to its offset.

    A flipped joint's variable is ``-q`` (the sign is exact, so arms without
    flipped joints compute the same bits as before flip existed).  theta is
    (..., n); d is (..., n), or the table's constant column (n,) when no
    joint is prismatic (it then broadcasts against theta).
    """
    if table.any_flip:
        q = q * table.sign
    prismatic = table.prismatic
    if not prismatic.any():
        return q + table.theta, table.d
    theta = np.where(prismatic, table.theta, q + table.theta)
    return theta, np.where(prismatic, q + table.d, table.d)


def cos_sin(
    theta: npt.NDArray[np.float64],
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """cos(theta) and sin(theta) from ``t = tan(theta / 2)`` (Weierstrass).

    ``cos = (1 - t^2) / (1 + t^2)`` and ``sin = 2 t / (1 + t^2)``: one numpy
    ``tan`` (vectorised) instead of a ``cos`` and a ``sin`` (one libm call per
    element); see the module docstring.  At theta = pi, t is about 1.6e16 and
    the formulas still give cos = -1 and sin = 1.2e-16, as ``np.sin`` does.
    """
    t = np.tan(0.5 * theta)
    tt = t * t
    one_plus = 1.0 + tt
    return (1.0 - tt) / one_plus, (2.0 * t) / one_plus


def _joint_rows(
    table: LinkTable, q: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """cos(theta), sin(theta) and d of every link of a chunk q (N, n), link-major.

    Returns (n, N) rows (d may be the (n,) table column, see
    :func:`joint_values`), so that link i's values are one contiguous row.
    """
    theta, d = joint_values(table, q)
    c, s = cos_sin(np.ascontiguousarray(theta.T))
    return c, s, np.ascontiguousarray(d.T)


# -- one configuration, Python floats ---------------------------------------------
def frames_single(
    table: LinkTable, q: npt.NDArray[np.float64], last_only: bool = False
) -> list[list[float]]:
    """Frames 0..n of one configuration, q of shape (n,).

    Returns n+1 rows of 12 floats, ``[x0 y0 z0 p0 x1 y1 z1 p1 x2 y2 z2 p2]``
    (the top three rows of each 4x4 frame; see :func:`as_matrix`), or only
    the row of frame n with ``last_only``.  Everything is Python floats except
    the one numpy ``tan`` of :func:`cos_sin`, whose remaining operations are
    repeated here on floats (same IEEE operations, same bits).
    """
    half_theta, d_all = [], []
    qs = q.tolist()
    if table.any_flip:
        qs = [sign * qi for sign, qi in zip(table.sign_list, qs, strict=True)]
    for qi, theta0, d0, prismatic in zip(
        qs, table.theta_list, table.d_list, table.prismatic_list, strict=True
    ):
        theta, d = (theta0, qi + d0) if prismatic else (qi + theta0, d0)
        half_theta.append(0.5 * theta)
        d_all.append(d)
    t_all = np.tan(half_theta).tolist()
    B = table.base_rows
    x0, x1, x2 = B[0][0], B[1][0], B[2][0]
    y0, y1, y2 = B[0][1], B[1][1], B[2][1]
    z0, z1, z2 = B[0][2], B[1][2], B[2][2]
    p0, p1, p2 = B[0][3], B[1][3], B[2][3]
    out = [[x0, y0, z0, p0, x1, y1, z1, p1, x2, y2, z2, p2]]
    standard = table.standard
    # The loop body is twinned, on purpose, by sandbox.dh._numba._link_py,
    # the link step the compiled kernels inline: that module imports this
    # one, and this reference keeps the pose as 12 local floats emitting
    # rows for as_matrix.  Same operations, same order: test_numba_kernel.py
    # (test_the_link_step_twins_give_the_same_bits) pins the bits.
    for (a, ca, sa, twist, z_offset), t, d in zip(
        table.constants, t_all, d_all, strict=True
    ):
        tt = t * t  # cos_sin, on floats
        one_plus = 1.0 + tt
        c, s = (1.0 - tt) / one_plus, (2.0 * t) / one_plus
        if not standard and twist:  # MDH: Rx(alpha) Tx(a) first
            y0, y1, y2, z0, z1, z2 = (
                ca * y0 + sa * z0, ca * y1 + sa * z1, ca * y2 + sa * z2,
                ca * z0 - sa * y0, ca * z1 - sa * y1, ca * z2 - sa * y2,
            )  # fmt: skip
        if not standard and a != 0.0:
            p0, p1, p2 = p0 + a * x0, p1 + a * x1, p2 + a * x2
        # Rz(theta)
        x0, x1, x2, y0, y1, y2 = (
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
        if not last_only:
            out.append([x0, y0, z0, p0, x1, y1, z1, p1, x2, y2, z2, p2])
    if last_only:
        return [[x0, y0, z0, p0, x1, y1, z1, p1, x2, y2, z2, p2]]
    return out


# -- batches, (3, N) columns ------------------------------------------------------
def _rotate(u, v, c, s, t1, t2) -> None:
    """In place: ``u, v <- c u + s v,  c v - s u`` (t1, t2 are scratch)."""
    np.multiply(s, v, out=t1)
    np.multiply(s, u, out=t2)
    u *= c
    u += t1
    v *= c
    v -= t2


def _translate(p, length, axis, t1) -> None:
    """In place: ``p <- p + length * axis``."""
    np.multiply(length, axis, out=t1)
    p += t1


def _chain_block(
    table: LinkTable,
    c_all: npt.NDArray[np.float64],
    s_all: npt.NDArray[np.float64],
    d_all: npt.NDArray[np.float64],
    out: npt.NDArray[np.float64],
    all_frames: bool,
) -> None:
    """Write frames of one chunk into ``out``: (N, n+1, 4, 4) or (N, 4, 4).

    Columns are held as (3, N) arrays and joint values as (n, N) rows (from
    :func:`_joint_rows`), so every operation broadcasts along the fast axis,
    and updated in
    place with two scratch arrays: no temporaries are allocated per link.
    The arithmetic is the same, in the same order, as :func:`frames_single`.
    """
    N = c_all.shape[1]
    B = table.base
    pose = np.empty((4, 3, N))  # the columns x, y, z, p of every frame
    pose[:] = B[:3, :4].T[:, :, None]
    x, y, z, p = pose
    t1, t2 = np.empty((3, N)), np.empty((3, N))
    standard = table.standard
    if all_frames:
        out[:, 0] = B
    for i, (a, ca, sa, twist, z_offset) in enumerate(table.constants):
        c, s, d = c_all[i], s_all[i], d_all[i]
        if not standard and twist:  # MDH: Rx(alpha) Tx(a) first
            _rotate(y, z, ca, sa, t1, t2)
        if not standard and a != 0.0:
            _translate(p, a, x, t1)
        _rotate(x, y, c, s, t1, t2)  # Rz(theta)
        if z_offset:  # Tz(d)
            _translate(p, d, z, t1)
        if standard and a != 0.0:  # SDH: Tx(a) Rx(alpha) last
            _translate(p, a, x, t1)
        if standard and twist:
            _rotate(y, z, ca, sa, t1, t2)
        if all_frames:
            _store(out[:, i + 1], pose)
    if not all_frames:
        _store(out, pose)


def _store(frame: npt.NDArray[np.float64], pose: npt.NDArray[np.float64]) -> None:
    """Write columns x, y, z, p, ``pose`` (4, 3, N), into frames (N, 4, 4)."""
    frame[:, :3, :] = pose.transpose(2, 1, 0)  # one copy, not four
    frame[:, 3, 3] = 1.0


def frames_batch(
    table: LinkTable, q: npt.NDArray[np.float64], all_frames: bool
) -> npt.NDArray[np.float64]:
    """Frames 0..n, (..., n+1, 4, 4), or frame n only, (..., 4, 4)."""
    lead = q.shape[:-1]
    flat = q.reshape(-1, table.n)
    N = flat.shape[0]
    shape = (N, table.n + 1, 4, 4) if all_frames else (N, 4, 4)
    if 0 < N <= SMALL_BATCH:  # numpy's per-call overhead would dominate
        frames = [frames_single(table, qi) for qi in flat]
        picked = [f if all_frames else f[-1:] for f in frames]
        out = np.array([[as_matrix(row) for row in f] for f in picked])
        return out.reshape(lead + shape[1:])
    out = np.zeros(shape)
    for start in range(0, N, CHUNK):
        block = slice(start, start + CHUNK)
        c, s, d = _joint_rows(table, flat[block])
        _chain_block(table, c, s, d, out[block], all_frames)
    return out.reshape(lead + shape[1:])


def tool_single(table: LinkTable, row: list[float]) -> list[float]:
    """``frame_n @ tool`` for one 12-float row (same operation order as batch)."""
    if table.tool_is_identity:
        return row
    t0, t1, t2 = table.tool_rows[:3]
    out = []
    for r in range(3):
        x, y, z, p = row[4 * r : 4 * r + 4]
        for k in range(3):
            out.append(x * t0[k] + y * t1[k] + z * t2[k])
        out.append(x * t0[3] + y * t1[3] + z * t2[3] + p)
    return out


def tool_batch(
    table: LinkTable, frame: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """``frame_n @ tool`` for frames (..., 4, 4) (same operation order as single)."""
    if table.tool_is_identity:
        return frame
    t = table.tool
    x, y, z, p = (
        frame[..., :3, 0],
        frame[..., :3, 1],
        frame[..., :3, 2],
        frame[..., :3, 3],
    )
    out = np.zeros(frame.shape)
    for k in range(3):
        out[..., :3, k] = x * t[0, k] + y * t[1, k] + z * t[2, k]
    out[..., :3, 3] = x * t[0, 3] + y * t[1, 3] + z * t[2, 3] + p
    out[..., 3, 3] = 1.0
    return out


def as_matrix(row: list[float]) -> npt.NDArray[np.float64]:
    """A 12-float row of :func:`frames_single` as a 4x4 array."""
    return np.array(row + [0.0, 0.0, 0.0, 1.0]).reshape(4, 4)  # flat: 0.5 us faster
