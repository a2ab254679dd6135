"""Numeric IK kernels for one configuration, on Python floats.

Owns the chain and Jacobian columns (:func:`_pose_one`, :func:`_jac_cols`,
:func:`_fk_jac_one`), the pose error (:func:`_error_one`,
:func:`_log_error_one`), the joint-limit handling (:func:`_project_one`,
:func:`_jump_one`, :func:`_limit_step_one`) and the small Cholesky solve
(:func:`_spd_solve_one`) of the one-target solver
(``sandbox.ik._lm_numpy._lm_leg``).  Each repeats a kernel of
``sandbox.ik._lm_kernels`` or ``sandbox.ik._lm_columns`` for one
configuration, and is tested against it.
"""

from __future__ import annotations

import math
from typing import cast

import numpy as np
import numpy.typing as npt
from scipy.linalg.lapack import dposv as _dposv

from sandbox.dh import as_matrix, frames_single, tool_single
from sandbox.ik._lm_kernels import AT_LIMIT_ATOL, _Kin
from sandbox.limits import shift_row_into_range

# -- one configuration: the same kernels in Python floats ----------------------
# numpy costs about a microsecond per call whatever the size, so for one
# configuration the 3-vectors and 6-vectors below are Python floats and lists.


def _pose_one(kin: _Kin, q: list[float]) -> tuple[list[list[float]], list[float]]:
    """Frames 0..n of q and the tool pose, as 12-float rows.

    The frames come from :func:`sandbox.dh.frames_single` (the same chain
    as :func:`_fk_jac`, on floats), the tool row from
    :func:`sandbox.dh.tool_single`.
    """
    frames = frames_single(kin.table, np.array(q))
    return frames, tool_single(kin.table, frames[-1])


def _jac_cols(
    kin: _Kin, frames: list[list[float]], tool: list[float]
) -> list[list[float]]:
    """The geometric Jacobian from :func:`_pose_one`'s rows, as n columns of 6.

    Column j is ``[z_j x (p - o_j); z_j]`` for a revolute joint and
    ``[z_j; 0]`` for a prismatic one (z_j, o_j: the joint's axis and origin).
    """
    px, py, pz = tool[3], tool[7], tool[11]
    axes = frames[:-1] if kin.axis_first else frames[1:]
    cols = []
    for f, revolute in zip(axes, kin.revolute_list, strict=True):
        zx, zy, zz = f[2], f[6], f[10]
        if revolute:
            rx, ry, rz = px - f[3], py - f[7], pz - f[11]
            cols.append(
                [zy * rz - zz * ry, zz * rx - zx * rz, zx * ry - zy * rx, zx, zy, zz]
            )
        else:
            cols.append([zx, zy, zz, 0.0, 0.0, 0.0])
    if kin.any_flip:  # d(joint value)/dq = -1 for a flipped joint
        cols = [
            c if sg > 0 else [-v for v in c]
            for c, sg in zip(cols, kin.sign_list, strict=True)
        ]
    return cols


def _error_one(tool: list[float], target: list[float]) -> list[float]:
    """:func:`_log_error` for one pose pair given as 12-float rows, a list of 6."""
    (x0, y0, z0, p0, x1, y1, z1, p1, x2, y2, z2, p2) = tool
    (a0, b0, c0, t0, a1, b1, c1, t1, a2, b2, c2, t2) = target
    # R_t R^T: only the trace and the skew part are needed (near 0)
    r00 = a0 * x0 + b0 * y0 + c0 * z0
    r11 = a1 * x1 + b1 * y1 + c1 * z1
    r22 = a2 * x2 + b2 * y2 + c2 * z2
    r21 = a2 * x1 + b2 * y1 + c2 * z1
    r12 = a1 * x2 + b1 * y2 + c1 * z2
    r02 = a0 * x2 + b0 * y2 + c0 * z2
    r20 = a2 * x0 + b2 * y0 + c2 * z0
    r10 = a1 * x0 + b1 * y0 + c1 * z0
    r01 = a0 * x1 + b0 * y1 + c0 * z1
    c = 0.5 * (r00 + r11 + r22 - 1.0)
    vx, vy, vz = 0.5 * (r21 - r12), 0.5 * (r02 - r20), 0.5 * (r10 - r01)
    s = math.sqrt(vx * vx + vy * vy + vz * vz)
    angle = math.atan2(s, c)
    dp = [t0 - p0, t1 - p1, t2 - p2]
    if c >= 0.0:
        f = angle / s if s > 0.0 else 1.0
        return dp + [f * vx, f * vy, f * vz]
    # beyond pi/2, _far_rotation on floats: the axis from the largest column
    # of (R + R^T)/2 - c I = (1 - c) a a^T, its sign from v = sin(angle) a.
    # (Random starts meet this often; numpy here cost 130 us a call.)
    cols = (
        (r00 - c, 0.5 * (r10 + r01), 0.5 * (r20 + r02)),
        (0.5 * (r01 + r10), r11 - c, 0.5 * (r21 + r12)),
        (0.5 * (r02 + r20), 0.5 * (r12 + r21), r22 - c),
    )
    diag = (cols[0][0], cols[1][1], cols[2][2])
    ux, uy, uz = cols[diag.index(max(diag))]
    norm = math.sqrt(ux * ux + uy * uy + uz * uz)
    f = (angle if ux * vx + uy * vy + uz * vz >= 0.0 else -angle) / norm
    return dp + [f * ux, f * uy, f * uz]


