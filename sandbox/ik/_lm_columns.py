"""Numeric IK kernels on columns: (., m) arrays with the rows m last.

Owns FK and the Jacobian (:func:`_fk_jac_cols`), the pose error
(:func:`_log_error_cols`), the normal-equations solve (:func:`_spd_solve_cols`)
and the joint-limit handling of a step (:func:`_limit_step_cols`,
:func:`_project_cols`) in the layout the batch iteration
(``sandbox.ik._lm_numpy_batch``) keeps.  The same kernels for (m, n) batches
are in ``sandbox.ik._lm_kernels``; tested against the public FK, Jacobian and
pose error in ``tests/unit/test_ik_numeric_kernels.py``.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from sandbox.dh import cos_sin
from sandbox.ik._lm_kernels import (
    _VEE_MINUS,
    _VEE_PLUS,
    _far_rotation,
    _Kin,
    _spd_solve,
)
from sandbox.limits import LIMIT_ATOL, TWO_PI, shift_into_range

# -- the same kernels on columns: (., m) arrays, rows m last -------------------
# The batch iteration (sandbox.ik._lm_numpy_batch._solve) keeps every quantity with
# the row axis last: q (n, m), e (6, m), frames as columns x, y, z, p of shape
# (4, 3, m), J (n, 6, m).  Then each numpy call works on contiguous rows and
# no layout copies are needed between FK, the error and the step; a few
# rows cost about as much as many (numpy's cost per call dominates), so the
# kernels below are written for few calls.


#: Below this many rows, :func:`_fk_jac_cols` chains 4x4 link matrices
#: (:func:`_fk_jac_few`), from it on it updates frame columns
#: (:func:`_fk_jac_many`).  Measured (7-joint arm, median of timeit runs of
#: both forms in turns in one process): 1 row 34 us against 96 us, 16 rows
#: 52 against 106, 64 rows 148 against 184, about equal near 128 (a Panda:
#: 185 against 244 us at 64, 290 against 284 at 128), 1000 rows 3.4 ms
#: against 0.6 ms (numpy's stacked matmul calls BLAS once per 4x4 matrix).
#: 64 keeps the few-row form where it wins on every arm measured.
FEW_ROWS = 64


def _fk_jac_cols(
    kin: _Kin, q: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Tool frame columns F (4, 3, m) and Jacobian J (n, 6, m) at q (n, m).

    :func:`_fk_jac` on columns, in one of two forms that give the same
    result to rounding: few rows cost about as much as many (numpy's cost
    per call dominates), so few rows take the form with the fewest calls.
    """
    if q.shape[1] < FEW_ROWS:
        return _fk_jac_few(kin, q)
    return _fk_jac_many(kin, q)


