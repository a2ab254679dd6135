"""sandbox.urdf: the text itself, check_urdf, and the urdf/ folder in sync.

FK agreement of the generated files is in tests/oracle (PyBullet and
pytransform3d); here: structure, number formatting and readers' acceptance.
"""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import sandbox
from sandbox.cli import main
from sandbox.dh import DHLink, DHRobot
from sandbox.spatial import random_rotation
from sandbox.urdf import rpy_from_matrix, to_urdf
from sandbox.urdf._export import _num
from tests.strategies import dh_robot
from tests.tolerances import ROT_ATOL_RAD

REPO = Path(__file__).resolve().parents[2]
IN_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")


def _rot(rpy: tuple[float, float, float]) -> np.ndarray:
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def test_num_writes_plain_floats_never_numpy_reprs() -> None:
    # numpy 2: repr(np.float64(-0.425)) == 'np.float64(-0.425)', which PyBullet
    # reads as 0 without a warning.
    assert repr(np.float64(-0.425)) == "np.float64(-0.425)"
    assert _num(np.float64(-0.425)) == "-0.425"
    assert _num(-0.0) == "0"
    x = 0.1 + 0.2
    assert float(_num(x)) == x  # shortest round-trip repr


def test_no_numpy_repr_in_any_builtin(builtin_robot: DHRobot) -> None:
    text = to_urdf(builtin_robot)
    assert "np." not in text and "float64" not in text and "nan" not in text


def test_structure_mdh_and_sdh(builtin_robot: DHRobot) -> None:
    root = ET.fromstring(to_urdf(builtin_robot))
    n = builtin_robot.n
    movable = [j for j in root.iter("joint") if j.get("type") != "fixed"]
    assert [j.get("name") for j in movable] == [f"j{i}" for i in range(1, n + 1)]
    kinds = [j.get("type") for j in movable]
    assert kinds == [lk.kind for lk in builtin_robot.links]
    links = [lk.get("name") for lk in root.iter("link")]
    assert links[0] == "base_link" and links[-1] == "tool0"
    assert {f"link{i}" for i in range(n + 1)} <= set(links)
    for j, (low, high) in zip(movable, builtin_robot.qlim, strict=True):
        lim = j.find("limit")
        assert float(lim.get("lower")) == low and float(lim.get("upper")) == high
        assert float(lim.get("effort")) > 0 and float(lim.get("velocity")) > 0
    # Every inertial origin sits at its link frame, with a positive mass.
    for link in root.iter("link"):
        inertial = link.find("inertial")
        assert inertial.find("origin").get("xyz") == "0 0 0"
        assert inertial.find("origin").get("rpy") == "0 0 0"
        assert float(inertial.find("mass").get("value")) > 0


def test_sdh_joint_turns_on_the_previous_z_axis() -> None:
    # SDH joint i turns about z_{i-1}: its child is a helper link on that
    # axis, and DH frame i hangs on it through Tx(a) Rx(alpha).
    robot = DHRobot([DHLink(a=0.5, alpha=math.pi / 2, d=0.2)], convention="standard")
    root = ET.fromstring(to_urdf(robot))
    j1 = next(j for j in root.iter("joint") if j.get("name") == "j1")
    assert j1.find("child").get("link") == "link1_axis"
    assert j1.find("origin").get("xyz") == "0 0 0.2"
    dh = next(j for j in root.iter("joint") if j.get("name") == "link1_dh")
    assert dh.find("origin").get("xyz") == "0.5 0 0"
    assert dh.find("origin").get("rpy") == f"{math.pi / 2!r} 0 0"


def test_without_visuals_only_drops_visuals(builtin_robot: DHRobot) -> None:
    full = ET.fromstring(to_urdf(builtin_robot))
    bare = ET.fromstring(to_urdf(builtin_robot, visuals=False))
    assert len(list(full.iter("visual"))) > builtin_robot.n
    assert not list(bare.iter("visual"))
    for elem in full.iter("link"):
        for v in elem.findall("visual"):
            elem.remove(v)

    def tags(root: ET.Element) -> list[tuple[str, dict]]:
        return [(e.tag, e.attrib) for e in root.iter()]

    assert tags(full) == tags(bare)


def test_name_is_escaped() -> None:
    robot = DHRobot([DHLink(a=1.0)], name='a "quoted" <arm> & co')
    root = ET.fromstring(to_urdf(robot))
    assert root.get("name") == 'a "quoted" <arm> & co'


@given(st.integers(0, 2**32 - 1))
def test_rpy_from_matrix_reproduces_random_rotations(seed: int) -> None:
    R = random_rotation(rng=seed)
    np.testing.assert_allclose(_rot(rpy_from_matrix(R)), R, rtol=0, atol=ROT_ATOL_RAD)


@pytest.mark.parametrize("pitch", [math.pi / 2, -math.pi / 2, math.pi / 2 - 1e-9])
@pytest.mark.parametrize("yaw", [0.0, 0.7, -2.5])
def test_rpy_from_matrix_at_gimbal_lock(pitch: float, yaw: float) -> None:
    # scipy's as_euler warns here (an error under -W error); ours is exact.
    R = _rot((0.3, pitch, yaw))
    np.testing.assert_allclose(
        _rot(rpy_from_matrix(R)), R, rtol=0, atol=ROT_ATOL_RAD, err_msg=f"{pitch=}"
    )


