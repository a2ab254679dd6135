"""from_urdf against independent URDF FK: PyBullet and pytransform3d.

* Vendor URDFs shipped with PyBullet and a UR5 in the ROS layout: the
  extracted table (with base and tool) against PyBullet's double-precision
  centre-of-mass fields with the inertial frame removed (PyBullet parses the
  file itself), at 1000 random configurations, both conventions.
* Every built-in table -> to_urdf -> from_urdf: the same FK as the table.
* Hypothesis chains (random axes, rpy, fixed and prismatic joints, parallel
  and intersecting pairs) against pytransform3d's UrdfTransformManager.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sandbox.bullet import BulletArm
from sandbox.dh import DHRobot, random_q
from sandbox.errors import UrdfError
from sandbox.spatial import invert_pose, pose_error
from sandbox.urdf import from_urdf, to_urdf
from tests.tolerances import FK_ATOL_M, ROT_ATOL_RAD
from tests.urdf._chains import Chain, urdf_chain

pytestmark = pytest.mark.oracle

UR5_ROS = Path(__file__).parent / "fixtures" / "ur5_ros.urdf"
#: (file, tip): the vendor arms of pybullet_data and the ROS-layout UR5.
VENDOR = [
    ("pybullet_data:kuka_iiwa/model.urdf", "lbr_iiwa_link_7"),
    ("pybullet_data:franka_panda/panda.urdf", "panda_link8"),
    ("pybullet_data:xarm/xarm6_robot.urdf", "link6"),
    (str(UR5_ROS), "tool0"),
]
SAMPLES = 1000


def _assert_fk(got: np.ndarray, want: np.ndarray, what: str) -> None:
    pos, rot = pose_error(got, want)
    worst = int(np.argmax(pos + rot))
    assert pos.max() <= FK_ATOL_M and rot.max() <= ROT_ATOL_RAD, (
        f"{what}: max {pos.max():.3g} m, {rot.max():.3g} rad; worst sample "
        f"{worst}:\nours:\n{got[worst]}\noracle:\n{want[worst]}"
    )


@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize(("path", "tip"), VENDOR, ids=lambda v: Path(str(v)).stem)
def test_vendor_against_pybullet(path: str, tip: str, convention: str) -> None:
    robot = from_urdf(path, tip=tip, convention=convention)
    q = random_q(robot, np.random.default_rng(7), size=SAMPLES)
    with BulletArm.from_urdf(path, ee_link=tip) as arm:
        assert arm.n == robot.n
        root = arm.link_names[0]  # the URDF root (PyBullet's base, index -1)
        want = [invert_pose(arm.fk(qk, link=root)) @ arm.fk(qk, link=tip) for qk in q]
    _assert_fk(robot.fkine(q), np.array(want), f"{path} {convention}")


def test_builtin_round_trip(builtin_robot: DHRobot) -> None:
    """table -> URDF -> table: the same FK, in both conventions."""
    text = to_urdf(builtin_robot, visuals=False)
    q = random_q(builtin_robot, np.random.default_rng(3), size=SAMPLES)
    for convention in ("standard", "modified"):
        back = from_urdf(text, tip="tool0", root="base_link", convention=convention)
        assert back.n == builtin_robot.n
        np.testing.assert_array_equal(back.qlim, builtin_robot.qlim)
        _assert_fk(back.fkine(q), builtin_robot.fkine(q), builtin_robot.name)


def _pytransform3d_fk(chain: Chain, q: np.ndarray) -> np.ndarray:
    from pytransform3d.urdf import UrdfTransformManager

    tm = UrdfTransformManager()
    tm.load_urdf(chain.text)
    out = []
    for qk in q:
        for name, value in zip(chain.names, qk, strict=True):
            tm.set_joint(name, float(value))
        out.append(tm.get_transform(chain.tip, "root"))
    return np.array(out)


@given(chain=urdf_chain(), convention=st.sampled_from(["standard", "modified"]))
def test_random_chains_against_pytransform3d(chain: Chain, convention: str) -> None:
    with warnings.catch_warnings():  # near-parallel pairs warn; FK stays exact
        warnings.simplefilter("ignore", UserWarning)
        try:
            robot = from_urdf(chain.text, convention=convention, strict=False)
        except UrdfError as exc:
            # The one refusal allowed: axes so nearly parallel (hypothesis
            # likes tilts of 1e-9 rad) that no double-precision table exists.
            assert "from parallel" in str(exc) and "double precision" in str(exc)
            return
    low, high = np.array(chain.limits).T
    q = np.random.default_rng(0).uniform(low, high, size=(8, len(chain.names)))
    _assert_fk(robot.fkine(q), _pytransform3d_fk(chain, q), chain.text)
