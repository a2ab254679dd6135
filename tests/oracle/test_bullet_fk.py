"""FK against PyBullet: our URDF (both readings) and the vendor URDFs.

PyBullet computes in double precision.  ``getLinkState``'s COM fields 0/1 are
exact and, with the inertial origin at the link frame as in our URDF, they are
the link frames: agreement to FK_ATOL_M.  Its link-frame fields 4/5 come back
rounded to single precision: bounded by BULLET_F32_ATOL_M and visibly above
BULLET_F32_VISIBLE.  A failure prints both poses and the largest difference.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import sandbox
from sandbox.bullet import BulletArm  # noqa: E402
from sandbox.dh import DHRobot, random_q
from sandbox.spatial import pose_error
from tests.strategies import dh_robot, q_within
from tests.tolerances import (
    BULLET_F32_ATOL_M,
    BULLET_F32_ATOL_RAD,
    BULLET_F32_VISIBLE,
    FK_ATOL_M,
    ROT_ATOL_RAD,
    VENDOR_EXACT_ATOL,
)

pytestmark = pytest.mark.oracle


def _ours(robot: DHRobot, q: np.ndarray) -> np.ndarray:
    """Frames 1..n and the tool, shape (n+1, 4, 4)."""
    return np.concatenate([robot.fkine_all(q)[1:], robot.fkine(q)[None]])


def _theirs(arm: BulletArm, q: np.ndarray, exact: bool) -> np.ndarray:
    return np.concatenate([arm.link_frames(q, exact), arm.fk(q, exact=exact)[None]])


def assert_poses(
    got: np.ndarray, want: np.ndarray, pos_atol: float, rot_atol: float, what: str
) -> None:
    pos, rot = pose_error(got, want)
    if pos.max() > pos_atol or rot.max() > rot_atol:
        k = int(np.argmax(pos + rot))
        pytest.fail(
            f"{what}: frame {k + 1} differs by {pos[k]:.3e} m, {rot[k]:.3e} rad "
            f"(tolerances {pos_atol:g} m, {rot_atol:g} rad)\n"
            f"PyBullet:\n{got[k]}\nours:\n{want[k]}\nlargest entry difference "
            f"{np.abs(got - want).max():.3e}"
        )


def test_builtin_exact_fields(builtin_robot: DHRobot, rng: np.random.Generator) -> None:
    with BulletArm(builtin_robot) as arm:
        assert arm.n == builtin_robot.n
        for q in random_q(builtin_robot, rng, size=20):
            assert_poses(
                _theirs(arm, q, True),
                _ours(builtin_robot, q),
                FK_ATOL_M,
                ROT_ATOL_RAD,
                f"{builtin_robot.name} exact q={q}",
            )


def test_builtin_float32_fields_are_rounded_and_bounded(
    builtin_robot: DHRobot, rng: np.random.Generator
) -> None:
    worst = 0.0
    with BulletArm(builtin_robot) as arm:
        for q in random_q(builtin_robot, rng, size=20):
            got, want = _theirs(arm, q, False), _ours(builtin_robot, q)
            assert_poses(
                got,
                want,
                BULLET_F32_ATOL_M,
                BULLET_F32_ATOL_RAD,
                f"{builtin_robot.name} float32 q={q}",
            )
            worst = max(worst, float(pose_error(got, want)[0].max()))
    assert worst > BULLET_F32_VISIBLE, (
        f"{builtin_robot.name}: link-frame fields agreed to {worst:.1e} m; are they"
        " no longer single precision? Update docs/architecture.md, 'Oracles'."
    )


def test_float32_reading_of_a_known_offset() -> None:
    # docs/architecture.md's example: a 0.088 m offset reads 0.08799999952
    # in fields 4/5.
    robot = DHRobot([sandbox.DHLink(a=0.088)], convention="modified")
    with BulletArm(robot) as arm:
        assert arm.fk([0.0], link="link1", exact=True)[0, 3] == 0.088
        f32 = arm.fk([0.0], link="link1", exact=False)[0, 3]
    assert f32 != 0.088 and abs(f32 - 0.088) < 1e-8
    assert f32 == pytest.approx(float(np.float32(0.088)), abs=1e-9)


@given(robot=dh_robot(), data=st.data())
def test_random_arms_exact_fields(robot: DHRobot, data: st.DataObject) -> None:
    _assert_exact_fields_agree(robot, data, draws=3)


def _assert_exact_fields_agree(robot: DHRobot, data: st.DataObject, draws: int) -> None:
    """PyBullet's exact (COM) link fields equal our frames at ``draws`` drawn q."""
    with BulletArm(robot) as arm:
        for _ in range(draws):
            q = data.draw(q_within(robot))
            assert_poses(
                _theirs(arm, q, True),
                _ours(robot, q),
                FK_ATOL_M,
                ROT_ATOL_RAD,
                f"{robot} q={q}",
            )


