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
A step that would carry a joint past a limit it cannot wrap around stops
that joint on the limit and re-solves the others (an active set); every
candidate is then projected into the limits (a revolute joint first tries a
2*pi-equivalent inside them, :func:`sandbox.limits.shift_into_range`, then
it is clipped).

Solutions against the limits.  A revolute joint with just under a turn of
range (+-3.1 rad, say) has a gap it cannot cross: a start that needs the
joint a little past +3.1 stalls there, though the target is solved just
past -3.1.  So a start that stalls with a joint held at a limit continues
once from that joint's other limit.  Measured on 12 random 6- and 7-joint
arms (limits +-3.1 or sub-ranges such as [-2.2, 1.4]) x 400 reachable
targets, one target at a time: 99.375% solved before, 99.958% after, with
the median iterations unchanged (11) and the 99th percentile down from 353
to 223.

Initial guesses matter more than anything else for speed.  For each arm a
table of random configurations and their poses is built once (and cached).
Every target tries one list of starts on every path: q0, then
the table entries whose poses are nearest to the target (a k-d tree over
position and rotation), then uniformly random ones, drawn from a per-target
key by a counter-based generator.  With no ``rng`` the key is a hash of the
target, so the same call gives the same answer (docs/conventions.md,
"Randomness and reproducibility").  Rows of the batch solver are
(target, start) pairs.  The few targets left after the first starts run
several starts side by side, and the very last ones finish in the
one-target solver.

Hard targets: probe, then continue the best.  A target that its first
start does not solve (29% on random general arms, 9% on the built-ins) is
often one where every solution has a joint near a limit; it needed 7 to 40
starts of some 17 iterations each, which made the numpy path's 99th
percentile ten times its median.  Whether a start will succeed shows
early, so the numpy one-target solver runs the next 16 starts of the list
side by side for 4 iterations (one numpy call per step for all of them)
and then continues them one at a time, lowest error first
(``sandbox.ik._lm_schedule``).  On six sets of 6 general arms x 200
targets like those of ``sandbox bench`` (before and after run at the same
time, one per core) this took the 99th percentile from 9.1-10.7 ms to
4.9-6.6 ms (p99/median from 11.3-14.5 to 5.8-7.1); the median target is
still solved by its first start in the same iterations, and the success
rate is unchanged.  The compiled kernel
runs every start one after another: at about 2 us an iteration, a probe
would only cost it.

Speed (measured here, 2 shared cores whose speed drifts by up to 2x, so
compare within one run; reproduce with ``sandbox bench --only ik``, and
``SANDBOX_NUMBA=0`` for the numpy path): on UR5 targets, with the optional
compiled kernel (Numba, see :func:`load_compiled`) a single solve took a
median of 0.48 ms and batches of 200 40 us per target; the numpy path
alone 0.94 ms single (Python floats, one small LAPACK solve per iteration)
and 167 us per target in batches of 200 (one numpy call per step serves
every row; the cost per call, not per row, dominates once few rows are
left).  A single solve has a fixed cost of about 0.5 ms (the checks, the
seed look-up, the answer's FK: a UR5 target given its own solution as q0
took a median of 0.56 ms on the numpy path); each iteration adds about
2 us compiled and 0.1-0.15 ms on the numpy path (7 for the median target).
Success on random reachable targets at 1e-10 m / 1e-10 rad: >= 99.9% for
every built-in arm (the slow tests run 5000 targets per arm on both paths)
and on hypothesis-generated general arms
(``tests/reliability/test_numeric_general_arms.py``); ``sandbox bench``
times the general arms next to roboticstoolbox-python's ``ik_LM``.

Internally, FK and the Jacobian are evaluated on frame columns, the way
:mod:`sandbox.dh._chain` does (Python floats for one configuration, (3, m) arrays
for batches), and are tested against :func:`sandbox.dh.fkine` and
:func:`sandbox.dh.jacobian`; the errors reported in
:class:`~sandbox.ik.result.IKResult` always come from the public
:func:`sandbox.dh.fkine` and :func:`sandbox.spatial.pose_error`.

