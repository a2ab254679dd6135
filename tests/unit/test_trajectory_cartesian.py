"""Cartesian straight lines: IK along the line, flips, unreachable, singular."""

from __future__ import annotations

import numpy as np
import pytest

import sandbox
from sandbox import trajectory as tr
from sandbox.errors import NoClosedForm, ShapeError, TrajectoryError
from sandbox.spatial import pose_error
from sandbox.trajectory._cartesian import line_poses
from tests.tolerances import IK_ATOL_M

UR5 = sandbox.load_robot("ur5")
PANDA = sandbox.load_robot("panda")
Q_UR5 = np.array([0.3, -1.2, 1.4, -1.8, -1.57, 0.2])
Q_PANDA = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785])


def _moved(T: np.ndarray, dxyz, angle_z: float = 0.0) -> np.ndarray:
    c, s = np.cos(angle_z), np.sin(angle_z)
    out = T.copy()
    out[:3, :3] = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ T[:3, :3]
    out[:3, 3] += dxyz
    return out


def test_line_poses_linear_position_and_slerp() -> None:
    A = UR5.fkine(Q_UR5)
    B = _moved(A, [0.2, -0.1, 0.1], 0.6)
    P = line_poses(A, B, 7)
    np.testing.assert_allclose(P[0], A, atol=1e-15)
    np.testing.assert_allclose(P[-1], B, atol=1e-15)
    np.testing.assert_allclose(P[3, :3, 3], 0.5 * (A[:3, 3] + B[:3, 3]), atol=1e-15)
    # constant angular step about one axis: equal rotation angles between poses
    _, steps = pose_error(P[1:], P[:-1])
    np.testing.assert_allclose(steps, 0.1, atol=1e-12)
    with pytest.raises(TrajectoryError, match=r"n_points must be an integer >= 2"):
        line_poses(A, B, 1)
    with pytest.raises(ShapeError, match=r"T_goal needs shape"):
        line_poses(A, np.eye(3), 5)


@pytest.mark.parametrize(
    ("robot", "q0", "method"),
    [(UR5, Q_UR5, "analytic"), (PANDA, Q_PANDA, "numeric")],
    ids=["ur5", "panda"],
)
def test_line_is_followed(robot, q0, method) -> None:
    A = robot.fkine(q0)
    B = _moved(A, [0.15, 0.2, -0.1], 0.4)
    cp = tr.cartesian_line(robot, A, B, n_points=25, q_start=q0)
    assert cp.method == method
    assert cp.ok, cp.problems()
    assert cp.problems() == []
    np.testing.assert_allclose(cp.q[0], q0, atol=1e-6)
    pos, rot = pose_error(robot.fkine(cp.q), cp.poses)
    np.testing.assert_array_less(pos, 1e-9)
    np.testing.assert_array_less(rot, 1e-9)
    np.testing.assert_allclose(cp.pos_err, pos, atol=1e-15)
    # the timed trajectory stays on the line up to the spline between points
    traj = tr.plan(robot, cp.q, **({"vmax": 1.0, "amax": 2.0} if robot is UR5 else {}))
    _, q, _, _ = traj.sample(500.0)
    dev = cp.line_deviation(robot, q)
    print(f"{robot.name}: max deviation from the line {dev.max():.2e} m")
    assert dev.max() < 1e-3
    np.testing.assert_allclose(cp.line_deviation(robot, cp.q), 0.0, atol=IK_ATOL_M)


def test_unreachable_points_are_reported() -> None:
    A = UR5.fkine(Q_UR5)
    B = _moved(A, [1.5, 0.0, 0.0])
    cp = tr.cartesian_line(UR5, A, B, n_points=20, q_start=Q_UR5)
    assert not cp.ok
    assert not cp.reachable.all() and cp.reachable[0]
    first = int(np.flatnonzero(~cp.reachable)[0])
    assert cp.problems()[0] == (
        f"{(~cp.reachable).sum()} of 20 points unreachable (first at index {first})"
    )
    # unreachable rows repeat the last reachable configuration
    np.testing.assert_array_equal(cp.q[first], cp.q[first - 1])


def test_singularity_crossing_is_reported() -> None:
    """A line through a UR5 wrist singularity (q5 = 0), followed by warm starts."""
    q_mid = np.array([0.3, -1.2, 1.4, -1.8, 0.0, 0.2])
    T = UR5.fkine(q_mid)
    A, B = _moved(T, [-0.05, 0, 0]), _moved(T, [0.05, 0, 0])
    cp = tr.cartesian_line(UR5, A, B, n_points=21, method="numeric")
    assert cp.crossings == (10,)
    assert cp.singular and 10 in cp.singular
    assert "singularity crossing(s) at index [10]" in cp.problems()
    assert np.sign(cp.q[0, 4]) != np.sign(cp.q[-1, 4])
    # The closed form, free to choose its branch, goes the other way round.
    cp = tr.cartesian_line(UR5, A, B, n_points=21)
    assert cp.ok, cp.problems()


def test_branch_flip_is_reported() -> None:
    """Near the wrist singularity on the q5 > 0 branch, q4 and q6 swing fast."""
    qa = np.array([0.3, -1.2, 1.4, -1.8, 0.3, 0.2])
    qb = qa.copy()
    qb[4] = -0.3
    cp = tr.cartesian_line(UR5, UR5.fkine(qa), UR5.fkine(qb), n_points=41, q_start=qa)
    assert cp.branch_flips, cp.problems()
    assert any(p.startswith("branch flip(s) at index") for p in cp.problems())
    steps = np.abs(np.diff(cp.q, axis=0)).max(axis=1)
    assert steps.max() > 0.25


def test_errors() -> None:
    A = UR5.fkine(Q_UR5)
    with pytest.raises(TrajectoryError, match=r"method must be 'auto', 'analytic'"):
        tr.cartesian_line(UR5, A, A, method="magic")
    with pytest.raises(TrajectoryError, match=r"q_start does not reach T_start"):
        tr.cartesian_line(UR5, A, _moved(A, [0.1, 0, 0]), q_start=Q_UR5 + 0.1)
    with pytest.raises(NoClosedForm, match=r"'Panda' \(7 joints\) has no closed-form"):
        tr.cartesian_line(PANDA, PANDA.fkine(Q_PANDA), PANDA.fkine(Q_PANDA),
                          method="analytic")  # fmt: skip
