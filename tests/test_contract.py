"""docs/contract.md: the public names, shapes and CLI exit codes others rely on."""

from __future__ import annotations

import importlib
import json
import re
import subprocess
import sys
import types
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pytest

import sandbox
from sandbox.cli import main

ROOT = Path(__file__).resolve().parents[1]


#: Every public name the README and docs/contract.md document, by module.
#: A name the README starts to document must be added here (a test checks),
#: with a behaviour check below.
PUBLIC = {
    "sandbox": ["DHLink", "DHRobot", "list_robots", "load_robot", "errors"],
    "sandbox.dh": [
        "DHLink",
        "DHRobot",
        "sdh_transform",
        "mdh_transform",
        "fkine",
        "fkine_all",
        "jacobian",
        "convert",
        "random_q",
    ],
    "sandbox.ik": [
        "IKResult",
        "analytic",
        "analytic_batch",
        "analytic_info",
        "classify_singularity",
        "numeric",
        "numeric_batch",
        "judge",
    ],
    "sandbox.limits": [
        "LIMIT_ATOL",
        "within_limits",
        "wrap_to_pi",
        "shift_into_limits",
        "nearest_equivalent",
        "reach_bound",
        "beyond_reach_reason",
    ],
    "sandbox.ik.numerical": ["numeric", "position_only_slsqp", "pinv_newton_steps"],
    "sandbox.ik.closed_form": ["analytic"],
    "sandbox.ik.select": ["within_limits", "wrap_into_limits", "nearest"],
    "sandbox.ik.pybullet_ik": ["bullet_ik", "SETTINGS"],
    "sandbox.urdf": ["to_urdf", "from_urdf"],
    "sandbox.matlab": ["load"],
    "sandbox.bullet": ["BulletArm"],
    "sandbox.trajectory": [
        "plan",
        "quintic",
        "trapezoid",
        "cartesian_line",
        "replay",
        "sampled_jerk",
    ],
    "sandbox.plot": [
        "DPI",
        "along_path",
        "animation",
        "branch_labels",
        "configurations",
        "conventions",
        "error_histograms",
        "ik_solutions",
        "path_metrics",
        "png_bytes",
        "robot",
        "save",
        "simulator_view",
        "tool_path",
        "trajectory",
    ],
    "sandbox.compare": ["ik_methods"],
    "sandbox.lesson": ["Narrator", "NotebookNarrator"],
    "sandbox.interactive": [
        "TeachSession",
        "GuiArm",
        "play",
        "video",
        "arm_page",
        "trajectory_page",
        "figure_page",
    ],
    "sandbox.errors": [
        "SandboxError",
        "NoClosedForm",
        "TableError",
        "ShapeError",
        "UnitWarning",
    ],
    "sandbox.units": [
        "ANGLE_PLAUSIBLE_RAD",
        "QLIM_PLAUSIBLE_RAD",
        "LENGTH_PLAUSIBLE_M",
        "REACH_MM_FACTOR",
        "strict_units",
    ],
    "sandbox.accel": ["ENV_VAR", "MIN_BATCH", "enabled", "kernels", "report"],
}

#: Documented names that are not there yet, with the reason (the lead
#: removes an entry when its branch is merged).
NOT_YET: dict[str, str] = {}

#: The lazy submodules ``import sandbox`` offers as attributes.
LAZY = (
    "accel",
    "bullet",
    "compare",
    "dh",
    "grading",
    "ik",
    "limits",
    "matlab",
    "notebooks",
    "plot",
    "spatial",
    "tables",
    "trajectory",
    "units",
    "urdf",
    "bench",
    "lesson",
)

DOCUMENTED = re.compile(r"(?<![\w./-])sandbox(?:\.[A-Za-z_]\w*)+")


