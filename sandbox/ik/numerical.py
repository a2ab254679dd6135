"""Numeric IK: damped least squares / Levenberg-Marquardt on the full pose.

Owns the general-purpose solver (:func:`numeric`, :func:`numeric_batch`) and,
deliberately, two naive approaches for the lessons
(:func:`position_only_slsqp`, :func:`pinv_newton_steps`).  Does not own the
closed form (``sandbox.ik.closed_form``), choosing among solutions
(``sandbox.ik.select``) or PyBullet (``sandbox.ik.pybullet_ik``).

The method
----------
The error between the current tool pose ``T(q)`` and the target is the 6-vector
``e = [p_t - p; log(R_t R^T)]`` (position in metres, rotation vector in
radians, world frame), so that ``J(q) dq ~ e`` for the geometric Jacobian.
Each iteration solves the Levenberg-Marquardt normal equations::

    (J^T J + lambda I) dq = J^T e

and accepts the step only if it lowers ``E = |e|^2 / 2``.  The damping
``lambda`` adapts with the gain ratio (Madsen, Nielsen & Tingleff, *Methods
for Non-Linear Least Squares Problems*, 2004, eq. 2.21 and Algorithm 3.16):
small where the linear model is good (Gauss-Newton, quadratic convergence),
large where it is not (short gradient steps, robust near singularities).
Every candidate is projected into the joint limits: a revolute joint first
tries a 2*pi-equivalent inside its limits, then it is clipped.

Initial guesses matter more than anything else for speed.  For each arm a
table of random configurations and their poses is built once (and cached);
the first starts are the configurations whose poses are nearest to the target
(a k-d tree over position and rotation), then uniformly random ones from the
caller's seeded generator.  Rows of the batch solver are (target, start)
pairs; the few targets left after the first starts run several starts side
by side, and the very last ones finish in the one-target solver.

Speed (measured here, 2 shared cores under a load average of 2 to 5, so
numbers vary by about 2x; reproduce with ``sandbox.compare.ik_methods(robot,
1000)`` or ``numeric_batch`` on ``robot.fkine(random_q(robot, size=N))``):
with the optional compiled kernel (Numba, below) a single solve takes a
median of 0.2-0.4 ms and batches of 1000-10000 targets 22-55 us per target;
the numpy path alone 0.8-1.5 ms single and 40-130 us per target in batches.
Success on random reachable targets at 1e-10 m / 1e-10 rad: >= 99.9% for
every built-in arm (the slow tests run 5000 targets per arm on both paths).

Internally, FK and the Jacobian are evaluated on frame columns, the way
:mod:`sandbox._chain` does (Python floats for one configuration, (3, m) arrays
for batches), and are tested against :func:`sandbox.dh.fkine` and
:func:`sandbox.dh.jacobian`; the errors reported in
:class:`~sandbox.ik.result.IKResult` always come from the public
:func:`sandbox.dh.fkine` and :func:`sandbox.spatial.pose_error`.
"""

from __future__ import annotations

import functools
import math
import os
from dataclasses import dataclass
from typing import cast

import numpy as np
import numpy.typing as npt
from scipy.spatial import cKDTree

from sandbox._chain import frames_single, link_constants
from sandbox._checks import check_pose, check_q, check_rng
from sandbox.dh import DHLink, DHRobot
from sandbox.errors import SandboxError
from sandbox.ik.result import IKResult
from sandbox.spatial import pose_error

__all__ = [
    "numeric",
    "numeric_batch",
    "reach_bound",
    "position_only_slsqp",
    "pinv_newton_steps",
    "NewtonHistory",
    "load_compiled",
]

#: Starting damping [m^2, i.e. units of J^T J] of every start.
LAMBDA0 = 1e-3
#: Smallest factor by which a very good step shrinks the damping (Nielsen's
#: rule uses 1/3).
SHRINK_MIN = 1.0 / 3.0
#: Smallest damping [m^2]: keeps J^T J + lambda I invertible for a redundant
#: arm (rank 6 < n) while leaving Gauss-Newton's quadratic convergence intact.
LAMBDA_MIN = 1e-10
#: Damping above which a start counts as stuck in a local minimum [same unit].
LAMBDA_STUCK = 1e8
#: Largest joint step per iteration [rad or m]: keeps a bad linearization from
#: throwing the arm across the workspace before the damping has adapted.
MAX_STEP = 1.0
#: A start must halve E = |e|^2 / 2 every this many iterations, else it is
#: taken to be stuck in a local minimum and the next start begins.
PROGRESS_EVERY = 5
#: Starts every target gets in the first, cheap phase of the batch solver.
FIRST_PHASE_STARTS = 2
#: Iterations per start in that first phase: a start from a good seed
#: converges in about 8; the rest go to the second phase.
FIRST_PHASE_ITER = 15
#: Rows the second phase aims at: enough to amortize numpy's per-call cost,
#: few enough that parallel starts are not wasted work.
TAIL_BATCH_ROWS = 1024
#: Below this many running rows, a batch phase hands its targets on.
TAIL_ROWS = 8
#: Starts run side by side for the few targets left after the first phase.
TAIL_PARALLEL = 8
#: Below this E [m^2] (errors of about 1e-4) a start is close and may converge
#: slowly (linearly, near a singular target) without being cut off.
E_CLOSE = 1e-8
#: A close start may run this many times ``max_iter`` before it is given up.
CLOSE_ITER_FACTOR = 4
#: From this many rows on, :func:`_spd_solve` uses its vectorized Cholesky.
SPD_VECTOR_ROWS = 500
#: Floor of a Cholesky pivot [m^2]: H = J^T J + lambda I has pivots of at
#: least LAMBDA_MIN in exact arithmetic; rounding must not make one negative.
SPD_PIVOT_MIN = 1e-300
#: numeric_batch loads the optional compiled kernel for this many targets.
COMPILED_MIN_BATCH = 64
#: Number of (q, pose) samples in the per-arm seed table.
SEED_TABLE_SIZE = 8192
#: How many nearest table entries are tried before random starts.
NEAREST_SEEDS = 16
#: Approximate nearest neighbours (within a factor 1 + eps of the nearest
#: distance) are good enough for a start and about 3x cheaper to find.
SEED_QUERY_EPS = 0.5
#: Weight of rotation-matrix entries against metres in the seed look-up.
SEED_ROT_WEIGHT = 0.25


# -- the kinematics kernel (trusted inputs, (m, n) batches) ---------------------
@dataclass(frozen=True)
class _Kin:
    """The arm's constants in the forms the kernels below read them."""

    n: int
    robot: DHRobot  # for the one-configuration chain of sandbox._chain
    link_constants: tuple  # (a, cos alpha, sin alpha, has twist, has z offset)
    theta: npt.NDArray[np.float64]  # theta column of the table (n,)
    d0: npt.NDArray[np.float64]  # d of prismatic links, 0 for revolute ones
    d_const: tuple[float, ...]  # d of each link
    revolute: npt.NDArray[np.bool_]
    revolute_list: tuple[bool, ...]
    any_prismatic: bool
    base: npt.NDArray[np.float64]
    tool: npt.NDArray[np.float64]
    axis_first: bool  # SDH: joint i moves about z of frame i-1
    lo: npt.NDArray[np.float64]
    hi: npt.NDArray[np.float64]
    mid: npt.NDArray[np.float64]
    bounded: npt.NDArray[np.bool_]  # joints whose limits cannot be wrapped around
    any_bounded: bool
    wraps: npt.NDArray[np.bool_]  # revolute joints with more than a turn of range


def _kin(robot: DHRobot) -> _Kin:
    d, theta = robot._d, robot._theta
    revolute = ~robot.is_prismatic
    qlim = robot.qlim
    bounded = ~revolute | (qlim[:, 1] - qlim[:, 0] < 2 * math.pi)
    return _Kin(
        n=robot.n,
        robot=robot,
        link_constants=link_constants(tuple(robot.links)),
        theta=np.array(theta),
        d0=np.where(revolute, 0.0, d),
        d_const=tuple(float(v) for v in d),
        revolute=revolute,
        revolute_list=tuple(bool(v) for v in revolute),
        any_prismatic=bool(np.any(~revolute)),
        base=np.array(robot.base),
        tool=np.array(robot.tool),
        axis_first=robot.convention == "standard",
        lo=qlim[:, 0].copy(),
        hi=qlim[:, 1].copy(),
        mid=qlim.mean(axis=1),
        bounded=bounded,
        any_bounded=bool(np.any(bounded)),
        wraps=revolute & (qlim[:, 1] - qlim[:, 0] > 2 * math.pi),
    )


