"""sandbox.compare: statistics, the hand-eye offsets, verdicts and the CLI."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import sandbox
from sandbox import compare  # noqa: E402
from sandbox.cli import main
from sandbox.compare import _fk  # noqa: E402
from sandbox.dh import DHRobot
from sandbox.errors import SandboxError
from sandbox.spatial import random_rotation
from sandbox.tables import pose_from_xyz_rpy, save
from sandbox.urdf import to_urdf  # noqa: E402

PANDA_URDF = "pybullet_data:franka_panda/panda.urdf"
#: [m, rad] offsets recovered from exact (double) readings of our own URDF:
#: hand-eye least squares on noise-free data, well above 1e-15 rounding.
OFFSET_ATOL = 1e-9


def _pose(rng: np.random.Generator) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = random_rotation(rng=rng)
    T[:3, 3] = rng.uniform(-0.5, 0.5, 3)
    return T


@given(st.integers(0, 2**32 - 1))
def test_hand_eye_recovers_a_known_offset(seed: int) -> None:
    rng = np.random.default_rng(seed)
    X = _pose(rng)
    D = np.stack([_pose(rng) for _ in range(6)])
    A = np.linalg.inv(X) @ D @ X  # D_i X = X A_i
    np.testing.assert_allclose(compare.hand_eye(A, D), X, rtol=0, atol=1e-9)


def test_vendor_recovers_base_and_tool_of_a_shifted_copy(tmp_path: Path) -> None:
    # The "vendor" is our own URDF of the UR5 with a base and a tool added:
    # the comparison must find exactly those two constant offsets.
    ur5 = sandbox.load_robot("ur5")
    B = pose_from_xyz_rpy([0.3, -0.2, 0.5], [0.1, -0.4, 2.0])
    C = pose_from_xyz_rpy([0.01, 0.02, 0.15], [math.pi / 2, 0.3, 0.0])
    shifted = DHRobot(ur5.links, name="vendor", base=B, tool=C)
    path = tmp_path / "vendor.urdf"
    path.write_text(to_urdf(shifted))
    res = compare.compare_vendor(ur5, path, "tool0", samples=20, rng=3, exact=True)
    np.testing.assert_allclose(res.T_base, B, rtol=0, atol=OFFSET_ATOL)
    np.testing.assert_allclose(res.T_tool, C, rtol=0, atol=OFFSET_ATOL)
    assert res.raw_pos_max > 0.1 and res.passed
    assert res.ee_pos_spread < OFFSET_ATOL
    # Frame k of the vendor file (link k_axis for SDH) sits at a constant
    # offset from DH frame k too.
    assert max(res.frame_pos_spread) < OFFSET_ATOL


def test_panda_against_franka_urdf_has_no_offset() -> None:
    res = compare.compare_vendor(
        sandbox.load_robot("panda"), PANDA_URDF, "panda_link8", samples=20, rng=0
    )
    assert res.passed, compare.format_vendor(res)
    np.testing.assert_allclose(res.T_base, np.eye(4), rtol=0, atol=1e-6)
    np.testing.assert_allclose(res.T_tool, np.eye(4), rtol=0, atol=1e-6)
    assert res.frame_names == tuple(f"panda_link{i}" for i in range(1, 8))
    assert res.raw_pos_max < 1e-6  # float32 reading, no offset to remove


def _with_alpha(robot: DHRobot, i: int, alpha: float) -> DHRobot:
    links = list(robot.links)
    links[i] = dataclasses.replace(links[i], alpha=alpha)
    return DHRobot(links, robot.convention, robot.name, robot.base, robot.tool)


def test_a_wrong_alpha_sign_cannot_be_explained_by_offsets() -> None:
    # Flip alpha_2 of the panda: joint 3 then turns the other way relative to
    # the URDF, and no constant offset can make up for that.
    wrong = _with_alpha(sandbox.load_robot("panda"), 2, -math.pi / 2)
    res = compare.compare_vendor(wrong, PANDA_URDF, "panda_link8", samples=20, rng=0)
    assert not res.passed
    assert res.ee_pos_spread > 0.01
    assert "DO NOT agree" in compare.format_vendor(res)


def test_vendor_joint_count_mismatch() -> None:
    with pytest.raises(SandboxError, match=r"has 7 movable joints up to 'panda_link8'"):
        compare.compare_vendor(sandbox.load_robot("ur5"), PANDA_URDF, "panda_link8")


@pytest.mark.parametrize("samples", [0, -3, 2.5, True])
def test_samples_must_be_a_positive_int(samples: object) -> None:
    with pytest.raises(SandboxError, match="samples: expected a positive integer"):
        compare.fk_vs_pytransform3d(sandbox.load_robot("ur5"), samples=samples)


def test_agreement_rows_and_readings() -> None:
    rows = compare.fk_agreement(sandbox.load_robot("stanford"), samples=5, rng=1)
    assert [r.reading for r in rows] == ["bullet-exact", "bullet-f32", "pytransform3d"]
    assert all(r.passed for r in rows)
    assert rows[1].pos_max > rows[0].pos_max  # float32 fields are coarser
    text = compare.format_agreement(rows)
    for r in rows:
        assert compare.READINGS[r.reading] in text
    assert "FAIL" not in text


def test_agreement_verdict_can_fail() -> None:
    robot = sandbox.load_robot("ur5")
    Q = sandbox.dh.random_q(robot, 0, size=4)
    theirs = _fk._ours(robot, Q).copy()
    theirs[2, 3, 0, 3] += 1e-9  # one frame off by a nanometre
    res = _fk._agreement(robot, "bullet-exact", Q, theirs)
    assert not res.passed and res.worst_frame == "link4"
    assert res.worst_q == tuple(Q[2])
    assert "FAIL" in compare.format_agreement([res])


# -- CLI --------------------------------------------------------------------------
def test_cli_compare_table(capsys) -> None:
    assert main(["compare", "ur5", "--samples", "5"]) == 0
    out = capsys.readouterr().out
    assert "COM fields 0/1" in out and "fields 4/5 (single precision)" in out
    assert "pytransform3d" in out and "FAIL" not in out


def test_cli_compare_json(capsys) -> None:
    assert main(["compare", "panda", "--samples", "3", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["passed"] is True
    assert [r["reading"] for r in data["rows"]] == list(compare.READINGS)


def test_cli_compare_vendor(capsys) -> None:
    argv = ["compare", "panda", "--urdf", PANDA_URDF, "--link", "panda_link8"]
    assert main([*argv, "--samples", "10"]) == 0
    out = capsys.readouterr().out
    assert "panda_link7" in out and "frames agree" in out


def test_cli_compare_vendor_wrong_table_exits_1(tmp_path: Path, capsys) -> None:
    wrong = _with_alpha(sandbox.load_robot("panda"), 2, -math.pi / 2)
    table = tmp_path / "wrong_panda.toml"
    save(wrong, table)
    argv = ["compare", str(table), "--urdf", PANDA_URDF, "--link", "panda_link8"]
    assert main([*argv, "--samples", "10", "--json"]) == 1
    assert json.loads(capsys.readouterr().out)["passed"] is False


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["compare", "ur5", "--samples", "0"], "--samples: expected a positive"),
        (["compare", "ur5", "--urdf", PANDA_URDF], "--urdf and --link go together"),
        (["compare", "ur5", "--urdf", "no.urdf", "--link", "x"], "no file at"),
        (["compare", "ur5", "--exact"], "--exact: expected --urdf FILE --link NAME"),
    ],
)
def test_cli_compare_bad_input_exits_2(argv: list[str], match: str, capsys) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and match in err[0]
