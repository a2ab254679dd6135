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
    _project,
    _spd_solve,
)

# -- the same kernels on columns: (., m) arrays, rows m last -------------------
# The batch iteration (sandbox.ik._lm_numpy_batch._solve) keeps every quantity with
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