def _fk_jac(
    kin: _Kin, q: npt.NDArray[np.float64], want_jac: bool = True
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64] | None]:
    """Tool poses (m, 4, 4) and geometric Jacobians (m, 6, n) at q (m, n).

    Evaluated on frame columns (as :mod:`sandbox._chain` does): a frame is
    kept as its axes ``x, y, z`` and origin ``p``, each a (3, m) array, and
    each elementary transform of the link updates only what it changes, so
    every operation runs along the long axis m.
    """
    m, n = q.shape
    qT = np.ascontiguousarray(q.T)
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
    t = kin.tool
    T = np.empty((m, 4, 4))
    cols = []
    for k in range(3):
        cols.append(x * t[0, k] + y * t[1, k] + z * t[2, k])
    p_tool = x * t[0, 3] + y * t[1, 3] + z * t[2, 3] + p
    for k in range(3):
        T[:, :3, k] = cols[k].T
    T[:, :3, 3] = p_tool.T
    T[:, 3] = (0.0, 0.0, 0.0, 1.0)
    if not want_jac:
        return T, None
    J = np.empty((6, n, m))
    for j in range(n):
        zj = zs[j]
        if kin.revolute_list[j]:
            r = p_tool - ps[j]
            J[0, j] = zj[1] * r[2] - zj[2] * r[1]
            J[1, j] = zj[2] * r[0] - zj[0] * r[2]
            J[2, j] = zj[0] * r[1] - zj[1] * r[0]
            J[3:, j] = zj
        else:
            J[:3, j] = zj
            J[3:, j] = 0.0
    return T, np.ascontiguousarray(J.transpose(2, 0, 1))


def _log_error(
    T: npt.NDArray[np.float64], Tt: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """``[p_t - p; log(R_t R^T)]``, shape (m, 6), accurate near 0 and pi."""
    e = np.empty((T.shape[0], 6))
    e[:, :3] = Tt[:, :3, 3] - T[:, :3, 3]
    R = Tt[:, :3, :3] @ np.swapaxes(T[:, :3, :3], 1, 2)
    v = 0.5 * np.stack(
        [R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]],
        axis=1,
    )
    s = np.sqrt(np.einsum("ij,ij->i", v, v))
    c = 0.5 * (R[:, 0, 0] + R[:, 1, 1] + R[:, 2, 2] - 1.0)
    angle = np.arctan2(s, c)
    safe = np.where(s > 0.0, s, 1.0)
    w = v * np.where(s > 0.0, angle / safe, 1.0)[:, None]
    far = c < 0.0
    if np.any(far):
        # beyond pi/2, sin is a poor guide: (R + R^T)/2 - c I = (1 - c) a a^T
        Rf, cf, vf = R[far], c[far], v[far]
        S = 0.5 * (Rf + np.swapaxes(Rf, 1, 2)) - cf[:, None, None] * np.eye(3)
        k = np.argmax(np.diagonal(S, axis1=1, axis2=2), axis=1)
        col = S[np.arange(len(k)), :, k]
        axis = col / np.linalg.norm(col, axis=1, keepdims=True)
        sign = np.where(np.einsum("ij,ij->i", axis, vf) < 0.0, -1.0, 1.0)
        w[far] = axis * (sign * angle[far])[:, None]
    e[:, 3:] = w
    return e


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
        return cast(npt.NDArray[np.float64], np.linalg.solve(H, g[..., None])[..., 0])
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


