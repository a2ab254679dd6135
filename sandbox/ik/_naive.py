"""The deliberately naive numeric IK methods, kept for the lessons.

Owns :func:`position_only_slsqp` (scipy's SLSQP on the position error only,
so the orientation ends wherever the optimizer leaves it) and
:func:`pinv_newton_steps` with its :class:`NewtonHistory` (undamped
pseudo-inverse Newton steps, which explode near a singularity).  Both are
public through ``sandbox.ik.numerical``.

Does not own the general-purpose solver they are contrasted with
(:func:`sandbox.ik.numerical.numeric`); they only reuse its kinematics
kernels (``sandbox.ik._lm_kernels``, ``_lm_one``) and per-arm preparation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from sandbox.dh import DHRobot, check_q
from sandbox.errors import SandboxError
from sandbox.ik._lm_kernels import _project
from sandbox.ik._lm_one import _fk_jac_one, _log_error_one
from sandbox.ik._lm_seeds import _prepare
from sandbox.ik.result import IKResult
from sandbox.spatial import check_pose, pose_error

__all__ = ["position_only_slsqp", "NewtonHistory", "pinv_newton_steps"]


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
    rotation error is typically large (measured: a median of about
    2.3 rad on UR5; README.md, "Inverse kinematics", and lesson 5).  Kept
    as a named function so a lesson can show it.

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
