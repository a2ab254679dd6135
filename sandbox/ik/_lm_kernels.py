"""Kinematics kernels of the numeric IK solver (trusted inputs, no checks).

Owns the arm's constants in the form the solver reads them (:class:`_Kin`),
FK and the geometric Jacobian for (m, n) batches (:func:`_fk_jac`), the
pose error ``[p_t - p; log(R_t R^T)]`` (:func:`_log_error`), the symmetric
positive definite solve of the Levenberg-Marquardt normal equations
(:func:`_spd_solve`), and the joint limits of a candidate (:func:`_project`,
:func:`_jump`).  The same kernels on columns, for the batch iteration, are in
``sandbox.ik._lm_columns``; for one configuration, on Python floats, in
``sandbox.ik._lm_one``.

Does not own the iteration (``sandbox.ik._lm_numpy``), the per-arm seed
table (``sandbox.ik._lm_seeds``), the compiled kernel
(``sandbox.ik._lm_numba``) or input checks and results
(``sandbox.ik.numerical``).  These kernels are tested against the public
:func:`sandbox.dh.fkine`, :func:`sandbox.dh.jacobian` and
:func:`sandbox.spatial.pose_error` (``tests/unit/test_ik_numeric_kernels.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import cast

import numpy as np
import numpy.typing as npt

from sandbox.dh import DHRobot, LinkTable, cos_sin
from sandbox.limits import shift_into_range

#: From this many rows on, :func:`_spd_solve` uses its vectorized Cholesky.
SPD_VECTOR_ROWS = 500
#: A joint this close to a limit [rad] counts as held there (the limit step
#: and the projection put it exactly on the limit).
AT_LIMIT_ATOL = 1e-9
#: Floor of a Cholesky pivot [m^2]: H = J^T J + lambda I has pivots of at
#: least LAMBDA_MIN in exact arithmetic; rounding must not make one negative.
SPD_PIVOT_MIN = 1e-300


# -- the kinematics kernel (trusted inputs, (m, n) batches) ---------------------
@dataclass(frozen=True)
class _Kin:
    """The arm's constants in the forms the kernels below read them."""

    n: int
    table: LinkTable  # the arm's link table (the one-configuration chain reads it)
    link_constants: tuple  # (a, cos alpha, sin alpha, has twist, has z offset)
    theta: npt.NDArray[np.float64]  # theta column of the table (n,)
    d0: npt.NDArray[np.float64]  # d of prismatic links, 0 for revolute ones
    d_const: tuple[float, ...]  # d of each link
    revolute: npt.NDArray[np.bool_]
    revolute_list: tuple[bool, ...]
    any_prismatic: bool
    sign: npt.NDArray[np.float64]  # -1 for a flipped joint (value -q + offset)
    sign_list: tuple[float, ...]
    any_flip: bool
    base: npt.NDArray[np.float64]
    tool: npt.NDArray[np.float64]
    axis_first: bool  # SDH: joint i moves about z of frame i-1
    lo: npt.NDArray[np.float64]
    hi: npt.NDArray[np.float64]
    mid: npt.NDArray[np.float64]
    bounded: npt.NDArray[np.bool_]  # joints whose limits cannot be wrapped around
    any_bounded: bool
    wraps: npt.NDArray[np.bool_]  # revolute joints with more than a turn of range
    any_wraps: bool
    # lo, hi, mid and bounded as floats and bools, for the one-configuration path
    lo_list: tuple[float, ...]
    hi_list: tuple[float, ...]
    mid_list: tuple[float, ...]
    bounded_list: tuple[bool, ...]
    bounds_list: tuple[tuple[float, float], ...]  # (lo, hi) of every joint
    # column shapes (n, 1), (4, 3, 1), (n, 2, 1, 1) for the (., m) batch path
    theta_col: npt.NDArray[np.float64]
    lo_col: npt.NDArray[np.float64]
    hi_col: npt.NDArray[np.float64]
    mid_col: npt.NDArray[np.float64]
    revolute_col: npt.NDArray[np.bool_]
    bounded_col: npt.NDArray[np.bool_]
    base_cols: npt.NDArray[np.float64]  # columns x, y, z, p of the base
    twist_pm: npt.NDArray[np.float64]  # [sin alpha, -sin alpha] per link
    # the limits a step stops at (n, 1): -inf, inf for a joint that wraps around
    stop_lo_col: npt.NDArray[np.float64]
    stop_hi_col: npt.NDArray[np.float64]
    link_coef: npt.NDArray[np.float64]  # (n, 3, 16), see _link_coefficients


