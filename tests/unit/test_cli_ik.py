"""``sandbox ik``: exit codes, JSON contract, methods, degrees.

Oracle: FK of every printed solution reproduces the requested pose.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import sandbox
from sandbox.cli import main
from sandbox.spatial import pose_error
from sandbox.tables import pose_from_xyz_rpy
from tests.tolerances import IK_ATOL_M, IK_ATOL_RAD

XYZ = ["0.4", "0.2", "0.3"]
RPY_DEG = ["180", "0", "0"]


def _json(capsys, argv):
    code = main(argv + ["--json"])
    return code, json.loads(capsys.readouterr().out)


def _check(robot_name, out, xyz, rpy, tol=(IK_ATOL_M, IK_ATOL_RAD)):
    robot = sandbox.load_robot(robot_name)
    T = pose_from_xyz_rpy([float(v) for v in xyz], rpy)
    Q = np.array(out["solutions"])
    pos, rot = pose_error(robot.fkine(Q), T)
    assert np.all(pos <= tol[0]) and np.all(rot <= tol[1])
    return Q


def test_default_is_analytic_with_every_solution(capsys):
    code, out = _json(capsys, ["ik", "ur5", "--xyz", *XYZ, "--rpy", *RPY_DEG, "--deg"])
    assert code == 0 and out["method"] == "analytic" and out["success"]
    Q = _check("ur5", out, XYZ, [math.pi, 0, 0])
    assert Q.shape == (8, 6)


def test_default_is_numeric_without_closed_form(capsys):
    code, out = _json(
        capsys, ["ik", "panda", "--xyz", *XYZ, "--rpy", str(math.pi), "0", "0"]
    )
    assert code == 0 and out["method"] == "numeric"
    assert _check("panda", out, XYZ, [math.pi, 0, 0]).shape == (1, 7)


def test_unreachable_exits_1_with_empty_solutions(capsys):
    for method in ("analytic", "numeric"):
        argv = ["ik", "ur5", "--xyz", "3", "0", "0", "--rpy", "0", "0", "0"]
        code, out = _json(capsys, argv + ["--method", method])
        assert code == 1 and out["solutions"] == [] and not out["success"]
    code = main(
        [
            "ik",
            "ur5",
            "--xyz",
            "3",
            "0",
            "0",
            "--rpy",
            "0",
            "0",
            "0",
            "--method",
            "numeric",
        ]
    )
    text = capsys.readouterr().out
    assert code == 1 and "unreachable: target" in text and "beyond reach" in text


def test_method_all_prints_a_table(capsys):
    code = main(
        ["ik", "ur5", "--xyz", *XYZ, "--rpy", *RPY_DEG, "--deg", "--method", "all"]
    )
    text = capsys.readouterr().out
    assert code == 0
    lines = text.splitlines()
    assert lines[1].split()[:2] == ["method", "found"]
    assert [ln.split()[0] for ln in lines[2:5]] == ["analytic", "numeric", "pybullet"]
    assert lines[2].split()[1] == "8"


def test_method_all_json_unions_solutions(capsys):
    argv = ["ik", "ur5", "--xyz", *XYZ, "--rpy", *RPY_DEG, "--deg", "--method", "all"]
    code, out = _json(capsys, argv)
    assert code == 0
    assert [m["method"] for m in out["methods"]] == ["analytic", "numeric", "pybullet"]
    assert len(out["solutions"]) >= 8
    _check("ur5", out, XYZ, [math.pi, 0, 0])


def test_method_all_without_closed_form_still_runs(capsys):
    argv = ["ik", "iiwa14", "--xyz", "0.4", "0.1", "0.5", "--rpy", "3.14159", "0", "0"]
    code, out = _json(capsys, argv + ["--method", "all"])
    assert code == 0
    assert "no closed-form IK" in out["methods"][0]["reason"]
    assert out["methods"][1]["solutions"]


def test_pybullet_method_reports_its_error(capsys):
    argv = [
        "ik",
        "ur5",
        "--xyz",
        *XYZ,
        "--rpy",
        *RPY_DEG,
        "--deg",
        "--method",
        "pybullet",
    ]
    code, out = _json(capsys, argv + ["--tol", "1e-6"])
    assert code in (0, 1)  # PyBullet may or may not get there: judged by our FK
    if code == 0:
        _check("ur5", out, XYZ, [math.pi, 0, 0], tol=(1e-6, 1e-6))
    else:
        assert "PyBullet" in out["methods"][0]["reason"]


def test_q0_guides_numeric(capsys):
    robot = sandbox.load_robot("ur5")
    q = np.array([0.1, -1.0, 1.2, -0.5, 1.4, 0.3])
    T = robot.fkine(q)
    from sandbox.tables import xyz_rpy_from_pose

    xyz, rpy = xyz_rpy_from_pose(T)
    argv = [
        "ik",
        "ur5",
        "--xyz",
        *map(repr, xyz.tolist()),
        "--rpy",
        *map(repr, rpy.tolist()),
    ]
    code, out = _json(
        capsys, argv + ["--method", "numeric", "--q0", *map(str, q + 0.02)]
    )
    assert code == 0
    np.testing.assert_allclose(out["solutions"][0], q, atol=1e-8)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            [
                "ik",
                "panda",
                "--xyz",
                *XYZ,
                "--rpy",
                "0",
                "0",
                "0",
                "--method",
                "analytic",
            ],
            "has no closed-form IK",
        ),
        (
            ["ik", "ur5", "--xyz", *XYZ, "--rpy", "0", "0", "0", "--q0", "1", "2"],
            "--q0: 'UR5' has 6 joints, got 2 values",
        ),
        (
            ["ik", "ur5", "--xyz", *XYZ, "--rpy", "0", "0", "0", "--tol", "-1"],
            "--tol: expected a positive number, got -1.0",
        ),
        (
            ["ik", "ur5", "--rpy", "0", "0", "0"],
            "the following arguments are required: --xyz",
        ),
        (["ik", "nosuchbot", "--xyz", *XYZ, "--rpy", "0", "0", "0"], "nosuchbot"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, argv, message):
    with pytest.raises(SystemExit) if "--xyz" not in argv else _noop():
        code = main(argv)
        assert code == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


class _noop:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False
