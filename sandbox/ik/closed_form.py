"""Closed-form inverse kinematics: every solution, for two families of 6R arms.

Owns :func:`analytic` (one target, the contract's ``(k, n)`` array),
:func:`analytic_info` (the same with the number of solutions dropped by joint
limits), :func:`analytic_batch` (many targets, vectorized) and
:func:`classify_singularity`.  The family of an arm is decided from its
geometry by :func:`sandbox.ik._geometry.closed_form_family`, never from its
name; numeric IK lives in :mod:`sandbox.ik.numerical`.

Both families split the six joints into an *arm* that places a point and a
*wrist* that turns the tool about it (Pieper 1968):

* **Spherical wrist** (Puma 560, ABB IRB 140, KUKA KR): axes 4, 5, 6 meet in
  the wrist centre ``W``, so ``W`` depends on joints 1-3 only.  Joint 1 comes
  from the constant distance ``h`` of ``W`` along axis 2 (two roots:
  shoulder left/right), joints 2-3 from a planar 2R arm (elbow up/down), and
  joints 4-6 are Euler-like angles of ``R_3_6`` (wrist flip).  Craig,
  *Introduction to Robotics*, ch. 4; Siciliano et al., *Robotics: Modelling,
  Planning and Control*, sec. 2.12.
* **UR layout** (UR3/5/10, e-series): axes 2, 3, 4 are parallel.  The point
  ``o5`` where axes 5 and 6 meet lies at the constant distance ``h`` along
  them (joint 1), the tool z axis makes the angle ``theta5`` with them
  (joint 5), the direction of the parallel axes seen from the tool gives
  joint 6, and what is left is a planar 3R arm (joints 2, 3, 4).  Hawkins,
  *Analytic Inverse Kinematics for the Universal Robots UR-5/UR-10 Arms*,
  2013.

Every angle is a two-argument arctangent of quantities that are exact in the
target, so that nothing is lost near singularities (``arccos(1 - 1e-17)``
would be).  Singular targets give valid representatives: the free angle is
whatever the arctangent of the (zero) arguments returns, and the remaining
angles are solved for it.

Branch order: ``index = 4 i_shoulder + 2 i_1 + i_2`` with
``(i_1, i_2) = (i_elbow, i_wrist)`` for the spherical wrist and
``(i_wrist, i_elbow)`` for the UR layout, ``i = 0`` for the ``+`` root.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from sandbox._checks import ORTHONORMAL_ATOL, check_pose, check_q
from sandbox.dh import DHRobot, _numba
from sandbox.errors import ShapeError
from sandbox.ik._geometry import Geometry, closed_form_family, geometry
from sandbox.limits import (
    LIMIT_ATOL,
    shift_into_range,
    shift_row_into_range,
    wrap_to_pi,
)

__all__ = [
    "analytic",
    "analytic_info",
    "analytic_batch",
    "AnalyticIK",
    "AnalyticBatch",
    "closed_form_family",
    "classify_singularity",
    "singularity_distances",
    "SINGULARITIES",
    "MAX_SOLUTIONS",
]

#: A 6R arm of these families has at most 8 inverse-kinematics solutions.
MAX_SOLUTIONS = 8

TAU = 2.0 * math.pi

#: [unitless] how far past +-1 the cosine of the elbow angle, or how far below
#: zero the shoulder discriminant (relative to r^2 + h^2), may be and still
#: count as reachable (then clamped).  Rounding of a reachable target
#: produces about 1e-16; clamping 1e-12 moves the tool by under 1e-12 m.
REACH_RTOL = 1e-12
# [m^2] absolute floor of that test, for p on axis 1 with h = 0: clamping
# r^2 - h^2 = -1e-30 moves the point by at most sqrt(1e-30) = 1e-15 m.
_REACH_FLOOR_M2 = 1e-30
#: [unitless] inside the reachable range, an elbow cosine within this of +-1,
#: or a shoulder discriminant below this (relative to r^2 + h^2), is snapped
#: onto the singularity, so that its two branches become one solution instead
#: of two that differ by ~sqrt(eps) = 1.5e-8 rad, the noise of arccos there.
#: Snapping moves the tool by under 1e-13 m for arms up to a few metres.
SNAP_RTOL = 1e-13
#: [rad] two solutions whose joints all agree to this (modulo 2 pi) are one.
DUPLICATE_ATOL = 1e-9
#: [rad] a solution this far outside a joint limit is clipped onto it (the
#: project's one policy, :data:`sandbox.limits.LIMIT_ATOL`).
LIMIT_SLACK = LIMIT_ATOL

_MATH = SimpleNamespace(
    sin=math.sin,
    cos=math.cos,
    atan2=math.atan2,
    hypot=math.hypot,
    sqrt=math.sqrt,
    maximum=max,
    abs=abs,
    clip=lambda x, lo, hi: min(max(x, lo), hi),
    where=lambda cond, x, y: x if cond else y,
    copysign=math.copysign,
    isfinite=math.isfinite,
)
_NUMPY = SimpleNamespace(
    sin=np.sin,
    cos=np.cos,
    atan2=np.arctan2,
    hypot=np.hypot,
    sqrt=np.sqrt,
    maximum=np.maximum,
    abs=np.abs,
    clip=np.clip,
    where=np.where,
    copysign=np.copysign,
    isfinite=np.isfinite,
)

# Each step below works on Python floats (``xp = _MATH``, the fast single
# call) and on broadcasting numpy arrays (``xp = _NUMPY``, the batch), so the
# derivation is written once.  Signs ``k = +-1`` pick the branch.


# -- shared steps -----------------------------------------------------------
def _shoulder(g: Geometry, xp, px, py, k1):
    """Joint 1 from the point that stays at distance ``h`` along axis 2.

    The point ``p`` (wrist centre, or ``o5`` for the UR layout) seen in
    ``Rz(theta1)^T`` has y component ``-sa1 h``: ``-px sin(t1) + py cos(t1) =
    -sa1 h``.  With ``r^2 = px^2 + py^2`` its x component is ``u = +-sqrt(r^2 -
    h^2)``, and ``theta1 = atan2(py, px) - atan2(-sa1 h, u)`` (Hawkins' theta1
    step; with h = 0 it is Siciliano's ``atan2(py, px)`` and its opposite).
    The root ``-u`` mirrors ``u`` about the y axis, ``atan2(y, -u) =
    copysign(pi, y) - atan2(y, u)``, so one arctangent serves both.
    Unreachable when ``r < |h|``; ``u = 0`` is the shoulder singularity.
    """
    h = g.h
    r2 = px * px + py * py
    disc, scale = r2 - h * h, r2 + h * h
    ok = disc >= -REACH_RTOL * scale - _REACH_FLOOR_M2
    disc = xp.where(disc <= SNAP_RTOL * scale, 0.0, disc)
    y = -g.sa1 * h
    gamma = xp.atan2(y, xp.sqrt(disc))  # the root u >= 0
    gamma = xp.where(k1 > 0, gamma, xp.copysign(math.pi, y) - gamma)
    return xp.atan2(py, px) - gamma, ok


def _opposite(xp, angle, k):
    """``angle`` for ``k = +1``; for ``k = -1`` the opposite direction.

    ``atan2(-y, -x) = atan2(y, x) - copysign(pi, atan2(y, x))``, in [-pi, pi]
    like the arctangent it replaces.  The wrist flip (``theta5 -> -theta5``)
    negates the arguments of the arctangents that give joints 4 and 6, so
    their flipped values cost no second arctangent.
    """
    return angle - (0.5 - 0.5 * k) * xp.copysign(math.pi, angle)


def _elbow(g: Geometry, xp, X, Y):
    """The triangle of the planar 2R arm, for the elbow branch ``sin(beta) >= 0``.

    ``(X, Y) = Rz(t2) [(a2, 0) + Rz(beta) (L3, 0)]``, so by the law of cosines
    ``X^2 + Y^2 = a2^2 + L3^2 + 2 a2 L3 cos(beta)`` (Craig ch. 4; Siciliano
    sec. 2.12).  Returns the direction ``psi = atan2(Y, X)`` of the point, the
    inner angle of the triangle at joint 2, ``atan2(L3 |sin beta|, a2 + L3 cos
    beta)``, the elbow angle ``|beta|``, ``|sin(beta)|`` and whether the point
    is reachable (the cosine within +-1).  ``sin(beta) = 0``, the arm
    stretched or folded, is the elbow singularity.
    """
    a2, L3 = g.a[1], g.L3
    c = (X * X + Y * Y - a2 * a2 - L3 * L3) / (2.0 * a2 * L3)
    ok = xp.abs(c) <= 1.0 + REACH_RTOL
    c = xp.where(xp.abs(c) >= 1.0 - SNAP_RTOL, xp.copysign(1.0, c), c)
    s_abs = xp.sqrt(xp.maximum(1.0 - c * c, 0.0))
    inner = xp.atan2(L3 * s_abs, a2 + L3 * c)
    return xp.atan2(Y, X), inner, xp.atan2(s_abs, c), s_abs, ok


def _planar_2r(g: Geometry, psi, inner, beta_abs, k3):
    """Joints 2 and 3 for the elbow branch ``sin(beta) = k3 |sin(beta)|``.

    ``theta2`` is the direction ``psi`` to the point minus the inner angle of
    the triangle; the other branch mirrors the triangle about the line to the
    point, which negates both angles (atan2 is odd).  ``beta = ca2 theta3 +
    phi3`` (``phi3`` tilts the forearm when ``d4`` is not along it, as the
    Puma's ``a3`` does).
    """
    return psi - k3 * inner, g.ca2 * (k3 * beta_abs - g.phi3)


# -- the spherical wrist (Pieper) -----------------------------------------------
def _arm_point(g: Geometry, xp, p, theta1):
    """The planar coordinates of ``p`` in frame 1, where joints 2 and 3 turn.

    ``p`` is the wrist centre of the spherical wrist, ``o5`` of the UR layout.

    ``Rz(theta1)^T (W - o1)`` with ``o1 = (a1 cos t1, a1 sin t1, d1)``, then
    ``Rx(alpha1)^T`` turns ``(x, y, z)`` into ``(x, sa1 z, -sa1 y)``.
    """
    c1, s1 = xp.cos(theta1), xp.sin(theta1)
    X = p[0] * c1 + p[1] * s1 - g.a[0]
    Y = g.sa1 * (p[2] - g.d[0])
    return X, Y, c1, s1


def _sw_wrist(g: Geometry, xp, R, c1, s1, theta2, theta3):
    """Joints 4-6 from ``R_3_6 = R_0_3^T R = Rz(t4) Rx(a4) Rz(t5) Rx(a5) Rz(t6)``.

    With ``cos alpha4 = cos alpha5 = 0`` the z column of ``R_3_6`` is
    ``Rz(t4) (sa5 sin t5, 0, -sa4 sa5 cos t5)``: ``theta5`` from its length in
    the xy plane and its z, ``theta4`` from its direction (as for ZYZ Euler
    angles, Craig ch. 2).  ``theta6`` is then read from what remains of the x
    column, ``Rz(t6)`` alone, which stays exact when ``sin t5 = 0`` (the wrist
    singularity, where only ``t4 + t6`` matters).  Returns ``(theta4, theta5,
    theta6)`` of the branch ``k5 = +1``; the flipped wrist ``(t4 + pi, -t5, t6 +
    pi)`` gives the same ``R_3_6`` (Craig ch. 4), see :func:`_wrist_flip`.
    """
    sa1, sa4, sa5 = g.sa1, g.sa4, g.sa5
    # R_0_3 = Rz(t1) Rx(alpha1) Rz(t2 + ca2 t3) Rx(alpha2 + alpha3); the last
    # twist has cos = ca2 ca3 and sin = ca2 sa3 because alpha2 is 0 or pi.
    t23 = theta2 + g.ca2 * theta3
    c23, s23 = xp.cos(t23), xp.sin(t23)
    cg, sg = g.ca2 * g.ca3, g.ca2 * g.sa3

    def to_frame3(v):
        x0 = v[0] * c1 + v[1] * s1
        y0 = -v[0] * s1 + v[1] * c1
        w0, w1, w2 = x0, sa1 * v[2], -sa1 * y0
        u0, u1 = c23 * w0 + s23 * w1, -s23 * w0 + c23 * w1
        return u0, cg * u1 + sg * w2, -sg * u1 + cg * w2

    nx, ny, nz = to_frame3(R[2])  # z column of R_3_6
    ex, ey, ez = to_frame3(R[0])  # x column of R_3_6
    theta5 = xp.atan2(xp.hypot(nx, ny), -sa4 * sa5 * nz)
    theta4 = xp.atan2(sa5 * ny, sa5 * nx)
    c4, s4, c5, s5 = xp.cos(theta4), xp.sin(theta4), xp.cos(theta5), xp.sin(theta5)
    # x column through Rz(t4)^T, Rx(alpha4)^T, Rz(t5)^T, Rx(alpha5)^T = Rz(t6) e1
    t0, t1, t2 = c4 * ex + s4 * ey, -s4 * ex + c4 * ey, ez
    theta6 = xp.atan2(-sa5 * sa4 * t1, c5 * t0 + s5 * sa4 * t2)
    return theta4, theta5, theta6


# -- the UR layout (Hawkins 2013) ----------------------------------------------
def _ur_wrist(g: Geometry, xp, R, c1, s1):
    """Joints 5 and 6 for the wrist branch ``k5 = +1``, and what the wrist adds
    to the planar arm.

    Seen in ``Rz(theta1)^T`` (components ``b``) the parallel axes point along
    ``-sa1 y``.  The tool z axis ``n`` (axis 6) makes the angle ``theta5``
    with them: ``cos t5 = sa1 ca2 ca3 sa4 sa5 n_y`` and ``|sin t5| = hypot(n_x,
    n_z)`` (Hawkins' theta5 step).  Seen from the tool, the parallel axes are
    ``(sa4 sin t5 cos t6, -sa4 sin t5 sin t6, .)``, which gives ``theta6``
    (Hawkins' theta6 step; free when ``sin t5 = 0``, the wrist singularity).
    Knowing t5 and t6, axis 5 is ``z4 = sa5 (sin t6 x + cos t6 y)`` and ``x4 =
    cos t5 (cos t6 x - sin t6 y) + sa5 sin t5 n``.

    Walking back, ``o3 = o5 - d5 z4 - a4 x4 - d4 z3`` (Hawkins' theta3 step).
    ``z3`` is normal to the plane of joints 2-4 (frame 1, where a vector ``v``
    has the coordinates ``(v_bx, sa1 v_z)``), so there ``o3 = o5 - W`` with
    ``W`` the image of ``d5 z4 + a4 x4``; ``phi``, the direction of ``x4`` in
    that plane, is ``theta2 + ca2 theta3 + ca2 ca3 theta4``.

    The other branch, ``-theta5``, turns ``theta6`` by pi (the sign of ``sin
    t5`` flips both arguments of its arctangent), which negates ``z4`` and
    ``x4``: ``-W``, and ``phi`` turned by pi (:func:`_wrist_flip`).
    """
    sa1, sa5 = g.sa1, g.sa5
    x, y, n = R  # c1, s1: cos and sin of theta1
    xbx, xby = x[0] * c1 + x[1] * s1, -x[0] * s1 + x[1] * c1
    ybx, yby = y[0] * c1 + y[1] * s1, -y[0] * s1 + y[1] * c1
    nbx, nby = n[0] * c1 + n[1] * s1, -n[0] * s1 + n[1] * c1
    theta5 = xp.atan2(xp.hypot(nbx, n[2]), sa1 * g.ca2 * g.ca3 * g.sa4 * sa5 * nby)
    K = g.ca2 * g.ca3 * sa1 * g.sa4
    theta6 = xp.atan2(K * yby, -K * xby)
    c5, s5, c6, s6 = xp.cos(theta5), xp.sin(theta5), xp.cos(theta6), xp.sin(theta6)
    # z4 and x4 in the plane of joints 2-4
    z4X, z4Y = sa5 * (s6 * xbx + c6 * ybx), sa1 * sa5 * (s6 * x[2] + c6 * y[2])
    ss = sa5 * s5
    x4X = c5 * (c6 * xbx - s6 * ybx) + ss * nbx
    x4Y = sa1 * (c5 * (c6 * x[2] - s6 * y[2]) + ss * n[2])
    d5, a4 = g.d[4], g.a[3]
    W = (d5 * z4X + a4 * x4X, d5 * z4Y + a4 * x4Y)
    return theta5, theta6, xp.atan2(x4Y, x4X), W


def _wrist_flip(xp, k5, theta5, turned_a, turned_b):
    """The wrist branch ``k5`` from the branch ``+1``: ``k5 theta5``, and the
    two angles ``turned`` (joints 4 and 6, or 6 and ``phi``) turned by pi for
    ``k5 = -1`` (:func:`_opposite`)."""
    return k5 * theta5, _opposite(xp, turned_a, k5), _opposite(xp, turned_b, k5)


def _ur_theta4(g: Geometry, phi, theta2, theta3):
    return g.ca2 * g.ca3 * (phi - theta2 - g.ca2 * theta3)


# -- drivers ---------------------------------------------------------------
_SIGNS = (1.0, -1.0)


#: [rad, or unitless sine] siblings closer than this at their level (theta1
#: of the two shoulders; |sin| of the elbow and wrist angles) might be
#: duplicates, so the single-target path screens them; 1000 x DUPLICATE_ATOL.
_SUSPECT = 1e-6


def _theta_scalar(g: Geometry, M: list[list[float]]):
    """All 8 branches for one stripped target, with Python floats.

    Returns a list of 8 tuples ``(theta1, .., theta6)``, None where the branch
    is unreachable, and whether two siblings may coincide (near a
    singularity; otherwise no duplicate screen is needed).
    """
    xp = _MATH
    R = ([M[0][0], M[1][0], M[2][0]], [M[0][1], M[1][1], M[2][1]],
         [M[0][2], M[1][2], M[2][2]])  # fmt: skip
    p = (M[0][3], M[1][3], M[2][3])
    rows: list[tuple[float, ...] | None] = []
    theta1s = []
    suspect = False
    for k1 in _SIGNS:
        theta1, ok1 = _shoulder(g, xp, p[0], p[1], k1)
        if not ok1:  # r < |h|: no shoulder branch reaches
            return [None] * MAX_SOLUTIONS, False
        theta1s.append(theta1)
        X5, Y5, c1, s1 = _arm_point(g, xp, p, theta1)
        if g.family == "ur":
            t5, t6, phi, W = _ur_wrist(g, xp, R, c1, s1)
            suspect |= abs(math.sin(t5)) <= _SUSPECT
            flips = ((t5, t6, phi), _wrist_flip(xp, -1.0, t5, t6, phi))
            for k5, (t5k, t6k, phik) in zip(_SIGNS, flips, strict=True):
                X, Y = X5 - k5 * W[0], Y5 - k5 * W[1]  # o3 = o5 -+ W
                psi, inner, beta, s_abs, ok = _elbow(g, xp, X, Y)
                if not ok:
                    rows.extend((None, None))
                    continue
                suspect |= s_abs <= _SUSPECT
                for k3 in _SIGNS:
                    t2, t3 = _planar_2r(g, psi, inner, beta, k3)
                    t4 = _ur_theta4(g, phik, t2, t3)
                    rows.append((theta1, t2, t3, t4, t5k, t6k))
        else:
            psi, inner, beta, s_abs, ok = _elbow(g, xp, X5, Y5)
            if not ok:
                rows.extend((None,) * 4)
                continue
            suspect |= s_abs <= _SUSPECT
            for k3 in _SIGNS:
                t2, t3 = _planar_2r(g, psi, inner, beta, k3)
                t4, t5, t6 = _sw_wrist(g, xp, R, c1, s1, t2, t3)
                suspect |= abs(math.sin(t5)) <= _SUSPECT
                t5k, t4k, t6k = _wrist_flip(xp, -1.0, t5, t4, t6)
                rows.append((theta1, t2, t3, t4, t5, t6))
                rows.append((theta1, t2, t3, t4k, t5k, t6k))
    suspect |= abs(math.remainder(theta1s[0] - theta1s[1], TAU)) <= _SUSPECT
    return rows, suspect


def _theta_batch(g: Geometry, M: npt.NDArray[np.float64]):
    """All 8 branches for stripped targets (m, 4, 4): theta (m, 8, 6), ok (m, 8)."""
    xp = _NUMPY
    # components first, then the layout (m, shoulder, level 1, level 2)
    col = np.moveaxis(M[:, :3, :], 0, -1)[..., None, None, None]
    R = (col[:, 0], col[:, 1], col[:, 2])
    p = col[:, 3]
    kA = np.array(_SIGNS).reshape(2, 1, 1)
    kB = np.array(_SIGNS).reshape(2, 1)
    kC = np.array(_SIGNS)
    theta1, ok1 = _shoulder(g, xp, p[0], p[1], kA)
    X5, Y5, c1, s1 = _arm_point(g, xp, p, theta1)
    if g.family == "ur":
        t5, t6, phi, W = _ur_wrist(g, xp, R, c1, s1)
        X, Y = X5 - kB * W[0], Y5 - kB * W[1]  # o3 = o5 -+ W
        t5, t6, phi = _wrist_flip(xp, kB, t5, t6, phi)
        psi, inner, beta, _, ok = _elbow(g, xp, X, Y)
        t2, t3 = _planar_2r(g, psi, inner, beta, kC)
        t4 = _ur_theta4(g, phi, t2, t3)
    else:
        psi, inner, beta, _, ok = _elbow(g, xp, X5, Y5)
        t2, t3 = _planar_2r(g, psi, inner, beta, kB)
        t4, t5, t6 = _sw_wrist(g, xp, R, c1, s1, t2, t3)
        t5, t4, t6 = _wrist_flip(xp, kC, t5, t4, t6)
    m = M.shape[0]
    shape = (m, 2, 2, 2)
    theta = np.empty(shape + (6,))
    for j, t in enumerate((theta1, t2, t3, t4, t5, t6)):
        theta[..., j] = t
    ok = np.broadcast_to(ok1 & ok, shape)
    return theta.reshape(m, MAX_SOLUTIONS, 6), ok.reshape(m, MAX_SOLUTIONS)


# Which joint tells the two branches of a level apart (shoulder: theta1,
# elbow: theta3, wrist: theta5), per slot axis of the (m, 2, 2, 2) layout.
_LEVEL_JOINT = {"ur": (0, 4, 2), "spherical-wrist": (0, 2, 4)}
# Per level, the bit of the branch index it sets (index = 4 i_shoulder + 2 i_1
# + i_2) with that joint: siblings differ in that bit only.
_LEVEL_BITS = {
    family: tuple(zip((4, 2, 1), joints, strict=True))
    for family, joints in _LEVEL_JOINT.items()
}


# Angles into [-pi, pi] (in place when ``out is x``), and the 2 pi-equivalent
# inside the joint limits: the rules of sandbox.limits, used here unchanged.
_wrap = wrap_to_pi


def _fit_limits(g: Geometry, q):
    """Move wrapped angles (..., 6) to the 2 pi-equivalent that fits the limits.

    Returns the moved angles and whether every joint fits, shape (...,).
    Joints whose limits hold all of [-pi, pi] (``g.limited`` excludes them)
    keep their wrapped value; the others follow
    :func:`sandbox.limits.shift_into_range`.
    """
    if not g.limited:
        return q, np.ones(q.shape[:-1], dtype=bool)
    j = list(g.limited)
    shifted, fits = shift_into_range(q[..., j], g.qlim[j, 0], g.qlim[j, 1])
    q[..., j] = shifted
    return q, np.all(fits, axis=-1)


def _finish(g: Geometry, theta, ok):
    """Offsets, duplicates, joint limits: (q, valid, dropped) for (m, 8, 6).

    A branch is a duplicate when it agrees (modulo 2 pi, to
    :data:`DUPLICATE_ATOL`) with a valid branch of lower index that differs
    from it at one level only (its sibling); only siblings can meet, at the
    singularity of their level.
    """
    m = theta.shape[0]
    unique = ok.copy()
    tb = theta.reshape(m, 2, 2, 2, 6)
    ub = unique.reshape(m, 2, 2, 2)
    okb = ok.reshape(m, 2, 2, 2)
    for level, joint in enumerate(_LEVEL_JOINT[g.family]):
        axis = level + 1
        # screen on the joint that tells the two apart, then compare in full
        tj = tb[..., joint]
        gap = np.abs(_wrap(np.take(tj, 0, axis=axis) - np.take(tj, 1, axis=axis)))
        near = gap <= DUPLICATE_ATOL
        near &= np.take(okb, 0, axis=axis)
        near &= np.take(okb, 1, axis=axis)
        if near.any():
            diff = np.take(tb, 0, axis=axis) - np.take(tb, 1, axis=axis)
            same = np.all(np.abs(_wrap(diff)) <= DUPLICATE_ATOL, axis=-1)
            idx: list[int | slice] = [slice(None)] * 4
            idx[axis] = 1  # the second sibling goes
            ub[tuple(idx)] &= ~(near & same)
    q = theta - g.offset
    q, inside = _fit_limits(g, _wrap(q, out=q))
    valid = unique & inside
    dropped = np.count_nonzero(unique & ~inside, axis=-1)
    q[~valid] = 0.0
    return q, valid, dropped


def _same(u, v) -> bool:
    return all(
        abs(math.remainder(x - y, TAU)) <= DUPLICATE_ATOL
        for x, y in zip(u, v, strict=True)
    )


_ROW = np.dtype((np.float64, 6))  # one joint vector, for np.fromiter


def _finish_rows(g: Geometry, rows, suspect: bool = True):
    """The single-target :func:`_finish`: (q (k, 6), dropped).

    The duplicate screen runs on Python floats (numpy costs about 1 us per
    call on arrays this small); the kept rows then go through numpy once
    (``np.fromiter`` builds the array in half the time of ``np.array``).
    """
    rem = math.remainder
    levels = _LEVEL_BITS[g.family]
    keep = []
    if not suspect:  # no singularity near: siblings are all distinct
        keep = [row for row in rows if row is not None]
    for idx, row in enumerate(rows if suspect else ()):
        if row is None:
            continue
        for bit, j in levels:  # siblings of lower index
            other = rows[idx ^ bit] if idx & bit else None
            if (
                other is not None
                and abs(rem(row[j] - other[j], TAU)) <= DUPLICATE_ATOL
                and _same(row, other)
            ):
                break
        else:
            keep.append(row)
    if not keep:
        return np.empty((0, 6)), 0
    q: npt.NDArray[np.float64] = np.fromiter(keep, _ROW, len(keep))
    if g.has_offset:  # (subtracting zeros changes nothing)
        q -= g.offset
    _wrap(q, out=q)
    if not g.limited:
        return q, 0
    fitted = [
        row for row in q.tolist() if shift_row_into_range(row, g.limited, g.qlim_list)
    ]
    return (np.array(fitted) if fitted else np.empty((0, 6))), len(keep) - len(fitted)


# -- input -----------------------------------------------------------------
def _rigid(xp, rows):
    """Whether ``rows`` (4 rows of 4) is a finite rigid transform.

    A sufficient test for :func:`sandbox._checks.check_pose` (which costs
    about 35 us per call, and 0.5 us per target of a batch): the six entries
    of ``R^T R - I`` sum to at most what check_pose allows for the largest,
    ``det R > 0``, the last row is ``[0, 0, 0, 1]``.  On any doubt the caller
    falls back to check_pose, for its verdict and its message.  Works on
    Python floats and on arrays of many targets alike.
    """
    (x0, y0, z0, p0), (x1, y1, z1, p1), (x2, y2, z2, p2), r3 = rows
    tol = ORTHONORMAL_ATOL
    gram = (
        xp.abs(x0 * x0 + x1 * x1 + x2 * x2 - 1.0)
        + xp.abs(y0 * y0 + y1 * y1 + y2 * y2 - 1.0)
        + xp.abs(z0 * z0 + z1 * z1 + z2 * z2 - 1.0)
        + xp.abs(x0 * y0 + x1 * y1 + x2 * y2)
        + xp.abs(x0 * z0 + x1 * z1 + x2 * z2)
        + xp.abs(y0 * z0 + y1 * z1 + y2 * z2)
    )
    # det = x . (y cross z)
    det = x0 * (y1 * z2 - y2 * z1) - x1 * (y0 * z2 - y2 * z0) + x2 * (y0 * z1 - y1 * z0)
    last = xp.abs(r3[0]) + xp.abs(r3[1]) + xp.abs(r3[2]) + xp.abs(r3[3] - 1.0)
    return (gram <= tol) & (det > 0) & (last <= tol) & xp.isfinite(p0 + p1 + p2)


def _rigid_rows(T: npt.NDArray[np.float64]) -> list[list[float]] | None:
    """``T`` (4, 4) as nested lists if :func:`_rigid` says so, else None."""
    rows = T.tolist()
    return rows if _rigid(_MATH, rows) else None


def _pose_stack(T: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """``T`` as a float64 array (..., 4, 4), rigid or not (see :func:`_rigid`)."""
    try:
        arr = np.asarray(T, dtype=np.float64)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.ndim < 2 or arr.shape[-2:] != (4, 4):
        return check_pose(T)  # raises the precise message
    return arr


def _stripped_target(g: Geometry, T: npt.ArrayLike) -> list[list[float]]:
    """``M = pre @ T @ post`` as nested lists, after checking ``T`` (4, 4).

    ``pre`` and ``post`` are rigid, so ``M`` is rigid exactly when ``T`` is:
    checking ``M`` checks ``T``.
    """
    try:
        arr = np.asarray(T, dtype=np.float64)
    except (TypeError, ValueError):
        arr = None
    if arr is not None and arr.shape == (4, 4):
        M = arr @ g.post if g.pre_is_identity else g.pre @ arr @ g.post
        rows = _rigid_rows(M)
        if rows is not None:
            return rows
    if arr is not None and arr.ndim > 2 and arr.shape[-2:] == (4, 4):
        raise ShapeError(
            f"T for analytic needs shape (4, 4), got {arr.shape}. "
            "Use analytic_batch for many targets."
        )
    check_pose(T)  # raises the precise message
    return (g.pre @ np.asarray(T, dtype=np.float64) @ g.post).tolist()


# -- public API ------------------------------------------------------------
@dataclass(frozen=True)
class AnalyticIK:
    """Every closed-form solution of one target, and what the limits removed.

    Attributes
    ----------
    q : ndarray, shape (k, 6)
        Solutions within the joint limits [rad], ``k <= 8``; ``k = 0`` when
        the target is unreachable or every solution is outside the limits.
    dropped : int
        Distinct solutions removed because no 2 pi-equivalent of some joint
        fits its limits.
    family : str
        ``"spherical-wrist"`` or ``"ur"``.
    """

    q: npt.NDArray[np.float64]
    dropped: int
    family: str


class AnalyticBatch(NamedTuple):
    """Closed-form solutions of many targets, in fixed branch slots.

    Attributes
    ----------
    q : ndarray, shape (..., 8, 6)
        Slot ``j`` holds branch ``j`` [rad] (module docstring) where
        ``valid[..., j]``; other slots hold 0.0 and mean nothing.
    valid : ndarray of bool, shape (..., 8)
        The slot is a solution: reachable, not a duplicate of an earlier
        slot, within the joint limits.
    dropped : ndarray of int, shape (...,)
        Distinct solutions removed by the joint limits.
    """

    q: npt.NDArray[np.float64]
    valid: npt.NDArray[np.bool_]
    dropped: npt.NDArray[np.int64]


def analytic_info(robot: DHRobot, T: npt.ArrayLike) -> AnalyticIK:
    """Every closed-form IK solution of one target, with the dropped count.

    Parameters
    ----------
    robot : DHRobot
        An arm of a closed-form family (:func:`closed_form_family`).
    T : array_like, shape (4, 4)
        Target pose ``T_world_tool``, as :meth:`DHRobot.fkine` returns it
        (base and tool included).

    Returns
    -------
    AnalyticIK
        ``.q`` (k, 6) [rad], ``.dropped``, ``.family``.

    Raises
    ------
    NoClosedForm
        When the arm's geometry is in neither family (the message says why).
    ShapeError
        When ``T`` is not one rigid transform.

    See Also
    --------
    analytic : the same, just the array.
    analytic_batch : many targets at once.
    """
    g = geometry(robot)
    q, dropped = _solve_one(g, T)
    return AnalyticIK(q=q, dropped=dropped, family=g.family)


def _solve_one(g: Geometry, T: npt.ArrayLike):
    return _finish_rows(g, *_theta_scalar(g, _stripped_target(g, T)))


def analytic(robot: DHRobot, T: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Every closed-form IK solution of one target pose.

    Parameters
    ----------
    robot : DHRobot
        A 6R arm with a spherical wrist (Pieper) or the UR layout, in either
        DH convention, with any theta offsets, twist signs, base and tool.
    T : array_like, shape (4, 4)
        Target pose ``T_world_tool``, as :meth:`DHRobot.fkine` returns it.

    Returns
    -------
    q : ndarray, shape (k, 6)
        Joint vectors [rad], ``k <= 8``, each within the joint limits (the 2
        pi-equivalent that fits), no two equal; ``k = 0`` if unreachable.

    Raises
    ------
    NoClosedForm
        For any other geometry, naming the condition that fails.
    ShapeError
        When ``T`` is not a (4, 4) rigid transform.

    See Also
    --------
    analytic_info : also says how many solutions the joint limits removed.
    analytic_batch : many targets, vectorized.

    Examples
    --------
    >>> import numpy as np, sandbox
    >>> ur5 = sandbox.load_robot("ur5")
    >>> q = np.array([0.1, -1.2, 1.4, -0.3, 1.5, 0.2])
    >>> Q = analytic(ur5, ur5.fkine(q))
    >>> Q.shape
    (8, 6)
    >>> bool(np.any(np.all(np.abs(Q - q) < 1e-9, axis=1)))
    True
    """
    return _solve_one(geometry(robot), T)[0]


def analytic_batch(robot: DHRobot, T: npt.ArrayLike) -> AnalyticBatch:
    """Every closed-form IK solution of many targets, vectorized.

    Parameters
    ----------
    robot : DHRobot
        As for :func:`analytic`.
    T : array_like, shape (..., 4, 4)
        Target poses ``T_world_tool``.

    Returns
    -------
    AnalyticBatch
        ``q`` (..., 8, 6) [rad], ``valid`` (..., 8), ``dropped`` (...,).
        ``q[i][valid[i]]`` equals ``analytic(robot, T[i])`` up to rounding.

    Raises
    ------
    NoClosedForm, ShapeError
        As for :func:`analytic`.

    Notes
    -----
    With Numba installed (and ``SANDBOX_NUMBA`` not ``0``), batches of at
    least ``sandbox.dh._numba.MIN_BATCH`` targets run a compiled loop over the
    same steps (:mod:`sandbox.ik._closed_form_numba`); it calls libm like
    :func:`analytic` does, so off the exact singularities it matches this
    numpy path to 1e-13 (more loosely within about 1e-3 of one).

    Examples
    --------
    >>> import numpy as np, sandbox
    >>> puma = sandbox.load_robot("puma560")
    >>> T = puma.fkine(np.zeros((3, 6)) + [0.0, 0.5, -0.5, 0.2, 0.7, 0.1])
    >>> out = analytic_batch(puma, T)
    >>> out.q.shape, out.valid.sum(axis=-1).tolist(), out.dropped.tolist()
    ((3, 8, 6), [4, 4, 4], [4, 4, 4])
    """
    g = geometry(robot)
    arr = _pose_stack(T)
    lead = arr.shape[:-2]
    flat = arr.reshape(-1, 4, 4)
    # as _stripped_target does it, so that both see the same M
    M = flat @ g.post if g.pre_is_identity else g.pre @ flat @ g.post
    if M.shape[0] >= _numba.MIN_BATCH and _numba.available():
        from sandbox.ik import _closed_form_numba

        q, valid, dropped, rigid = _closed_form_numba.solve_batch(g, M)
        if not rigid.all():
            check_pose(T)  # raises the precise message, unless borderline
    else:
        if not _rigid(_NUMPY, np.moveaxis(M, 0, -1)).all():
            check_pose(T)
        q, valid, dropped = _finish(g, *_theta_batch(g, M))
    return AnalyticBatch(
        q=q.reshape(lead + (MAX_SOLUTIONS, 6)),
        valid=valid.reshape(lead + (MAX_SOLUTIONS,)),
        dropped=dropped.reshape(lead),
    )


#: [m for "shoulder", unitless sine for "elbow" and "wrist"] default distance
#: from a singularity that still counts as on it.
SINGULAR_ATOL = 1e-6


#: Names of the columns of :func:`singularity_distances`, in order.
SINGULARITIES = ("shoulder", "elbow", "wrist")


def singularity_distances(robot: DHRobot, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """How far each configuration is from the family's three singularities.

    Parameters
    ----------
    robot : DHRobot
        An arm of a closed-form family.
    q : array_like, shape (..., 6)
        Joint angles [rad], e.g. the samples of a path.

    Returns
    -------
    dist : ndarray, shape (..., 3)
        Columns in the order of :data:`SINGULARITIES`.  **shoulder** [m]:
        ``|u|``, the distance of the point the arm places (wrist centre, or
        ``o5`` for the UR layout) from the plane where the two shoulder
        branches meet (:func:`_shoulder`).  **elbow** [unitless]:
        ``|sin(beta)|`` of the planar 2R arm, 0 when stretched or folded.
        **wrist** [unitless]: ``|sin(theta5)|``, 0 when axes 4 and 6
        (spherical wrist) or axis 6 and the parallel axes (UR) line up.

    Examples
    --------
    >>> import numpy as np, sandbox
    >>> ur5 = sandbox.load_robot("ur5")
    >>> path = np.linspace([0, -1, 1, 0, 0.5, 0], [0, -1, 1, 0, -0.5, 0], 3)
    >>> singularity_distances(ur5, path)[:, 2].round(3)
    array([0.479, 0.   , 0.479])
    """
    g = geometry(robot)
    q = check_q(robot, q)
    theta = q + g.offset
    p = (g.pre @ robot.fkine(q) @ g.post)[..., :3, 3]
    # u: the x component of p in Rz(theta1)^T, as in the theta1 step
    u = p[..., 0] * np.cos(theta[..., 0]) + p[..., 1] * np.sin(theta[..., 0])
    beta = g.ca2 * theta[..., 2] + g.phi3
    return np.abs(np.stack([u, np.sin(beta), np.sin(theta[..., 4])], axis=-1))


def classify_singularity(
    robot: DHRobot, q: npt.ArrayLike, atol: float = SINGULAR_ATOL
) -> tuple[str, ...]:
    """Name the singularities of a closed-form arm at one configuration.

    Parameters
    ----------
    robot : DHRobot
        An arm of a closed-form family.
    q : array_like, shape (6,)
        Joint angles [rad].
    atol : float
        How close counts: metres for the shoulder test, the sine of the angle
        for the elbow and wrist tests (:func:`singularity_distances`).

    Returns
    -------
    names : tuple of str
        A subset of :data:`SINGULARITIES` ``("shoulder", "elbow", "wrist")``
        in that order, empty away from singularities.

    Raises
    ------
    ShapeError
        When ``q`` is not one configuration of 6 joints.

    Examples
    --------
    >>> import sandbox
    >>> classify_singularity(sandbox.load_robot("puma560"), [0, 0.3, 0.2, 0, 0, 0])
    ('wrist',)
    """
    q = check_q(robot, q)
    if q.shape != (6,):
        raise ShapeError(
            f"q for classify_singularity needs shape (6,), got {q.shape}. "
            "Classify one configuration at a time, or use singularity_distances."
        )
    dist = singularity_distances(robot, q)
    return tuple(name for name, x in zip(SINGULARITIES, dist, strict=True) if x <= atol)