def _kin(robot: DHRobot) -> _Kin:
    table = robot.table
    d, theta = table.d, table.theta
    revolute = ~table.prismatic
    qlim = robot.qlim
    bounded = ~revolute | (qlim[:, 1] - qlim[:, 0] < 2 * math.pi)
    wraps = revolute & (qlim[:, 1] - qlim[:, 0] > 2 * math.pi)
    return _Kin(
        n=robot.n,
        table=table,
        link_constants=table.constants,
        theta=np.array(theta),
        d0=np.where(revolute, 0.0, d),
        d_const=tuple(float(v) for v in d),
        revolute=revolute,
        revolute_list=tuple(bool(v) for v in revolute),
        any_prismatic=bool(np.any(~revolute)),
        sign=np.array(table.sign),
        sign_list=table.sign_list,
        any_flip=table.any_flip,
        base=np.array(table.base),
        tool=np.array(table.tool),
        axis_first=table.standard,
        lo=qlim[:, 0].copy(),
        hi=qlim[:, 1].copy(),
        mid=qlim.mean(axis=1),
        bounded=bounded,
        any_bounded=bool(bounded.any()),
        wraps=wraps,
        any_wraps=bool(wraps.any()),
        lo_list=tuple(qlim[:, 0].tolist()),
        hi_list=tuple(qlim[:, 1].tolist()),
        mid_list=tuple(qlim.mean(axis=1).tolist()),
        bounded_list=tuple(bool(v) for v in bounded),
        bounds_list=tuple((float(lo), float(hi)) for lo, hi in qlim),
        theta_col=np.array(theta, dtype=float)[:, None],
        lo_col=qlim[:, :1].copy(),
        hi_col=qlim[:, 1:].copy(),
        mid_col=qlim.mean(axis=1)[:, None],
        revolute_col=revolute[:, None],
        bounded_col=bounded[:, None],
        base_cols=np.array(table.base)[:3, :4].T[:, :, None].copy(),
        twist_pm=np.array([[sa, -sa] for sa in table.sin_alpha]).reshape(
            robot.n, 2, 1, 1
        ),
        stop_lo_col=np.where(bounded, qlim[:, 0], -np.inf)[:, None],
        stop_hi_col=np.where(bounded, qlim[:, 1], np.inf)[:, None],
        link_coef=_link_coefficients(table),
    )


def _link_coefficients(table: LinkTable) -> npt.NDArray[np.float64]:
    """Link matrices as linear maps of ``w = [1, cos theta, sin theta]``, (n, 3, 16).

    Link i's 4x4 transform, flattened, is ``w @ K[i]``: theta enters it only
    through ``Rz(theta)``, linearly in its cosine and sine.  A prismatic
    link's theta is fixed and d = q + d0 enters linearly through ``Tz(d)``,
    so its ``w`` is ``[1, q, 0]``.  Every entry of K is exact (products of
    ``a``, ``d``, ``cos alpha``, ``sin alpha`` with 0 and +-1).
    """
    out = np.zeros((table.n, 3, 16))
    c_fixed, s_fixed = cos_sin(table.theta)
    for i in range(table.n):
        d = table.d_list[i]
        if table.prismatic_list[i]:
            c, s = float(c_fixed[i]), float(s_fixed[i])
            out[i, 0] = _link_matrix(table, i, c, s, d)
            out[i, 1] = _link_matrix(table, i, c, s, 1.0) - _link_matrix(
                table, i, c, s, 0.0
            )
        else:
            out[i, 0] = _link_matrix(table, i, 0.0, 0.0, d)
            out[i, 1] = _link_matrix(table, i, 1.0, 0.0, d) - out[i, 0]
            out[i, 2] = _link_matrix(table, i, 0.0, 1.0, d) - out[i, 0]
    return out


def _link_matrix(
    table: LinkTable, i: int, c: float, s: float, d: float
) -> npt.NDArray[np.float64]:
    """Link i's transform (16,) with ``cos theta, sin theta = c, s`` and offset d:
    ``Rz Tz Tx Rx`` (SDH) or ``Rx Tx Rz Tz`` (MDH).

    :func:`sandbox.dh.sdh_transform` and ``mdh_transform`` take theta; the
    coefficients need the pairs (c, s) = (0, 0), (1, 0) and (0, 1) exactly,
    and the table's own cos/sin alpha, so the product is written here.
    """
    a, ca, sa, _, _ = table.constants[i]
    Rz = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    Rx = np.array([[1, 0, 0, 0], [0, ca, -sa, 0], [0, sa, ca, 0], [0, 0, 0, 1]])
    Tz, Tx = np.eye(4), np.eye(4)
    Tz[2, 3], Tx[0, 3] = d, a
    A = Rz @ Tz @ Tx @ Rx if table.standard else Rx @ Tx @ Rz @ Tz
    return A.ravel()


