"""Joint limits, 2*pi equivalents and the reach bound: one home for each rule.

Owns the three domain rules every solver, planner, benchmark and lesson
needs, so that they all give the same answer:

* **Is a configuration within the joint limits?**  :func:`within_limits`,
  :func:`outside_limits` and :func:`joints_outside`, all with one tolerance
  policy, :data:`LIMIT_ATOL`.
* **Which 2*pi-equivalent of a revolute joint value to use.**  A revolute
  joint at ``q`` is at the same place at ``q + 2*pi*k``.  :func:`wrap_to_pi`
  picks the one in ``[-pi, pi]``, :func:`shift_into_limits` the one inside
  the limits (nearest the limit the value broke), :func:`nearest_equivalent`
  the one inside the limits nearest a reference configuration.
* **How far the tool can be from the base.**  :func:`reach_bound`, and
  the one sentence every solver gives for a target beyond it,
  :func:`beyond_reach_reason`.

Does not own the limits themselves (``robot.qlim``, from the DH table), the
velocity and acceleration limits of trajectories, or the choice among IK
solutions (:mod:`sandbox.ik.select` builds on this module).

Imports only numpy, :mod:`sandbox.errors` and :mod:`sandbox.dh` (its gate
for joint values, :func:`sandbox.dh.check_q`), none of which imports this
module, so that every package above ``dh`` can use it without an import
circle.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from sandbox.dh import check_q
from sandbox.errors import ShapeError

if TYPE_CHECKING:
    from sandbox.dh import DHRobot

__all__ = [
    "LIMIT_ATOL",
    "TWO_PI",
    "within_limits",
    "outside_limits",
    "joints_outside",
    "wrap_to_pi",
    "shift_into_range",
    "shift_row_into_range",
    "shift_into_limits",
    "nearest_equivalent",
    "reach_bound",
    "beyond_reach_reason",
]

#: [rad for revolute joints, m for prismatic joints] how far outside a limit
#: a joint value may be and still count as within it.  The limits are
#: inclusive, and a value computed to sit *on* a limit (``atan2`` returning
#: +-pi, a solver clipping onto a limit and then adding an offset or a
#: multiple of 2*pi) lands a few ulp away: about 1e-15 for values up to
#: 4*pi.  1e-12 covers that with a factor 1000 to spare, and moves the tool
#: by at most 1e-12 m per metre of reach, below every FK tolerance of the
#: project.  It replaces three policies: 0 (exact; rejected such rounding),
#: 1e-9 (admitted joint errors 1000 times larger than FK's precision) and
#: 1e-12, the one the closed-form solver, whose results are bitwise tested,
#: already used.
LIMIT_ATOL = 1e-12

#: [rad] one turn.
TWO_PI = 2.0 * math.pi
_INV_TWO_PI = 1.0 / TWO_PI


def _name(robot: DHRobot) -> str:
    return repr(robot.name or "the robot")


def _check_atol(atol: float) -> float:
    value = float(atol)
    if not (math.isfinite(value) and value >= 0.0):
        raise ShapeError(
            f"atol: expected a finite number >= 0 (rad or m), got {atol!r}; "
            f"the default is LIMIT_ATOL = {LIMIT_ATOL:g}"
        )
    return value


def _joints(robot: DHRobot, q: npt.ArrayLike, what: str) -> npt.NDArray[np.float64]:
    """The joint-value gate of :mod:`sandbox.dh`; NaN allowed (it is outside)."""
    return check_q(robot, q, what, finite=False)


# -- the joint-limit test -----------------------------------------------------
def _inside(x, lo, hi, tol):
    """``lo - tol <= x <= hi + tol``, elementwise: the one joint-limit test
    (False for NaN).  :func:`shift_row_into_range` writes it out on floats."""
    return (x >= lo - tol) & (x <= hi + tol)


def outside_limits(
    robot: DHRobot, q: npt.ArrayLike, atol: float = LIMIT_ATOL
) -> npt.NDArray[np.bool_]:
    """Mark the joint values outside ``robot.qlim`` by more than ``atol``.

    Parameters
    ----------
    robot : DHRobot
    q : array_like, shape (..., n)
        Joint values; rad for revolute joints, m for prismatic joints.
    atol : float
        Slack [rad or m] on both sides of every limit.

    Returns
    -------
    outside : ndarray of bool, shape (..., n)
        True where ``q < lo - atol`` or ``q > hi + atol``, and where ``q``
        is NaN (a NaN is not within any limit).

    Raises
    ------
    ShapeError
        ``q`` is not numeric or its last axis is not ``robot.n`` long, or
        ``atol`` is negative or not finite.

    Examples
    --------
    >>> import sandbox
    >>> robot = sandbox.load_robot("puma560")   # q3 in [-3.93, 0.785] rad
    >>> outside_limits(robot, [0, 0, 1.0, 0, 0, 0]).tolist()
    [False, False, True, False, False, False]
    """
    arr = _joints(robot, q, "q")
    tol = _check_atol(atol)
    qlim = robot.qlim
    return ~_inside(arr, qlim[:, 0], qlim[:, 1], tol)


def within_limits(
    robot: DHRobot, q: npt.ArrayLike, atol: float = LIMIT_ATOL
) -> npt.NDArray[np.bool_]:
    """Test whether every joint of each configuration is within ``robot.qlim``.

    Parameters
    ----------
    robot : DHRobot
    q : array_like, shape (..., n)
        Joint values; rad for revolute joints, m for prismatic joints.
    atol : float
        Slack [rad or m] on both sides of every limit (see
        :data:`LIMIT_ATOL` for why the default).

    Returns
    -------
    inside : ndarray of bool, shape (...,)
        ``lo - atol <= q_j <= hi + atol`` for every joint ``j``; False for a
        configuration with a NaN.

    Raises
    ------
    ShapeError
        As :func:`outside_limits`.

    Examples
    --------
    >>> import sandbox
    >>> robot = sandbox.load_robot("puma560")
    >>> within_limits(robot, [[0, 0, 0, 0, 0, 0], [0, 0, 1.0, 0, 0, 0]]).tolist()
    [True, False]
    """
    return ~np.any(outside_limits(robot, q, atol), axis=-1)


def joints_outside(
    robot: DHRobot, q: npt.ArrayLike, atol: float = LIMIT_ATOL
) -> tuple[int, ...]:
    """Name the joints of one configuration that are outside their limits.

    Parameters
    ----------
    robot : DHRobot
    q : array_like, shape (n,)
        One configuration (rad, m).
    atol : float
        Slack [rad or m], as in :func:`within_limits`.

    Returns
    -------
    joints : tuple of int
        1-based joint numbers (joint 1 is ``q[0]``, as in "q1"), in order;
        empty when the configuration is within the limits.

    Raises
    ------
    ShapeError
        ``q`` is not one configuration of ``robot.n`` values, or a bad
        ``atol``.

    Examples
    --------
    >>> import sandbox
    >>> robot = sandbox.load_robot("puma560")
    >>> joints_outside(robot, [0, 0, 1.0, 0, 0, 9.0])
    (3, 6)
    """
    arr = _joints(robot, q, "q")
    if arr.ndim != 1:
        raise ShapeError(
            f"joints_outside for {_name(robot)}: expected one configuration, "
            f"shape ({robot.n},), got {arr.shape}; use outside_limits for a batch"
        )
    return tuple(int(j) + 1 for j in np.flatnonzero(outside_limits(robot, arr, atol)))


# -- 2*pi equivalents -------------------------------------------------------------
def wrap_to_pi(
    x: npt.ArrayLike, out: npt.NDArray[np.float64] | None = None
) -> npt.NDArray[np.float64]:
    """Wrap angles into ``[-pi, pi]``: ``x - 2 pi rint(x / (2 pi))``.

    Parameters
    ----------
    x : array_like, any shape
        Angles [rad].
    out : ndarray, optional
        Where to write the result (may be ``x`` itself, for in place).

    Returns
    -------
    ndarray, shape of ``x``
        The equivalent angle in ``[-pi, pi]`` [rad]; angles already in
        ``(-pi, pi)`` come back unchanged, bit for bit.

    Notes
    -----
    Computed as ``x + rint(x * (1 / (2 pi))) * (-2 pi)``: a multiplication
    instead of a division, and three times faster than ``np.remainder``.
    ``+-pi`` may come back as either ``pi`` or ``-pi`` (the same angle).

    Examples
    --------
    >>> import numpy as np
    >>> wrap_to_pi(np.array([0.5, 4.0, -7.0])).round(4).tolist()
    [0.5, -2.2832, -0.7168]
    """
    k = np.multiply(x, _INV_TWO_PI)
    if isinstance(k, np.ndarray):  # in place: one temporary, not three
        np.rint(k, out=k)
        k *= -TWO_PI
    else:  # a 0-d input gives a numpy scalar
        k = np.rint(k) * -TWO_PI
    return np.add(x, k, out=out)


def shift_into_range(
    q: npt.ArrayLike,
    lo: npt.ArrayLike,
    hi: npt.ArrayLike,
    atol: float = LIMIT_ATOL,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """Move angles to their 2*pi-equivalent inside ``[lo, hi]``, if one exists.

    The array kernel of :func:`shift_into_limits`, for callers that already
    hold the limits of the revolute joints they care about (every column of
    ``q`` is treated as an angle).

    Parameters
    ----------
    q : array_like, shape (..., k)
        Angles [rad].
    lo, hi : array_like, shape (k,)
        Lower and upper limits [rad], ``lo <= hi``.
    atol : float
        Slack [rad] on both limits.

    Returns
    -------
    shifted : ndarray, shape (..., k)
        A value within ``atol`` of ``[lo, hi]`` stays, clipped onto it.  A
        value below ``lo - atol`` moves to its smallest equivalent ``>= lo``,
        one above ``hi + atol`` to its largest equivalent ``<= hi``; when
        that one fits (clipped as before), it is returned, otherwise the
        value comes back unchanged.
    fits : ndarray of bool, shape (..., k)
        Whether the value (or an equivalent) is within the range.

    Examples
    --------
    >>> import numpy as np
    >>> s, ok = shift_into_range(np.array([4.0, 4.0]), [-3.0, -1.0], [3.0, 1.0])
    >>> s.round(4).tolist(), ok.tolist()
    ([-2.2832, 4.0], [True, False])
    """
    # Twinned on Python floats by shift_row_into_range (speed, one row):
    # the same operations; test_limits pins that both give the same bits.
    q = np.asarray(q, dtype=np.float64)
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    qj = np.where(q < lo - atol, q + TWO_PI * np.ceil((lo - q) / TWO_PI), q)
    qj = np.where(qj > hi + atol, qj - TWO_PI * np.ceil((qj - hi) / TWO_PI), qj)
    fits = _inside(qj, lo, hi, atol)
    return np.where(fits, np.clip(qj, lo, hi), q), fits


def shift_row_into_range(
    row: list[float],
    joints: Sequence[int],
    bounds: Sequence[tuple[float, float]],
    atol: float = LIMIT_ATOL,
) -> bool:
    """:func:`shift_into_range` for one joint vector of Python floats, in place.

    The single-configuration twin for speed-critical callers (numpy costs
    about a microsecond per call on arrays this small): the same rule, the
    same floating-point operations, so the same bits.

    Parameters
    ----------
    row : list of float, length n
        One joint vector [rad]; the listed joints are changed in place.
    joints : sequence of int
        Indices (0-based) of the revolute joints to fit.
    bounds : sequence of (float, float), length n
        ``(lo, hi)`` of every joint [rad], indexed like ``row``.
    atol : float
        Slack [rad] on both limits.

    Returns
    -------
    bool
        True when every listed joint fits; on False, ``row`` is partly
        changed and should be dropped.

    Examples
    --------
    >>> row = [4.0, 0.0]
    >>> shift_row_into_range(row, [0], [(-3.0, 3.0), (-1.0, 1.0)])
    True
    >>> round(row[0], 4)
    -2.2832
    """
    for j in joints:
        lo, hi = bounds[j]
        x = row[j]
        if x < lo - atol:
            x += TWO_PI * math.ceil((lo - x) / TWO_PI)
        elif x > hi + atol:
            x -= TWO_PI * math.ceil((x - hi) / TWO_PI)
        if not lo - atol <= x <= hi + atol:  # _inside, on floats
            return False
        row[j] = min(max(x, lo), hi)
    return True


def shift_into_limits(
    robot: DHRobot, q: npt.ArrayLike, atol: float = LIMIT_ATOL
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """Move revolute joints to the 2*pi-equivalent inside ``robot.qlim``.

    Parameters
    ----------
    robot : DHRobot
    q : array_like, shape (..., n)
        Joint values; rad for revolute joints, m for prismatic joints.
    atol : float
        Slack [rad or m] on the limits, as in :func:`within_limits`.

    Returns
    -------
    q_shifted : ndarray, shape (..., n)
        Revolute values moved by :func:`shift_into_range` (a value outside
        moves to the equivalent nearest the limit it broke; values within
        ``atol`` are clipped onto the limits); prismatic values unchanged.
        The pose is the same: only whole turns are added.
    inside : ndarray of bool, shape (...,)
        Whether the whole configuration is now within the limits (False
        when a revolute joint has no equivalent inside, e.g. limits
        spanning less than a turn, or a prismatic joint is outside).

    Raises
    ------
    ShapeError
        As :func:`outside_limits`.

    Examples
    --------
    >>> import sandbox
    >>> robot = sandbox.load_robot("puma560")   # q6 in [-4.64, 4.64] rad
    >>> q, inside = shift_into_limits(robot, [0, 0, 0, 0, 0, 5.0])
    >>> round(float(q[5]), 4), bool(inside)
    (-1.2832, True)
    """
    arr = _joints(robot, q, "q")
    tol = _check_atol(atol)
    qlim = robot.qlim
    shifted, fits = shift_into_range(arr, qlim[:, 0], qlim[:, 1], tol)
    revolute = ~robot.is_prismatic
    out = np.where(revolute, shifted, arr)
    prismatic_in = _inside(arr, qlim[:, 0], qlim[:, 1], tol)
    return out, np.all(np.where(revolute, fits, prismatic_in), axis=-1)


def nearest_equivalent(
    robot: DHRobot,
    q: npt.ArrayLike,
    q_ref: npt.ArrayLike,
    atol: float = LIMIT_ATOL,
) -> npt.NDArray[np.float64]:
    """Per revolute joint, the 2*pi-equivalent within limits nearest ``q_ref``.

    Parameters
    ----------
    robot : DHRobot
    q : array_like, shape (..., n)
        Joint values (rad, m).
    q_ref : array_like, shape (..., n)
        Reference configuration(s), e.g. the current one; broadcast against
        ``q``.
    atol : float
        Slack [rad] on the limits for the equivalents.

    Returns
    -------
    ndarray, shape of ``q`` broadcast with ``q_ref``
        ``q_j + 2 pi k`` for the integer ``k`` that puts it within the
        limits (to ``atol``) nearest ``q_ref_j``; a revolute value with no
        equivalent inside, and every prismatic value, unchanged.  Ties go to
        the smaller value.

    Raises
    ------
    ShapeError
        As :func:`outside_limits`, for ``q`` and for ``q_ref``.

    Notes
    -----
    The equivalents inside ``[lo, hi]`` nearest ``q_ref`` are the two that
    bracket ``r = clip(q_ref, lo, hi)``: one at most 2*pi below ``r``, one
    at most 2*pi above.  Both are among ``q + 2 pi (k0 + {-1, 0, 1})`` with
    ``k0 = round((r - q) / (2 pi))``, and if neither is inside, none is.

    Examples
    --------
    >>> import sandbox
    >>> robot = sandbox.load_robot("ur5")   # limits +-2*pi
    >>> q = nearest_equivalent(robot, [3.0, 0, 0, 0, 0, 0], [-3.0] + [0] * 5)
    >>> round(float(q[0]), 4)
    -3.2832
    """
    arr = _joints(robot, q, "q")
    ref = _joints(robot, q_ref, "q_ref")
    tol = _check_atol(atol)
    lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
    revolute = ~robot.is_prismatic
    r = np.clip(ref, lo, hi)
    k0 = np.round((r - arr) / TWO_PI)
    best = np.broadcast_to(arr, np.broadcast_shapes(arr.shape, ref.shape)).copy()
    best_dist = np.full(best.shape, np.inf)
    for dk in (-1.0, 0.0, 1.0):
        c = arr + TWO_PI * (k0 + dk)
        take = _inside(c, lo, hi, tol) & revolute
        dist = np.abs(c - ref)
        take &= dist < best_dist
        best = np.where(take, c, best)
        best_dist = np.where(take, dist, best_dist)
    return best


# -- reach -------------------------------------------------------------------------
def reach_bound(robot: DHRobot) -> float:
    """An upper bound [m] on the distance of the tool from the base origin.

    Parameters
    ----------
    robot : DHRobot

    Returns
    -------
    float
        ``|t_tool| + sum_i sqrt(a_i^2 + d_i^2)`` [m], with ``d_i`` at the
        limit farthest from 0 (``max(|s lo + d|, |s hi + d|)``, ``s = -1``
        for a flipped joint, else 1) for a prismatic joint: for every
        ``q`` within the limits, ``|p(q) - p_base| <= reach_bound(robot)``
        where ``p(q) = fkine(q)[:3, 3]`` and ``p_base = robot.base[:3, 3]``.
        Every frame
        of ``fkine_all`` lies within it too.

    Notes
    -----
    Proof.  Write ``fkine(q) = B A_1 ... A_n T`` with the base ``B``, the
    link transforms ``A_i`` and the tool ``T``.  The tool's position is
    ``p = p_B + R_B (t_1 + R_1 t_2 + ... + R_1..R_(n-1) t_n + R_1..R_n t_T)``
    with ``t_i`` the translation of ``A_i``, ``R_i`` its rotation and
    ``t_T`` the tool's.  Rotations keep lengths, so by the triangle
    inequality ``|p - p_B| <= sum_i |t_i| + |t_T|``.  Standard DH:
    ``A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha)`` translates by ``(a cos
    theta, a sin theta, d)``; modified DH: ``A_i = Rx(alpha) Tx(a)
    Rz(theta) Tz(d)`` by ``(a, -d sin alpha, d cos alpha)``.  Both have
    length ``sqrt(a^2 + d^2)``, whatever ``theta``.  A revolute joint moves
    ``theta`` only; a prismatic joint's ``d`` is ``q + d_i`` with ``q`` in
    ``[lo, hi]``, so ``|d| <= max(|lo + d_i|, |hi + d_i|)``.  The bound is
    attained by a stretched arm (a planar arm with ``d = 0`` at ``q = 0``,
    or one link with both ``a`` and ``d``), so it cannot be lowered in
    general; ``sum |a| + |d|`` is a weaker bound.

    Examples
    --------
    >>> import sandbox
    >>> round(reach_bound(sandbox.load_robot("ur5")), 4)
    1.1925
    """
    total = float(np.linalg.norm(robot.tool[:3, 3]))
    for link, (lo, hi) in zip(robot.links, robot.qlim, strict=True):
        if link.is_prismatic:  # d = sign q + d_i, sign -1 for a flipped joint
            d = max(abs(link.sign * lo + link.d), abs(link.sign * hi + link.d))
        else:
            d = link.d
        total += math.hypot(link.a, d)
    return total


def beyond_reach_reason(dist: float, reach: float) -> str:
    """Say why a target beyond the reach bound has no IK answer.

    The one wording of this failure, for ``IKResult.reason`` and the CLI.

    Parameters
    ----------
    dist : float
        [m] distance of the target's position from the base origin.
    reach : float
        [m] the arm's :func:`reach_bound`.

    Returns
    -------
    str
        ``"target X m beyond reach (D m from the base, reach at most R m)"``
        with ``X = dist - reach``, three significant digits each.

    Examples
    --------
    >>> beyond_reach_reason(2.0, 1.25)
    'target 0.75 m beyond reach (2 m from the base, reach at most 1.25 m)'
    """
    return (
        f"target {dist - reach:.3g} m beyond reach ({dist:.3g} m from the "
        f"base, reach at most {reach:.3g} m)"
    )