def _limit_step(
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
    stall against the limit.  Shapes: q, h (m, n), J (m, 6, n), e (m, 6),
    lam (m,).
    """
    target = q + h
    viol = kin.bounded & ((target < kin.lo) | (target > kin.hi))
    rows = np.flatnonzero(viol.any(axis=1))
    if not len(rows):
        return h
    v = viol[rows]
    d = np.where(v, np.clip(target[rows], kin.lo, kin.hi) - q[rows], 0.0)
    Jr = J[rows]
    e_left = e[rows] - np.einsum("ikj,ij->ik", Jr, d)
    Jf = Jr * ~v[:, None, :]
    g = np.einsum("ikj,ik->ij", Jf, e_left)
    H = np.swapaxes(Jf, 1, 2) @ Jf + lam[rows, None, None] * np.eye(kin.n)
    h = h.copy()
    h[rows] = np.linalg.solve(H, g[..., None])[..., 0] + d
    return h


def _project(kin: _Kin, q: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Into the limits: a 2*pi-equivalent for revolute joints, else clipped."""
    outside = (q < kin.lo) | (q > kin.hi)
    if not np.any(outside):
        return q
    wrapped = kin.mid + np.remainder(q - kin.mid + math.pi, 2 * math.pi) - math.pi
    q = np.where(outside & kin.revolute, wrapped, q)
    return np.clip(q, kin.lo, kin.hi)


# -- per-arm preparation (cached) -----------------------------------------------
@dataclass(frozen=True)
class _Prepared:
    kin: _Kin
    reach: float
    base_origin: npt.NDArray[np.float64]
    seed_q: npt.NDArray[np.float64]  # (S, n)
    tree: cKDTree
    nb_args: tuple  # the arm's arrays as the compiled kernel takes them


def _robot_key(robot: DHRobot) -> tuple:
    return (
        robot.links,
        robot.convention,
        robot.base.tobytes(),
        robot.tool.tobytes(),
    )


def _features(T: npt.NDArray[np.float64], scale: float) -> npt.NDArray[np.float64]:
    m = T.shape[0]
    return np.concatenate(
        [T[:, :3, 3], (SEED_ROT_WEIGHT * scale) * T[:, :3, :3].reshape(m, 9)], axis=1
    )


@functools.lru_cache(maxsize=32)
def _prepare_key(key: tuple) -> _Prepared:
    links, convention, base, tool = key
    robot = DHRobot(
        links,
        convention=convention,
        base=np.frombuffer(base).reshape(4, 4),
        tool=np.frombuffer(tool).reshape(4, 4),
    )
    kin = _kin(robot)
    # A fixed generator: the table is part of the solver, not of the caller's
    # random stream, and the same arm always gets the same table.
    table_rng = np.random.default_rng(0x5EED)
    seed_q = table_rng.uniform(kin.lo, kin.hi, size=(SEED_TABLE_SIZE, kin.n))
    T, _ = _fk_jac(kin, seed_q, want_jac=False)
    reach = reach_bound(robot)
    tree = cKDTree(_features(T, max(reach, 1e-3)))
    seed_q.setflags(write=False)
    consts = kin.link_constants
    nb_args = (
        np.ascontiguousarray(robot._theta), np.ascontiguousarray(robot._d),
        np.ascontiguousarray(robot.is_prismatic),
        np.array([c[0] for c in consts], dtype=np.float64),
        np.array([c[1] for c in consts], dtype=np.float64),
        np.array([c[2] for c in consts], dtype=np.float64),
        np.array([c[3] for c in consts], dtype=np.bool_),
        np.array([c[4] for c in consts], dtype=np.bool_),
        np.ascontiguousarray(kin.base), np.ascontiguousarray(kin.tool),
        kin.axis_first, kin.lo, kin.hi, kin.mid, np.ascontiguousarray(kin.bounded),
    )  # fmt: skip
    return _Prepared(kin, reach, np.array(robot.base[:3, 3]), seed_q, tree, nb_args)


def _prepare(robot: DHRobot) -> _Prepared:
    return _prepare_key(_robot_key(robot))


def reach_bound(robot: DHRobot) -> float:
    """An upper bound [m] on the distance of the tool point from the base.

    The sum of the translations of every link transform (``sqrt(a^2 + d^2)``,
    with ``d`` at its farthest joint limit for a prismatic joint) plus the
    tool offset: the triangle inequality along the chain.

    Examples
    --------
    >>> import sandbox
    >>> round(reach_bound(sandbox.load_robot("ur5")), 4)
    1.1925
    """
    total = float(np.linalg.norm(robot.tool[:3, 3]))
    for link, (lo, hi) in zip(robot.links, robot.qlim, strict=True):
        d = max(abs(lo + link.d), abs(hi + link.d)) if link.is_prismatic else link.d
        total += math.hypot(link.a, d)
    return total


# -- the solver -------------------------------------------------------------------
def _by_margin(kin: _Kin, near: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Order each target's nearest seeds (m, k, n) by their distance to the limits.

    A start near a joint limit tends to run into it and stall there; among
    seeds about equally near the target pose, the one with the largest
    smallest margin (as a fraction of each joint's range) goes first.
    Measured on 2000 Panda targets: the first start succeeds for 89% instead
    of 81%.
    """
    if not kin.any_bounded:
        return near
    span = kin.hi - kin.lo
    margin = np.minimum(near - kin.lo, kin.hi - near) / np.where(span > 0, span, 1.0)
    margin = np.where(kin.bounded, margin, 0.5).min(axis=2)
    order = np.argsort(-margin, axis=1, kind="stable")
    return np.take_along_axis(near, order[:, :, None], axis=1)


def _solve(
    prep: _Prepared,
    Tt: npt.NDArray[np.float64],
    q0: npt.NDArray[np.float64] | None,
    rng: np.random.Generator,
    tol_pos: float,
    tol_rot: float,
    max_iter: int,
    restarts: int,
    parallel: int,
    first_start: int = 0,
    stop_below: int = 0,
) -> tuple[
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.bool_],
    npt.NDArray[np.int64],
    npt.NDArray[np.int64],
]:
    """LM over (target, start) rows.

    ``Tt`` (m, 4, 4) are trusted targets.  Each target runs starts
    ``first_start .. restarts`` (0 is q0 if given, then the nearest
    seed-table entries, then random ones), ``parallel`` at a time, and is
    finished by the first start that meets both tolerances.  With
    ``stop_below``, the loop returns as soon as fewer rows are running (a
    nearly empty batch costs as much per iteration as a full one); the
    running rows' current q then counts as their target's best.

    Returns the best q (m, n), its E, converged (m,), iterations (m,) and the
    number of starts used (m,).
    """
    kin = prep.kin
    n = kin.n
    m = Tt.shape[0]
    n_starts = 1 + restarts
    k_near = min(NEAREST_SEEDS, n_starts)
    _, idx = prep.tree.query(
        _features(Tt, max(prep.reach, 1e-3)), k=k_near, eps=SEED_QUERY_EPS
    )
    near = _by_margin(kin, prep.seed_q[np.asarray(idx).reshape(m, k_near)])
    if q0 is not None:
        near = np.concatenate([_project(kin, q0)[:, None, :], near], axis=1)
    n_listed = near.shape[1]

    def seed_of(target, k):
        out = np.empty((len(target), n))
        listed = k < n_listed
        out[listed] = near[target[listed], k[listed]]
        rand = ~listed
        if np.any(rand):
            out[rand] = rng.uniform(kin.lo, kin.hi, size=(int(rand.sum()), n))
        return out

    best_q = near[:, 0].copy()
    best_E = np.full(m, np.inf)
    done = np.zeros(m, dtype=bool)
    iters = np.zeros(m, dtype=np.int64)
    used = np.zeros(m, dtype=np.int64)

    # Row slot j of a target takes starts first + j, first + j + p, ...
    p = max(1, min(parallel, n_starts - first_start))
    tgt = np.repeat(np.arange(m), p)
    k = first_start + np.tile(np.arange(p), m)
    keep = k < n_starts
    tgt, k = tgt[keep], k[keep]
    np.maximum.at(used, tgt, k + 1)
    q = seed_of(tgt, k)
    rows = len(tgt)
    lam = np.full(rows, LAMBDA0)
    nu = np.full(rows, 2.0)
    E = np.full(rows, np.inf)  # inf marks a fresh start, not yet evaluated
    E_check = np.full(rows, np.inf)  # E at the last progress check
    e = np.zeros((rows, 6))
    J = np.zeros((rows, 6, n))
    g = np.zeros((rows, n))
    it = np.zeros(rows, dtype=np.int64)
    fresh = np.ones(rows, dtype=bool)
    cand = q.copy()
    diag = np.arange(n)
    tol_p2, tol_r2 = (0.5 * tol_pos) ** 2, (0.5 * tol_rot) ** 2

    while len(tgt):
        # evaluate the candidates (fresh starts have E = inf: always accepted)
        Tc, Jc_ = _fk_jac(kin, cand)
        Jc = cast(npt.NDArray[np.float64], Jc_)
        ec = _log_error(Tc, Tt[tgt])
        Ec = 0.5 * np.einsum("ij,ij->i", ec, ec)
        accept = Ec < E
        # gain ratio: actual / predicted decrease (Madsen et al. eq. 2.21)
        h = cand - q
        pred = 0.5 * np.einsum("ij,ij->i", h, lam[:, None] * h + g)
        ok = (pred > 0) & ~fresh
        rho = np.where(ok, (np.where(ok, E, 0.0) - Ec) / np.where(ok, pred, 1.0), 0.0)
        shrink = np.maximum(SHRINK_MIN, 1.0 - (2.0 * rho - 1.0) ** 3)
        lam = np.where(accept, lam * shrink, lam * nu)
        lam = np.where(fresh, LAMBDA0, np.maximum(lam, LAMBDA_MIN))
        nu = np.where(accept, 2.0, 2.0 * nu)
        np.copyto(cand, q, where=~accept[:, None])  # cand is ours: reuse it
        q = cand
        np.copyto(ec, e, where=~accept[:, None])
        e = ec
        np.copyto(Jc, J, where=~accept[:, None, None])
        J = Jc
        E = np.where(accept, Ec, E)
        it += ~fresh
        conv = (np.einsum("ij,ij->i", e[:, :3], e[:, :3]) <= tol_p2) & (
            np.einsum("ij,ij->i", e[:, 3:], e[:, 3:]) <= tol_r2
        )
        if np.any(conv):
            done[tgt[conv]] = True
            best_q[tgt[conv]] = q[conv]
            best_E[tgt[conv]] = E[conv]
        # a start is spent when out of iterations, stuck (damping huge), or
        # not halving E every PROGRESS_EVERY iterations (a local minimum)
        check = (it % PROGRESS_EVERY == 0) & ~fresh
        slow = check & (E > 0.5 * E_check) & (E > E_CLOSE)
        E_check = np.where(check | fresh, E, E_check)
        close = E <= E_CLOSE
        out_of_iter = (it >= max_iter) & ~close | (it >= CLOSE_ITER_FACTOR * max_iter)
        spent = (out_of_iter | (lam > LAMBDA_STUCK) | slow) & ~conv
        finished = done[tgt]
        leaving = spent | finished
        if np.any(leaving):
            np.add.at(iters, tgt[leaving], it[leaving])
            s = np.flatnonzero(spent & ~finished)
            s = s[np.argsort(-E[s])]  # the lowest E is written last
            better = E[s] < best_E[tgt[s]]
            best_E[tgt[s[better]]] = E[s[better]]
            best_q[tgt[s[better]]] = q[s[better]]
            k = np.where(spent, k + p, k)
            stay = ~finished & (k < n_starts)
            sel = np.flatnonzero(stay)
            tgt, k, q, lam, nu, E, E_check, e, J, it, spent = (
                tgt[sel], k[sel], q[sel], lam[sel], nu[sel], E[sel],
                E_check[sel], e[sel], J[sel], it[sel], spent[sel],
            )  # fmt: skip
            if not len(tgt):
                break
            if len(tgt) < stop_below:
                np.add.at(iters, tgt, it)
                order = np.argsort(-E)
                better = E[order] < best_E[tgt[order]]
                sel = order[better]
                best_E[tgt[sel]] = E[sel]
                best_q[tgt[sel]] = q[sel]
                break
            if np.any(spent):
                np.maximum.at(used, tgt[spent], k[spent] + 1)
                q[spent] = seed_of(tgt[spent], k[spent])
                E[spent], it[spent] = np.inf, 0
        fresh = np.isinf(E)
        # the LM step of every running row; fresh starts are evaluated as is
        g = np.einsum("ikj,ik->ij", J, e)
        H = np.ascontiguousarray(np.swapaxes(J, 1, 2)) @ J
        H[:, diag, diag] += lam[:, None]
        h = _spd_solve(H, g)
        h = _limit_step(kin, q, h, J, e, lam)
        big = np.abs(h).max(axis=1)
        h *= np.minimum(1.0, MAX_STEP / np.where(big > 0, big, 1.0))[:, None]
        cand = _project(kin, q + h)
        if np.any(fresh):
            cand[fresh] = q[fresh]

    return best_q, best_E, done, iters, used


# -- one target: the same method, with scalar bookkeeping --------------------------
def _fk_jac_one(
    kin: _Kin, q: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """:func:`_fk_jac` for one configuration (n,), in Python floats.

    The frames come from :func:`sandbox._chain.frames_single` (the same chain,
    evaluated on frame columns); the Jacobian columns ``[z x (p - o); z]``
    are then a few float operations each, cheaper than numpy calls on
    3-vectors.
    """
    frames = frames_single(kin.robot, q)
    F = np.array(frames[-1]).reshape(3, 4)
    T = np.eye(4)
    T[:3] = F[:, :3] @ kin.tool[:3]
    T[:3, 3] += F[:, 3]
    px, py, pz = T[0, 3], T[1, 3], T[2, 3]
    axes = frames[:-1] if kin.axis_first else frames[1:]
    v0, v1, v2, w0, w1, w2 = [], [], [], [], [], []
    for f, revolute in zip(axes, kin.revolute_list, strict=True):
        zx, zy, zz = f[2], f[6], f[10]
        if revolute:
            rx, ry, rz = px - f[3], py - f[7], pz - f[11]
            v0.append(zy * rz - zz * ry)
            v1.append(zz * rx - zx * rz)
            v2.append(zx * ry - zy * rx)
            w0.append(zx)
            w1.append(zy)
            w2.append(zz)
        else:
            v0.append(zx)
            v1.append(zy)
            v2.append(zz)
            w0.append(0.0)
            w1.append(0.0)
            w2.append(0.0)
    return T, np.array([v0, v1, v2, w0, w1, w2])


def _log_error_one(
    T: npt.NDArray[np.float64], Tt: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """:func:`_log_error` for one pose pair, shape (6,)."""
    if (Tt[0, 0] * T[0, 0] + Tt[1, 1] * T[1, 1] + Tt[2, 2] * T[2, 2]) < -0.5:
        return _log_error(T[None], Tt[None])[0]  # far from aligned: the careful way
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = (
        Tt[:3, :3] @ T[:3, :3].T
    ).tolist()
    c = 0.5 * (r00 + r11 + r22 - 1.0)
    if c < 0.0:
        return _log_error(T[None], Tt[None])[0]
    vx, vy, vz = 0.5 * (r21 - r12), 0.5 * (r02 - r20), 0.5 * (r10 - r01)
    s = math.sqrt(vx * vx + vy * vy + vz * vz)
    f = math.atan2(s, c) / s if s > 0.0 else 1.0
    dp = Tt[:3, 3] - T[:3, 3]
    return np.array([dp[0], dp[1], dp[2], f * vx, f * vy, f * vz])


def _lam_arr(lam: float) -> npt.NDArray[np.float64]:
    return np.array([lam])


def _solve_one(
    prep: _Prepared,
    Tt: npt.NDArray[np.float64],
    q0: npt.NDArray[np.float64] | None,
    rng: np.random.Generator | int | None,
    tol_pos: float,
    tol_rot: float,
    max_iter: int,
    restarts: int,
) -> tuple[npt.NDArray[np.float64], bool, int, int]:
    """One target, starts one after another; returns q, converged, iterations, starts.

    The same Levenberg-Marquardt iteration as :func:`_solve` (read that one
    first); here each start is a plain Python loop over small arrays.
    """
    kin = prep.kin
    n = kin.n
    n_starts = 1 + restarts
    k_near = min(NEAREST_SEEDS, n_starts)
    _, idx = prep.tree.query(
        _features(Tt[None], max(prep.reach, 1e-3))[0], k=k_near, eps=SEED_QUERY_EPS
    )
    seeds = list(_by_margin(kin, prep.seed_q[np.atleast_1d(idx)][None])[0])
    if q0 is not None:
        seeds.insert(0, _project(kin, q0))
    tol_p2, tol_r2 = (0.5 * tol_pos) ** 2, (0.5 * tol_rot) ** 2
    eye = np.eye(n)
    best_q, best_E = seeds[0], math.inf
    total = 0
    for start in range(n_starts):
        if start < len(seeds):
            q = seeds[start]
        else:
            if not isinstance(rng, np.random.Generator):
                rng = check_rng(rng)  # made only when a random start is needed
            q = rng.uniform(kin.lo, kin.hi)
        T, J = _fk_jac_one(kin, q)
        e = _log_error_one(T, Tt)
        E = 0.5 * float(e @ e)
        lam, nu, E_check = LAMBDA0, 2.0, E
        it = 0
        while True:
            ep, er = e[:3], e[3:]
            if float(ep @ ep) <= tol_p2 and float(er @ er) <= tol_r2:
                return q, True, total + it, start + 1
            if it >= CLOSE_ITER_FACTOR * max_iter or (it >= max_iter and E > E_CLOSE):
                break
            if lam > LAMBDA_STUCK:
                break
            if it and it % PROGRESS_EVERY == 0:
                if E > 0.5 * E_check and E > E_CLOSE:
                    break
                E_check = E
            it += 1
            g = J.T @ e
            h = cast(npt.NDArray[np.float64], np.linalg.solve(J.T @ J + lam * eye, g))
            if kin.any_bounded and np.any(
                kin.bounded & ((q + h < kin.lo) | (q + h > kin.hi))
            ):
                h = _limit_step(kin, q[None], h[None], J[None], e[None], _lam_arr(lam))
                h = h[0]
            big = float(np.abs(h).max())
            if big > MAX_STEP:
                h *= MAX_STEP / big
            cand = _project(kin, q + h)
            Tc, Jc = _fk_jac_one(kin, cand)
            ec = _log_error_one(Tc, Tt)
            Ec = 0.5 * float(ec @ ec)
            if Ec < E:
                h = cand - q
                pred = 0.5 * float(h @ (lam * h + g))
                rho = (E - Ec) / pred if pred > 0 else 0.0
                lam *= max(SHRINK_MIN, 1.0 - (2.0 * rho - 1.0) ** 3)
                nu = 2.0
                q, J, e, E = cand, Jc, ec, Ec
            else:
                lam *= nu
                nu *= 2.0
            lam = max(lam, LAMBDA_MIN)
        total += it
        if E < best_E:
            best_q, best_E = q, E
    return best_q, False, total, n_starts


def _solve_phased(prep, Tt, q0, rng, tol_pos, tol_rot, max_iter, restarts, parallel):
    """Cheap first starts for all targets, then many starts side by side.

    Most targets are solved by one of their first starts.  The rest would run
    their restarts one after another in a nearly empty batch, where each
    iteration costs as much as in a full one; so the second phase runs
    :data:`TAIL_PARALLEL` starts at a time per target, and the last
    :data:`TAIL_ROWS` or so targets finish in the one-target solver, each
    continuing from where the batch left it.
    """
    first = min(restarts, FIRST_PHASE_STARTS - 1)
    q, E, done, iters, used = _solve(
        prep, Tt, q0, rng, tol_pos, tol_rot, min(max_iter, FIRST_PHASE_ITER), first,
        parallel, stop_below=TAIL_ROWS,
    )  # fmt: skip
    left = np.flatnonzero(~done)
    if len(left) > TAIL_ROWS and restarts > first:
        # side by side only as far as the batch stays about TAIL_BATCH_ROWS wide
        p2 = int(np.clip(TAIL_BATCH_ROWS // len(left), 1, TAIL_PARALLEL))
        p2 = max(p2, parallel)
        q2, E2, d2, i2, u2 = _solve(
            prep, Tt[left], q[left], rng, tol_pos, tol_rot, max_iter,
            restarts - first, p2, stop_below=TAIL_ROWS,
        )  # fmt: skip
        better = d2 | (E2 < E[left])
        q[left[better]] = q2[better]
        done[left] = d2
        iters[left] += i2
        used[left] += u2
        left = left[~d2]
    for i in left:
        budget = max(0, restarts - int(used[i]))
        qi, ok, it, starts = _solve_one(
            prep, Tt[i], q[i], rng, tol_pos, tol_rot, max_iter, budget
        )
        q[i], done[i] = qi, ok
        iters[i] += it
        used[i] += starts
    return q, done, iters, used


def _reason(
    prep: _Prepared,
    q: npt.NDArray[np.float64],
    pos_err: float,
    rot_err: float,
    tol_pos: float,
    tol_rot: float,
    starts: int,
) -> str:
    """A human reason for a failure (empty on success)."""
    if pos_err <= tol_pos and rot_err <= tol_rot:
        return ""
    at_limit = np.flatnonzero(
        np.isclose(q, prep.kin.lo, rtol=0, atol=1e-9)
        | np.isclose(q, prep.kin.hi, rtol=0, atol=1e-9)
    )
    limits = (
        "; joints " + ", ".join(str(int(i) + 1) for i in at_limit) + " at their limits"
        if len(at_limit)
        else ""
    )
    return (
        f"no solution within {tol_pos:.0e} m / {tol_rot:.0e} rad after {starts} "
        f"starts (best: {pos_err:.3g} m, {rot_err:.3g} rad{limits}); the target "
        "may be outside the workspace or need joints beyond their limits"
    )


def _rng_spec(
    rng: np.random.Generator | int | None,
) -> np.random.Generator | int | None:
    """Validate ``rng`` now; build a Generator from a seed only when needed."""
    if rng is None or isinstance(rng, np.random.Generator):
        return rng
    if isinstance(rng, (int, np.integer)) and not isinstance(rng, bool):
        return rng
    return check_rng(rng)  # raises the standard message


def _check_settings(tol_pos: float, tol_rot: float, max_iter: int, restarts: int):
    for name, value in (("tol_pos", tol_pos), ("tol_rot", tol_rot)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise SandboxError(
                f"numeric IK {name}: expected a positive number, got {value!r}"
            )
    for name, value, low in (("max_iter", max_iter, 1), ("restarts", restarts, 0)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise SandboxError(
                f"numeric IK {name}: expected an integer >= {low}, got {value!r}"
            )
        if value < low:
            raise SandboxError(
                f"numeric IK {name}: expected an integer >= {low}, got {value!r}"
            )


def numeric_batch(
    robot: DHRobot,
    T: npt.ArrayLike,
    q0: npt.ArrayLike | None = None,
    *,
    rng: np.random.Generator | int | None = None,
    tol_pos: float = 1e-10,
    tol_rot: float = 1e-10,
    max_iter: int = 30,
    restarts: int = 40,
    parallel: int = 1,
) -> list[IKResult]:
    """Solve many targets at once, vectorized over targets (and starts).

    Parameters
    ----------
    robot : DHRobot
    T : array_like, shape (m, 4, 4)
        Target tool poses ``T_base_tool`` as :func:`sandbox.dh.fkine` returns
        them (base and tool included).
    q0 : array_like, shape (n,) or (m, n), optional
        Current configuration(s), tried first (rad, m).
    rng : Generator, int or None
        Source of the random restarts.
    tol_pos, tol_rot : float
        Success tolerances [m] and [rad] on the position distance and the
        rotation angle.
    max_iter : int
        Iterations per start.
    restarts : int
        Further starts after the first, per target.
    parallel : int
        Starts run side by side per target (1 is cheapest per target).

    Returns
    -------
    results : list of IKResult, length m

    Examples
    --------
    >>> import sandbox
    >>> robot = sandbox.load_robot("panda")
    >>> q = sandbox.dh.random_q(robot, rng=1, size=3)
    >>> [r.success for r in numeric_batch(robot, robot.fkine(q), rng=2)]
    [True, True, True]
    """
    _check_settings(tol_pos, tol_rot, max_iter, restarts)
    T = check_pose(T)
    if T.ndim != 3:
        raise SandboxError(
            f"numeric_batch T: expected shape (m, 4, 4), got {T.shape}. "
            "Use sandbox.ik.numeric for one target."
        )
    m = T.shape[0]
    prep = _prepare(robot)
    rng = check_rng(rng)
    q0_arr = None
    if q0 is not None:
        q0_arr = check_q(robot, q0, name="q0")
        q0_arr = np.broadcast_to(q0_arr, (m, robot.n)).copy()
    # targets beyond the reach bound fail at once
    dist = np.linalg.norm(T[:, :3, 3] - prep.base_origin, axis=1)
    far = dist > prep.reach + tol_pos
    q = np.zeros((m, robot.n))
    conv = np.zeros(m, dtype=bool)
    iters = np.zeros(m, dtype=np.int64)
    starts = np.zeros(m, dtype=np.int64)
    q[far] = prep.kin.mid if q0_arr is None else q0_arr[far]
    near = np.flatnonzero(~far)
    kernel = _nb_kernel(load=len(near) >= COMPILED_MIN_BATCH)
    if len(near) and kernel is not None:
        q[near], conv[near], iters[near], starts[near] = _solve_compiled(
            kernel,
            prep,
            T[near],
            None if q0_arr is None else q0_arr[near],
            rng,
            tol_pos,
            tol_rot,
            max_iter,
            restarts,
        )
    elif len(near):
        q[near], conv[near], iters[near], starts[near] = _solve_phased(
            prep,
            T[near],
            None if q0_arr is None else q0_arr[near],
            rng,
            tol_pos,
            tol_rot,
            max_iter,
            restarts,
            parallel,
        )
    q = _tidy(robot, prep, q, q0_arr)
    pos, rot = pose_error(robot.fkine(q), T)
    return [
        _result(
            robot,
            prep,
            q[i],
            dist[i],
            pos[i],
            rot[i],
            iters[i],
            starts[i],
            far[i],
            tol_pos,
            tol_rot,
        )  # fmt: skip
        for i in range(m)
    ]


def _tidy(robot, prep, q, q0):
    """The 2*pi-equivalent (within limits) of each answer nearest q0, else the
    middle of the limits: the same pose, joint values people recognise."""
    kin = prep.kin
    if not np.any(kin.wraps):
        return q
    ref = kin.mid if q0 is None else q0
    best = q.copy()
    best_dist = np.where(kin.wraps, np.abs(q - ref), np.inf)
    turns = np.round((ref - q) / (2 * math.pi))
    for dj in (-1.0, 0.0, 1.0):
        c = q + 2 * math.pi * (turns + dj)
        dist = np.abs(c - ref)
        take = kin.wraps & (c >= kin.lo) & (c <= kin.hi) & (dist < best_dist)
        best = np.where(take, c, best)
        best_dist = np.where(take, dist, best_dist)
    return best


def _result(robot, prep, q, dist, pos, rot, iters, starts, far, tol_pos, tol_rot):
    if far:
        reason = (
            f"target {dist - prep.reach:.3g} m beyond reach ({dist:.3g} m "
            f"from the base, reach at most {prep.reach:.3g} m)"
        )
    else:
        reason = _reason(prep, q, pos, rot, tol_pos, tol_rot, starts)
    return IKResult(
        q=q,
        success=not reason,
        pos_err=float(pos),
        rot_err=float(rot),
        iterations=int(iters),
        reason=reason,
    )


def numeric(
    robot: DHRobot,
    T: npt.ArrayLike,
    q0: npt.ArrayLike | None = None,
    *,
    rng: np.random.Generator | int | None = None,
    tol_pos: float = 1e-10,
    tol_rot: float = 1e-10,
    max_iter: int = 30,
    restarts: int = 40,
) -> IKResult:
    """Solve one target by Levenberg-Marquardt on the full pose error.

    Parameters
    ----------
    robot : DHRobot
    T : array_like, shape (4, 4)
        Target tool pose ``T_base_tool`` (base and tool included).
    q0 : array_like, shape (n,), optional
        Current configuration (rad, m), tried as the first start, so that the
        answer tends to be the solution nearest to it.
    rng : Generator, int or None
        Source of the random restarts (seed it for reproducible answers).
    tol_pos, tol_rot : float
        Success tolerances: position distance [m] and rotation angle [rad].
    max_iter : int
        Iterations per start.
    restarts : int
        Further starts after the first (nearest seed-table entries, then
        uniformly random within the limits), run one after another.

    Returns
    -------
    IKResult
        ``q`` within ``robot.qlim`` and finite; ``success`` when both errors
        are within tolerance; otherwise ``reason`` says why.

    See Also
    --------
    numeric_batch : many targets at once.
    sandbox.ik.analytic : every closed-form solution, when the arm has one.

    Examples
    --------
    >>> import numpy as np, sandbox
    >>> robot = sandbox.load_robot("ur5")
    >>> res = numeric(robot, robot.fkine([0.1, -1.0, 1.2, -0.5, 1.4, 0.3]), rng=0)
    >>> res.success, res.pos_err < 1e-10, res.rot_err < 1e-10
    (True, True, True)
    >>> far = np.eye(4); far[0, 3] = 2.0
    >>> numeric(robot, far).reason
    'target 0.807 m beyond reach (2 m from the base, reach at most 1.19 m)'
    """
    T = check_pose(T)
    if T.shape != (4, 4):
        raise SandboxError(
            f"numeric T: expected shape (4, 4), got {T.shape}. "
            "Use sandbox.ik.numeric_batch for many targets."
        )
    if q0 is not None:
        q0 = check_q(robot, q0, name="q0")
        if q0.shape != (robot.n,):
            raise SandboxError(
                f"numeric q0: expected shape ({robot.n},), got {q0.shape}"
            )
    _check_settings(tol_pos, tol_rot, max_iter, restarts)
    prep = _prepare(robot)
    dist = float(np.linalg.norm(T[:3, 3] - prep.base_origin))
    far = dist > prep.reach + tol_pos
    if far:
        q, iters, starts = (prep.kin.mid if q0 is None else q0), 0, 0
    else:
        kernel = _nb_kernel(load=False)
        if kernel is not None:
            Q, _, it_, st_ = _solve_compiled(
                kernel, prep, T[None], None if q0 is None else q0[None],
                _rng_spec(rng), tol_pos, tol_rot, max_iter, restarts,
            )  # fmt: skip
            q, iters, starts = Q[0], int(it_[0]), int(st_[0])
        else:
            q, _, iters, starts = _solve_one(
                prep, T, q0, _rng_spec(rng), tol_pos, tol_rot, max_iter, restarts
            )
    q = _tidy(robot, prep, q[None], None if q0 is None else q0[None])[0]
    pos, rot = pose_error(robot.fkine(q), T)
    return _result(robot, prep, q, dist, pos, rot, iters, starts, far, tol_pos, tol_rot)


# -- the naive approaches, kept for the lessons -------------------------------------
def position_only_slsqp(
    robot: DHRobot,
    T: npt.ArrayLike,
    q0: npt.ArrayLike,
    *,
    tol_pos: float = 1e-10,
    tol_rot: float = 1e-10,
) -> IKResult:
    """Minimize only the position error with scipy's SLSQP (a naive approach).

    The objective ``|p(q) - p_target|^2`` ignores orientation, so the answer
    reaches the point with whatever orientation the optimizer ends at: the
    rotation error is typically large (REFERENCE.md measured a median of
    2.4 rad on UR5).  Kept as a named function so a lesson can show it.

    Parameters
    ----------
    robot : DHRobot
    T : array_like, shape (4, 4)
        Target tool pose; only its position is used by the objective.
    q0 : array_like, shape (n,)
        Start (rad, m).
    tol_pos, tol_rot : float
        Tolerances [m], [rad] of the full-pose success test in the result.

    Returns
    -------
    IKResult
        ``success`` judged on the full pose, so usually False with a reason
        naming the orientation error.
    """
    from scipy.optimize import minimize

    T = check_pose(T)
    q0 = check_q(robot, q0, name="q0")
    p_t = T[:3, 3]
    kin = _prepare(robot).kin

    def cost(q: npt.NDArray[np.float64]) -> tuple[float, npt.NDArray[np.float64]]:
        Tq, J = _fk_jac_one(kin, q)
        dp = Tq[:3, 3] - p_t
        return float(dp @ dp), 2.0 * (J[:3].T @ dp)

    res = minimize(
        cost,
        _project(kin, q0),
        jac=True,
        method="SLSQP",
        bounds=list(zip(kin.lo, kin.hi, strict=True)),
        options={"ftol": 1e-24, "maxiter": 500},
    )
    q = np.clip(res.x, kin.lo, kin.hi)
    pos, rot = (float(v) for v in pose_error(robot.fkine(q), T))
    reason = ""
    if pos > tol_pos or rot > tol_rot:
        reason = (
            f"position-only objective: position error {pos:.3g} m, but the "
            f"orientation was never asked for and is off by {rot:.3g} rad"
        )
    return IKResult(q, not reason, pos, rot, int(res.nit), reason)


@dataclass(frozen=True)
class NewtonHistory:
    """Every iterate of plain pseudo-inverse Newton steps.

    Attributes
    ----------
    q : ndarray, shape (steps + 1, n)
        Iterates, ``q[0]`` the start (rad, m); not kept within limits.
    pos_err, rot_err : ndarray, shape (steps + 1,)
        Position [m] and rotation [rad] error at each iterate.
    step : ndarray, shape (steps,)
        Largest joint change of each step [rad or m]: it blows up near a
        singularity, where ``pinv(J)`` has huge entries.
    cond : ndarray, shape (steps,)
        Condition number of ``J`` where each step was taken.
    """

    q: npt.NDArray[np.float64]
    pos_err: npt.NDArray[np.float64]
    rot_err: npt.NDArray[np.float64]
    step: npt.NDArray[np.float64]
    cond: npt.NDArray[np.float64]


def pinv_newton_steps(
    robot: DHRobot, T: npt.ArrayLike, q0: npt.ArrayLike, steps: int
) -> NewtonHistory:
    """Take ``steps`` undamped Newton steps ``dq = pinv(J) e`` (a naive approach).

    No damping, no step limit, no joint limits: near a singularity the
    smallest singular value of ``J`` is tiny, ``pinv(J)`` divides by it and the
    step explodes.  Compare :func:`numeric`, whose damping keeps the step
    bounded.  Values stay finite (``pinv`` cuts singular values below its
    ``rcond``), never NaN.

    Parameters
    ----------
    robot : DHRobot
    T : array_like, shape (4, 4)
        Target tool pose.
    q0 : array_like, shape (n,)
        Start (rad, m).
    steps : int
        Number of steps (>= 0).

    Returns
    -------
    NewtonHistory
    """
    T = check_pose(T)
    q = check_q(robot, q0, name="q0").copy()
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 0:
        raise SandboxError(
            f"pinv_newton_steps steps: expected an integer >= 0, got {steps!r}"
        )
    kin = _prepare(robot).kin
    qs, step, cond = [q.copy()], [], []
    for _ in range(steps):
        Tq, J = _fk_jac_one(kin, q)
        e = _log_error_one(Tq, T)
        s = np.linalg.svd(J, compute_uv=False)
        cond.append(s[0] / s[-1] if s[-1] > 0 else math.inf)
        dq = np.linalg.pinv(J) @ e
        step.append(float(np.abs(dq).max()))
        q = q + dq
        qs.append(q.copy())
    Q = np.array(qs)
    pos, rot = pose_error(robot.fkine(Q), T)
    return NewtonHistory(Q, pos, rot, np.array(step), np.array(cond))


# -- optional compiled kernel (Numba), same method -----------------------------------
# The numpy code above is the reference and is what a reader should study.  With
# Numba installed (``pip install dh-sandbox[fast]``; ``SANDBOX_NUMBA=0`` switches
# it off, see ``sandbox._numba``), the iteration below runs compiled: the same
# Levenberg-Marquardt steps, gain ratio, active-set limit handling, progress
# check and start order, written as loops over floats.  Seeds are computed by
# the numpy code (nearest table entries, q0, the caller's random generator) and
# passed in, so both paths try the same starts in the same order.
_nb_eval = None  # the compiled _nb_eval_py, set by _nb_kernel()
_NB_KERNEL = None


def _nb_eval_py(q, theta, d, prismatic, a, ca, sa, twist, zoff, base, tool,
                standard, Tt, J, e):  # fmt: skip
    """FK, Jacobian and log-map error at q; returns (E, |dp|^2, |w|^2)."""
    n = q.shape[0]
    x0, x1, x2 = base[0, 0], base[1, 0], base[2, 0]
    y0, y1, y2 = base[0, 1], base[1, 1], base[2, 1]
    z0, z1, z2 = base[0, 2], base[1, 2], base[2, 2]
    p0, p1, p2 = base[0, 3], base[1, 3], base[2, 3]
    zs = np.empty((n, 3))
    os_ = np.empty((n, 3))
    for i in range(n):
        if prismatic[i]:
            th, di = theta[i], q[i] + d[i]
        else:
            th, di = q[i] + theta[i], d[i]
        if standard:
            zs[i, 0], zs[i, 1], zs[i, 2] = z0, z1, z2
            os_[i, 0], os_[i, 1], os_[i, 2] = p0, p1, p2
        else:
            if twist[i]:
                y0, y1, y2, z0, z1, z2 = (
                    ca[i] * y0 + sa[i] * z0, ca[i] * y1 + sa[i] * z1,
                    ca[i] * y2 + sa[i] * z2, ca[i] * z0 - sa[i] * y0,
                    ca[i] * z1 - sa[i] * y1, ca[i] * z2 - sa[i] * y2,
                )  # fmt: skip
            p0, p1, p2 = p0 + a[i] * x0, p1 + a[i] * x1, p2 + a[i] * x2
        c, s = np.cos(th), np.sin(th)
        x0, x1, x2, y0, y1, y2 = (
            c * x0 + s * y0, c * x1 + s * y1, c * x2 + s * y2,
            c * y0 - s * x0, c * y1 - s * x1, c * y2 - s * x2,
        )  # fmt: skip
        if zoff[i]:
            p0, p1, p2 = p0 + di * z0, p1 + di * z1, p2 + di * z2
        if standard:
            p0, p1, p2 = p0 + a[i] * x0, p1 + a[i] * x1, p2 + a[i] * x2
            if twist[i]:
                y0, y1, y2, z0, z1, z2 = (
                    ca[i] * y0 + sa[i] * z0, ca[i] * y1 + sa[i] * z1,
                    ca[i] * y2 + sa[i] * z2, ca[i] * z0 - sa[i] * y0,
                    ca[i] * z1 - sa[i] * y1, ca[i] * z2 - sa[i] * y2,
                )  # fmt: skip
        else:
            zs[i, 0], zs[i, 1], zs[i, 2] = z0, z1, z2
            os_[i, 0], os_[i, 1], os_[i, 2] = p0, p1, p2
    # tool: R = [x y z] R_tool, p = [x y z] t_tool + p
    R = np.empty((3, 3))
    for k in range(3):
        R[0, k] = x0 * tool[0, k] + y0 * tool[1, k] + z0 * tool[2, k]
        R[1, k] = x1 * tool[0, k] + y1 * tool[1, k] + z1 * tool[2, k]
        R[2, k] = x2 * tool[0, k] + y2 * tool[1, k] + z2 * tool[2, k]
    px = x0 * tool[0, 3] + y0 * tool[1, 3] + z0 * tool[2, 3] + p0
    py = x1 * tool[0, 3] + y1 * tool[1, 3] + z1 * tool[2, 3] + p1
    pz = x2 * tool[0, 3] + y2 * tool[1, 3] + z2 * tool[2, 3] + p2
    for j in range(n):
        zx, zy, zz = zs[j, 0], zs[j, 1], zs[j, 2]
        if prismatic[j]:
            J[0, j], J[1, j], J[2, j] = zx, zy, zz
            J[3, j], J[4, j], J[5, j] = 0.0, 0.0, 0.0
        else:
            rx, ry, rz = px - os_[j, 0], py - os_[j, 1], pz - os_[j, 2]
            J[0, j] = zy * rz - zz * ry
            J[1, j] = zz * rx - zx * rz
            J[2, j] = zx * ry - zy * rx
            J[3, j], J[4, j], J[5, j] = zx, zy, zz
    # error [p_t - p; log(R_t R^T)]
    e[0], e[1], e[2] = Tt[0, 3] - px, Tt[1, 3] - py, Tt[2, 3] - pz
    M = np.empty((3, 3))
    for r in range(3):
        for k in range(3):
            M[r, k] = Tt[r, 0] * R[k, 0] + Tt[r, 1] * R[k, 1] + Tt[r, 2] * R[k, 2]
    vx, vy, vz = (
        0.5 * (M[2, 1] - M[1, 2]),
        0.5 * (M[0, 2] - M[2, 0]),
        0.5 * (M[1, 0] - M[0, 1]),
    )
    sn = np.sqrt(vx * vx + vy * vy + vz * vz)
    cs = 0.5 * (M[0, 0] + M[1, 1] + M[2, 2] - 1.0)
    ang = np.arctan2(sn, cs)
    if cs >= 0.0:
        f = ang / sn if sn > 0.0 else 1.0
        e[3], e[4], e[5] = f * vx, f * vy, f * vz
    else:  # (R + R^T)/2 - c I = (1 - c) a a^T
        best, kk = -1.0, 0
        for k in range(3):
            if M[k, k] - cs > best:
                best, kk = M[k, k] - cs, k
        col = np.empty(3)
        for r in range(3):
            col[r] = 0.5 * (M[r, kk] + M[kk, r]) - (cs if r == kk else 0.0)
        nrm = np.sqrt(col[0] ** 2 + col[1] ** 2 + col[2] ** 2)
        sign = 1.0 if col[0] * vx + col[1] * vy + col[2] * vz >= 0.0 else -1.0
        for r in range(3):
            e[3 + r] = sign * ang * col[r] / nrm
    pos2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2]
    rot2 = e[3] * e[3] + e[4] * e[4] + e[5] * e[5]
    return 0.5 * (pos2 + rot2), pos2, rot2


def _nb_lm_py(Tts, seeds, n_seeds, theta, d, prismatic, a, ca, sa, twist, zoff,
              base, tool, standard, lo, hi, mid, bounded, tol_p2, tol_r2,
              max_iter, params, out_q, out_conv, out_iters, out_starts):  # fmt: skip
    """The LM iteration of :func:`_solve_one` over every target, compiled."""
    lam0, lam_min, lam_stuck, max_step, e_close, shrink_min = (
        params[0], params[1], params[2], params[3], params[4], params[5],
    )  # fmt: skip
    progress_every, close_factor = int(params[6]), int(params[7])
    m, _, n = seeds.shape
    two_pi = 2.0 * np.pi
    J = np.empty((6, n))
    Jc = np.empty((6, n))
    e = np.empty(6)
    ec = np.empty(6)
    H = np.empty((n, n))
    L = np.empty((n, n))
    g = np.empty(n)
    rhs = np.empty(n)
    h = np.empty(n)
    dfix = np.empty(n)
    q = np.empty(n)
    cand = np.empty(n)
    free = np.empty(n, np.bool_)
    eres = np.empty(6)
    for t in range(m):
        Tt = Tts[t]
        best_E = np.inf
        total = 0
        out_conv[t] = False
        for r in range(n):
            out_q[t, r] = seeds[t, 0, r]
        for st in range(n_seeds[t]):
            for r in range(n):
                q[r] = seeds[t, st, r]
            E, p2, r2 = _nb_eval(q, theta, d, prismatic, a, ca, sa, twist, zoff,
                                 base, tool, standard, Tt, J, e)  # fmt: skip
            lam, nu, E_check, it = lam0, 2.0, E, 0
            done = False
            while True:
                if p2 <= tol_p2 and r2 <= tol_r2:
                    done = True
                    break
                if it >= close_factor * max_iter or (it >= max_iter and E > e_close):
                    break
                if lam > lam_stuck:
                    break
                if it > 0 and it % progress_every == 0:
                    if E > 0.5 * E_check and E > e_close:
                        break
                    E_check = E
                it += 1
                for i in range(n):
                    free[i] = True
                    dfix[i] = 0.0
                for sweep in range(2):  # 2nd sweep: blocked joints held
                    for k in range(6):
                        eres[k] = e[k]
                        for j in range(n):
                            eres[k] -= J[k, j] * dfix[j]
                    for i in range(n):
                        acc = 0.0
                        for k in range(6):
                            acc += J[k, i] * eres[k]
                        g[i] = acc if free[i] else 0.0
                        for j in range(n):
                            if free[i] and free[j]:
                                acc = 0.0
                                for k in range(6):
                                    acc += J[k, i] * J[k, j]
                                H[i, j] = acc
                            else:
                                H[i, j] = 0.0
                        H[i, i] += lam
                    # Cholesky H = L L^T, then two triangular solves
                    for j in range(n):
                        s_ = H[j, j]
                        for k in range(j):
                            s_ -= L[j, k] * L[j, k]
                        L[j, j] = np.sqrt(max(s_, 1e-300))
                        for i in range(j + 1, n):
                            s_ = H[i, j]
                            for k in range(j):
                                s_ -= L[i, k] * L[j, k]
                            L[i, j] = s_ / L[j, j]
                    for i in range(n):
                        s_ = g[i]
                        for k in range(i):
                            s_ -= L[i, k] * rhs[k]
                        rhs[i] = s_ / L[i, i]
                    for i in range(n - 1, -1, -1):
                        s_ = rhs[i]
                        for k in range(i + 1, n):
                            s_ -= L[k, i] * h[k]
                        h[i] = s_ / L[i, i]
                    for i in range(n):
                        h[i] += dfix[i]
                    if sweep == 1:
                        break
                    blocked = False
                    for i in range(n):
                        tgt_i = q[i] + h[i]
                        if bounded[i] and (tgt_i < lo[i] or tgt_i > hi[i]):
                            blocked = True
                            free[i] = False
                            dfix[i] = min(max(tgt_i, lo[i]), hi[i]) - q[i]
                    if not blocked:
                        break
                big = 0.0
                for i in range(n):
                    big = max(big, abs(h[i]))
                if big > max_step:
                    for i in range(n):
                        h[i] *= max_step / big
                for i in range(n):
                    v = q[i] + h[i]
                    if v < lo[i] or v > hi[i]:
                        if not prismatic[i]:
                            v = mid[i] + ((v - mid[i] + np.pi) % two_pi) - np.pi
                        v = min(max(v, lo[i]), hi[i])
                    cand[i] = v
                Ec, p2c, r2c = _nb_eval(cand, theta, d, prismatic, a, ca, sa,
                                        twist, zoff, base, tool, standard, Tt,
                                        Jc, ec)  # fmt: skip
                if Ec < E:
                    pred = 0.0
                    for i in range(n):
                        hh = cand[i] - q[i]
                        pred += hh * (lam * hh + g[i])
                    pred *= 0.5
                    rho = (E - Ec) / pred if pred > 0.0 else 0.0
                    lam *= max(shrink_min, 1.0 - (2.0 * rho - 1.0) ** 3)
                    nu = 2.0
                    for i in range(n):
                        q[i] = cand[i]
                    for k in range(6):
                        e[k] = ec[k]
                        for j in range(n):
                            J[k, j] = Jc[k, j]
                    E, p2, r2 = Ec, p2c, r2c
                else:
                    lam *= nu
                    nu *= 2.0
                lam = max(lam, lam_min)
            total += it
            if done or E < best_E:
                best_E = E
                for r in range(n):
                    out_q[t, r] = q[r]
            if done:
                out_conv[t] = True
                out_starts[t] = st + 1
                break
            out_starts[t] = st + 1
        out_iters[t] = total


def _nb_kernel(load: bool = True):
    """The compiled kernel, or None (no Numba, SANDBOX_NUMBA=0, or not loaded
    yet and ``load`` is False)."""
    global _NB_KERNEL, _nb_eval
    if os.environ.get("SANDBOX_NUMBA", "1") == "0":
        return None
    if _NB_KERNEL is not None or not load:
        return _NB_KERNEL
    from sandbox import _numba

    if not _numba.available():
        return None
    import numba

    _nb_eval = numba.njit(cache=True, nogil=True)(_nb_eval_py)
    _NB_KERNEL = numba.njit(cache=True, nogil=True)(_nb_lm_py)
    return _NB_KERNEL


def load_compiled() -> bool:
    """Load the optional compiled kernel now; True if it is in use.

    With Numba installed, :func:`numeric_batch` loads it on its first batch
    of :data:`COMPILED_MIN_BATCH` targets or more (about a second from the
    on-disk cache; the first compile on a machine takes longer), and
    :func:`numeric` uses it from then on.  Call this first to make single
    solves fast from the start.  ``SANDBOX_NUMBA=0`` keeps the numpy path.
    """
    kernel = _nb_kernel(load=True)
    if kernel is None:
        return False
    robot = DHRobot([DHLink(a=1.0)], name="warm-up")
    numeric_batch(robot, robot.fkine(np.zeros((COMPILED_MIN_BATCH, 1))), rng=0)
    return True


def _nb_run(kernel, prep, Tt, seeds, n_seeds, tol_pos, tol_rot, max_iter):
    m, n = Tt.shape[0], prep.kin.n
    out_q = np.empty((m, n))
    out_conv = np.zeros(m, dtype=np.bool_)
    out_iters = np.zeros(m, dtype=np.int64)
    out_starts = np.zeros(m, dtype=np.int64)
    kernel(
        np.ascontiguousarray(Tt), np.ascontiguousarray(seeds),
        np.ascontiguousarray(n_seeds, dtype=np.int64), *prep.nb_args,
        (0.5 * tol_pos) ** 2, (0.5 * tol_rot) ** 2, int(max_iter), _NB_PARAMS,
        out_q, out_conv, out_iters, out_starts,
    )  # fmt: skip
    return out_q, out_conv, out_iters, out_starts


#: Solver constants in the order the compiled kernel reads them.
_NB_PARAMS = np.array(
    [LAMBDA0, LAMBDA_MIN, LAMBDA_STUCK, MAX_STEP, E_CLOSE, SHRINK_MIN,
     PROGRESS_EVERY, CLOSE_ITER_FACTOR], dtype=np.float64,
)  # fmt: skip
_NB_PARAMS.setflags(write=False)


def _solve_compiled(kernel, prep, Tt, q0, rng, tol_pos, tol_rot, max_iter, restarts):
    """The compiled iteration over the same starts as the numpy solver.

    First the listed starts (q0, the nearest table entries by margin), then,
    for the targets still unsolved, uniformly random ones from ``rng``.
    """
    kin = prep.kin
    m = Tt.shape[0]
    n_starts = 1 + restarts
    k_near = min(NEAREST_SEEDS, n_starts)
    _, idx = prep.tree.query(
        _features(Tt, max(prep.reach, 1e-3)), k=k_near, eps=SEED_QUERY_EPS
    )
    near = _by_margin(kin, prep.seed_q[np.asarray(idx).reshape(m, k_near)])
    if q0 is not None:
        near = np.concatenate([_project(kin, q0)[:, None, :], near], axis=1)
    near = near[:, :n_starts]
    listed = near.shape[1]
    q, conv, iters, starts = _nb_run(
        kernel, prep, Tt, near, np.full(m, listed), tol_pos, tol_rot, max_iter
    )
    left = np.flatnonzero(~conv)
    n_random = n_starts - listed
    if len(left) and n_random > 0:
        rng = check_rng(rng)
        seeds = rng.uniform(kin.lo, kin.hi, size=(len(left), n_random, kin.n))
        q2, c2, i2, s2 = _nb_run(
            kernel, prep, Tt[left], seeds, np.full(len(left), n_random), tol_pos,
            tol_rot, max_iter,
        )  # fmt: skip
        # keep the better of the two passes for targets that failed both
        T1, _ = _fk_jac(kin, q[left], want_jac=False)
        T2, _ = _fk_jac(kin, q2, want_jac=False)
        e1 = _log_error(T1, Tt[left])
        e2 = _log_error(T2, Tt[left])
        better = c2 | (np.einsum("ij,ij->i", e2, e2) < np.einsum("ij,ij->i", e1, e1))
        q[left[better]] = q2[better]
        conv[left] = c2
        iters[left] += i2
        starts[left] += s2
    return q, conv, iters, starts
