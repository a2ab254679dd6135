"""docs/contract.md: the public names, shapes and CLI exit codes others rely on."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import sandbox
from sandbox.cli import main


def test_public_names_exist():
    assert "ur5" in sandbox.list_robots()
    robot = sandbox.load_robot("ur5")
    assert isinstance(robot, sandbox.DHRobot)
    assert robot.n == 6 and robot.convention == "standard"
    assert isinstance(robot.links, tuple) and isinstance(robot.links[0], sandbox.DHLink)
    assert robot.qlim.shape == (6, 2)
    link = sandbox.DHLink(
        a=0.0, alpha=0.0, d=0.0, theta=0.0, kind="revolute", qlim=None
    )
    sandbox.DHRobot([link], convention="standard", name="", base=None, tool=None)
    for module in ("ik", "urdf", "matlab", "errors"):
        assert getattr(sandbox, module) is not None
    assert issubclass(sandbox.errors.NoClosedForm, sandbox.errors.SandboxError)


def test_shapes(rng):
    robot = sandbox.load_robot("panda")
    q = sandbox.dh.random_q(robot, rng, (2, 3))
    assert robot.fkine(q).shape == (2, 3, 4, 4)
    assert robot.fkine_all(q).shape == (2, 3, robot.n + 1, 4, 4)
    assert robot.jacobian(q).shape == (2, 3, 6, robot.n)
    assert robot.fkine(q[0, 0]).shape == (4, 4)


def test_all_is_unique():
    assert len(sandbox.__all__) == len(set(sandbox.__all__))
    for name in sandbox.__all__:
        assert hasattr(sandbox, name)


def test_import_sandbox_needs_only_numpy_and_scipy():
    code = (
        "import sys, sandbox; sandbox.load_robot('ur5').fkine([0.0] * 6); "
        "heavy = [m for m in ('pybullet', 'toppra', 'matplotlib', 'pytransform3d') "
        "if m in sys.modules]; print(heavy)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "[]"


def run_cli(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cli_robots_and_show(capsys):
    code, out, _ = run_cli(capsys, "robots")
    assert code == 0 and "ur5" in out and "puma560_mdh" in out
    code, out, _ = run_cli(capsys, "show", "puma560")
    assert (
        code == 0
        and "Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)" in out
        and "0.43180" in out
    )
    code, out, _ = run_cli(capsys, "show", "panda", "--json")
    data = json.loads(out)
    assert code == 0 and data["convention"] == "modified" and len(data["links"]) == 7


def test_cli_show_convention_toml_reproduces_puma560_mdh(capsys):
    code, out, _ = run_cli(
        capsys, "show", "puma560", "--convention", "modified", "--toml"
    )
    assert code == 0
    assert sandbox.tables.loads(out).links == sandbox.load_robot("puma560_mdh").links


def test_cli_fk_json(capsys):
    code, out, _ = run_cli(
        capsys, "fk", "ur5", "0", "-90", "0", "-90", "0", "0", "--deg", "--json"
    )
    assert code == 0
    T = np.array(json.loads(out)["T"])
    q = np.deg2rad([0, -90, 0, -90, 0, 0])
    np.testing.assert_allclose(
        T, sandbox.load_robot("ur5").fkine(q), rtol=0, atol=1e-15
    )


def test_cli_fk_warns_about_degrees(capsys):
    code, _, err = run_cli(capsys, "fk", "ur5", "0", "90", "0", "0", "0", "0")
    assert code == 0 and "look like degrees" in err


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["fk", "ur5", "1", "2"], "'UR5' has 6 joints, got 2 values"),
        (["fk", "ur9", "1"], "unknown robot 'ur9'"),
        (["fk", "ur5", "a", "b"], "invalid float value: 'a'"),
        (["show", "nosuch.toml"], "nosuch.toml: no such file"),
        (["fk", "ur5", "nan", "0", "0", "0", "0", "0"], "joint values must be finite"),
        (["frobnicate"], "invalid choice: 'frobnicate'"),
    ],
)
def test_cli_bad_input_exits_2_with_one_line(argv, match):
    proc = subprocess.run(
        [sys.executable, "-m", "sandbox", *argv],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and match in lines[0], proc.stderr
    assert "Traceback" not in proc.stderr


def test_cli_debug_shows_the_traceback():
    proc = subprocess.run(
        [sys.executable, "-m", "sandbox", "--debug", "fk", "ur9", "1"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode != 0 and "Traceback" in proc.stderr


def test_cli_options_may_come_before_the_joint_values(tmp_path, capsys):
    """argparse alone refuses 'plot ur5 --deg 0 -90 ...' (nargs='*')."""
    out = tmp_path / "a.png"
    assert (
        main(["plot", "ur5", "--deg", "0", "-90", "0", "-90", "0", "0", "-o", str(out)])
        == 0
    )
    assert out.is_file()
    out2 = tmp_path / "b.png"
    assert main(["plot", "ur5", "-o", str(out2), "0", "0", "0", "0", "0", "0"]) == 0
    assert out2.is_file()
