"""Compiled closed-form IK for large batches (optional, needs Numba).

The numpy path of :func:`sandbox.ik.closed_form.analytic_batch` is the
reference and the default.  When :func:`sandbox.accel.wanted` says so,
batches of at least :data:`sandbox.accel.MIN_BATCH` targets go through
:func:`solve_batch`, a loop over targets that repeats the steps of
:mod:`sandbox.ik.closed_form` (same names, same elementary operations in the
same order) and its ``_finish`` (duplicates, offsets, joint limits), filling
the same 8 branch slots, and its ``_rigid`` test of each target (the caller
falls back to ``check_pose`` for the message).  Like the reference, it takes
one arctangent for two branches wherever an exact identity allows: the second
shoulder root, the mirrored elbow and the flipped wrist (see ``_shoulder``,
``_planar_2r``, ``_opposite``); about 20 libm ``atan2`` calls per UR target
(was 25 before those identities), at ~20 ns each most of the kernel's time.

It calls libm like :func:`sandbox.ik.closed_form.analytic` does, and equals it
to 1e-13 on every target.  numpy's SIMD ``arctan2`` and ``hypot`` differ from
libm by an ulp on some inputs, so against the numpy batch the two agree to
1e-13 away from singularities and to about 1e-14 / distance near one; on an
exact wrist singularity the free angle can differ (both are valid; see
tests/unit/test_ik_closed_form_numba.py).

Numba is imported on the first large batch; the kernel is cached on disk
(``cache=True``).  The derivation and its references (Hawkins 2013 for the UR
layout; Pieper 1968, Craig ch. 4, Siciliano sec. 2.12 for the spherical
wrist) are in :mod:`sandbox.ik.closed_form`; only the step names are repeated
here.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from sandbox import accel
from sandbox._jit import njit_cached
from sandbox.ik._geometry import (
    _REACH_FLOOR_M2,
    DUPLICATE_ATOL,
    LIMIT_SLACK,
    REACH_RTOL,
    SNAP_RTOL,
    TAU,
    Geometry,
)
from sandbox.spatial import ORTHONORMAL_ATOL

# Layout of the ``consts`` vector handed to the kernel.
_A, _D = 0, 6
_SA1, _CA2, _SA3, _CA3, _SA4, _SA5, _H, _L3, _PHI3 = range(12, 21)
_OFFSET, _LO, _HI = 21, 27, 33
_TOL = 39
_N_CONSTS = 40


def _elbow_py(X, Y, a2, L3):
    """``closed_form._elbow`` (the law of cosines) and the angles of
    ``_planar_2r`` for both k3 (by the oddness of atan2): returns
    (reachable, psi, inner, beta) for the point (X, Y) and links a2, L3."""
    c = (X * X + Y * Y - a2 * a2 - L3 * L3) / (2.0 * a2 * L3)
    if not abs(c) <= 1.0 + REACH_RTOL:
        return False, 0.0, 0.0, 0.0
    if abs(c) >= 1.0 - SNAP_RTOL:
        c = math.copysign(1.0, c)
    s_abs = np.sqrt(max(1.0 - c * c, 0.0))
    psi = math.atan2(Y, X)
    inner = math.atan2(L3 * s_abs, a2 + L3 * c)
    beta = math.atan2(s_abs, c)
    return True, psi, inner, beta


#: What _solve_py calls the elbow by: the plain function until _build()
#: compiles it (a kernel binds the compiled callee when it is compiled).
_elbow = _elbow_py


def _solve_py(M, consts, ur, limited, q_out, valid_out, dropped_out, rigid_out):
    """All 8 slots of every target M (m, 4, 4) into q_out, valid_out, dropped_out.

    One function on purpose: split into helpers inlined by Numba (tried: the
    steps as float-in, tuple-out helpers, then also the duplicate and limit
    passes), the same operations and bit-identical results ran 7-20% slower
    per target (UR5, Puma 560; CPU time, interleaved A/B against this code).
    The steps are named in comments after their closed_form counterparts.

    ``q_out`` (m, 8, 6), ``valid_out`` (m, 8) and ``dropped_out`` (m,) must
    come zeroed.  Slot ``4 i_shoulder + 2 i_1 + i_2`` as in closed_form.
    ``rigid_out`` (m,) says which targets pass closed_form._rigid.
    """
    a, d = consts[_A : _A + 6], consts[_D : _D + 6]
    sa1, ca2, sa3, ca3 = consts[_SA1], consts[_CA2], consts[_SA3], consts[_CA3]
    sa4, sa5, h, L3, phi3 = (
        consts[_SA4], consts[_SA5], consts[_H], consts[_L3], consts[_PHI3],
    )  # fmt: skip
    tol = consts[_TOL]
    a2 = a[1]
    theta = np.empty((8, 6))
    ok = np.zeros(8, dtype=np.bool_)
    signs = (1.0, -1.0)
    # the joint that tells siblings apart, per level (closed_form._LEVEL_JOINT)
    joints = (0, 4, 2) if ur else (0, 2, 4)
    for m in range(M.shape[0]):
        T = M[m]
        x0, x1, x2 = T[0, 0], T[1, 0], T[2, 0]
        y0, y1, y2 = T[0, 1], T[1, 1], T[2, 1]
        n0, n1, n2 = T[0, 2], T[1, 2], T[2, 2]
        p0, p1, p2 = T[0, 3], T[1, 3], T[2, 3]
        # closed_form._rigid
        gram = (
            abs(x0 * x0 + x1 * x1 + x2 * x2 - 1.0)
            + abs(y0 * y0 + y1 * y1 + y2 * y2 - 1.0)
            + abs(n0 * n0 + n1 * n1 + n2 * n2 - 1.0)
            + abs(x0 * y0 + x1 * y1 + x2 * y2)
            + abs(x0 * n0 + x1 * n1 + x2 * n2)
            + abs(y0 * n0 + y1 * n1 + y2 * n2)
        )
        det = (
            x0 * (y1 * n2 - y2 * n1)
            - x1 * (y0 * n2 - y2 * n0)
            + x2 * (y0 * n1 - y1 * n0)
        )
        last = abs(T[3, 0]) + abs(T[3, 1]) + abs(T[3, 2]) + abs(T[3, 3] - 1.0)
        rigid_out[m] = (
            gram <= tol and det > 0 and last <= tol and math.isfinite(p0 + p1 + p2)
        )
        ok[:] = False
        # _shoulder: joint 1, the same reachability for both roots
        r2 = p0 * p0 + p1 * p1
        disc, scale = r2 - h * h, r2 + h * h
        if not disc >= -REACH_RTOL * scale - _REACH_FLOOR_M2:
            continue
        if disc <= SNAP_RTOL * scale:
            disc = 0.0
        direction = math.atan2(p1, p0)
        y = -sa1 * h
        gamma_plus = math.atan2(y, np.sqrt(disc))
        for i1 in range(2):
            # the root -u mirrors +u
            gamma = gamma_plus if i1 == 0 else math.copysign(math.pi, y) - gamma_plus
            theta1 = direction - gamma
            c1, s1 = np.cos(theta1), np.sin(theta1)
            # _arm_point: the wrist centre, or o5, in frame 1
            X5 = p0 * c1 + p1 * s1 - a[0]
            Y5 = sa1 * (p2 - d[0])
            if ur:
                # _ur_wrist: the branch k5 = +1
                xbx, xby = x0 * c1 + x1 * s1, -x0 * s1 + x1 * c1
                ybx, yby = y0 * c1 + y1 * s1, -y0 * s1 + y1 * c1
                nbx, nby = n0 * c1 + n1 * s1, -n0 * s1 + n1 * c1
                t5 = math.atan2(math.hypot(nbx, n2), sa1 * ca2 * ca3 * sa4 * sa5 * nby)
                K = ca2 * ca3 * sa1 * sa4
                t6 = math.atan2(K * yby, -K * xby)
                c5, s5, c6, s6 = np.cos(t5), np.sin(t5), np.cos(t6), np.sin(t6)
                z4X, z4Y = sa5 * (s6 * xbx + c6 * ybx), sa1 * sa5 * (s6 * x2 + c6 * y2)
                ss = sa5 * s5
                x4X = c5 * (c6 * xbx - s6 * ybx) + ss * nbx
                x4Y = sa1 * (c5 * (c6 * x2 - s6 * y2) + ss * n2)
                WX, WY = d[4] * z4X + a[3] * x4X, d[4] * z4Y + a[3] * x4Y
                phi = math.atan2(x4Y, x4X)
                for i5 in range(2):
                    k5 = signs[i5]
                    X, Y = X5 - k5 * WX, Y5 - k5 * WY  # o3 = o5 -+ W
                    # _wrist_flip
                    t5k, t6k, phik = t5, t6, phi
                    if i5 == 1:
                        t5k = -t5
                        t6k = t6 - math.copysign(math.pi, t6)
                        phik = phi - math.copysign(math.pi, phi)
                    reachable, psi, inner, beta = _elbow(X, Y, a2, L3)
                    if not reachable:
                        continue
                    for i3 in range(2):
                        k3 = signs[i3]
                        t2 = psi - k3 * inner
                        t3 = ca2 * (k3 * beta - phi3)
                        t4 = ca2 * ca3 * (phik - t2 - ca2 * t3)  # _ur_theta4
                        j = 4 * i1 + 2 * i5 + i3
                        theta[j, 0], theta[j, 1], theta[j, 2] = theta1, t2, t3
                        theta[j, 3], theta[j, 4], theta[j, 5] = t4, t5k, t6k
                        ok[j] = True
                continue
            reachable, psi, inner, beta = _elbow(X5, Y5, a2, L3)
            if not reachable:
                continue
            for i3 in range(2):
                k3 = signs[i3]
                # _planar_2r (atan2 is odd: atan2(k3 |.|, .) = k3 atan2(|.|, .))
                t2 = psi - k3 * inner
                t3 = ca2 * (k3 * beta - phi3)
                # _sw_wrist: R_3_6 = R_0_3^T R, then ZYZ-like angles (k5 = +1)
                t23 = t2 + ca2 * t3
                c23, s23 = np.cos(t23), np.sin(t23)
                cg, sg = ca2 * ca3, ca2 * sa3
                # to_frame3 of the z column (n) and of the x column (e)
                v0 = n0 * c1 + n1 * s1
                v1 = -n0 * s1 + n1 * c1
                w1, w2 = sa1 * n2, -sa1 * v1
                u0, u1 = c23 * v0 + s23 * w1, -s23 * v0 + c23 * w1
                nx, ny, nz = u0, cg * u1 + sg * w2, -sg * u1 + cg * w2
                v0 = x0 * c1 + x1 * s1
                v1 = -x0 * s1 + x1 * c1
                w1, w2 = sa1 * x2, -sa1 * v1
                u0, u1 = c23 * v0 + s23 * w1, -s23 * v0 + c23 * w1
                ex, ey, ez = u0, cg * u1 + sg * w2, -sg * u1 + cg * w2
                t5 = math.atan2(math.hypot(nx, ny), -sa4 * sa5 * nz)
                t4 = math.atan2(sa5 * ny, sa5 * nx)
                c4, s4, c5, s5 = np.cos(t4), np.sin(t4), np.cos(t5), np.sin(t5)
                e0, e1 = c4 * ex + s4 * ey, -s4 * ex + c4 * ey
                t6 = math.atan2(-sa5 * sa4 * e1, c5 * e0 + s5 * sa4 * ez)
                for i5 in range(2):
                    t4k, t5k, t6k = t4, t5, t6  # _wrist_flip
                    if i5 == 1:
                        t4k = t4 - math.copysign(math.pi, t4)
                        t5k = -t5
                        t6k = t6 - math.copysign(math.pi, t6)
                    j = 4 * i1 + 2 * i3 + i5
                    theta[j, 0], theta[j, 1], theta[j, 2] = theta1, t2, t3
                    theta[j, 3], theta[j, 4], theta[j, 5] = t4k, t5k, t6k
                    ok[j] = True
        # _finish: the second of two sibling duplicates goes
        valid = valid_out[m]
        valid[:] = ok
        for level in range(3):
            bit, jt = 4 >> level, joints[level]
            for i in range(8):
                if i & bit or not (ok[i] and ok[i | bit]):
                    continue
                same = True
                for jj in (jt, 0, 1, 2, 3, 4, 5):  # screen on jt first
                    x = theta[i, jj] - theta[i | bit, jj]
                    x = x + np.rint(x * (1.0 / TAU)) * -TAU  # closed_form._wrap
                    if abs(x) > DUPLICATE_ATOL:
                        same = False
                        break
                if same:
                    valid[i | bit] = False
        # offsets, wrap, then the 2 pi-equivalent within the limits
        for i in range(8):
            if not valid[i]:
                continue
            inside = True
            q = q_out[m, i]
            for jj in range(6):
                x = theta[i, jj] - consts[_OFFSET + jj]
                x = x + np.rint(x * (1.0 / TAU)) * -TAU  # closed_form._wrap
                if limited[jj]:
                    lo, hi = consts[_LO + jj], consts[_HI + jj]
                    if x < lo - LIMIT_SLACK:
                        x = x + TAU * np.ceil((lo - x) / TAU)
                    if x > hi + LIMIT_SLACK:
                        x = x - TAU * np.ceil((x - hi) / TAU)
                    if not (x >= lo - LIMIT_SLACK and x <= hi + LIMIT_SLACK):
                        inside = False
                    x = min(max(x, lo), hi)
                q[jj] = x
            if not inside:
                valid[i] = False
                dropped_out[m] += 1
                q[:] = 0.0


def _build() -> tuple[Any, list[Any]]:
    """Compile (or load from Numba's cache) the kernel, and warm it up."""
    global _elbow

    _elbow = njit_cached(_elbow_py, nogil=True)
    kernel = njit_cached(_solve_py, nogil=True)
    # Compile (or load from cache) now, so the first timing is honest.
    kernel(
        np.eye(4)[None], np.ones(_N_CONSTS), True, np.zeros(6, np.bool_),
        np.zeros((1, 8, 6)), np.zeros((1, 8), np.bool_), np.zeros(1, np.int64),
        np.zeros(1, np.bool_),
    )  # fmt: skip
    return kernel, [kernel, _elbow]


def _load() -> Any:
    return accel.load("ik.closed_form", "closed-form IK", _build)


def solve_batch(
    g: Geometry, M: npt.NDArray[np.float64]
) -> tuple[
    npt.NDArray[np.float64], npt.NDArray[np.bool_], npt.NDArray[np.int64],
    npt.NDArray[np.bool_],
]:  # fmt: skip
    """``_finish(g, *_theta_batch(g, M))`` compiled: q (m, 8, 6), valid, dropped,
    and which targets pass ``closed_form._rigid``."""
    kernel = _load()
    consts = np.zeros(_N_CONSTS)
    consts[_A : _A + 6] = g.a
    consts[_D : _D + 6] = g.d
    consts[_SA1 : _PHI3 + 1] = (
        g.sa1, g.ca2, g.sa3, g.ca3, g.sa4, g.sa5, g.h, g.L3, g.phi3,
    )  # fmt: skip
    consts[_OFFSET : _OFFSET + 6] = g.offset
    consts[_LO : _LO + 6] = g.qlim[:, 0]
    consts[_HI : _HI + 6] = g.qlim[:, 1]
    consts[_TOL] = ORTHONORMAL_ATOL
    limited = np.zeros(6, dtype=np.bool_)
    limited[list(g.limited)] = True
    m = M.shape[0]
    q = np.zeros((m, 8, 6))
    valid = np.zeros((m, 8), dtype=np.bool_)
    dropped = np.zeros(m, dtype=np.int64)
    rigid = np.empty(m, dtype=np.bool_)
    kernel(
        np.ascontiguousarray(M), consts, g.family == "ur", limited, q, valid, dropped,
        rigid,
    )  # fmt: skip
    if g.any_flip:  # back from the unflipped joint values (slots not valid stay 0)
        q *= g.sign
        q[~valid] = 0.0
    return q, valid, dropped, rigid