def _fk_jac_few(
    kin: _Kin, q: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """:func:`_fk_jac_cols` as the textbook product of 4x4 link matrices.

    Two numpy calls build every link matrix of every row (each is linear in
    ``[1, cos theta, sin theta]``, ``_Kin.link_coef``) and one stacked
    matmul per link chains them: about 25 + n calls in all, against about 100
    for the frame-column updates of :func:`_fk_jac_many`, whose cost per
    element is lower (it skips the zeros and ones of the 4x4 matrices).
    """
    n, m = q.shape
    if kin.any_flip:  # the joint value is -q for a flipped joint
        q = q * kin.sign[:, None]
    w = np.empty((n, m, 3))  # [1, cos theta, sin theta] of each link and row
    w[..., 0] = 1.0
    w[..., 1], w[..., 2] = cos_sin(q + kin.theta_col)
    for j in range(n):
        if not kin.revolute_list[j]:  # [1, d - d0, 0]
            w[j, :, 1] = q[j]
            w[j, :, 2] = 0.0
    A = (w @ kin.link_coef).reshape(n, m, 4, 4)
    T = np.empty((n + 1, m, 4, 4))  # the frames 0..n of every row
    T[0] = kin.base
    for i in range(n):
        np.matmul(T[i], A[i], out=T[i + 1])
    tool = T[n] if kin.table.tool_is_identity else T[n] @ kin.tool
    joints = T[:n] if kin.axis_first else T[1:]
    Z = joints[..., :3, 2]  # (n, m, 3): joint axes and origins
    r = tool[:, :3, 3] - joints[..., :3, 3]
    J = np.empty((n, 6, m))
    Jt = J.transpose(0, 2, 1)
    # z x r = eps : (z r^T), one product and one matmul (2 calls, not 8)
    zr = (Z[..., :, None] * r[..., None, :]).reshape(n, m, 9)
    np.matmul(zr, _LEVI_CIVITA, out=Jt[..., :3])
    Jt[..., 3:] = Z
    _joint_kinds(kin, J, Z.transpose(0, 2, 1))
    return np.ascontiguousarray(tool[:, :3].transpose(2, 1, 0)), J


def _joint_kinds(
    kin: _Kin, J: npt.NDArray[np.float64], Z: npt.NDArray[np.float64]
) -> None:
    """Jacobian columns J (n, 6, m) of prismatic joints ``[z_j; 0]`` (Z: the
    joint axes (n, 3, m)), and of flipped ones negated, in place."""
    for j in range(kin.n):
        if not kin.revolute_list[j]:
            J[j, :3] = Z[j]
            J[j, 3:] = 0.0
    if kin.any_flip:
        J *= kin.sign[:, None, None]


def _fk_jac_many(
    kin: _Kin, q: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """:func:`_fk_jac_cols` by elementary transforms on frame columns.

    A rotation about z updates the pair (x, y)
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
    _joint_kinds(kin, J, Z)
    return F, J


#: The Levi-Civita symbol as a (9, 3) matrix: (a x b)_i = sum_jk eps_ijk a_j b_k
#: is ``(a b^T).ravel() @ _LEVI_CIVITA``; its entries are 0 and +-1, so the
#: result has the bits of ``a1 b2 - a2 b1``.
_EPS = np.zeros((3, 3, 3))
for _i, _j, _k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
    _EPS[_i, _j, _k], _EPS[_i, _k, _j] = 1.0, -1.0
_LEVI_CIVITA = _EPS.transpose(1, 2, 0).reshape(9, 3)

#: Cyclic index shifts (1, 2, 0) and (2, 0, 1): a x b = a1 b2 - a2 b1.
_CYC1 = np.array([1, 2, 0])
_CYC2 = np.array([2, 0, 1])


def _log_error_cols(
    F: npt.NDArray[np.float64], Ft: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """:func:`_log_error` on columns: F, Ft (4, 3, m) (x, y, z, p); e (6, m).

    The halves of :func:`_log_error` are left out (``v = 2 sin(angle) axis``,
    ``c = 2 cos(angle)``): scaling by 2 is exact, so the angle and the error
    come out the same, with two numpy calls fewer.
    """
    m = F.shape[2]
    e = np.empty((6, m))
    np.subtract(Ft[3], F[3], out=e[:3])
    # R_t R^T: entry (a, b) is sum_k R_t[a, k] R[b, k], and R[:, k] is F[k]
    Rf = np.einsum("kar,kbr->abr", Ft[:3], F[:3]).reshape(9, m)
    vee = Rf.take(_VEE_COLS, axis=0)
    v = vee[:3] - vee[3:]
    s = np.sqrt(np.einsum("ij,ij->j", v, v))
    c = Rf[::4].sum(axis=0) - 1.0
    angle = np.arctan2(s, c)
    # angle / s with s floored: at s = 0 the angle is 0 (or pi, taken below)
    # and so is v, as with a masked divide, which costs two calls more
    np.multiply(v, angle / np.maximum(s, _SIN_FLOOR), out=e[3:])
    far = np.flatnonzero(c < 0.0)
    if len(far):
        R = np.ascontiguousarray(Rf[:, far].T).reshape(-1, 3, 3)
        w = _far_rotation(R, 0.5 * c[far], 0.5 * v[:, far].T, angle[far])
        e[3:, far] = w.T
    return e


#: Floor of ``2 sin(angle)`` in the division by it (below it, v is as small).
_SIN_FLOOR = 1e-300
#: R21, R02, R10 then R12, R20, R01 (flat indices): v = vee(R - R^T).
_VEE_COLS = np.concatenate((_VEE_PLUS, _VEE_MINUS))


def _spd_solve_cols(
    H: npt.NDArray[np.float64], g: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """:func:`_spd_solve` on columns: H (n, n, m), g (n, m); h (n, m)."""
    return _spd_solve(H.transpose(2, 0, 1), g.T).T


def _limit_step_cols(
    kin: _Kin,
    q: npt.NDArray[np.float64],
    h: npt.NDArray[np.float64],
    H: npt.NDArray[np.float64],
    g: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]:
    """Redo LM steps that leave the limits: blocked joints stop at their limit.

    An active-set step (as in bound-constrained least squares): a joint whose
    step would cross a limit it cannot wrap around moves to the limit and is
    then held, and the other joints are re-solved for the remaining error
    ``e - J_blocked dq_blocked``.  Clipping the plain step instead would
    leave the free joints doing the wrong share of the work, and a start would
    stall against the limit.  On columns: q, h (n, m), H = J^T J + lam I
    (n, n, m) and g = J^T e (n, m), the step's normal equations.

    As ``sandbox.ik._lm_one._limit_step_one``: the free joints' right-hand
    side ``J_f^T (e - J d)`` is ``(g - H d)_f`` (d: the blocked joints'
    steps, H's diagonal does not meet them), and their system is the full
    one with the blocked rows and columns zeroed (those unknowns come out 0),
    so J is not needed.  Measured (7 joints, 8 in 10 rows blocked) against
    the re-solve from J's products: 16 rows 87 us against 127 us, 1000 rows
    1.0 ms against 2.8 ms, 10000 rows 11 ms against 31 ms.
    """
    target = q + h
    viol = (target < kin.stop_lo_col) | (target > kin.stop_hi_col)
    blocked = viol.any(axis=0)
    cols = np.flatnonzero(blocked)
    if not len(cols):
        return h
    # when most rows are blocked, solving all is cheaper than gathering them
    few = 2 * len(cols) <= len(h[0])
    if few:
        viol, target, q = viol[:, cols], target[:, cols], q[:, cols]
        H, g = H.take(cols, axis=2), g.take(cols, axis=1)
    free = np.where(viol, 0.0, 1.0)
    d = np.where(viol, _clip_cols(kin, target) - q, 0.0)
    rhs = (g - np.einsum("ijr,jr->ir", H, d)) * free
    Hf = H * (free[:, None] * free[None, :])
    _diagonal(Hf)[...] += viol  # 1 when blocked: those unknowns come out 0
    step = _spd_solve_cols(Hf, rhs) + d
    if not few:
        return np.where(blocked, step, h)
    h = h.copy()
    h[:, cols] = step
    return h


def _diagonal(H: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """The diagonals of H (n, n, m) as a writable (n, m) view, whatever H's
    memory layout (a reshape would copy a non-contiguous H, and a write into
    the copy would be lost)."""
    return np.einsum("iir->ir", H)


#: [rad] Margin of :func:`_project_cols`'s test for values that may have a
#: 2*pi-equivalent within the limits (wider than LIMIT_ATOL and rounding).
_WRAP_MARGIN = 1e-9


def _project_cols(kin: _Kin, q: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """``sandbox.ik._lm_kernels._project`` on columns, q (n, m).

    Two shortcuts give ``_project``'s result with fewer numpy calls (6 to 10
    against about 35).  A joint that a blocked step put on its limit may
    land a rounding error past it, which ``_project`` clips (it is within
    ``LIMIT_ATOL``).  And a value past ``hi`` has its 2*pi-equivalent inside
    only if it is above ``lo + 2 pi`` (past ``lo``: below ``hi - 2 pi``), up
    to ``LIMIT_ATOL``; a value short of that (by a far wider margin) is
    clipped too.  Free joints re-solved after a blocked one often land a
    little past their limits, so this is common (about 4 steps in 10 of the
    one-target probe).
    """
    outside = (q < kin.lo_col) | (q > kin.hi_col)
    if not outside.any():
        return q
    if not kin.any_wraps:  # a joint with over a turn of range defeats both
        clipped = _clip_cols(kin, q)
        if np.abs(q - clipped).max() <= LIMIT_ATOL:
            return clipped
        reach = TWO_PI - _WRAP_MARGIN
        if not ((q >= kin.lo_col + reach) | (q <= kin.hi_col - reach)).any():
            return clipped
    shifted, _ = shift_into_range(q, kin.lo_col, kin.hi_col)
    if kin.any_prismatic:
        shifted = np.where(kin.revolute_col, shifted, q)
    return _clip_cols(kin, shifted)


def _clip_cols(kin: _Kin, q: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """q (n, m) clipped onto the limits: ``np.clip``'s result through two
    ufunc calls, 4.5 us on 16 rows against 6 us (its Python layers)."""
    return np.minimum(np.maximum(q, kin.lo_col), kin.hi_col)
