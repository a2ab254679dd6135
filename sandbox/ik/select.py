"""Choosing among IK solutions: limits, 2*pi equivalents, nearest, along a path.

Owns what happens *after* a solver returned candidates (``(k, n)`` arrays from
:func:`sandbox.ik.analytic`, or the ``q`` of several numeric solves): which of
them a robot can use, and which one it should use.  Does not solve IK, and
does not own the rules it applies: the joint-limit test and the
2*pi-equivalents are those of :mod:`sandbox.limits`.

* A revolute joint at ``q`` is at the same place at ``q + 2*pi*j``; when the
  limits span more than a turn (UR: +-2*pi) a solution has several
  equivalents, and the one to use is the one nearest the current
  configuration (:func:`align_to`), not the one the solver happened to print.
* Distances between configurations are weighted Euclidean norms in joint space,
  ``sqrt(sum_j w_j (q_j - r_j)^2)`` (rad and m mixed; choose ``w`` to taste,
  e.g. larger for the heavy base joints).
* Along a path, choosing the nearest solution at each waypoint (greedy) can
  switch branch (elbow up to elbow down) mid-path; :func:`choose_path` picks
  the sequence with the least total motion by dynamic programming (Viterbi).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from sandbox import limits
from sandbox._checks import check_q
from sandbox.dh import DHRobot
from sandbox.errors import SandboxError, ShapeError
from sandbox.limits import nearest_equivalent, shift_into_limits

__all__ = [
    "wrap_into_limits",
    "within_limits",
    "keep_within_limits",
    "align_to",
    "joint_distance",
    "nearest",
    "choose_path",
]

TWO_PI = limits.TWO_PI

#: [rad or m] slack on the limits for values that sit on a limit up to
#: rounding: the project's one policy, :data:`sandbox.limits.LIMIT_ATOL`.
LIMIT_SLACK = limits.LIMIT_ATOL


def _weights(robot: DHRobot, weights: npt.ArrayLike | None) -> npt.NDArray[np.float64]:
    if weights is None:
        return np.ones(robot.n)
    w = np.asarray(weights, dtype=np.float64)
    if w.shape != (robot.n,) or not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise SandboxError(
            f"weights for {robot.name or 'the robot'!r}: expected {robot.n} positive "
            f"finite numbers, got {np.asarray(weights).tolist()!r}"
        )
    return w


def _candidates(robot: DHRobot, Q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    Q = check_q(robot, np.asarray(Q, dtype=np.float64).reshape(-1, robot.n), "Q")
    return Q


def wrap_into_limits(robot: DHRobot, Q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Move revolute values outside the limits to a 2*pi-equivalent inside.

    Parameters
    ----------
    robot : DHRobot
    Q : array_like, shape (..., n)
        Joint vectors (rad, m).

    Returns
    -------
    ndarray, shape (..., n)
        :func:`sandbox.limits.shift_into_limits`: values inside the limits
        are unchanged (within :data:`LIMIT_SLACK` of one, clipped onto it);
        a value outside moves to the equivalent nearest the limit it broke;
        values with no equivalent inside (the limits span less than a turn)
        are unchanged, so check with :func:`within_limits`.

    Examples
    --------
    >>> import numpy as np, sandbox
    >>> robot = sandbox.load_robot("puma560")
    >>> float(wrap_into_limits(robot, [0, 0, 0, 0, 0, 5.0])[5].round(4))
    -1.2832
    """
    return shift_into_limits(robot, check_q(robot, Q, "Q"))[0]


def within_limits(robot: DHRobot, Q: npt.ArrayLike) -> npt.NDArray[np.bool_]:
    """True where every joint of a configuration is within ``robot.qlim``.

    :func:`sandbox.limits.within_limits` (to :data:`LIMIT_SLACK`), after
    the input gate of this module.

    Returns
    -------
    ndarray of bool, shape (...,)
    """
    return limits.within_limits(robot, check_q(robot, Q, "Q"))


def keep_within_limits(
    robot: DHRobot, Q: npt.ArrayLike
) -> tuple[npt.NDArray[np.float64], int]:
    """Wrap candidates into the limits, then drop the ones still outside.

    Parameters
    ----------
    Q : array_like, shape (k, n)

    Returns
    -------
    kept : ndarray, shape (k', n)
    dropped : int
        How many were dropped (``k - k'``).
    """
    Q = wrap_into_limits(robot, _candidates(robot, Q))
    ok = within_limits(robot, Q)
    return Q[ok], int((~ok).sum())


def align_to(
    robot: DHRobot, Q: npt.ArrayLike, q_ref: npt.ArrayLike
) -> npt.NDArray[np.float64]:
    """Per revolute joint, the 2*pi-equivalent within limits nearest ``q_ref``.

    Parameters
    ----------
    Q : array_like, shape (..., n)
    q_ref : array_like, shape (n,)
        The current configuration.

    Returns
    -------
    ndarray, shape (..., n)
        The same poses (FK is unchanged), joint values as close to ``q_ref``
        as the limits allow.

    Examples
    --------
    >>> import sandbox
    >>> robot = sandbox.load_robot("ur5")   # limits +-2*pi
    >>> float(align_to(robot, [3.0, 0, 0, 0, 0, 0], [-3.0] + [0] * 5)[0].round(4))
    -3.2832
    """
    Q = check_q(robot, Q, "Q")
    ref = check_q(robot, q_ref, "q_ref")
    return nearest_equivalent(robot, Q, ref)