# -- check_urdf (liburdfdom-tools): fails in CI when absent or rejecting ------------
def _check_urdf() -> str:
    exe = shutil.which("check_urdf")
    if exe is None:
        if IN_CI:
            pytest.fail("check_urdf is missing in CI: apt-get install liburdfdom-tools")
        pytest.skip("check_urdf not installed (apt-get install liburdfdom-tools)")
    return exe


def _run_check_urdf(exe: str, path: Path) -> None:
    proc = subprocess.run(  # noqa: S603 - fixed executable, our own file
        [exe, str(path)], capture_output=True, text=True, timeout=30, check=False
    )
    assert proc.returncode == 0 and "Successfully Parsed" in proc.stdout, (
        f"check_urdf rejected {path}:\n{proc.stdout}\n{proc.stderr}"
    )


def test_check_urdf_accepts_every_builtin(tmp_path: Path) -> None:
    exe = _check_urdf()
    for name in sandbox.list_robots():
        path = tmp_path / f"{name}.urdf"
        path.write_text(to_urdf(sandbox.load_robot(name)))
        _run_check_urdf(exe, path)


def test_check_urdf_accepts_random_arms(tmp_path: Path) -> None:
    exe = _check_urdf()
    seen = []

    @given(dh_robot())
    def check(robot: DHRobot) -> None:
        path = tmp_path / "arm.urdf"
        path.write_text(to_urdf(robot))
        _run_check_urdf(exe, path)
        seen.append(robot.n)

    check()
    assert seen


def test_check_urdf_really_rejects_a_broken_file(tmp_path: Path) -> None:
    # The check above can fail: a joint to a missing link is rejected.
    exe = _check_urdf()
    text = to_urdf(sandbox.load_robot("ur5")).replace(
        '<child link="tool0"/>', '<child link="nowhere"/>'
    )
    path = tmp_path / "broken.urdf"
    path.write_text(text)
    with pytest.raises(AssertionError, match="check_urdf rejected"):
        _run_check_urdf(exe, path)


# -- the urdf/ folder ----------------------------------------------------------------
def test_urdf_folder_matches_to_urdf() -> None:
    folder = REPO / "urdf"
    names = sandbox.list_robots()
    assert sorted(p.stem for p in folder.glob("*.urdf")) == sorted(names), (
        "urdf/ does not hold one file per built-in arm; "
        "run 'sandbox urdf --all -o urdf/'"
    )
    for name in names:
        assert (folder / f"{name}.urdf").read_text() == to_urdf(
            sandbox.load_robot(name)
        ), f"urdf/{name}.urdf drifted from to_urdf; run 'sandbox urdf --all -o urdf/'"


def test_cli_urdf_all_writes_the_folder(tmp_path: Path, capsys) -> None:
    assert main(["urdf", "--all", "-o", str(tmp_path / "out")]) == 0
    for name in sandbox.list_robots():
        assert (tmp_path / "out" / f"{name}.urdf").read_text() == to_urdf(
            sandbox.load_robot(name)
        )


def test_cli_urdf_stdout_and_file(tmp_path: Path, capsys) -> None:
    assert main(["urdf", "ur5"]) == 0
    assert capsys.readouterr().out == to_urdf(sandbox.load_robot("ur5"))
    assert main(["urdf", "panda", "-o", str(tmp_path / "p.urdf")]) == 0
    assert (tmp_path / "p.urdf").read_text() == to_urdf(sandbox.load_robot("panda"))


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["urdf", "--all"], r"expected a folder with -o DIR"),
        (["urdf", "ur5", "--all", "-o", "x"], r"expected no ROBOT"),
        (["urdf"], r"expected ROBOT"),
    ],
)
def test_cli_urdf_bad_input_exits_2(argv: list[str], match: str, capsys) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert re.search(match, err)


def test_cli_urdf_output_is_a_folder(tmp_path: Path, capsys) -> None:
    assert main(["urdf", "ur5", "-o", str(tmp_path)]) == 2
    assert "expected a file name" in capsys.readouterr().err


def test_rpy_from_matrix_at_gimbal_lock_puts_all_turn_in_roll() -> None:
    # Rounding noise in the first column must not pick an arbitrary yaw: the
    # UR5 at q2 = 90 deg printed rpy = [45, -90, 45] deg instead of [90, -90, 0].
    T = sandbox.load_robot("ur5").fkine(np.radians([0, 90, 0, 0, 0, 0]))
    roll, pitch, yaw = rpy_from_matrix(T[:3, :3])
    assert yaw == 0.0
    np.testing.assert_allclose([roll, pitch], [math.pi / 2, -math.pi / 2], atol=1e-9)
    np.testing.assert_allclose(
        _rot((roll, pitch, yaw)), T[:3, :3], rtol=0, atol=ROT_ATOL_RAD
    )