def _fk_jac(
    kin: _Kin, q: npt.NDArray[np.float64], want_jac: bool = True
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64] | None]:
    """Tool poses (m, 4, 4) and geometric Jacobians (m, 6, n) at q (m, n).

    Evaluated on frame columns (as :mod:`sandbox.dh` does): a frame is
    kept as its axes ``x, y, z`` and origin ``p``, each a (3, m) array, and
    each elementary transform of the link updates only what it changes, so
    every operation runs along the long axis m.
    """
    m, n = q.shape
    qT = np.ascontiguousarray(q.T)
    if kin.any_flip:  # the joint value is -q for a flipped joint
        qT = qT * kin.sign[:, None]
    if kin.any_prismatic:  # a prismatic joint keeps its fixed theta
        ang = np.where(kin.revolute[:, None], qT, 0.0) + kin.theta[:, None]
    else:
        ang = qT + kin.theta[:, None]
    c_all, s_all = np.cos(ang), np.sin(ang)
    B = kin.base
    x, y, z, p = (np.repeat(B[:3, k, None], m, axis=1) for k in range(4))
    standard = kin.axis_first
    zs, ps = [], []
    for i, (a, ca, sa, twist, z_offset) in enumerate(kin.link_constants):
        if standard:
            zs.append(z)
            ps.append(p)
        else:
            if twist:
                y, z = ca * y + sa * z, ca * z - sa * y
            if a != 0.0:
                p = p + a * x
        c, s = c_all[i], s_all[i]
        x, y = c * x + s * y, c * y - s * x
        if z_offset:
            d = qT[i] + kin.d0[i] if not kin.revolute_list[i] else kin.d_const[i]
            p = p + d * z
        if not standard:
            zs.append(z)
            ps.append(p)
        else:
            if a != 0.0:
                p = p + a * x
            if twist:
                y, z = ca * y + sa * z, ca * z - sa * y
    # the tool: [x y z p] @ tool (skipped when it is the identity)
    F = np.stack([x, y, z, p], axis=1)  # (3, 4, m): the top three rows of T
    if not kin.table.tool_is_identity:
        F = np.einsum("ikm,kj->ijm", F, kin.tool)
    T = np.empty((m, 4, 4))
    T[:, :3] = F.transpose(2, 0, 1)
    T[:, 3] = (0.0, 0.0, 0.0, 1.0)
    if not want_jac:
        return T, None
    # columns [z_j x (p - o_j); z_j] of every joint at once, on (n, m) arrays
    Z = np.array(zs)  # (n, 3, m)
    r = F[:, 3] - np.array(ps)
    zx, zy, zz = Z[:, 0], Z[:, 1], Z[:, 2]
    rx, ry, rz = r[:, 0], r[:, 1], r[:, 2]
    J = np.empty((6, n, m))
    J[0] = zy * rz - zz * ry
    J[1] = zz * rx - zx * rz
    J[2] = zx * ry - zy * rx
    J[3:] = Z.transpose(1, 0, 2)
    for j in range(n):
        if not kin.revolute_list[j]:  # prismatic: [z_j; 0]
            J[:3, j] = Z[j]
            J[3:, j] = 0.0
    if kin.any_flip:
        J *= kin.sign[:, None]
    return T, np.ascontiguousarray(J.transpose(2, 0, 1))


#: Flat indices of R21, R02, R10 and of R12, R20, R01 in a 3x3 matrix: the
#: vee of R - R^T (np.take with an index array is the cheapest gather).
_VEE_PLUS = np.array([7, 2, 3])
_VEE_MINUS = np.array([5, 6, 1])