def _project_one(kin: _Kin, q: list[float]) -> list[float]:
    """:func:`_project` for one configuration, on floats
    (:func:`sandbox.limits.shift_row_into_range`, the same operations)."""
    out = list(q)
    for j, (v, lo, hi, revolute) in enumerate(
        zip(q, kin.lo_list, kin.hi_list, kin.revolute_list, strict=True)
    ):
        if v < lo or v > hi:
            if revolute:
                shift_row_into_range(out, (j,), kin.bounds_list)
            out[j] = min(max(out[j], lo), hi)
    return out


def _jump_one(kin: _Kin, q: list[float]) -> list[float] | None:
    """:func:`_jump` for one configuration; None when no joint is held."""
    out, moved = list(q), False
    for i, (v, lo, hi, bounded, revolute) in enumerate(
        zip(q, kin.lo_list, kin.hi_list, kin.bounded_list, kin.revolute_list,
            strict=True)
    ):  # fmt: skip
        if bounded and revolute and v >= hi - AT_LIMIT_ATOL:
            out[i], moved = lo, True
        elif bounded and revolute and v <= lo + AT_LIMIT_ATOL:
            out[i], moved = hi, True
    return out if moved else None


def _limit_step_one(
    kin: _Kin,
    q: list[float],
    h: list[float],
    JtJ: npt.NDArray[np.float64],
    g: npt.NDArray[np.float64],
    lam: float,
) -> list[float]:
    """``_lm_columns._limit_step_cols`` for one configuration, from ``J^T J``
    and ``g = J^T e``.

    The free joints' right-hand side ``J_f^T (e - J d)`` is ``(g - J^T J d)_f``
    (d: the blocked joints' steps to their limits), so J itself is not needed.
    The free joints' system is solved as the full n x n one with the blocked
    rows and columns zeroed (their unknowns come out 0), as the compiled
    kernel does: one LAPACK call and no index gathering.
    """
    limits = (kin.lo_list, kin.hi_list, kin.bounded_list)
    for qi, hi_, lo, hi, bounded in zip(q, h, *limits, strict=True):
        if bounded and not lo <= qi + hi_ <= hi:
            break
    else:
        return h  # no joint blocked (the common case): the step stands
    d, free = [], []
    for qi, hi_, lo, hi, bounded in zip(q, h, *limits, strict=True):
        target = qi + hi_
        if bounded and (target < lo or target > hi):
            d.append(min(max(target, lo), hi) - qi)
            free.append(0.0)
        else:
            d.append(0.0)
            free.append(1.0)
    n_free = sum(free)
    if n_free == len(q) or not n_free:
        return h if n_free else d
    mask = np.array(free)
    rhs = (g - JtJ @ d) * mask
    H = JtJ * np.multiply.outer(mask, mask)
    H.ravel()[:: len(q) + 1] += lam
    for i, step in enumerate(_spd_solve_one(H, rhs)):
        if free[i]:
            d[i] = step
    return d


def _spd_solve_one(
    H: npt.NDArray[np.float64], g: npt.NDArray[np.float64]
) -> list[float]:
    """Solve ``H h = g`` for one symmetric positive definite H (n, n), as floats.

    LAPACK's Cholesky solve (``dposv``) directly: for a 6 x 6 system about
    6 us against 10-40 us for :func:`numpy.linalg.solve` (its per-call
    checks cost more than the solve).  A pivot that rounding makes
    non-positive (``info > 0``) falls back to the LU solve.
    """
    _, x, info = _dposv(H, g)
    if info:
        return cast("list[float]", np.linalg.solve(H, g).tolist())
    return cast("list[float]", x.tolist())


def _fk_jac_one(
    kin: _Kin, q: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """:func:`_fk_jac` for one configuration (n,): T (4, 4) and J (6, n)."""
    frames, tool = _pose_one(kin, q.tolist())
    return as_matrix(tool), np.array(_jac_cols(kin, frames, tool)).T.reshape(6, kin.n)


def _log_error_one(
    T: npt.NDArray[np.float64], Tt: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """:func:`_log_error` for one pose pair (4, 4), shape (6,)."""
    return np.array(_error_one(T[:3].ravel().tolist(), Tt[:3].ravel().tolist()))
