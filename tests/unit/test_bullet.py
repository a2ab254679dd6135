"""sandbox.bullet: sessions (no leaks), errors, replay and snapshots."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet as pb
import pytest

import sandbox
from sandbox.bullet import BulletArm, resolve_urdf_path  # noqa: E402
from sandbox.errors import BulletError, ShapeError
from sandbox.spatial import pose_error
from tests.tolerances import FK_ATOL_M

UR5 = sandbox.load_robot("ur5")


def _connected(client: int) -> bool:
    info = pb.getConnectionInfo(physicsClientId=client)
    return bool(info["isConnected"]) or bool(pb.isConnected(physicsClientId=client))


@pytest.mark.parametrize(("sessions", "visuals"), [(200, False), (20, True)])
def test_sessions_leave_no_client(sessions: int, visuals: bool) -> None:
    # 200 sessions without visuals take about 1 s (3 ms each, measured); with
    # visuals PyBullet tessellates every cylinder (18 ms each).
    seen = set()
    for _ in range(sessions):
        with BulletArm(UR5, visuals=visuals) as arm:
            assert _connected(arm.client)
            seen.add(arm.client)
        assert arm.client is None
    assert not any(_connected(c) for c in range(max(seen) + 8)), seen
    # Ids are reused because every session really went away.
    assert len(seen) <= 2


def test_disconnects_on_exception_and_keyboard_interrupt() -> None:
    for exc in (RuntimeError("boom"), KeyboardInterrupt()):
        with pytest.raises(type(exc)), BulletArm(UR5) as arm:
            client = arm.client
            raise exc
        assert not _connected(client)


def test_close_is_idempotent_and_a_closed_session_refuses_work() -> None:
    arm = BulletArm(UR5)
    arm.close()
    arm.close()
    with pytest.raises(BulletError, match="the session is closed"):
        arm.fk(np.zeros(6))


def test_failed_load_disconnects(tmp_path: Path) -> None:
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/><joint></robot>")
    before = [c for c in range(16) if _connected(c)]
    with pytest.raises(BulletError, match="PyBullet could not load it"):
        BulletArm.from_urdf(bad)
    assert [c for c in range(16) if _connected(c)] == before


def test_needs_a_dhrobot() -> None:
    with pytest.raises(BulletError, match=r"expected a DHRobot, got str\. Use"):
        BulletArm("ur5")  # type: ignore[arg-type]


def test_missing_file_and_pybullet_data_prefix() -> None:
    with pytest.raises(BulletError, match=r"URDF 'nope\.urdf': expected an existing"):
        BulletArm.from_urdf("nope.urdf")
    with pytest.raises(BulletError, match="pybullet_data:<path>"):
        resolve_urdf_path("pybullet_data:no/such.urdf")
    assert resolve_urdf_path("pybullet_data:franka_panda/panda.urdf").is_file()


def test_unknown_link_lists_the_names() -> None:
    with BulletArm(UR5) as arm:
        with pytest.raises(BulletError, match=r"link 'tool1': expected one of \["):
            arm.link_index("tool1")
        with pytest.raises(BulletError, match=r"link index 99: expected -1\.\."):
            arm.link_index(99)
        assert arm.link_index("base_link") == -1
        assert arm.link_index("tool0") == arm.ee_index
    with pytest.raises(BulletError, match="'panda_link8'"):
        BulletArm.from_urdf("pybullet_data:franka_panda/panda.urdf", ee_link="hand")


def test_joint_map_and_limits() -> None:
    with BulletArm(UR5) as arm:
        assert arm.n == 6 and len(arm.joint_indices) == 6
        np.testing.assert_array_equal(arm.qlim, UR5.qlim)
        arm.set_q(np.arange(6) * 0.1)
        np.testing.assert_allclose(arm.joint_positions(), np.arange(6) * 0.1, atol=0)
    with BulletArm.from_urdf("pybullet_data:franka_panda/panda.urdf") as arm:
        # The default end effector is the last link; the fingers are not on
        # the chain to it.
        assert arm.link_names[arm.ee_index + 1] == "panda_grasptarget"
        assert arm.n == 7


def test_root_link_pose_is_the_world() -> None:
    base = sandbox.tables.pose_from_xyz_rpy([0.1, 0.2, 0.3], [0.1, 0.2, 0.3])
    robot = sandbox.DHRobot(UR5.links, base=base, name="moved")
    with BulletArm(robot) as arm:
        np.testing.assert_allclose(arm.fk(np.zeros(6), link="base_link"), np.eye(4))
        np.testing.assert_allclose(
            arm.fk(np.zeros(6), link="link0"), base, rtol=0, atol=FK_ATOL_M
        )


def test_set_q_shape_errors() -> None:
    with BulletArm(UR5) as arm:
        with pytest.raises(ShapeError, match=r"needs shape \(\.\.\., 6\), got \(5,\)"):
            arm.fk(np.zeros(5))
        with pytest.raises(ShapeError, match=r"set_q needs one configuration"):
            arm.set_q(np.zeros((2, 6)))


def test_replay_kinematic_equals_fkine() -> None:
    t = np.linspace(0.0, 1.0, 11)
    q = np.outer(t, [0.3, -0.2, 0.4, 0.1, -0.3, 0.2])
    with BulletArm(UR5) as arm:
        poses = arm.replay(t, q)
    np.testing.assert_allclose(poses, UR5.fkine(q), rtol=0, atol=FK_ATOL_M)


def test_replay_position_mode_tracks_and_settles() -> None:
    # Position control lags behind the samples (gains, timing) but settles
    # on the last one while it is held.
    t = np.linspace(0.0, 3.0, 301)
    shape = np.clip(t / 2.0, 0, 1)
    q = np.outer(shape, [0.3, -0.2, 0.4, 0.1, -0.3, 0.2])
    with BulletArm(UR5) as arm:
        poses = arm.replay(t, q, mode="position")
    pos, rot = pose_error(poses, UR5.fkine(q))
    assert pos.max() < 0.05 and rot.max() < 0.1, (pos.max(), rot.max())
    assert pos[-1] < 1e-3 and rot[-1] < 1e-3, (pos[-1], rot[-1])
    assert pos.max() > 1e-6  # it is a simulation, not a reset


def test_replay_errors() -> None:
    with BulletArm(UR5) as arm:
        with pytest.raises(BulletError, match="expected 'kinematic' or 'position'"):
            arm.replay([0.0], np.zeros((1, 6)), mode="torque")
        with pytest.raises(ShapeError, match=r"t of shape \(m,\) and q of shape"):
            arm.replay([0.0, 1.0], np.zeros((3, 6)))
        with pytest.raises(ShapeError, match="non-decreasing"):
            arm.replay([1.0, 0.0], np.zeros((2, 6)))


def test_snapshot_writes_a_png(tmp_path: Path) -> None:
    from PIL import Image

    with BulletArm(sandbox.load_robot("panda")) as arm:
        path = arm.snapshot(
            tmp_path / "sub" / "panda.png", np.zeros(7) - 0.5, width=160, height=120
        )
        with pytest.raises(BulletError, match=r"expected integers 16\.\.4096"):
            arm.snapshot(tmp_path / "x.png", np.zeros(7), width=0)
    with (
        BulletArm(UR5, visuals=False) as arm,
        pytest.raises(BulletError, match="opened with visuals=False"),
    ):
        arm.snapshot(tmp_path / "y.png", np.zeros(6))
    assert path == tmp_path / "sub" / "panda.png"
    img = np.asarray(Image.open(path))
    assert img.shape == (120, 160, 3)
    background = img[0, 0]
    assert (np.abs(img.astype(int) - background).sum(axis=-1) > 60).mean() > 0.01
    assert not list((tmp_path / "sub").glob(".*tmp"))  # written atomically


def _movable_by_query(arm: BulletArm) -> tuple[int, ...]:
    """Every movable joint of the body, asked of PyBullet now (not the cache)."""
    cid = arm.client_id()
    return tuple(
        j
        for j in range(pb.getNumJoints(arm.body, physicsClientId=cid))
        if pb.getJointInfo(arm.body, j, physicsClientId=cid)[2] != pb.JOINT_FIXED
    )


def test_movable_joint_indices_are_read_once_per_session() -> None:
    # The vendor Panda has fixed joints (panda_joint8, the hand, the grasp
    # target) between and after its movable ones, and two finger joints that
    # are movable but not on the chain to the flange.
    panda = BulletArm.from_urdf(
        "pybullet_data:franka_panda/panda.urdf", ee_link="panda_link8"
    )
    with BulletArm(UR5, visuals=False) as ur5, panda:
        assert panda.dof_indices == _movable_by_query(panda)
        assert len(panda.dof_indices) == 9 and panda.n == 7
        assert ur5.dof_indices == _movable_by_query(ur5) and len(ur5.dof_indices) == 6
        for arm in (ur5, panda):
            assert isinstance(arm.dof_indices, tuple)
            assert tuple(arm.dof_indices[i] for i in arm.arm_in_dofs) == (
                arm.joint_indices
            )
        fingers = set(panda.dof_indices) - set(panda.joint_indices)
        names = {pb.getJointInfo(panda.body, j, physicsClientId=panda.client)[1]
                 for j in fingers}  # fmt: skip
        assert names == {b"panda_finger_joint1", b"panda_finger_joint2"}


def test_set_q_resets_positions_exactly_and_velocities_to_zero() -> None:
    q = np.array([0.3, -1.1, 1.0, -0.4, 1.3, 0.5])
    with BulletArm(UR5, visuals=False) as arm:
        cid, joints = arm.client, list(arm.joint_indices)
        pb.resetJointStatesMultiDof(
            arm.body, joints, [[2.0]] * 6, targetVelocities=[[3.0]] * 6,
            physicsClientId=cid,
        )  # fmt: skip
        arm.set_q(q)
        states = pb.getJointStates(arm.body, joints, physicsClientId=cid)
        assert [s[0] for s in states] == q.tolist()
        assert [s[1] for s in states] == [0.0] * 6
    with BulletArm.from_urdf("pybullet_data:franka_panda/panda.urdf") as arm:
        cid = arm.client
        finger = pb.getJointState(arm.body, 9, physicsClientId=cid)[0]
        arm.set_q(np.full(7, 0.25))
        assert arm.joint_positions().tolist() == [0.25] * 7
        assert pb.getJointState(arm.body, 9, physicsClientId=cid)[0] == finger
