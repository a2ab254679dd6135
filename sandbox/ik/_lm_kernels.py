"""Kinematics kernels of the numeric IK solver (trusted inputs, no checks).

Owns the arm's constants in the form the solver reads them (:class:`_Kin`),
FK and the geometric Jacobian on frame columns for (m, n) batches
(:func:`_fk_jac`) and for one configuration (:func:`_fk_jac_one`), the
pose error ``[p_t - p; log(R_t R^T)]`` (:func:`_log_error`,
:func:`_log_error_one`), the symmetric positive definite solve of the
Levenberg-Marquardt normal equations (:func:`_spd_solve`), and the joint-limit
handling of a step (:func:`_limit_step_cols`, :func:`_project`).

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
from scipy.linalg.lapack import dposv as _dposv

from sandbox.dh import (
    DHRobot,
    LinkTable,
    as_matrix,
    cos_sin,
    frames_single,
    tool_single,
)
from sandbox.limits import shift_into_range, shift_row_into_range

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


def _kin(robot: DHRobot) -> _Kin:
    table = robot.table
    d, theta = table.d, table.theta
    revolute = ~table.prismatic
    qlim = robot.qlim
    bounded = ~revolute | (qlim[:, 1] - qlim[:, 0] < 2 * math.pi)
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
        wraps=revolute & (qlim[:, 1] - qlim[:, 0] > 2 * math.pi),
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
    )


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


# -- the same kernels on columns: (., m) arrays, rows m last -------------------
# The batch iteration (sandbox.ik._lm_numpy._solve) keeps every quantity with
# the row axis last: q (n, m), e (6, m), frames as columns x, y, z, p of shape
# (4, 3, m), J (n, 6, m).  Then each numpy call works on contiguous rows and
# no layout copies are needed between FK, the error and the step; a few
# rows cost about as much as many (numpy's cost per call dominates), so the
# kernels below are written for few calls.


def _fk_jac_cols(
    kin: _Kin, q: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Tool frame columns F (4, 3, m) and Jacobian J (n, 6, m) at q (n, m).

    :func:`_fk_jac` on columns.  A rotation about z updates the pair (x, y)
    at once: ``[x; y] <- c [x; y] + [s; -s] [y; x]`` (and likewise (y, z)
    for the twist about x), three numpy calls instead of six.
    """
    n, m = q.shape
    if kin.any_flip:  # the joint value is -q for a flipped joint
        q = q * kin.sign[:, None]
    if kin.any_prismatic:  # a prismatic joint keeps its fixed theta
        ang = np.where(kin.revolute_col, q, 0.0) + kin.theta_col
    else:
        ang = q + kin.theta_col
    c_all, s_all = cos_sin(ang)
    s_pm = np.stack((s_all, -s_all), axis=1)[:, :, None]  # (n, 2, 1, m)
    P = np.empty((4, 3, m))  # the moving frame's columns x, y, z, p
    P[:] = kin.base_cols
    ZO = np.empty((n, 2, 3, m))  # axis z and origin p of each joint
    standard = kin.axis_first
    for i, (a, ca, _, twist, z_offset) in enumerate(kin.link_constants):
        if standard:
            ZO[i] = P[2:]
        else:
            if twist:
                np.add(P[1:3] * ca, P[2:0:-1] * kin.twist_pm[i], out=P[1:3])
            if a != 0.0:
                P[3] += a * P[0]
        np.add(P[:2] * c_all[i], P[1::-1] * s_pm[i], out=P[:2])
        if z_offset:
            d = q[i] + kin.d0[i] if not kin.revolute_list[i] else kin.d_const[i]
            P[3] += d * P[2]
        if not standard:
            ZO[i] = P[2:]
        else:
            if a != 0.0:
                P[3] += a * P[0]
            if twist:
                np.add(P[1:3] * ca, P[2:0:-1] * kin.twist_pm[i], out=P[1:3])
    # the tool: column j of [x y z p] @ tool is sum_k tool[k, j] P[k]
    F = P
    if not kin.table.tool_is_identity:
        F = (kin.tool.T @ P.reshape(4, 3 * m)).reshape(4, 3, m)
    # columns [z_j x (p - o_j); z_j] of every joint at once
    Z = ZO[:, 0]
    r = F[3] - ZO[:, 1]
    J = np.empty((n, 6, m))
    np.multiply(Z.take(_CYC1, axis=1), r.take(_CYC2, axis=1), out=J[:, :3])
    J[:, :3] -= Z.take(_CYC2, axis=1) * r.take(_CYC1, axis=1)
    J[:, 3:] = Z
    for j in range(n):
        if not kin.revolute_list[j]:  # prismatic: [z_j; 0]
            J[j, :3] = Z[j]
            J[j, 3:] = 0.0
    if kin.any_flip:
        J *= kin.sign[:, None, None]
    return F, J


#: Cyclic index shifts (1, 2, 0) and (2, 0, 1): a x b = a1 b2 - a2 b1.
_CYC1 = np.array([1, 2, 0])
_CYC2 = np.array([2, 0, 1])


