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
with the optional compiled kernel (Numba, see :func:`load_compiled`) a single
solve takes a median of 0.2-0.4 ms and batches of 1000-10000 targets 22-55 us
per target; the numpy path alone 0.45-0.65 ms single (Python floats, one
small numpy solve per iteration) and 70-110 us per target in batches of 200
(about 60 iterations, each some 150 numpy calls on (., rows) columns: the
cost per call, not per row, dominates once few rows are left).
Success on random reachable targets at 1e-10 m / 1e-10 rad: >= 99.9% for
every built-in arm (the slow tests run 5000 targets per arm on both paths).

Internally, FK and the Jacobian are evaluated on frame columns, the way
:mod:`sandbox.dh._chain` does (Python floats for one configuration, (3, m) arrays
for batches), and are tested against :func:`sandbox.dh.fkine` and
:func:`sandbox.dh.jacobian`; the errors reported in
:class:`~sandbox.ik.result.IKResult` always come from the public
:func:`sandbox.dh.fkine` and :func:`sandbox.spatial.pose_error`.

Layout: this module is the public face (input checks, the reach test,
results and reasons).  The iteration lives in ``sandbox.ik._lm_numpy``, its
kernels in ``sandbox.ik._lm_kernels``, the per-arm seed table in
``sandbox.ik._lm_seeds``, the compiled copy in ``sandbox.ik._lm_numba``, and
the naive methods in ``sandbox.ik._naive``.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from sandbox import accel
from sandbox._checks import check_rng
from sandbox.dh import DHRobot, check_q, check_robot
from sandbox.errors import SandboxError
from sandbox.ik._lm_numba import _nb_kernel, _solve_compiled
from sandbox.ik._lm_numpy import _solve_one, _solve_phased
from sandbox.ik._lm_seeds import _prepare, _Prepared, reach_bound
from sandbox.ik._naive import NewtonHistory, pinv_newton_steps, position_only_slsqp
from sandbox.ik.result import IKResult
from sandbox.spatial import check_pose, distance, pose_error

__all__ = [
    "numeric",
    "numeric_batch",
    "reach_bound",
    "position_only_slsqp",
    "pinv_newton_steps",
    "NewtonHistory",
    "load_compiled",
]

#: numeric_batch takes the optional compiled kernel for this many targets
#: (the one threshold of :mod:`sandbox.accel`); numeric takes it whenever
#: Numba is available.
COMPILED_MIN_BATCH = accel.MIN_BATCH
#: Seconds the first :func:`load_compiled` took (compiling, or loading from
#: Numba's cache, and one warm-up batch); None until then.
load_seconds: float | None = None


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
        Iterations per start; a start already within about 1e-4 of the target
        may run 16 times as many (the last digits near a singular target come
        slowly).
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
    robot = check_robot(robot)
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
    dist = distance(T[:, :3, 3], prep.base_origin)
    far = dist > prep.reach + tol_pos
    q = np.zeros((m, robot.n))
    conv = np.zeros(m, dtype=bool)
    iters = np.zeros(m, dtype=np.int64)
    starts = np.zeros(m, dtype=np.int64)
    q[far] = prep.kin.mid if q0_arr is None else q0_arr[far]
    near = np.flatnonzero(~far)
    kernel = _nb_kernel() if accel.wanted(len(near)) else None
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
        Iterations per start; a start already within about 1e-4 of the target
        may run 16 times as many (the last digits near a singular target come
        slowly).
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
    robot = check_robot(robot)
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
    dist = float(distance(T[:3, 3], prep.base_origin))
    far = dist > prep.reach + tol_pos
    if far:
        q, iters, starts = (prep.kin.mid if q0 is None else q0), 0, 0
    else:
        kernel = _nb_kernel()  # loaded now if wanted: the path is not history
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


def load_compiled() -> bool:
    """Load the optional compiled kernel now; True if it is in use.

    With Numba installed (and ``SANDBOX_NUMBA`` not ``0``), :func:`numeric`
    and batches of :data:`COMPILED_MIN_BATCH` targets or more load it when
    they first need it (about a second from the on-disk cache; the first
    compile on a machine takes longer).  Call this first to pay that before
    timing anything.
    """
    global load_seconds
    if _nb_kernel() is None:
        return False
    if load_seconds is None:
        load_seconds = sum(k.seconds for k in accel.kernels() if k.name == "ik.lm")
    return True
