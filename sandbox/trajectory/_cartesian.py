"""Cartesian straight lines: poses along a line, IK at each, problems reported.

The tool position moves on the straight segment between two poses and its
orientation by slerp (constant angular rate about one axis).  At every path
point the joint values come from the closed-form IK (every branch, then the
sequence with the least joint motion, :func:`sandbox.ik.select.choose_path`:
branch-consistent) where the arm has one, or
from the numeric IK warm-started at the previous point otherwise.  Problems
are reported, not hidden:

* **unreachable** points (no closed-form solution inside the joint limits,
  or the numeric IK failed);
* **branch flips**: a step in joint space larger than ``jump_tol`` between
  consecutive points, which no smooth joint motion along the line makes;
* **singularity crossings**: ``det(J)`` changes sign between two points
  (6-joint arms), or the Jacobian's condition number exceeds ``cond_max``.

The joint path (``CartesianPath.q``) is then timed like any other with
:func:`sandbox.trajectory.plan`; the spline through the points deviates
from the straight line between them by a small amount, which the PyBullet
replay test measures.

Private: :mod:`sandbox.trajectory` re-exports :func:`cartesian_line` and
:class:`CartesianPath`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation, Slerp

from sandbox.dh import check_q, condition_number, jacobian
from sandbox.errors import NoClosedForm, TrajectoryError
from sandbox.spatial import check_pose, pose_error

if TYPE_CHECKING:
    from sandbox.dh import DHRobot

__all__ = ["CartesianPath", "cartesian_line", "line_poses"]

#: [rad or m] a joint step larger than this between consecutive path points is
#: reported as a branch flip (with 50 points on a 0.5 m line, steps are ~0.02).
JUMP_TOL = 0.25
#: Jacobian condition number above which a point counts as near-singular.
COND_MAX = 1e3
#: [m] and [rad] IK accuracy required at each path point.
IK_TOL_POS = 1e-9
IK_TOL_ROT = 1e-9


@dataclass(frozen=True)
class CartesianPath:
    """Joint values along a straight Cartesian line, with what went wrong.

    Attributes
    ----------
    poses : ndarray, shape (k, 4, 4)
        Target tool poses ``T_base_tool`` along the line.
    q : ndarray, shape (k, n)
        Joint values (rad, m); rows of unreachable points repeat the last
        reachable one.
    method : {"analytic", "numeric"}
        Which IK produced them.
    reachable : ndarray of bool, shape (k,)
    pos_err, rot_err : ndarray, shape (k,)
        [m], [rad] FK of ``q`` against ``poses``.
    branch_flips : tuple of int
        Indices i where the step from point i-1 to point i exceeds ``jump_tol``.
    singular : tuple of int
        Indices where the Jacobian's condition number exceeds ``cond_max``.
    crossings : tuple of int
        Indices i where ``det(J)`` changed sign since point i-1 (6 joints).
    """

    poses: npt.NDArray[np.float64]
    q: npt.NDArray[np.float64]
    method: Literal["analytic", "numeric"]
    reachable: npt.NDArray[np.bool_]
    pos_err: npt.NDArray[np.float64]
    rot_err: npt.NDArray[np.float64]
    branch_flips: tuple[int, ...] = ()
    singular: tuple[int, ...] = ()
    crossings: tuple[int, ...] = ()
    condition: npt.NDArray[np.float64] = field(
        default_factory=lambda: np.zeros(0), repr=False
    )

    @property
    def ok(self) -> bool:
        """True when every point is reachable with no flip, singularity or crossing."""
        return bool(
            self.reachable.all()
            and not self.branch_flips
            and not self.singular
            and not self.crossings
        )

    def line_deviation(
        self, robot: DHRobot, q: npt.ArrayLike
    ) -> npt.NDArray[np.float64]:
        """[m] distance of the tool point at ``q`` from the straight segment.

        Parameters
        ----------
        robot : DHRobot
        q : array_like, shape (k, n)
            For example the samples of the timed trajectory.

        Returns
        -------
        ndarray, shape (k,)
        """
        p = robot.fkine(check_q(robot, q))[..., :3, 3]
        a, b = self.poses[0, :3, 3], self.poses[-1, :3, 3]
        ab = b - a
        length2 = float(ab @ ab)
        u = np.clip(((p - a) @ ab) / length2, 0, 1) if length2 > 0 else 0.0
        return np.linalg.norm(p - (a + np.multiply.outer(u, ab)), axis=-1)

    def problems(self) -> list[str]:
        """One sentence per kind of problem found (empty when :attr:`ok`)."""
        out = []
        bad = np.flatnonzero(~self.reachable)
        if bad.size:
            out.append(
                f"{bad.size} of {self.reachable.size} points unreachable "
                f"(first at index {int(bad[0])})"
            )
        if self.branch_flips:
            out.append(f"branch flip(s) at index {list(self.branch_flips)}")
        if self.crossings:
            out.append(f"singularity crossing(s) at index {list(self.crossings)}")
        if self.singular:
            out.append(
                f"{len(self.singular)} point(s) near a singularity (condition "
                f"number > {COND_MAX:g}), first at index {self.singular[0]}"
            )
        return out


def line_poses(
    T_start: npt.ArrayLike, T_goal: npt.ArrayLike, n_points: int
) -> npt.NDArray[np.float64]:
    """Poses on the straight line: linear position, slerp orientation.

    Parameters
    ----------
    T_start, T_goal : array_like, shape (4, 4)
    n_points : int
        Number of poses, ends included, at least 2.

    Returns
    -------
    poses : ndarray, shape (n_points, 4, 4)
    """
    A = check_pose(T_start, name="T_start")
    B = check_pose(T_goal, name="T_goal")
    if not (isinstance(n_points, int) and n_points >= 2):
        raise TrajectoryError(f"n_points must be an integer >= 2, got {n_points!r}")
    u = np.linspace(0.0, 1.0, n_points)
    rots = Rotation.from_matrix(np.stack([A[:3, :3], B[:3, :3]]))
    poses = np.tile(np.eye(4), (n_points, 1, 1))
    poses[:, :3, :3] = Slerp([0.0, 1.0], rots)(u).as_matrix()
    poses[:, :3, 3] = (1 - u)[:, None] * A[:3, 3] + u[:, None] * B[:3, 3]
    return poses


def cartesian_line(
    robot: DHRobot,
    T_start: npt.ArrayLike,
    T_goal: npt.ArrayLike,
    *,
    n_points: int = 50,
    q_start: npt.ArrayLike | None = None,
    method: Literal["auto", "analytic", "numeric"] = "auto",
    jump_tol: float = JUMP_TOL,
    cond_max: float = COND_MAX,
    rng: np.random.Generator | int | None = 0,
) -> CartesianPath:
    """Joint values for a straight tool line, branch-consistent, checked.

    Parameters
    ----------
    robot : DHRobot
    T_start, T_goal : array_like, shape (4, 4)
        Tool poses ``T_base_tool`` at the ends of the line.
    n_points : int
        Path points, ends included.
    q_start : array_like, shape (n,), optional
        Configuration at ``T_start`` (selects the branch); default: the
        closed-form solution nearest zero, or the numeric IK from zero.
    method : {"auto", "analytic", "numeric"}
        ``"auto"`` uses the closed form when the arm has one.
    jump_tol : float
        [rad or m] joint step reported as a branch flip.
    cond_max : float
        Condition number reported as near-singular.
    rng : Generator, int or None
        Restarts of the numeric IK (only when the warm start fails).

    Returns
    -------
    CartesianPath

    Raises
    ------
    TrajectoryError
        Bad ``n_points`` or ``method``; ``q_start`` that does not reach
        ``T_start``.
    NoClosedForm
        ``method="analytic"`` for an arm without a closed form.
    """
    if method not in ("auto", "analytic", "numeric"):
        raise TrajectoryError(
            f"method must be 'auto', 'analytic' or 'numeric', got {method!r}"
        )
    poses = line_poses(T_start, T_goal, n_points)
    use = _ik_method(robot, method, poses[0])
    q_prev, first_free = _start(robot, q_start, poses[0])
    if use == "analytic":
        qs, reachable = _closed_form_path(robot, poses, q_prev, first_free)
    else:
        qs, reachable = _numeric_path(robot, poses, q_prev, first_free, rng)
    pos_err, rot_err = pose_error(robot.fkine(qs), poses)
    steps = np.abs(np.diff(qs, axis=0)).max(axis=1)
    flips = tuple(int(i) + 1 for i in np.flatnonzero(steps > jump_tol))
    cond = condition_number(robot, qs)
    singular = tuple(int(i) for i in np.flatnonzero(cond > cond_max))
    crossings: tuple[int, ...] = ()
    if robot.n == 6:
        det = np.linalg.det(jacobian(robot, qs))
        sign = np.sign(det)
        crossings = tuple(int(i) + 1 for i in np.flatnonzero(sign[1:] * sign[:-1] < 0))
    return CartesianPath(
        poses=poses,
        q=qs,
        method=use,
        reachable=reachable,
        pos_err=pos_err,
        rot_err=rot_err,
        branch_flips=flips,
        singular=singular,
        crossings=crossings,
        condition=cond,
    )


def _ik_method(
    robot: DHRobot, method: str, T0: npt.NDArray[np.float64]
) -> Literal["analytic", "numeric"]:
    """The IK a line uses: the closed form if asked (or ``"auto"``) and there is one."""
    from sandbox import ik

    if method == "numeric":
        return "numeric"
    try:
        ik.analytic(robot, T0)
    except NoClosedForm:
        if method == "analytic":
            raise
        return "numeric"
    return "analytic"


def _start(
    robot: DHRobot, q_start: npt.ArrayLike | None, T0: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], bool]:
    """The configuration the line starts from, and whether the IK may choose it.

    Without ``q_start``: zero clipped into the limits, free.  With it: the
    given one, which must reach the first pose ``T0``.
    """
    if q_start is None:
        qlim = robot.qlim
        return np.clip(np.zeros(robot.n), qlim[:, 0], qlim[:, 1]), True
    q0 = check_q(robot, q_start, name="q_start")
    pe, re = pose_error(robot.fkine(q0), T0)
    if pe > 1e-6 or re > 1e-6:
        raise TrajectoryError(
            f"q_start does not reach T_start (position error {float(pe):.3g} m, "
            f"rotation error {float(re):.3g} rad)"
        )
    return q0, False


def _closed_form_path(
    robot: DHRobot,
    poses: npt.NDArray[np.float64],
    q_prev: npt.NDArray[np.float64],
    first_free: bool,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """Joint values (and reachability) at every pose from the closed-form IK.

    Every closed-form branch at every point, then the sequence with the
    least total joint motion (Viterbi, :func:`sandbox.ik.select.choose_path`):
    branch-consistent unless every sequence must switch.  An unreachable
    point repeats the last reachable configuration.
    """
    from sandbox import ik
    from sandbox.ik import select

    qs, reachable = _unfilled(robot, poses)
    cands = []
    for i, T in enumerate(poses):
        kept, _ = select.keep_within_limits(robot, ik.analytic(robot, T))
        reachable[i] = len(kept) > 0
        if reachable[i]:
            cands.append(kept)
    if not cands:
        qs[:] = q_prev
        return qs, reachable
    start = None if first_free else q_prev
    chosen = select.choose_path(robot, cands, q_start=start)
    qs[reachable] = chosen
    last = chosen[0]
    for i in range(len(poses)):
        if reachable[i]:
            last = qs[i]
        else:
            qs[i] = last
    return qs, reachable


def _numeric_path(
    robot: DHRobot,
    poses: npt.NDArray[np.float64],
    q_prev: npt.NDArray[np.float64],
    first_free: bool,
    rng: np.random.Generator | int | None,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """Joint values (and reachability) from the numeric IK, each warm-started
    at the previous point; a miss keeps the previous configuration."""
    from sandbox import ik

    qs, reachable = _unfilled(robot, poses)
    for i, T in enumerate(poses):
        res = ik.numeric(
            robot,
            T,
            q0=q_prev,
            rng=rng,
            tol_pos=IK_TOL_POS,
            tol_rot=IK_TOL_ROT,
            restarts=40 if (i == 0 and first_free) else 4,
        )
        if res.success:
            reachable[i] = True
            q_prev = res.q
        qs[i] = q_prev
    return qs, reachable


def _unfilled(
    robot: DHRobot, poses: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """Joint values to fill, one row per pose, none reachable yet."""
    n_points = poses.shape[0]
    return np.empty((n_points, robot.n)), np.zeros(n_points, dtype=bool)