Layout: this module is the public face (input checks, the reach test,
results and reasons).  The iteration lives in ``sandbox.ik._lm_numpy`` (one
start) and ``sandbox.ik._lm_numpy_batch`` (rows of a batch), the order of a
target's starts in ``sandbox.ik._lm_schedule``, its kernels
in ``sandbox.ik._lm_kernels``, ``_lm_columns`` and ``_lm_one``, the per-arm
seed table in ``sandbox.ik._lm_seeds``, the compiled copy in
``sandbox.ik._lm_numba``, and the naive methods in ``sandbox.ik._naive``.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from sandbox import accel
from sandbox.dh import DHRobot, check_q, check_robot
from sandbox.errors import SandboxError
from sandbox.ik._lm_kernels import AT_LIMIT_ATOL
from sandbox.ik._lm_numba import _nb_kernel, _solve_compiled
from sandbox.ik._lm_numpy import _Settings
from sandbox.ik._lm_schedule import _solve_one, _solve_phased
from sandbox.ik._lm_seeds import _prepare, _Prepared, _start_keys
from sandbox.ik._naive import NewtonHistory, pinv_newton_steps, position_only_slsqp
from sandbox.ik.result import IKResult
from sandbox.limits import beyond_reach_reason, nearest_equivalent, reach_bound
from sandbox.spatial import check_pose, distance, pose_error, pose_error_vector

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
    settings: _Settings,
    starts: int,
) -> str:
    """A human reason for a failure (empty on success).

    The target was not shown to be outside the workspace (that reason comes
    from the reach bound, :func:`_result`), so the reason says what was
    tried and where the best attempt ended, naming the joints it held at a
    limit (a hint that the target needs them there, or beyond).
    """
    tol_pos, tol_rot = settings.tol_pos, settings.tol_rot
    if pos_err <= tol_pos and rot_err <= tol_rot:
        return ""
    held = []
    for j in range(len(q)):
        for side, bound in (("lower", prep.kin.lo[j]), ("upper", prep.kin.hi[j])):
            if abs(q[j] - bound) <= AT_LIMIT_ATOL:
                held.append(f"q{j + 1} at its {side} limit {bound:.4g}")
    limits = "; " + ", ".join(held) if held else ""
    return (
        f"no solution within {tol_pos:.0e} m / {tol_rot:.0e} rad after {starts} "
        f"start{'' if starts == 1 else 's'} (best: {pos_err:.3g} m, "
        f"{rot_err:.3g} rad{limits}); not shown "
        "to be outside the workspace: more restarts= or another rng= may find it"
    )


