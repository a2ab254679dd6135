"""PyBullet's ``calculateInverseKinematics``, called the way it needs to be.

Owns :func:`bullet_ik`, a wrapper that calls PyBullet's IK inside an open
:class:`sandbox.bullet.BulletArm`, and then judges the answer with *our* FK
(:func:`sandbox.dh.fkine`), because PyBullet reports no error and no "no
solution" (bullet3 issue 2405).  Does not own the session or the URDF.

What the wrapper does, and why (read in bullet3's source:
``examples/pybullet/pybullet.c`` for the keywords,
``PhysicsServerCommandProcessor.cpp``,
``processCalculateInverseKinematicsCommand``, for the loop; the issue numbers
are bullet3's GitHub issues):

* **Start state.** PyBullet seeds its iteration with the body's *current*
  joint state unless ``currentPositions`` is given, so answers depend on what
  was reset before (issue 1380).  The wrapper resets the joints to
  ``q_start`` *and* passes ``currentPositions``.
* **Iterations and threshold.** Defaults are 20 iterations and a residual
  threshold of 1e-4 m, and the residual that stops the loop is the
  *position* distance only; orientation error never stops it.
  ``max_iter`` and ``threshold`` pass them through; ``resolves`` repeats the
  call from its own answer (the outer loop of issue 1380).
* **Null space.** ``lowerLimits, upperLimits, jointRanges, restPoses`` are
  used only when all four have exactly one value per movable joint of the
  body; one wrong length silently disables all four (issues 3199, 2908,
  1714).  :class:`NullSpace` checks the lengths and raises instead.
* **Solver and damping.** ``solver="dls"`` (``IK_DLS``, PyBullet's default);
  ``joint_damping``, one value per movable joint (a wrong length is ignored
  with a message on stdout), checked here too.  ``IK_SDLS`` is refused: with
  pybullet 3.2.7 (the wheel installed here) every call crashes the process
  with a segmentation fault, even on PyBullet's own ``kuka_iiwa/model.urdf``
  (``python -c`` with ``solver=pybullet.IK_SDLS`` exits with code 139).
* **Limits.** PyBullet does not clamp: its answer can be outside the joint
  limits (issue 4640).  The result says so and is then not a success.

Also owns :data:`SETTINGS`, the one table of PyBullet IK settings that
``sandbox compare``, ``sandbox bench`` and lesson 7 compare, and
:func:`pybullet_keywords`, the bare call's keywords for the same settings.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
import numpy.typing as npt

from sandbox.bullet import BulletArm, pb
from sandbox.dh import DHRobot
from sandbox.errors import BulletError
from sandbox.ik._judge import IK_TOL_POS, IK_TOL_ROT, judge
from sandbox.ik.result import IKResult
from sandbox.limits import joints_outside
from sandbox.spatial import check_pose, quat_xyzw_from_matrix

__all__ = [
    "NullSpace",
    "null_space_from_limits",
    "movable_joints",
    "bullet_ik",
    "SETTINGS",
    "settings",
    "pybullet_keywords",
]

SOLVERS = {"dls": pb.IK_DLS}

#: PyBullet's own defaults (``pybullet.c``): iterations and residual [m].
DEFAULT_MAX_ITER = 20
DEFAULT_THRESHOLD = 1e-4


def movable_joints(arm: BulletArm) -> tuple[int, ...]:
    """PyBullet indices of every movable joint of the body, in index order.

    ``calculateInverseKinematics`` returns (and its list arguments take) one
    value per joint in this tuple: the arm's own joints and any others (a
    gripper's fingers in a vendor URDF).  Read from the body once, when the
    session loaded it (``arm.dof_indices``); a closed session raises.
    """
    arm.client_id()  # refuses a closed session
    return arm.dof_indices


#: [1] how far from orthonormal (max |R^T R - I|) a target rotation may be for
#: the direct quaternion formula; a sloppier (still valid) one goes through
#: scipy, which first finds the nearest rotation.
_QUAT_FAST_ORTHO = 1e-12


def _quat_xyzw(R: npt.NDArray[np.float64]) -> list[float]:
    """Quaternion (x, y, z, w) of one rotation matrix, as a list for PyBullet.

    For a rotation orthonormal to :data:`_QUAT_FAST_ORTHO`: the formula scipy
    applies after orthogonalizing (the largest of the diagonal and the trace
    picks the branch, so the same sign as ``Rotation.from_matrix``), in plain
    floats, about 15 times faster than scipy for one matrix.  Otherwise
    :func:`sandbox.spatial.quat_xyzw_from_matrix`.
    """
    M = R.tolist()
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = M
    ortho = max(  # the entries of R^T R - I on and above the diagonal
        abs(r00 * r00 + r10 * r10 + r20 * r20 - 1.0),
        abs(r01 * r01 + r11 * r11 + r21 * r21 - 1.0),
        abs(r02 * r02 + r12 * r12 + r22 * r22 - 1.0),
        abs(r00 * r01 + r10 * r11 + r20 * r21),
        abs(r00 * r02 + r10 * r12 + r20 * r22),
        abs(r01 * r02 + r11 * r12 + r21 * r22),
    )
    if not ortho <= _QUAT_FAST_ORTHO:
        return [float(v) for v in quat_xyzw_from_matrix(R)]
    trace = r00 + r11 + r22
    decision = (r00, r11, r22, trace)
    choice = max(range(4), key=decision.__getitem__)
    quat = [0.0, 0.0, 0.0, 0.0]
    if choice == 3:
        quat = [r21 - r12, r02 - r20, r10 - r01, 1.0 + trace]
    else:
        i = choice
        j, k = (i + 1) % 3, (i + 2) % 3
        quat[i] = 1.0 - trace + 2.0 * M[i][i]
        quat[j] = M[j][i] + M[i][j]
        quat[k] = M[k][i] + M[i][k]
        quat[3] = M[k][j] - M[j][k]
    norm = math.sqrt(sum(v * v for v in quat))
    return [v / norm for v in quat]


@dataclass(frozen=True)
class NullSpace:
    """The four null-space lists of ``calculateInverseKinematics``.

    Attributes
    ----------
    lower, upper : ndarray, shape (dof,)
        Joint limits the null-space term pushes away from (rad, m).
    ranges : ndarray, shape (dof,)
        ``upper - lower`` as PyBullet wants it (rad, m).
    rest : ndarray, shape (dof,)
        Preferred configuration (rad, m).

    ``dof`` is the number of movable joints of the body
    (:func:`movable_joints`), checked by :func:`bullet_ik`.
    """

    lower: npt.NDArray[np.float64]
    upper: npt.NDArray[np.float64]
    ranges: npt.NDArray[np.float64]
    rest: npt.NDArray[np.float64]

    def check(self, dof: int) -> None:
        """Raise unless all four lists have exactly ``dof`` finite values."""
        for name, pb_name in (
            ("lower", "lowerLimits"),
            ("upper", "upperLimits"),
            ("ranges", "jointRanges"),
            ("rest", "restPoses"),
        ):
            values = np.asarray(getattr(self, name), dtype=np.float64)
            if values.shape != (dof,) or not np.all(np.isfinite(values)):
                raise BulletError(
                    f"null space {pb_name}: expected {dof} finite values (one per "
                    f"movable joint), got shape {values.shape}; PyBullet would "
                    "silently ignore all four null-space lists"
                )


def null_space_from_limits(
    arm: BulletArm, rest: npt.ArrayLike | None = None
) -> NullSpace:
    """A :class:`NullSpace` from the joint limits PyBullet read from the URDF.

    Parameters
    ----------
    arm : BulletArm
    rest : array_like, shape (dof,), optional
        Preferred configuration; default the middle of the limits.
    """
    cid = arm.client_id()
    lim = np.array(
        [
            pb.getJointInfo(arm.body, j, physicsClientId=cid)[8:10]
            for j in movable_joints(arm)
        ],
        dtype=np.float64,
    ).reshape(-1, 2)
    lower, upper = lim[:, 0], lim[:, 1]
    mid = 0.5 * (lower + upper)
    rest_arr = mid if rest is None else np.asarray(rest, dtype=np.float64)
    return NullSpace(lower, upper, upper - lower, rest_arr)


def _per_dof(
    name: str, values: npt.ArrayLike | float | None, dof: int
) -> list[float] | None:
    if values is None:
        return None
    arr = np.asarray(values, dtype=np.float64)
    if arr.ndim == 0:
        arr = np.full(dof, float(arr))
    if arr.shape != (dof,) or not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise BulletError(
            f"bullet_ik {name}: expected one non-negative value or {dof} (one per "
            f"movable joint), got shape {arr.shape}; PyBullet would ignore it"
        )
    return arr.tolist()


# -- the settings compared across the project ------------------------------------
def _frozen(settings: dict[str, Any]) -> Mapping[str, Any]:
    return MappingProxyType(dict(settings))


#: PyBullet IK settings the project compares (``sandbox compare --ik``,
#: ``sandbox bench``, lesson 7): name -> :func:`bullet_ik` keywords, read-only.
#: PyBullet's defaults are 20 iterations, a 1e-4 m residual and joint damping
#: 0.5; "damping 1e-6" makes IK_DLS a near Gauss-Newton step (lesson 7
#: measures what each setting solves).  ``null_space: "limits"`` stands for
#: :func:`null_space_from_limits` of the session: use :func:`settings`.
SETTINGS: Mapping[str, Mapping[str, Any]] = MappingProxyType(
    {
        "defaults": _frozen({}),
        "200 it": _frozen({"max_iter": 200, "threshold": 1e-12}),
        "200 it, damping 1e-6": _frozen(
            {"max_iter": 200, "threshold": 1e-12, "joint_damping": 1e-6}
        ),
        "200 it, null space": _frozen(
            {"max_iter": 200, "threshold": 1e-12, "null_space": "limits"}
        ),
        "200 it, damping 1e-6, null space": _frozen(
            {
                "max_iter": 200,
                "threshold": 1e-12,
                "joint_damping": 1e-6,
                "null_space": "limits",
            }
        ),
    }
)


def settings(arm: BulletArm, name: str) -> dict[str, Any]:
    """The :func:`bullet_ik` keywords of one row of :data:`SETTINGS`.

    Parameters
    ----------
    arm : BulletArm
        The open session (a ``"limits"`` null space is read from it).
    name : str
        A key of :data:`SETTINGS`.

    Returns
    -------
    dict
        A fresh dict, ready for ``bullet_ik(arm, T, **kw)``.

    Raises
    ------
    BulletError
        For an unknown name (the message lists the known ones).
    """
    if name not in SETTINGS:
        raise BulletError(
            f"PyBullet IK settings: expected one of {sorted(SETTINGS)!r}, got {name!r}"
        )
    kw = dict(SETTINGS[name])
    if kw.get("null_space") == "limits":
        kw["null_space"] = null_space_from_limits(arm)
    return kw


def pybullet_keywords(
    arm: BulletArm,
    *,
    max_iter: int = DEFAULT_MAX_ITER,
    threshold: float = DEFAULT_THRESHOLD,
    solver: str = "dls",
    joint_damping: npt.ArrayLike | float | None = None,
    null_space: NullSpace | None = None,
) -> dict[str, Any]:
    """The keyword arguments of ``calculateInverseKinematics`` for settings.

    Parameters
    ----------
    arm : BulletArm
        An open session (its movable joints fix the list lengths).
    max_iter, threshold, solver, joint_damping, null_space
        As :func:`bullet_ik`.

    Returns
    -------
    dict
        ``maxNumIterations``, ``residualThreshold``, ``solver`` and, when
        given, ``jointDamping`` and the four null-space lists, each list one
        value per movable joint; pass ``currentPositions`` and
        ``physicsClientId`` besides.

    Raises
    ------
    BulletError
        For a wrong-length null space or damping, or an unknown solver.
    """
    if solver == "sdls":
        raise BulletError(
            "bullet_ik solver: 'sdls' (IK_SDLS) crashes pybullet 3.2.7 with a "
            "segmentation fault on every call; use solver='dls'"
        )
    if solver not in SOLVERS:
        raise BulletError(f"bullet_ik solver: expected 'dls', got {solver!r}")
    dof = len(movable_joints(arm))
    kwargs: dict[str, Any] = {
        "maxNumIterations": int(max_iter),
        "residualThreshold": float(threshold),
        "solver": SOLVERS[solver],
    }
    if null_space is not None:
        null_space.check(dof)
        kwargs.update(
            lowerLimits=np.asarray(null_space.lower, dtype=float).tolist(),
            upperLimits=np.asarray(null_space.upper, dtype=float).tolist(),
            jointRanges=np.asarray(null_space.ranges, dtype=float).tolist(),
            restPoses=np.asarray(null_space.rest, dtype=float).tolist(),
        )
    damping = _per_dof("joint_damping", joint_damping, dof)
    if damping is not None:
        kwargs["jointDamping"] = damping
    return kwargs


# -- the wrapper ---------------------------------------------------------------
def _judging_robot(arm: BulletArm, robot: DHRobot | None) -> DHRobot:
    robot = robot if robot is not None else arm.robot
    if robot is None:
        raise BulletError(
            "bullet_ik: this session was opened from a URDF file; pass robot= "
            "(the DHRobot whose FK judges the answer)"
        )
    return robot


def _start(
    arm: BulletArm, robot: DHRobot, q_start: npt.ArrayLike | None
) -> npt.NDArray[np.float64]:
    if q_start is None:
        qlim = robot.qlim
        return np.clip(np.zeros(robot.n), qlim[:, 0], qlim[:, 1])
    q = arm.check_q(q_start, "q_start").copy()
    if q.shape != (arm.n,):
        raise BulletError(
            f"bullet_ik q_start: expected shape ({arm.n},), got {q.shape}"
        )
    return q


def _iterate(
    arm: BulletArm,
    T: npt.NDArray[np.float64],
    q: npt.NDArray[np.float64],
    call: dict[str, Any],
    resolves: int,
    position_only: bool,
) -> tuple[npt.NDArray[np.float64], str]:
    """``resolves`` calls, each from the last answer: (q, "" or why it stopped)."""
    cid = arm.client_id()
    dofs = arm.dof_indices  # read once per session (movable_joints)
    where = arm.arm_in_dofs
    pos = T[:3, 3].tolist()
    args: tuple[Any, ...] = (arm.body, arm.ee_index, pos)
    if not position_only:
        args += (_quat_xyzw(T[:3, :3]),)
    for _ in range(resolves):
        arm.set_q(q)
        current = [
            state[0] for state in pb.getJointStates(arm.body, dofs, physicsClientId=cid)
        ]
        out = pb.calculateInverseKinematics(
            *args, currentPositions=current, physicsClientId=cid, **call
        )
        answer = np.array([out[i] for i in where], dtype=np.float64)
        if not np.all(np.isfinite(answer)):
            return q, "PyBullet returned NaN; keeping the last finite configuration"
        q = answer
    return q, ""


def bullet_ik(
    arm: BulletArm,
    T: npt.ArrayLike,
    q_start: npt.ArrayLike | None = None,
    *,
    robot: DHRobot | None = None,
    max_iter: int = DEFAULT_MAX_ITER,
    threshold: float = DEFAULT_THRESHOLD,
    solver: str = "dls",
    joint_damping: npt.ArrayLike | float | None = None,
    null_space: NullSpace | None = None,
    position_only: bool = False,
    resolves: int = 1,
    tol_pos: float = IK_TOL_POS,
    tol_rot: float = IK_TOL_ROT,
) -> IKResult:
    """Solve IK with PyBullet, then judge the answer with our FK.

    Parameters
    ----------
    arm : BulletArm or DHRobot
        An open session (the end effector is ``arm.ee_index``), or the arm
        itself: then a DIRECT session is opened for this call and closed.
    T : array_like, shape (4, 4)
        Target pose of the end effector in the world, as ``robot.fkine``
        returns it.
    q_start : array_like, shape (n,), optional
        Start configuration (rad, m); default zeros clipped into the limits
        (the state of a freshly loaded body).
    robot : DHRobot, optional
        The arm whose FK judges the answer; default ``arm.robot``.
    max_iter, threshold : int, float
        ``maxNumIterations`` and ``residualThreshold`` [m, position only].
    solver : {"dls"}
        ``IK_DLS`` (PyBullet's default); ``"sdls"`` raises (it segfaults).
    joint_damping : float or array_like, shape (dof,), optional
        ``jointDamping``; PyBullet's default when None.
    null_space : NullSpace, optional
        Null-space lists, length-checked.
    position_only : bool
        Pass no ``targetOrientation`` (the orientation is then whatever
        PyBullet ends at).
    resolves : int
        Calls in an outer loop, each starting from the previous answer.
    tol_pos, tol_rot : float
        Success tolerances [m], [rad] of *our* FK of the answer
        (:func:`sandbox.ik.judge`).

    Returns
    -------
    IKResult
        ``q`` (n,) as PyBullet returned it (never clamped); ``pos_err`` and
        ``rot_err`` from our FK; ``iterations`` = ``max_iter * resolves``;
        not a success when outside the limits or beyond tolerance.

    Raises
    ------
    BulletError
        For a wrong-length null space or damping, an unknown solver, or an
        arm without a DHRobot and no ``robot``.

    Examples
    --------
    >>> import sandbox
    >>> from sandbox.bullet import BulletArm
    >>> robot = sandbox.load_robot("ur5")
    >>> T = robot.fkine([0.3, -1.1, 1.0, -0.4, 1.3, 0.5])
    >>> with BulletArm(robot, visuals=False) as arm:
    ...     res = bullet_ik(arm, T)
    >>> res.success, bool(res.pos_err > 1e-6)   # defaults: 20 iterations
    (False, True)
    """
    if isinstance(arm, DHRobot):  # the natural call: open a session for it
        with BulletArm(arm, visuals=False) as session:
            return bullet_ik(
                session, T, q_start, robot=robot, max_iter=max_iter,
                threshold=threshold, solver=solver, joint_damping=joint_damping,
                null_space=null_space, position_only=position_only,
                resolves=resolves, tol_pos=tol_pos, tol_rot=tol_rot,
            )  # fmt: skip
    if not isinstance(arm, BulletArm):
        raise BulletError(
            f"bullet_ik: expected a DHRobot or an open BulletArm session, got "
            f"{type(arm).__name__} {arm!r:.60}; call bullet_ik(robot, T) or, to "
            "reuse a session, bullet_ik(arm, T) inside "
            "'with sandbox.bullet.BulletArm(robot) as arm:'"
        )
    robot = _judging_robot(arm, robot)
    call = pybullet_keywords(
        arm,
        max_iter=max_iter,
        threshold=threshold,
        solver=solver,
        joint_damping=joint_damping,
        null_space=null_space,
    )
    T = check_pose(T)
    if T.shape != (4, 4):
        raise BulletError(f"bullet_ik T: expected shape (4, 4), got {T.shape}")
    if isinstance(resolves, bool) or not isinstance(resolves, int) or resolves < 1:
        raise BulletError(
            f"bullet_ik resolves: expected an integer >= 1, got {resolves!r}"
        )
    q, reason = _iterate(
        arm, T, _start(arm, robot, q_start), call, resolves, position_only
    )
    verdict = judge(robot, T, q, tol_pos=tol_pos, tol_rot=tol_rot)
    pos_err, rot_err = float(verdict.pos_err), float(verdict.rot_err)
    if not reason and not verdict.in_limits:
        reason = (
            "PyBullet's answer is outside the joint limits at joints "
            + ", ".join(str(j) for j in joints_outside(robot, q))
            + " (PyBullet never clamps)"
        )
    if not reason and not verdict.ok:
        reason = (
            f"PyBullet stopped {pos_err:.3g} m, {rot_err:.3g} rad from the target "
            f"(tolerance {tol_pos:.0e} m, {tol_rot:.0e} rad) after "
            f"{resolves} x {max_iter} iterations"
        )
    return IKResult(
        q=q,
        success=not reason,
        pos_err=pos_err,
        rot_err=rot_err,
        iterations=int(max_iter) * resolves,
        reason=reason,
    )