def _log_error_cols(
    F: npt.NDArray[np.float64], Ft: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """:func:`_log_error` on columns: F, Ft (4, 3, m) (x, y, z, p); e (6, m)."""
    m = F.shape[2]
    e = np.empty((6, m))
    np.subtract(Ft[3], F[3], out=e[:3])
    # R_t R^T: entry (a, b) is sum_k R_t[a, k] R[b, k], and R[:, k] is F[k]
    Rf = np.einsum("kar,kbr->abr", Ft[:3], F[:3]).reshape(9, m)
    v = 0.5 * (Rf.take(_VEE_PLUS, axis=0) - Rf.take(_VEE_MINUS, axis=0))
    s = np.sqrt(np.einsum("ij,ij->j", v, v))
    c = 0.5 * (Rf[::4].sum(axis=0) - 1.0)
    angle = np.arctan2(s, c)
    np.multiply(v, np.divide(angle, s, out=np.ones(m), where=s > 0.0), out=e[3:])
    far = np.flatnonzero(c < 0.0)
    if len(far):
        R = np.ascontiguousarray(Rf[:, far].T).reshape(-1, 3, 3)
        e[3:, far] = _far_rotation(R, c[far], v[:, far].T, angle[far]).T
    return e


def _spd_solve_cols(
    H: npt.NDArray[np.float64], g: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """:func:`_spd_solve` on columns: H (n, n, m), g (n, m); h (n, m)."""
    return _spd_solve(H.transpose(2, 0, 1), g.T).T


def _limit_step_cols(
    kin: _Kin,
    q: npt.NDArray[np.float64],
    h: npt.NDArray[np.float64],
    J: npt.NDArray[np.float64],
    e: npt.NDArray[np.float64],
    lam: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]:
    """Redo LM steps that leave the limits: blocked joints stop at their limit.

    An active-set step (as in bound-constrained least squares): a joint whose
    step would cross a limit it cannot wrap around moves to the limit and is
    then held, and the other joints are re-solved for the remaining error
    ``e - J_blocked dq_blocked``.  Clipping the plain step instead would
    leave the free joints doing the wrong share of the work, and a start would
    stall against the limit.  On columns: q, h (n, m), J (n, 6, m), e (6, m),
    lam (m,).
    """
    target = q + h
    viol = kin.bounded_col & ((target < kin.lo_col) | (target > kin.hi_col))
    cols = np.flatnonzero(viol.any(axis=0))
    if not len(cols):
        return h
    v = viol[:, cols]
    d = np.where(v, np.clip(target[:, cols], kin.lo_col, kin.hi_col) - q[:, cols], 0.0)
    Jf = J[..., cols]
    e_left = e[:, cols] - np.einsum("jkr,jr->kr", Jf, d)
    Jf *= ~v[:, None, :]  # Jf is a copy (fancy index): hold the blocked joints
    g = np.einsum("ikr,kr->ir", Jf, e_left)
    H = np.einsum("ikr,jkr->ijr", Jf, Jf)
    H.reshape(kin.n * kin.n, -1)[:: kin.n + 1] += lam[cols]
    h = h.copy()
    h[:, cols] = _spd_solve_cols(H, g) + d
    return h


def _project_cols(kin: _Kin, q: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """:func:`_project` on columns, q (n, m)."""
    outside = (q < kin.lo_col) | (q > kin.hi_col)
    if not outside.any():
        return q
    return _project(kin, q.T).T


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
    # R_t R^T: only the trace and the skew part are needed
    r00 = a0 * x0 + b0 * y0 + c0 * z0
    r11 = a1 * x1 + b1 * y1 + c1 * z1
    r22 = a2 * x2 + b2 * y2 + c2 * z2
    c = 0.5 * (r00 + r11 + r22 - 1.0)
    if c < 0.0:  # beyond pi/2: the careful way (rare, numpy)
        T = np.array(tool + [0.0, 0.0, 0.0, 1.0]).reshape(1, 4, 4)
        Tt = np.array(target + [0.0, 0.0, 0.0, 1.0]).reshape(1, 4, 4)
        return _log_error(T, Tt)[0].tolist()
    r21 = a2 * x1 + b2 * y1 + c2 * z1
    r12 = a1 * x2 + b1 * y2 + c1 * z2
    r02 = a0 * x2 + b0 * y2 + c0 * z2
    r20 = a2 * x0 + b2 * y0 + c2 * z0
    r10 = a1 * x0 + b1 * y0 + c1 * z0
    r01 = a0 * x1 + b0 * y1 + c0 * z1
    vx, vy, vz = 0.5 * (r21 - r12), 0.5 * (r02 - r20), 0.5 * (r10 - r01)
    s = math.sqrt(vx * vx + vy * vy + vz * vz)
    f = math.atan2(s, c) / s if s > 0.0 else 1.0
    return [t0 - p0, t1 - p1, t2 - p2, f * vx, f * vy, f * vz]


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
    """:func:`_limit_step_cols` for one configuration, from ``J^T J`` and ``g = J^T e``.

    The free joints' right-hand side ``J_f^T (e - J d)`` is ``(g - J^T J d)_f``
    (d: the blocked joints' steps to their limits), so J itself is not needed.
    The free joints' system is solved as the full n x n one with the blocked
    rows and columns zeroed (their unknowns come out 0), as the compiled
    kernel does: one LAPACK call and no index gathering.
    """
    d, free = [], []
    for qi, hi_, lo, hi, bounded in zip(
        q, h, kin.lo_list, kin.hi_list, kin.bounded_list, strict=True
    ):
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