def joint_distance(
    robot: DHRobot,
    Q: npt.ArrayLike,
    q_ref: npt.ArrayLike,
    weights: npt.ArrayLike | None = None,
) -> npt.NDArray[np.float64]:
    """Weighted joint-space distance ``sqrt(sum_j w_j (Q_j - r_j)^2)``, (...,).

    No wrapping: this is the motion the joints make (use :func:`align_to`
    first to compare the nearest equivalents).
    """
    Q = check_q(robot, Q, "Q")
    ref = check_q(robot, q_ref, "q_ref")
    w = _weights(robot, weights)
    return np.sqrt(np.sum(w * (Q - ref) ** 2, axis=-1))


def nearest(
    robot: DHRobot,
    Q: npt.ArrayLike,
    q_ref: npt.ArrayLike,
    weights: npt.ArrayLike | None = None,
) -> npt.NDArray[np.float64]:
    """The candidate (within limits, aligned to ``q_ref``) nearest ``q_ref``.

    Parameters
    ----------
    Q : array_like, shape (k, n)
        Candidate solutions.
    q_ref : array_like, shape (n,)
        Current configuration.
    weights : array_like, shape (n,), optional
        Positive joint weights (default all 1).

    Returns
    -------
    q : ndarray, shape (n,)

    Raises
    ------
    SandboxError
        When no candidate is within the limits.
    """
    Q, dropped = keep_within_limits(robot, Q)
    if not len(Q):
        raise SandboxError(
            f"nearest: no candidate within the joint limits of "
            f"{robot.name or 'the robot'!r} ({dropped} dropped). Is the target "
            "reachable?"
        )
    Q = align_to(robot, Q, q_ref)
    return Q[int(np.argmin(joint_distance(robot, Q, q_ref, weights)))]


def choose_path(
    robot: DHRobot,
    solutions: Sequence[npt.ArrayLike],
    q_start: npt.ArrayLike | None = None,
    weights: npt.ArrayLike | None = None,
) -> npt.NDArray[np.float64]:
    """One solution per waypoint with the least total joint motion (Viterbi).

    Parameters
    ----------
    solutions : sequence of array_like, each shape (k_i, n)
        Candidates at each waypoint, e.g. ``analytic(robot, T_i)``.
    q_start : array_like, shape (n,), optional
        Current configuration; the motion to the first waypoint counts too.
    weights : array_like, shape (n,), optional
        Positive joint weights of the distance.

    Returns
    -------
    path : ndarray, shape (m, n)
        Within limits, each waypoint aligned (2*pi-equivalents) to the one
        before, so that consecutive configurations are on the same branch
        whenever that is possible.

    Raises
    ------
    SandboxError
        When a waypoint has no candidate within the limits (it names it).

    Notes
    -----
    Dynamic programming over the candidates: ``cost_i(b) = min_a cost_{i-1}(a)
    + d(a, b)``, with ``d`` the weighted distance between ``a`` and the
    equivalent of ``b`` nearest to it; then backtracking from the cheapest
    last candidate (Bellman's principle; the Viterbi algorithm).  Greedy
    nearest-next choice can switch branch mid-path; this cannot unless every
    path must.
    """
    w = _weights(robot, weights)
    sets = []
    for i, Q in enumerate(solutions):
        Q, dropped = keep_within_limits(robot, Q)
        if not len(Q):
            raise SandboxError(
                f"choose_path: waypoint {i} has no IK solution within the joint "
                f"limits ({dropped} outside); the path cannot be followed there"
            )
        sets.append(Q)
    if not sets:
        raise ShapeError("choose_path: expected at least one waypoint, got none")
    if q_start is not None:
        start = check_q(robot, q_start, "q_start").reshape(1, robot.n)
        sets.insert(0, start)

    def dist(A: npt.NDArray, B: npt.NDArray) -> npt.NDArray:
        # (a, b): B aligned to each A, then weighted distance
        Bal = nearest_equivalent(robot, B[None, :, :], A[:, None, :])
        return np.sqrt(np.sum(w * (Bal - A[:, None, :]) ** 2, axis=-1))

    cost = np.zeros(len(sets[0]))
    back = []
    for prev, cur in zip(sets[:-1], sets[1:], strict=True):
        total = cost[:, None] + dist(prev, cur)
        back.append(np.argmin(total, axis=0))
        cost = total.min(axis=0)
    idx = [int(np.argmin(cost))]
    for b in reversed(back):
        idx.append(int(b[idx[-1]]))
    idx.reverse()
    path = [sets[0][idx[0]]]
    for Q, k in zip(sets[1:], idx[1:], strict=True):
        path.append(nearest_equivalent(robot, Q[k], path[-1]))
    out = np.array(path)
    return out[1:] if q_start is not None else out
