"""from_urdf: the tables it gives (published ones), its choices and its errors."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import sandbox
from sandbox.errors import UrdfError
from sandbox.spatial import pose_error
from sandbox.tables import load_robot
from sandbox.urdf import CONTINUOUS_LIMIT, from_urdf, import_urdf
from tests.reliability._bad_inputs import URDF_BAD, _joint, _urdf
from tests.tolerances import FK_ATOL_M, IK_ATOL_M, IK_ATOL_RAD, IK_MATCH_ATOL_RAD

UR5_ROS = Path(__file__).parent / "fixtures" / "ur5_ros.urdf"
PANDA = "pybullet_data:franka_panda/panda.urdf"
IIWA = "pybullet_data:kuka_iiwa/model.urdf"
#: [m, rad] vendor files write pi/2 as 1.57079632679 (4.9e-12 short), which
#: moves the axes by that much times a link length; the tables carry it.
VENDOR_ROUNDING = 5e-12
P2 = math.pi / 2

#: Franka Emika, "Robot and interface specifications" (frankaemika.github.io,
#: control_parameters): MDH rows (a_{i-1}, alpha_{i-1}, d_i, theta_i) [m, rad].
FRANKA_MDH = [
    (0.0, 0.0, 0.333, 0.0),
    (0.0, -P2, 0.0, 0.0),
    (0.0, P2, 0.316, 0.0),
    (0.0825, P2, 0.0, 0.0),
    (-0.0825, -P2, 0.384, 0.0),
    (0.0, P2, 0.0, 0.0),
    (0.088, P2, 0.0, 0.0),
]


def _rows(robot: sandbox.DHRobot) -> np.ndarray:
    return np.array([(lk.a, lk.alpha, lk.d, lk.theta) for lk in robot.links])


def test_panda_is_frankas_published_table() -> None:
    robot = from_urdf(PANDA, tip="panda_link7", convention="modified")
    np.testing.assert_allclose(_rows(robot), FRANKA_MDH, rtol=0, atol=VENDOR_ROUNDING)
    np.testing.assert_array_equal(robot.base, np.eye(4))
    np.testing.assert_array_equal(robot.tool, np.eye(4))
    assert robot.vmax.tolist() == [2.175] * 4 + [2.61] * 3  # the URDF's velocity


def test_panda_flange_tip_moves_into_d7() -> None:
    robot = from_urdf(PANDA, tip="panda_link8", convention="modified")
    want = np.array(FRANKA_MDH)
    want[6, 2] = 0.107  # Franka's "flange" row, on the last axis
    np.testing.assert_allclose(_rows(robot), want, rtol=0, atol=VENDOR_ROUNDING)


def test_iiwa_is_the_builtin_table_up_to_the_tool() -> None:
    builtin = load_robot("iiwa14")
    robot = from_urdf(IIWA, convention="modified")
    want = _rows(builtin)
    want[6, 2] = 0.081  # the URDF's link 7 sits 0.081 m out, the flange 0.126 m
    np.testing.assert_allclose(_rows(robot), want, rtol=0, atol=VENDOR_ROUNDING)
    np.testing.assert_array_equal(robot.base, np.eye(4))
    np.testing.assert_allclose(robot.qlim, builtin.qlim, rtol=0, atol=1e-5)


def test_ur5_ros_layout_table_and_all_eight_ik_solutions() -> None:
    """Axes along y and pi/2 pitches: UR's numbers, z along the ROS axes."""
    result = import_urdf(UR5_ROS, tip="tool0")
    robot = result.robot
    want = [
        (0.0, -P2, 0.089159, 0.0),
        (0.425, 0.0, 0.0, 0.0),
        (0.39225, 0.0, 0.0, 0.0),
        (0.0, -P2, 0.10915, 0.0),
        (0.0, P2, 0.09465, 0.0),
        (0.0, 0.0, 0.0823, 0.0),
    ]
    np.testing.assert_allclose(_rows(robot), want, rtol=0, atol=1e-15)
    assert result.joints[0] == "shoulder_pan_joint"
    assert result.fixed == ("wrist_3_link-tool0_fixed_joint",)
    # Where the geometry gives 8 (the wrist centre off the shoulder axis and
    # within reach of both shoulder branches): 31 of these 40, as for the
    # built-in UR5 on 40 other configurations drawn the same way.
    counts = []
    for q in np.random.default_rng(11).uniform(-math.pi, math.pi, size=(40, 6)):
        T = robot.fkine(q)
        sols = sandbox.ik.analytic(robot, T)
        counts.append(len(sols))
        pos, rot = pose_error(robot.fkine(sols), T)
        assert pos.max() <= IK_ATOL_M and rot.max() <= IK_ATOL_RAD, q
        wrapped = np.angle(np.exp(1j * (sols - q)))
        assert np.any(np.all(np.abs(wrapped) <= IK_MATCH_ATOL_RAD, axis=1)), q
    assert counts.count(8) == 31, counts
    q = np.array([0.3, -1.2, 1.4, -0.8, 1.1, 0.4])  # a working pose
    assert sandbox.ik.analytic(robot, robot.fkine(q)).shape == (8, 6)


def test_choices_are_stated() -> None:
    result = import_urdf(UR5_ROS, tip="tool0")
    text = "\n".join(result.choices)
    assert "frame 0 = root link 'base_link'" in text
    assert "shoulder_lift_joint-elbow_joint parallel" in text
    assert "no flip" in text
    assert result.check.samples == 200 and result.check.passed


