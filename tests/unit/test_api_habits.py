"""Public functions called the natural way: no raw traceback, a readable repr."""

from __future__ import annotations

import numpy as np
import pytest

import sandbox
from sandbox.errors import BulletError
from sandbox.ik.pybullet_ik import bullet_ik
from sandbox.spatial import pose_error


def test_bullet_ik_takes_the_robot_and_opens_its_own_session() -> None:
    robot = sandbox.load_robot("ur5")
    T = robot.fkine([0.3, -1.1, 1.0, -0.4, 1.3, 0.5])
    res = bullet_ik(robot, T, max_iter=200, threshold=1e-12, joint_damping=1e-6)
    pos, rot = pose_error(robot.fkine(res.q), T)  # our FK is the judge
    assert res.pos_err == float(pos) and res.rot_err == float(rot)
    assert res.pos_err < 1e-6  # PyBullet's tuned settings get close on UR5
    from sandbox.bullet import BulletArm

    with BulletArm(robot, visuals=False) as arm:  # the session form agrees
        again = bullet_ik(arm, T, max_iter=200, threshold=1e-12, joint_damping=1e-6)
    np.testing.assert_array_equal(again.q, res.q)


def test_bullet_ik_with_a_name_says_the_right_call() -> None:
    robot = sandbox.load_robot("ur5")
    with pytest.raises(BulletError, match=r"got str 'ur5'; call bullet_ik\(robot, T\)"):
        bullet_ik("ur5", robot.fkine(np.zeros(6)))  # type: ignore[arg-type]


def test_repr_is_the_table() -> None:
    robot = sandbox.load_robot("stanford")
    lines = repr(robot).splitlines()
    assert lines[0].startswith("DHRobot 'Stanford arm': 6 joints, standard DH")
    assert len(lines) == 1 + robot.n  # no base or tool on this arm
    for line, link in zip(lines[1:], robot.links, strict=True):
        assert f"a={link.a:.6g}" in line and f"d={link.d:.6g}" in line
        assert f"alpha={link.alpha:.6g}" in line
    assert " P " in lines[3]  # the prismatic joint is marked
    assert str(robot) == repr(robot)