# -- vendor URDFs in pybullet_data ------------------------------------------------
PANDA_URDF = "pybullet_data:franka_panda/panda.urdf"
IIWA_URDF = "pybullet_data:kuka_iiwa/model.urdf"


def test_panda_table_reproduces_franka_panda_urdf(rng: np.random.Generator) -> None:
    # panda_link1..7 are the MDH frames 1..7 and panda_link8 the flange (tool).
    robot = sandbox.load_robot("panda")
    with BulletArm.from_urdf(PANDA_URDF, ee_link="panda_link8") as arm:
        assert arm.n == 7
        names = [arm.link_names[i + 1] for i in arm.frame_indices]
        assert names == [f"panda_link{i}" for i in range(1, 8)]
        for q in random_q(robot, rng, size=20):
            want = _ours(robot, q)
            assert_poses(
                _theirs(arm, q, False),
                want,
                BULLET_F32_ATOL_M,
                BULLET_F32_ATOL_RAD,
                f"panda.urdf float32 q={q}",
            )
            assert_poses(
                _theirs(arm, q, True),
                want,
                VENDOR_EXACT_ATOL,
                VENDOR_EXACT_ATOL,
                f"panda.urdf exact q={q}",
            )


def test_iiwa_urdf_differs_from_the_table_by_constant_offsets() -> None:
    from sandbox.compare import compare_vendor

    robot = sandbox.load_robot("iiwa14")
    res = compare_vendor(robot, IIWA_URDF, "lbr_iiwa_link_7", samples=30, rng=1)
    # Non-trivial: 0.045 m between lbr_iiwa_link_7 and the 0.126 m flange.
    assert res.raw_pos_max > 0.04
    np.testing.assert_allclose(res.T_tool[:3, 3], [0, 0, -0.045], rtol=0, atol=1e-6)
    np.testing.assert_allclose(res.T_base, np.eye(4), rtol=0, atol=1e-6)
    assert res.passed, res
    assert max(res.frame_pos_spread) < BULLET_F32_ATOL_M


def test_iiwa_offsets_exact_reading() -> None:
    # Read exactly (COM fields with the inertial frame removed), the spread left
    # is only the URDF's own rounding of pi/2 (1.57079632679).
    from sandbox.compare import compare_vendor

    robot = sandbox.load_robot("iiwa14")
    res = compare_vendor(robot, IIWA_URDF, "lbr_iiwa_link_7", 20, rng=2, exact=True)
    spread = max(
        res.ee_pos_spread,
        res.ee_rot_spread,
        *res.frame_pos_spread,
        *res.frame_rot_spread,
    )
    assert spread < VENDOR_EXACT_ATOL, res
    # Frames 1, 3, 5 of the xacro sit at the joint housings, below the DH
    # frames; 2, 5, 6 are turned half a turn about z.
    np.testing.assert_allclose(
        res.frame_offsets[:, 2, 3],
        [-0.2025, 0, -0.2155, 0, -0.2155, 0, -0.045],
        rtol=0,
        atol=1e-9,
    )
    np.testing.assert_allclose(
        res.frame_offsets[:, 0, 0], [1, -1, 1, 1, -1, -1, 1], rtol=0, atol=1e-9
    )


@given(robot=dh_robot(flip=None), data=st.data())
def test_flipped_joints_exact_fields(robot: DHRobot, data: st.DataObject) -> None:
    """A flipped joint is written with axis ``0 0 -1``: PyBullet moving it by
    q about -z is our joint value -q + offset (exact COM fields)."""
    _assert_exact_fields_agree(robot, data, draws=2)