def _chain(*joints: str, links: str = "a b c") -> str:
    return _urdf("".join(joints), links)


def test_continuous_limits_and_velocity() -> None:
    text = _chain(_joint("j1", "a", "b", "continuous"), _joint("j2", "b", "c"))
    robot = from_urdf(text)
    assert robot.links[0].qlim == (-CONTINUOUS_LIMIT, CONTINUOUS_LIMIT)
    assert robot.links[1].qlim == (-1.0, 1.0) and robot.links[1].vmax == 1.0


def test_joint_off_the_root_axis_puts_frame_0_on_it() -> None:
    text = _chain(
        '<joint name="j1" type="revolute"><parent link="a"/><child link="b"/>'
        '<origin xyz="0.3 0.2 0.1" rpy="0.4 0.5 0.6"/><axis xyz="0 -1 0"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>',
        _joint("j2", "b", "c", "prismatic"),
    )
    for convention in ("standard", "modified"):
        result = import_urdf(text, convention=convention)
        assert "frame 0 = frame 1 at q = 0" in result.choices[1]
        assert result.robot.links[0].theta == 0.0 and result.robot.links[0].d == 0.0
        assert result.robot.links[1].kind == "prismatic"
        assert "prismatic joints 'j2': axis line through" in result.choices[-1]
        assert result.check.pos_max <= FK_ATOL_M


def _near_parallel(angle: float, xyz: str = "0.4 0 0", third: bool = False) -> str:
    """Two axes ``xyz`` apart, tilted by ``angle`` about y (and a third joint)."""
    j3 = (
        '<joint name="j3" type="revolute"><parent link="c"/><child link="d"/>'
        '<origin xyz="0.3 0.2 0.1" rpy="0.3 0.2 0.1"/><axis xyz="1 0 0"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
    )
    return _chain(
        _joint("j1", "a", "b"),
        f'<joint name="j2" type="revolute"><parent link="b"/><child link="c"/>'
        f'<origin xyz="{xyz}" rpy="0 {angle!r} 0"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        + (j3 if third else ""),
        links="a b c d",
    )


def test_near_parallel_is_refused_with_the_angle() -> None:
    with pytest.raises(UrdfError, match=r"'j1' and 'j2' are 2 mrad from parallel.*200"):
        from_urdf(_near_parallel(0.002))


def test_near_parallel_allowed_is_exact_and_warns() -> None:
    with pytest.warns(UserWarning, match="2 mrad from parallel"):
        result = import_urdf(_near_parallel(0.002), strict=False)
    assert abs(result.robot.links[1].d) > 100  # the exact, unreadable table
    assert result.check.passed and result.near_parallel


def test_nearly_parallel_beyond_double_precision_fails_with_the_angle() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        with pytest.raises(
            UrdfError, match=r"misses the URDF chain.*1e-06 mrad.*double precision"
        ):
            from_urdf(_near_parallel(1e-9, "0.4 0.1 0", third=True), strict=False)


def test_parallel_within_rounding_is_parallel() -> None:
    result = import_urdf(_near_parallel(1e-15))
    assert "j1-j2 parallel" in "\n".join(result.choices)
    assert result.robot.links[1].d == 0.0


def _write(tmp_path: Path, key: str) -> Path:
    name, text = URDF_BAD[key]
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("key", "match"),
    [
        ("urdf_notxml", r"notxml\.urdf': expected XML, got a syntax error at line 1"),
        ("urdf_nojoints", r"no <joint> at all"),
        ("urdf_cycle", r"got a cycle"),
        (
            "urdf_loop",
            r"link 'c': expected one parent joint, got two \('j2' and 'j3'\)",
        ),
        ("urdf_missing_link", r"Child link 'zz' of joint 'j1' is not defined"),
        ("urdf_branching", r"branches below 'a', expected --tip LINK, one of: c, d\."),
        ("urdf_floating", r"joint 'free': .*got type 'floating'"),
        ("urdf_only_fixed", r"between 'a' and 'c', got only fixed ones"),
    ],
)
def test_bad_urdf_files(tmp_path: Path, key: str, match: str) -> None:
    with pytest.raises(UrdfError, match=match):
        from_urdf(_write(tmp_path, key))


def test_bad_arguments(tmp_path: Path) -> None:
    path = _write(tmp_path, "urdf_branching")
    with pytest.raises(UrdfError, match=r"--tip 'e': expected a link.*Links: a, b"):
        from_urdf(path, tip="e")
    with pytest.raises(UrdfError, match=r"--root 'c' above --tip 'd'"):
        from_urdf(path, root="c", tip="d")
    with pytest.raises(UrdfError, match=r"convention: expected one of .*'sdh'"):
        from_urdf(path, tip="c", convention="sdh")
    with pytest.raises(UrdfError, match=r"no file at"):
        from_urdf(tmp_path / "none.urdf")
    with pytest.raises(UrdfError, match=r"nonexistent"):
        from_urdf("pybullet_data:nonexistent/arm.urdf")


def test_refused_joint_kinds_are_named() -> None:
    planar = _chain(_joint("slide", "a", "b", "planar"), _joint("j2", "b", "c"))
    with pytest.raises(UrdfError, match=r"joint 'slide': .*'planar'"):
        from_urdf(planar)
    with pytest.raises(UrdfError, match=r"joint 'panda_finger_joint2': .*<mimic>"):
        from_urdf(PANDA, tip="panda_rightfinger")
    with pytest.raises(UrdfError, match=r"one of: panda_leftfinger, panda_rightfinger"):
        from_urdf(PANDA)
