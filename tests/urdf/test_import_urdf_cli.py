"""``sandbox import-urdf``: what it prints, and the table file it writes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sandbox.cli import main
from sandbox.dh import random_q
from sandbox.tables import load_robot
from sandbox.urdf import from_urdf
from tests.tolerances import FK_ATOL_M

UR5_ROS = Path(__file__).parent / "fixtures" / "ur5_ros.urdf"


def test_prints_table_choices_and_check(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["import-urdf", str(UR5_ROS), "--tip", "tool0"])
    out = capsys.readouterr().out
    assert code == 0
    assert "chain base_link -> tool0" in out
    assert "fixed joints folded in: wrist_3_link-tool0_fixed_joint" in out
    assert " 2 revolute    0.42500       0.000   0.00000       0.000" in out
    assert "tool: xyz = [0.0, 0.0, 0.0] m, rpy = [0.0, 0.0, 180.0] deg" in out
    assert "frame 0 = root link 'base_link'" in out
    assert "FK check: base @ table @ tool vs the URDF chain at 200 random" in out


def test_writes_a_table_that_loads_back(tmp_path: Path, capsys) -> None:
    out = tmp_path / "panda.toml"
    code = main(
        [
            "import-urdf",
            "pybullet_data:franka_panda/panda.urdf",
            "--tip",
            "panda_hand",
            "--convention",
            "modified",
            "-o",
            str(out),
        ]
    )
    assert code == 0 and f"wrote {out}" in capsys.readouterr().out
    text = out.read_text(encoding="utf-8")
    assert "[tool]" in text and 'convention = "modified"' in text
    back = load_robot(out)
    robot = from_urdf(
        "pybullet_data:franka_panda/panda.urdf", tip="panda_hand", convention="modified"
    )
    q = random_q(robot, np.random.default_rng(5), size=100)
    np.testing.assert_allclose(back.fkine(q), robot.fkine(q), rtol=0, atol=FK_ATOL_M)


def test_near_parallel_flag(tmp_path: Path, capsys) -> None:
    from tests.urdf.test_from_urdf import _near_parallel

    path = tmp_path / "near.urdf"
    path.write_text(_near_parallel(0.002), encoding="utf-8")
    assert main(["import-urdf", str(path)]) == 2
    assert "--allow-near-parallel" in capsys.readouterr().err
    assert main(["import-urdf", str(path), "--allow-near-parallel"]) == 0
    assert "! joints 'j1' and 'j2' are 2 mrad from parallel" in capsys.readouterr().out