def _log_error(
    T: npt.NDArray[np.float64], Tt: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """``[p_t - p; log(R_t R^T)]``, shape (m, 6), accurate near 0 and pi."""
    e = np.empty((T.shape[0], 6))
    e[:, :3] = Tt[:, :3, 3] - T[:, :3, 3]
    R = Tt[:, :3, :3] @ np.swapaxes(T[:, :3, :3], 1, 2)
    # sin(angle) axis = vee((R - R^T) / 2); cos(angle) = (trace R - 1) / 2
    Rf = R.reshape(-1, 9)
    v = 0.5 * (Rf.take(_VEE_PLUS, axis=1) - Rf.take(_VEE_MINUS, axis=1))
    s = np.sqrt(np.einsum("ij,ij->i", v, v))
    c = 0.5 * (np.einsum("mii->m", R) - 1.0)
    angle = np.arctan2(s, c)
    w = v * np.divide(angle, s, out=np.ones_like(s), where=s > 0.0)[:, None]
    far = c < 0.0
    if far.any():
        w[far] = _far_rotation(R[far], c[far], v[far], angle[far])
    e[:, 3:] = w
    return e


def _far_rotation(
    R: npt.NDArray[np.float64],
    c: npt.NDArray[np.float64],
    v: npt.NDArray[np.float64],
    angle: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]:
    """log(R) (k, 3) for rotations R (k, 3, 3) beyond pi/2 (cos angle = c < 0).

    There sin is a poor guide to the axis: take it from the largest column of
    (R + R^T)/2 - c I = (1 - c) a a^T, and its sign from v = sin(angle) a.
    """
    S = 0.5 * (R + np.swapaxes(R, 1, 2)) - c[:, None, None] * np.eye(3)
    k = np.argmax(np.diagonal(S, axis1=1, axis2=2), axis=1)
    col = S[np.arange(len(k)), :, k]
    axis = col / np.linalg.norm(col, axis=1, keepdims=True)
    sign = np.where(np.einsum("ij,ij->i", axis, v) < 0.0, -1.0, 1.0)
    return cast("npt.NDArray[np.float64]", axis * (sign * angle)[:, None])


def _spd_solve(
    H: npt.NDArray[np.float64], g: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """Solve ``H h = g`` for symmetric positive definite H (m, n, n), g (m, n).

    For many rows, a Cholesky factorization ``H = L L^T`` written out over
    the n x n entries, each a vector of length m (Golub & Van Loan,
    *Matrix Computations*, Algorithm 4.2.1), then forward and back
    substitution: about five times cheaper than ``numpy.linalg.solve``'s
    per-matrix LAPACK calls for 6 x 6 systems.  For few rows, LAPACK.
    """
    m, n = g.shape
    if m < SPD_VECTOR_ROWS:
        return cast("npt.NDArray[np.float64]", np.linalg.solve(H, g[..., None])[..., 0])
    A = np.ascontiguousarray(H.transpose(1, 2, 0))  # (n, n, m)
    b = np.ascontiguousarray(g.T)
    L = np.zeros((n, n, m))
    inv_diag = np.empty((n, m))
    tmp = np.empty(m)
    for j in range(n):
        s = A[j, j].copy()
        for k in range(j):
            np.multiply(L[j, k], L[j, k], out=tmp)
            s -= tmp
        np.maximum(s, SPD_PIVOT_MIN, out=s)
        np.sqrt(s, out=L[j, j])
        np.divide(1.0, L[j, j], out=inv_diag[j])
        for i in range(j + 1, n):
            acc = A[i, j].copy()
            for k in range(j):
                np.multiply(L[i, k], L[j, k], out=tmp)
                acc -= tmp
            np.multiply(acc, inv_diag[j], out=L[i, j])
    y = np.empty((n, m))
    for i in range(n):
        acc = b[i].copy()
        for k in range(i):
            np.multiply(L[i, k], y[k], out=tmp)
            acc -= tmp
        np.multiply(acc, inv_diag[i], out=y[i])
    x = np.empty((n, m))
    for i in reversed(range(n)):
        acc = y[i].copy()
        for k in range(i + 1, n):
            np.multiply(L[k, i], x[k], out=tmp)
            acc -= tmp
        np.multiply(acc, inv_diag[i], out=x[i])
    return np.ascontiguousarray(x.T)


def _project(kin: _Kin, q: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Into the limits, q (m, n): a revolute joint outside moves to its
    2*pi-equivalent inside (:func:`sandbox.limits.shift_into_range`), else
    every joint is clipped."""
    outside = (q < kin.lo) | (q > kin.hi)
    if not outside.any():
        return q
    if kin.revolute.any():
        shifted, _ = shift_into_range(q, kin.lo, kin.hi)
        q = np.where(kin.revolute, shifted, q)
    return np.clip(q, kin.lo, kin.hi)


def _jump(kin: _Kin, q: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """q (m, n) with every revolute joint held at a limit moved to its other limit.

    A revolute joint with less than a turn of range has a gap between its
    limits that the arm cannot cross: a start that needs the joint a little
    past ``hi`` stalls there, though the target may be solved just past
    ``lo`` (the same angle, the long way round).  Rows with no such joint
    come back unchanged.
    """
    held = kin.bounded & kin.revolute
    at_hi = held & (q >= kin.hi - AT_LIMIT_ATOL)
    at_lo = held & (q <= kin.lo + AT_LIMIT_ATOL)
    return np.where(at_hi, kin.lo, np.where(at_lo, kin.hi, q))
