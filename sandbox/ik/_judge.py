"""The IK judge: is this joint vector a good answer to that target?

Owns the one rule every comparison of IK methods applies (``sandbox compare``,
``sandbox bench``, the lessons, :func:`sandbox.ik.pybullet_ik.bullet_ik`): an
answer is good when *our* FK of it reproduces the target within a position
and a rotation tolerance and it lies within the joint limits
(:func:`sandbox.limits.within_limits`).  Whatever a solver says about its
own answer is not consulted.  Private: :func:`judge` and :class:`IKVerdict`
are public through :mod:`sandbox.ik`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from sandbox.dh import DHRobot
from sandbox.errors import ShapeError
from sandbox.limits import LIMIT_ATOL, within_limits
from sandbox.spatial import pose_error

__all__ = ["IK_TOL_POS", "IK_TOL_ROT", "IKVerdict", "judge"]

#: [m] default position tolerance of a good answer: the sandbox's own solvers
#: (closed form, numeric LM) reach it on every reachable target, and it is
#: 100 times the rounding of FK on metre-sized arms (1e-12 m).
IK_TOL_POS = 1e-10
#: [rad] the same for the rotation (angle of the relative rotation).
IK_TOL_ROT = 1e-10


@dataclass(frozen=True)
class IKVerdict:
    """How good IK answers are, by our FK and the joint limits.

    Attributes
    ----------
    pos_err : ndarray, shape (...,)
        Distance of ``fkine(q)``'s position from the target's [m].
    rot_err : ndarray, shape (...,)
        Angle of the relative rotation [rad].
    in_limits : ndarray of bool, shape (...,)
        Every joint within ``robot.qlim`` (to ``sandbox.limits.LIMIT_ATOL``).
    ok : ndarray of bool, shape (...,)
        ``pos_err <= tol_pos``, ``rot_err <= tol_rot`` and ``in_limits``.
        An answer with a NaN is not ok (its errors are ``inf``).
    tol_pos : float
        [m] the tolerance used.
    tol_rot : float
        [rad] the tolerance used.
    """

    pos_err: npt.NDArray[np.float64]
    rot_err: npt.NDArray[np.float64]
    in_limits: npt.NDArray[np.bool_]
    ok: npt.NDArray[np.bool_]
    tol_pos: float
    tol_rot: float

    @property
    def success_rate(self) -> float:
        """Share of good answers, 0..1 (0 for an empty batch)."""
        return float(np.mean(self.ok)) if self.ok.size else 0.0

    @property
    def close(self) -> npt.NDArray[np.bool_]:
        """Within both pose tolerances, limits aside, shape (...,)."""
        return (self.pos_err <= self.tol_pos) & (self.rot_err <= self.tol_rot)


def _tolerance(value: float, name: str, unit: str) -> float:
    tol = float(value)
    if not (math.isfinite(tol) and tol > 0):
        raise ShapeError(
            f"judge {name}: expected a positive number [{unit}], got {value!r}"
        )
    return tol


def judge(
    robot: DHRobot,
    T: npt.ArrayLike,
    q: npt.ArrayLike,
    *,
    tol_pos: float = IK_TOL_POS,
    tol_rot: float = IK_TOL_ROT,
    atol: float = LIMIT_ATOL,
) -> IKVerdict:
    """Judge IK answers ``q`` for targets ``T`` by our FK and the limits.

    Parameters
    ----------
    robot : DHRobot
        The arm whose FK and limits judge.
    T : array_like, shape (..., 4, 4)
        Targets, as ``robot.fkine`` returns poses (base and tool included).
    q : array_like, shape (..., n)
        Answers (rad, m); broadcast against ``T``, e.g. ``(k, n)``
        candidates for one target, or ``(m, 8, n)`` against ``T[:, None]``.
    tol_pos : float
        [m] position tolerance.
    tol_rot : float
        [rad] rotation tolerance.
    atol : float
        [rad or m] slack on the joint limits.

    Returns
    -------
    IKVerdict
        Arrays of the broadcast shape.

    Raises
    ------
    ShapeError
        ``q`` does not end in ``robot.n`` values, ``T`` is not a stack of
        4x4 poses, or a tolerance is not a positive number.

    Examples
    --------
    >>> import sandbox
    >>> from sandbox.ik import judge
    >>> robot = sandbox.load_robot("ur5")
    >>> q = [0.3, -1.1, 1.0, -0.4, 1.3, 0.5]
    >>> v = judge(robot, robot.fkine(q), [q, [0.3, -1.1, 1.0, -0.4, 1.3, 0.6]])
    >>> v.ok.tolist(), v.success_rate
    ([True, False], 0.5)
    """
    tol_pos = _tolerance(tol_pos, "tol_pos", "m")
    tol_rot = _tolerance(tol_rot, "tol_rot", "rad")
    inside = within_limits(robot, q, atol)  # checks the shape of q, too
    q = np.asarray(q, dtype=np.float64)
    finite = np.all(np.isfinite(q), axis=-1)
    if not finite.all():  # FK refuses NaN: judge those as infinitely far
        q = np.where(finite[..., None], q, 0.0)
    pos, rot = pose_error(robot.fkine(q), T)
    if not finite.all():
        pos = np.where(finite, pos, np.inf)
        rot = np.where(finite, rot, np.inf)
    inside = np.broadcast_to(inside, pos.shape)
    ok = (pos <= tol_pos) & (rot <= tol_rot) & inside
    return IKVerdict(
        np.asarray(pos), np.asarray(rot), inside, np.asarray(ok), tol_pos, tol_rot
    )