def test_every_documented_name_is_listed_here():
    """Each dotted sandbox name of the README and docs/contract.md is listed."""
    listed = set(PUBLIC) | {f"{m}.{n}" for m, names in PUBLIC.items() for n in names}
    listed |= {f"sandbox.{m}" for m in LAZY} | set(NOT_YET)
    for doc in ("README.md", "docs/contract.md"):
        text = (ROOT / doc).read_text(encoding="utf-8")
        names = set(DOCUMENTED.findall(text))
        assert len(names) > 10, doc  # the pattern finds the API listing
        assert names <= listed, f"{doc}: {sorted(names - listed)}"


@pytest.mark.parametrize("module", sorted(PUBLIC))
def test_public_names_import_and_are_exported(module):
    mod = importlib.import_module(module)
    exported = getattr(mod, "__all__", None)
    for name in PUBLIC[module]:
        obj = getattr(mod, name)  # AttributeError names the missing one
        assert isinstance(
            obj, (type, types.ModuleType, int, float, str, Mapping)
        ) or callable(obj), name
        if exported is not None and name != "errors":
            assert name in exported, f"{module}.{name} is not in __all__"


@pytest.fixture(scope="module")
def fresh_import() -> list[str]:
    """One fresh interpreter for both import checks (a start costs 1-4 s).

    Prints what ``import sandbox`` and one FK loaded of the heavy packages,
    then touches the lazy submodules and prints whether they are modules.
    """
    code = (
        "import sys, types, sandbox; sandbox.load_robot('ur5').fkine([0.0] * 6); "
        "heavy = [m for m in ('pybullet', 'toppra', 'matplotlib', 'pytransform3d') "
        "if m in sys.modules]; print(heavy); "
        f"mods = [getattr(sandbox, m) for m in {LAZY!r}]; "
        "print(all(isinstance(m, types.ModuleType) for m in mods), "
        "sorted(set(sandbox._LAZY)) == sorted(%r))" % (LAZY,)
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    return out.stdout.strip().splitlines()


def test_lazy_submodules_are_modules(fresh_import):
    assert fresh_import[1].split() == ["True", "True"], fresh_import
    for sub in ("closed_form", "numerical", "select", "pybullet_ik"):
        assert isinstance(getattr(sandbox.ik, sub), types.ModuleType)
    assert sorted(sandbox.plot.__all__) == sorted(PUBLIC["sandbox.plot"])
    assert len(sandbox.plot.__all__) == 15


def test_robot_model_names(tmp_path):
    assert "ur5" in sandbox.list_robots()
    assert all(isinstance(name, str) for name in sandbox.list_robots())
    robot = sandbox.load_robot("ur5")
    assert isinstance(robot, sandbox.DHRobot)
    assert robot.n == 6 and robot.convention == "standard"
    assert isinstance(robot.links, tuple) and isinstance(robot.links[0], sandbox.DHLink)
    assert robot.qlim.shape == (6, 2) and robot.qlim.dtype == np.float64
    link = sandbox.DHLink(
        a=0.0, alpha=0.0, d=0.0, theta=0.0, kind="revolute", qlim=None
    )
    one = sandbox.DHRobot([link], convention="standard", name="", base=None, tool=None)
    np.testing.assert_array_equal(one.fkine([0.0]), np.eye(4))
    table = tmp_path / "arm.toml"
    table.write_text(sandbox.tables.dumps(robot), encoding="utf-8")
    assert sandbox.load_robot(table).links == robot.links  # a path works too
    mdh = sandbox.dh.convert(robot, "modified")
    assert mdh.convention == "modified" and mdh.n == robot.n
    for cls in (sandbox.errors.NoClosedForm, sandbox.errors.TableError):
        assert issubclass(cls, sandbox.errors.SandboxError)
    assert issubclass(sandbox.errors.TableError, ValueError)


def test_ik_names_keep_their_shapes():
    ur5 = sandbox.load_robot("ur5")
    q = np.array([0.3, -1.2, 1.1, -0.4, 0.8, 0.2])
    T = ur5.fkine(q)
    sols = sandbox.ik.analytic(ur5, T)
    assert sols.ndim == 2 and sols.shape[1] == 6 and 1 <= sols.shape[0] <= 8
    far = np.eye(4)
    far[0, 3] = 10.0
    assert sandbox.ik.analytic(ur5, far).shape == (0, 6)
    assert sandbox.ik.analytic_info(ur5, T).dropped >= 0
    with pytest.raises(sandbox.errors.NoClosedForm):
        sandbox.ik.analytic(sandbox.load_robot("panda"), np.eye(4))
    res = sandbox.ik.numeric(ur5, T, rng=0)
    assert isinstance(res, sandbox.ik.IKResult)
    assert res.q.shape == (6,) and res.success and res.pos_err < 1e-9
    assert isinstance(res.iterations, int) and isinstance(res.reason, str)
    miss = sandbox.ik.numeric(ur5, far, rng=0)
    assert not miss.success and "reach" in miss.reason
    assert isinstance(sandbox.ik.classify_singularity(ur5, np.zeros(6)), tuple)


def test_urdf_and_matlab_names():
    text = sandbox.urdf.to_urdf(sandbox.load_robot("ur5"))
    assert text.lstrip().startswith("<?xml") or "<robot" in text
    assert all(f'<joint name="j{i}"' in text for i in range(1, 7))
    assert '<link name="tool0"' in text
    arm = sandbox.matlab.load(
        "L(1) = Link([0 0.1 0.2 pi/2]);\nL(2) = Link([0 0 0.3 0]);\n"
        "r = SerialLink(L, 'name', 'two');\n"
    )
    assert isinstance(arm, sandbox.DHRobot) and arm.n == 2


def test_units_and_accel_values_as_documented():
    """docs/contract.md states these values; a change must change the page."""
    import math

    from sandbox import accel, units

    assert (units.ANGLE_PLAUSIBLE_RAD, units.QLIM_PLAUSIBLE_RAD) == (
        2 * math.pi,
        4 * math.pi,
    )
    assert (units.LENGTH_PLAUSIBLE_M, units.REACH_MM_FACTOR) == (5.0, 20.0)
    assert issubclass(sandbox.errors.UnitWarning, sandbox.errors.SandboxError)
    assert issubclass(sandbox.errors.UnitWarning, UserWarning)
    with units.strict_units(), pytest.raises(sandbox.errors.UnitWarning):
        units.check_plausible_angle(90.0, "alpha", "declare degrees")
    assert (accel.ENV_VAR, accel.MIN_BATCH) == ("SANDBOX_NUMBA", 64)
    assert isinstance(accel.enabled(), bool) and isinstance(accel.kernels(), list)
    assert isinstance(accel.report(), str)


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


def test_import_sandbox_needs_only_numpy_and_scipy(fresh_import):
    assert fresh_import[0] == "[]", fresh_import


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
    assert code == 0 and "looks like degrees" in err


#: One fresh interpreter each (1-3 s): the default run keeps a sandbox error
#: and an argparse error; tests/reliability/test_cli_bad_input.py runs more
#: real processes and the whole bad-input matrix in-process.
_SLOW = pytest.mark.slow


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        pytest.param(
            ["fk", "ur5", "1", "2"], "'UR5' has 6 joints, got 2 values", marks=_SLOW
        ),
        (["fk", "ur9", "1"], "unknown robot 'ur9'"),
        pytest.param(["fk", "ur5", "a", "b"], "invalid float value: 'a'", marks=_SLOW),
        pytest.param(["show", "nosuch.toml"], "nosuch.toml: no such file", marks=_SLOW),
        pytest.param(
            ["fk", "ur5", "nan", "0", "0", "0", "0", "0"],
            "joint values must be finite",
            marks=_SLOW,
        ),
        (["frobnicate"], "invalid choice: 'frobnicate'"),
    ],
)
def test_cli_bad_input_exits_2_with_one_line(argv, match):
    proc = subprocess.run(
        [sys.executable, "-m", "sandbox", *argv],
        capture_output=True,
        text=True,
        timeout=180,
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
        timeout=180,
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