def _check_settings(
    tol_pos: float, tol_rot: float, max_iter: int, restarts: int, parallel: int = 1
) -> _Settings:
    """The call's :class:`_Settings`, or the error that names the bad one."""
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
    return _Settings(tol_pos, tol_rot, int(max_iter), int(restarts), int(parallel))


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
        Source of the random restarts.  None (the default): each target's
        restarts follow from a hash of its bytes (and of q0's), so a row's
        starts depend only on that target, not on the other rows, on
        earlier calls or on the process, and the same call gives the same
        answer (docs/conventions.md, "Randomness and reproducibility").  On
        the numpy path a row's last digits may differ with the other rows:
        the rows run side by side, and numpy's rounding depends on how many
        there are.  A seed or Generator gives one key per row, in order.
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

    Notes
    -----
    Every row tries the start list that :func:`numeric` tries for that
    target.  With ``rng=None`` and the compiled kernel, which runs the
    starts of each target one after another as :func:`numeric` does, row i
    is bit-for-bit ``numeric(robot, T[i], q0[i])``.  The numpy path runs
    the first starts of all rows with a shorter iteration budget and the
    rest several side by side (one numpy call per iteration serves every
    row), so a row may be solved from a later start of the same list and
    land on another of the arm's solutions; it is still the same for the
    same call.  With a seed, row i uses the seed's i-th key, so only row 0
    matches ``numeric(..., rng=seed)``.

    Examples
    --------
    >>> import sandbox
    >>> robot = sandbox.load_robot("panda")
    >>> q = sandbox.dh.random_q(robot, rng=1, size=3)
    >>> [r.success for r in numeric_batch(robot, robot.fkine(q), rng=2)]
    [True, True, True]
    """
    settings = _check_settings(tol_pos, tol_rot, max_iter, restarts, parallel)
    robot = check_robot(robot)
    T = check_pose(T)
    if T.ndim != 3:
        raise SandboxError(
            f"numeric_batch T: expected shape (m, 4, 4), got {T.shape}. "
            "Use sandbox.ik.numeric for one target."
        )
    m = T.shape[0]
    prep = _prepare(robot)
    q0_arr = None
    if q0 is not None:
        q0_arr = check_q(robot, q0, name="q0")
        q0_arr = np.broadcast_to(q0_arr, (m, robot.n)).copy()
    keys = _start_keys(T, q0_arr, rng)
    # targets beyond the reach bound fail at once
    dist = distance(T[:, :3, 3], prep.base_origin)
    far = dist > prep.reach + tol_pos
    q = np.zeros((m, robot.n))
    iters = np.zeros(m, dtype=np.int64)
    starts = np.zeros(m, dtype=np.int64)
    q[far] = prep.kin.mid if q0_arr is None else q0_arr[far]
    near = np.flatnonzero(~far)
    if len(near):
        q[near], iters[near], starts[near] = _solve_near(
            prep, T[near], None if q0_arr is None else q0_arr[near], keys[near],
            settings, one=False,
        )  # fmt: skip
    q = _tidy(robot, prep, q, q0_arr)
    pos, rot = pose_error(robot.fkine(q), T)
    measured = (pos, rot, iters)
    _polish_misses(robot, prep, T, q, q0=q0_arr, measured=measured, far=far,
                   settings=settings)  # fmt: skip
    return [
        _result(
            robot,
            prep,
            q[i],
            dist=dist[i],
            pos=pos[i],
            rot=rot[i],
            iters=iters[i],
            starts=starts[i],
            far=far[i],
            settings=settings,
        )  # fmt: skip
        for i in range(m)
    ]


def _solve_near(prep, T, q0, keys, settings, *, one):
    """q (m, n), iterations and starts used (m,) for targets T within reach.

    The compiled kernel when it is wanted (always for one target, ``one``;
    from :data:`COMPILED_MIN_BATCH` targets for a batch), else numpy: the
    one-target solver or the phased batch.
    """
    kernel = _nb_kernel() if one or accel.wanted(len(T)) else None
    if kernel is not None:  # loaded now if wanted: the path is not history
        q, _, iters, starts = _solve_compiled(kernel, prep, T, q0, keys, settings)
        return q, iters, starts
    if not one:
        q, _, iters, starts = _solve_phased(prep, T, q0, keys, settings)
        return q, iters, starts
    q1, _, it, st = _solve_one(
        prep, T[0], None if q0 is None else q0[0], keys[0], settings
    )
    return q1[None], np.array([it]), np.array([st])


#: [m, rad] a failed answer this close to its target gets the bounded polish.
POLISH_FROM = 1e-6
#: Residual evaluations the polish may spend on one target.  Near a singular
#: solution Gauss-Newton gains digits only linearly (a UR wrist at q5 = 1e-6:
#: about a factor 4 per step), so 200 left 1 in 30 such UR targets at 1e-9 m;
#: 5000 solved all of them.  Only a near miss pays: 30 such UR5 targets took
#: 2.7 s in all against 0.23 s with 200 (CPU time, compiled path).
POLISH_MAX_NFEV = 5000


def _polish(robot, T, q, settings: _Settings):
    """A bounded trust-region polish of a near miss: ``(q, evaluations)``.

    At an exactly singular target (a wrist or shoulder aligned, joints at
    simple values such as 0) damped Levenberg-Marquardt gains its last
    digits too slowly and stops just short (1.06e-10 m on a Stanford arm
    with q1 = q2 = q4 = 0).  :func:`scipy.optimize.least_squares` (``trf``,
    bounds = the joint limits, the analytic Jacobian) started from that best
    point takes Gauss-Newton steps in the directions that are left and
    finishes in a few dozen evaluations.  Only a failure within
    :data:`POLISH_FROM` of its target pays for it; the answer is kept only
    if it is better, so the polish cannot make a result worse.
    """
    from scipy.optimize import least_squares

    lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
    if not np.all(lo < hi):
        return q, 0
    x0 = np.clip(q, lo, hi)

    def residual(x):
        return pose_error_vector(robot.fkine(x), T)

    def jacobian(x):
        return -robot.jacobian(x)  # the error shrinks as fkine moves toward T

    sol = least_squares(
        residual, x0, jac=jacobian, bounds=(lo, hi), method="trf",
        xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=POLISH_MAX_NFEV,
    )  # fmt: skip
    x = np.clip(sol.x, lo, hi)
    before = pose_error(robot.fkine(q), T)
    after = pose_error(robot.fkine(x), T)
    better = (after[0] <= settings.tol_pos and after[1] <= settings.tol_rot) or (
        after[0] + after[1] < before[0] + before[1]
    )
    return (x if better else q), int(sol.nfev)


def _polish_misses(robot, prep, T, q, *, q0, measured, far, settings) -> None:
    """:func:`_polish` the rows of ``q`` (m, n) that missed by little, in place.

    ``measured`` is ``(pos, rot, iters)`` of the tidied answers, as the
    caller already has them: a solved target costs nothing here, and only a
    polished row is tidied and measured again (its entries updated in place).
    """
    pos, rot, iters = measured
    for i in range(len(q)):
        missed = pos[i] > settings.tol_pos or rot[i] > settings.tol_rot
        close = pos[i] <= POLISH_FROM and rot[i] <= POLISH_FROM
        if not (missed and close) or far[i]:
            continue
        x, spent = _polish(robot, T[i], q[i], settings)
        ref = None if q0 is None else q0[i : i + 1]
        q[i] = _tidy(robot, prep, x[None], ref)[0]
        pos[i], rot[i] = pose_error(robot.fkine(q[i]), T[i])
        iters[i] += spent


def _tidy(robot, prep, q, q0):
    """The 2*pi-equivalent (within limits) of each answer nearest q0, else the
    middle of the limits: the same pose, joint values people recognise
    (:func:`sandbox.limits.nearest_equivalent`, clipped onto the limits it
    admits within their tolerance)."""
    kin = prep.kin
    if not np.any(kin.wraps):
        return q
    ref = kin.mid if q0 is None else q0
    if np.all(np.abs(q - ref)[..., kin.wraps] <= math.pi):
        return q  # every other equivalent is more than pi further from ref
    best = np.clip(nearest_equivalent(robot, q, ref), kin.lo, kin.hi)
    return np.where(kin.wraps, best, q)


def _result(robot, prep, q, *, dist, pos, rot, iters, starts, far, settings):
    """The :class:`IKResult` of one target, with its reason on a failure."""
    if far:
        reason = beyond_reach_reason(dist, prep.reach)
    else:
        reason = _reason(prep, q, pos, rot, settings, starts)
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
        Source of the random restarts.  None (the default): they follow
        from a hash of the target's bytes (and of q0's), so the same call
        gives bit-identical ``q``, ``success`` and ``iterations`` every time,
        in any process (docs/conventions.md, "Randomness and
        reproducibility"); pass a seed or Generator for other restarts.
    tol_pos, tol_rot : float
        Success tolerances: position distance [m] and rotation angle [rad].
    max_iter : int
        Iterations per start; a start already within about 1e-4 of the target
        may run 16 times as many (the last digits near a singular target come
        slowly).
    restarts : int
        Further starts after the first (nearest seed-table entries, then
        uniformly random within the limits): run one after another with the
        compiled kernel; on the numpy path the next 16 after a failed first
        start are probed side by side first (see the module docstring).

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
    settings = _check_settings(tol_pos, tol_rot, max_iter, restarts)
    prep = _prepare(robot)
    key = _start_keys(T[None], None if q0 is None else q0[None], rng)
    dist = float(distance(T[:3, 3], prep.base_origin))
    far = dist > prep.reach + tol_pos
    if far:
        q, iters, starts = (prep.kin.mid if q0 is None else q0), 0, 0
    else:
        rows = None if q0 is None else q0[None]
        Q, it_, st_ = _solve_near(prep, T[None], rows, key, settings, one=True)
        q, iters, starts = Q[0], int(it_[0]), int(st_[0])
    q = _tidy(robot, prep, q[None], None if q0 is None else q0[None])[0]
    pos, rot = pose_error(robot.fkine(q), T)
    if pos > tol_pos or rot > tol_rot:  # a miss: perhaps one the polish finishes
        Q, measured = q[None].copy(), (np.array([pos]), np.array([rot]), [iters])
        rows = None if q0 is None else q0[None]
        _polish_misses(robot, prep, T[None], Q, q0=rows, measured=measured,
                       far=[far], settings=settings)  # fmt: skip
        q, pos, rot, iters = Q[0], measured[0][0], measured[1][0], measured[2][0]
    return _result(
        robot, prep, q, dist=dist, pos=pos, rot=rot, iters=iters, starts=starts,
        far=far, settings=settings,
    )  # fmt: skip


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
