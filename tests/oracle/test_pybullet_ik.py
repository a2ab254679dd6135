"""PyBullet's calculateInverseKinematics through sandbox.ik.pybullet_ik.

Oracle: our FK (``sandbox.dh.fkine``) of PyBullet's answer.  These tests pin
the behaviour REFERENCE.md describes (defaults stop far from the target, small
damping helps, the start state matters, wrong-length lists are refused).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pybullet as pb
import pytest

import sandbox  # noqa: E402
from sandbox.bullet import BulletArm  # noqa: E402
from sandbox.dh import DHLink, DHRobot, random_q  # noqa: E402
from sandbox.errors import BulletError  # noqa: E402
from sandbox.ik.pybullet_ik import (  # noqa: E402
    NullSpace,
    _quat_xyzw,
    bullet_ik,
    movable_joints,
    null_space_from_limits,
)
from sandbox.spatial import pose_error, quat_xyzw_from_matrix  # noqa: E402

pytestmark = pytest.mark.oracle

#: [m, rad] the success level REFERENCE.md measured PyBullet's IK at.
BULLET_IK_TOL = 1e-6


@pytest.fixture(scope="module")
def ur5_arm():
    robot = sandbox.load_robot("ur5")
    with BulletArm(robot, visuals=False) as arm:
        yield robot, arm


@pytest.fixture(scope="module")
def targets():
    robot = sandbox.load_robot("ur5")
    return robot.fkine(random_q(robot, rng=41, size=60))


def _rate(arm, T, **kw):
    res = [
        bullet_ik(arm, Ti, tol_pos=BULLET_IK_TOL, tol_rot=BULLET_IK_TOL, **kw)
        for Ti in T
    ]
    return res, np.mean([r.success for r in res])


def test_errors_are_measured_with_our_fk(ur5_arm, targets):
    robot, arm = ur5_arm
    res = bullet_ik(arm, targets[0], max_iter=200, joint_damping=1e-6)
    pos, rot = pose_error(robot.fkine(res.q), targets[0])
    assert res.pos_err == float(pos) and res.rot_err == float(rot)
    assert res.q.shape == (6,) and res.iterations == 200


def test_defaults_never_reach_1e_6(ur5_arm, targets):
    # REFERENCE.md: 0 of 1000 UR5 targets, median position error 0.16 m
    _, arm = ur5_arm
    res, rate = _rate(arm, targets)
    assert rate == 0.0
    assert np.median([r.pos_err for r in res]) > 1e-2
    assert all("PyBullet stopped" in r.reason for r in res)


def test_small_damping_and_more_iterations_help(ur5_arm, targets):
    # REFERENCE.md: about 87% with jointDamping 1e-6 and 200 iterations
    _, arm = ur5_arm
    _, rate = _rate(arm, targets, max_iter=200, threshold=1e-12, joint_damping=1e-6)
    assert rate >= 0.7


def test_start_state_is_reset_so_answers_repeat(ur5_arm, targets):
    robot, arm = ur5_arm
    s1, s2 = random_q(robot, rng=1), random_q(robot, rng=2)
    a = bullet_ik(arm, targets[1], s1, max_iter=5)
    b = bullet_ik(arm, targets[1], s2, max_iter=5)
    a_again = bullet_ik(arm, targets[1], s1, max_iter=5)
    np.testing.assert_array_equal(a.q, a_again.q)
    assert np.abs(a.q - b.q).max() > 1e-6  # the seed matters


def test_null_space_lengths_checked(ur5_arm, targets):
    _, arm = ur5_arm
    ns = null_space_from_limits(arm)
    assert len(movable_joints(arm)) == 6 and ns.rest.shape == (6,)
    res = bullet_ik(arm, targets[2], null_space=ns, max_iter=50)
    assert np.all(np.isfinite(res.q))
    short = dataclasses.replace(ns, rest=ns.rest[:5])
    with pytest.raises(
        BulletError,
        match=r"null space restPoses: expected 6 finite values \(one per movable "
        r"joint\), got shape \(5,\); PyBullet would silently ignore all four",
    ):
        bullet_ik(arm, targets[2], null_space=short)
    bad = NullSpace(ns.lower, ns.upper[:4], ns.ranges, ns.rest)
    with pytest.raises(BulletError, match=r"null space upperLimits: expected 6"):
        bullet_ik(arm, targets[2], null_space=bad)


def test_bad_arguments_raise(ur5_arm, targets):
    _, arm = ur5_arm
    with pytest.raises(
        BulletError,
        match=r"bullet_ik joint_damping: expected one non-negative value or 6 "
        r"\(one per movable joint\), got shape \(3,\)",
    ):
        bullet_ik(arm, targets[0], joint_damping=[0.1] * 3)
    with pytest.raises(BulletError, match=r"'sdls' \(IK_SDLS\) crashes pybullet"):
        bullet_ik(arm, targets[0], solver="sdls")
    with pytest.raises(
        BulletError, match=r"bullet_ik solver: expected 'dls', got 'lm'"
    ):
        bullet_ik(arm, targets[0], solver="lm")
    with pytest.raises(
        BulletError, match=r"bullet_ik resolves: expected an integer >= 1, got 0"
    ):
        bullet_ik(arm, targets[0], resolves=0)
    with pytest.raises(BulletError, match=r"bullet_ik q_start: expected shape \(6,\)"):
        bullet_ik(arm, targets[0], np.zeros((2, 6)))


def test_answer_outside_limits_is_not_a_success():
    # joint 1 limited to +-0.1 rad; the target needs q1 = 1.0 and PyBullet,
    # without a null space, ignores limits (bullet3 issue 4640)
    ur5 = sandbox.load_robot("ur5")
    links = list(ur5.links)
    links[0] = dataclasses.replace(links[0], qlim=(-0.1, 0.1))
    robot = DHRobot(links, convention=ur5.convention, name="ur5-narrow")
    q_true = np.array([1.0, -1.1, 1.0, -0.4, 1.3, 0.5])
    with BulletArm(robot, visuals=False) as arm:
        res = bullet_ik(arm, robot.fkine(q_true), max_iter=200, joint_damping=1e-6)
    assert not res.success
    assert "outside the joint limits at joints 1" in res.reason


def test_urdf_session_needs_a_robot():
    with BulletArm.from_urdf("pybullet_data:kuka_iiwa/model.urdf") as arm:
        with pytest.raises(BulletError, match=r"pass robot="):
            bullet_ik(arm, np.eye(4))


def test_dh_link_untouched():
    # guard: dataclasses.replace above must not mutate the built-in table
    assert sandbox.load_robot("ur5").links[0].qlim != (-0.1, 0.1)
    assert isinstance(sandbox.load_robot("ur5").links[0], DHLink)


def test_target_quaternion_is_scipys(targets):
    # The direct formula gives scipy's quaternion bit for bit (same branch,
    # same sign) for rotations orthonormal to rounding, and a rotation that is
    # only orthonormal to 1e-7 (9 printed digits) goes through scipy.
    from scipy.spatial.transform import Rotation

    Rs = [*Rotation.random(2000, random_state=5).as_matrix(), *targets[:, :3, :3]]
    Rs += [np.eye(3), np.diag([1.0, -1, -1]), np.diag([-1.0, 1, -1])]
    Rs += [np.diag([-1.0, -1, 1])]
    for R in Rs:
        assert _quat_xyzw(R) == quat_xyzw_from_matrix(R).tolist()
    sloppy = np.round(Rs[0], 7)
    assert _quat_xyzw(sloppy) == quat_xyzw_from_matrix(sloppy).tolist()


def test_vendor_urdf_with_fixed_joints_and_fingers():
    # pybullet_data's Panda: 9 movable joints (7 arm, 2 fingers) among fixed
    # ones; the answer is the 7 arm joints, picked from PyBullet's 9 values.
    robot = sandbox.load_robot("panda")
    q_true = np.array([0.1, -0.3, 0.2, -1.5, 0.1, 1.2, 0.3])
    q_start = q_true + 0.05
    T = robot.fkine(q_true)
    kw = dict(max_iter=200, threshold=1e-12, joint_damping=1e-6)
    with BulletArm.from_urdf(
        "pybullet_data:franka_panda/panda.urdf", ee_link="panda_link8"
    ) as arm:
        cid = arm.client
        dofs = [
            j
            for j in range(pb.getNumJoints(arm.body, physicsClientId=cid))
            if pb.getJointInfo(arm.body, j, physicsClientId=cid)[2] != pb.JOINT_FIXED
        ]
        assert movable_joints(arm) == tuple(dofs) and len(dofs) == 9
        res = bullet_ik(arm, T, q_start, robot=robot, tol_pos=1e-6, tol_rot=1e-6, **kw)
        fingers = [pb.getJointState(arm.body, j, physicsClientId=cid)[0]
                   for j in dofs[7:]]  # fmt: skip
        out = pb.calculateInverseKinematics(
            arm.body, arm.ee_index, T[:3, 3].tolist(),
            quat_xyzw_from_matrix(T[:3, :3]).tolist(),
            currentPositions=q_start.tolist() + fingers, maxNumIterations=200,
            residualThreshold=1e-12, jointDamping=[1e-6] * 9, physicsClientId=cid,
        )  # fmt: skip
        # a second session has its own indices (and the first still works)
        with BulletArm(sandbox.load_robot("ur5"), visuals=False) as ur5:
            assert len(movable_joints(ur5)) == 6 and movable_joints(arm) == tuple(dofs)
            again = bullet_ik(
                arm, T, q_start, robot=robot, tol_pos=1e-6, tol_rot=1e-6, **kw
            )
    np.testing.assert_array_equal(res.q, np.asarray(out)[:7])
    np.testing.assert_array_equal(again.q, res.q)
    assert res.q.shape == (7,)
    pos, rot = pose_error(robot.fkine(res.q), T)  # judged by our FK of 7 joints
    assert res.pos_err == float(pos) and res.rot_err == float(rot)
    with pytest.raises(BulletError, match="session is closed"):
        movable_joints(arm)


def test_the_settings_table_resolves_and_matches_the_bare_call(ur5_arm, targets):
    # Every row of the one settings table: bullet_ik with its keywords and the
    # bare call with pybullet_keywords of the same row give the same answer.
    from sandbox.ik.pybullet_ik import SETTINGS, pybullet_keywords, settings

    robot, arm = ur5_arm
    T = targets[1]
    orn = quat_xyzw_from_matrix(T[:3, :3]).tolist()
    for name in SETTINGS:
        kw = settings(arm, name)
        assert not isinstance(kw.get("null_space"), str)  # "limits" resolved
        got = bullet_ik(arm, T, np.zeros(robot.n), **kw).q
        raw = pb.calculateInverseKinematics(
            arm.body, arm.ee_index, T[:3, 3].tolist(), orn,
            currentPositions=[0.0] * robot.n, physicsClientId=arm.client,
            **pybullet_keywords(arm, **kw),
        )  # fmt: skip
        np.testing.assert_array_equal(got, np.asarray(raw), err_msg=name)
    with pytest.raises(TypeError):
        SETTINGS["defaults"]["max_iter"] = 1  # read-only
    with pytest.raises(BulletError, match=r"expected one of \[.*'defaults'.*got 'x'"):
        settings(arm, "x")
