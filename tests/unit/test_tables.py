"""Table files: units at the boundary, round trips, and every error message."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given

import sandbox
from sandbox import tables
from sandbox.errors import TableError
from tests.strategies import dh_robot
from tests.tolerances import FK_ATOL_M

UR5_SI = """
name = "UR5 SI"
[[links]]
a = 0.0
alpha = "pi/2"
d = 0.089159
[[links]]
a = -0.425
alpha = 0.0
d = 0.0
qlim = ["-pi", "pi"]
"""

UR5_MM_DEG = """
name = "UR5 mm"
[units]
length = "mm"
angle = "deg"
[[links]]
a = 0
alpha = 90
d = 89.159
[[links]]
a = -425
alpha = 0
d = 0
qlim = [-180, 180]
"""


def test_mm_deg_table_equals_si_table():
    si, mm = tables.loads(UR5_SI), tables.loads(UR5_MM_DEG)
    for a, b in zip(si.links, mm.links, strict=True):
        for field in ("a", "alpha", "d", "theta"):
            assert getattr(a, field) == pytest.approx(
                getattr(b, field), rel=0, abs=1e-15
            )
    np.testing.assert_allclose(si.qlim, mm.qlim, rtol=0, atol=1e-15)


def test_puma560_in_mm_deg_matches_corke_si_numbers():
    """Corke's mdl_puma560.m (Robotics Toolbox for MATLAB) in metres/radians."""
    puma = sandbox.load_robot("puma560")
    assert [lk.a for lk in puma.links] == [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.0]
    assert [lk.d for lk in puma.links] == [0.0, 0.0, 0.15005, 0.4318, 0.0, 0.0]
    np.testing.assert_allclose(
        [lk.alpha for lk in puma.links],
        [math.pi / 2, 0, -math.pi / 2, math.pi / 2, -math.pi / 2, 0],
        rtol=0,
        atol=1e-15,
    )


def test_every_builtin_round_trips_exactly(builtin_robot, tmp_path):
    path = tables.save(builtin_robot, tmp_path / "r.toml")
    again = sandbox.load_robot(path)
    assert again.links == builtin_robot.links
    assert (
        again.convention == builtin_robot.convention
        and again.name == builtin_robot.name
    )
    np.testing.assert_allclose(again.tool, builtin_robot.tool, rtol=0, atol=1e-15)


@given(robot=dh_robot())
def test_random_arm_round_trips(robot):
    again = tables.loads(tables.dumps(robot))
    assert again.links == robot.links
    np.testing.assert_allclose(again.base, robot.base, rtol=0, atol=1e-15)
    np.testing.assert_allclose(again.tool, robot.tool, rtol=0, atol=1e-15)
    q = sandbox.dh.random_q(robot, 0, 5)
    np.testing.assert_allclose(again.fkine(q), robot.fkine(q), rtol=0, atol=FK_ATOL_M)


def test_pi_multiples_are_written_as_pi_expressions():
    text = tables.dumps(sandbox.load_robot("ur5"))
    assert 'alpha = "pi/2"' in text and 'alpha = "-pi/2"' in text
    assert 'qlim = ["-2*pi", "2*pi"]' in text


def test_base_and_tool_are_read_in_declared_units():
    robot = tables.loads(
        '[units]\nlength = "mm"\nangle = "deg"\n[[links]]\na = 0\nalpha = 0\nd = 0\n'
        "[tool]\nxyz = [0, 0, 100]\nrpy = [0, 0, 90]\n"
    )
    want = tables.pose_from_xyz_rpy([0, 0, 0.1], [0, 0, math.pi / 2])
    np.testing.assert_allclose(robot.tool, want, rtol=0, atol=1e-15)


def bad(text: str) -> str:
    return "[[links]]\na = 0.0\nalpha = 0.0\nd = 0.0\n" + text


@pytest.mark.parametrize(
    ("text", "match"),
    [
        (
            "[[links]]\na = 0\nalfa = 0\nd = 0\n",
            r"t.toml, links\[0\] \(joint 1\).alfa: unknown key; expected one of .* "
            r"Did you mean 'alpha'\?",
        ),
        (
            "[[links]]\na = 0\nd = 0\n",
            r"links\[0\] \(joint 1\).alpha: missing; every link needs a, alpha and d",
        ),
        (
            '[[links]]\na = 0\nalpha = "90deg"\nd = 0\n',
            r"links\[0\] \(joint 1\).alpha: expected a number or a pi expression "
            r"such as 'pi/2', got '90deg'",
        ),
        (
            '[[links]]\na = "0.1"\nalpha = 0\nd = 0\n',
            r"links\[0\] \(joint 1\).a: expected a number in the length unit, "
            r"got '0.1'",
        ),
        (
            "[[links]]\na = nan\nalpha = 0\nd = 0\n",
            r"links\[0\] \(joint 1\).a: expected a finite number, got nan",
        ),
        (
            "[[links]]\na = 0\nalpha = inf\nd = 0\n",
            r"links\[0\] \(joint 1\).alpha: expected a finite number, got inf",
        ),
        (
            '[units]\nlength = "cm"\n' + bad(""),
            r"t.toml, units.length: expected 'm' or 'mm', got 'cm'",
        ),
        (
            '[units]\nangle = "grad"\n' + bad(""),
            r"units.angle: expected 'rad' or 'deg', got 'grad'",
        ),
        (
            'convention = "craig"\n' + bad(""),
            r"t.toml, convention: expected 'standard' or 'modified', got 'craig'",
        ),
        (
            bad('type = "rotary"\n'),
            r"links\[0\] \(joint 1\).type: expected 'revolute' or 'prismatic', "
            r"got 'rotary'",
        ),
        (
            bad("qlim = [1.0, -1.0]\n"),
            r"links\[0\] \(joint 1\).qlim: low must not exceed high, "
            r"got \[1.0, -1.0\]. Are the limits reversed\?",
        ),
        (
            bad("qlim = [1.0]\n"),
            r"links\[0\] \(joint 1\).qlim: expected \[low, high\], got \[1.0\]",
        ),
        (
            bad("vmax = 0.0\n"),
            r"links\[0\] \(joint 1\).vmax: expected a positive number, got 0.0",
        ),
        (
            'name = "x"\n',
            r"t.toml, links: missing; add one \[\[links\]\] table per joint",
        ),
        (
            "links = []\n",
            r"t.toml, links: expected at least one \[\[links\]\] table, got \[\]",
        ),
        ("[[links]\na = 0\n", r"t.toml: TOML syntax error: .*line 1"),
        (
            'nmae = "x"\n' + bad(""),
            r"t.toml, nmae: unknown key; .* Did you mean 'name'\?",
        ),
        (
            bad("") + "[tool]\nxyz = [0, 0]\n",
            r"t.toml, tool.xyz: expected a list of 3 numbers, got \[0, 0\]",
        ),
        (
            bad("") + '[tool]\nrpy = [0, 0, "pi/0"]\n',
            r"t.toml, tool.rpy\[2\]: division by zero in 'pi/0'",
        ),
        (
            bad("") + "[tool]\nxyz = [0, 0, 0]\nrot = 1\n",
            r"tool.rot: unknown key; expected one of xyz, rpy",
        ),
    ],
)
def test_table_errors_name_file_link_field(text, match):
    with pytest.raises(TableError, match=match):
        tables.loads(text, "t.toml")


def test_error_names_the_right_link():
    text = (
        bad("")
        + "[[links]]\na = 0\nalpha = 0\nd = 0\n[[links]]\na = 0\nalpha = 0\nd = true\n"
    )
    with pytest.raises(
        TableError, match=r"links\[2\] \(joint 3\).d: expected a number, got True"
    ):
        tables.loads(text, "t.toml")


def test_load_robot_errors(tmp_path):
    with pytest.raises(
        TableError, match=r"unknown robot 'ur6': .* Did you mean 'ur5'\?"
    ):
        sandbox.load_robot("ur6")
    with pytest.raises(TableError, match=r"missing.toml: no such file"):
        sandbox.load_robot(str(tmp_path / "missing.toml"))
    with pytest.raises(TableError, match="is a folder"):
        sandbox.load_robot(tmp_path)
    binary = tmp_path / "b.toml"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(TableError, match="not a text file"):
        sandbox.load_robot(binary)


def test_builtins_have_sources():
    for name in sandbox.list_robots():
        assert len(sandbox.load_robot(name).source) > 20, name


def test_ur5_d1_is_the_published_value():
    """Universal Robots' CB3 manual, Table C.3: d1 = 0.089159 m (not 0.089459)."""
    assert sandbox.load_robot("ur5").links[0].d == 0.089159


def test_stanford_is_corkes_mdl_stanford_table():
    """Corke's MATLAB toolbox ``models/mdl_stanford.m`` (the cited source), row by row:
    theta, d, a, alpha of ``Link([th d a alpha sigma])``; joint 3 prismatic with theta
    -pi/2, and the tool flange d6 = 0.263 m (roboticstoolbox-python's port has 0)."""
    published = [
        (0.0, 0.412, 0.0, -math.pi / 2),
        (0.0, 0.154, 0.0, math.pi / 2),
        (-math.pi / 2, 0.0, 0.0, 0.0),
        (0.0, 0.0, 0.0, -math.pi / 2),
        (0.0, 0.0, 0.0, math.pi / 2),
        (0.0, 0.263, 0.0, 0.0),
    ]
    robot = sandbox.load_robot("stanford")
    got = [(lk.theta, lk.d, lk.a, lk.alpha) for lk in robot.links]
    assert got == published
    assert [lk.is_prismatic for lk in robot.links] == [
        False,
        False,
        True,
        False,
        False,
        False,
    ]


@pytest.mark.parametrize("pitch", [math.pi / 2, -math.pi / 2])
def test_xyz_rpy_from_pose_at_gimbal_lock_is_exact_and_quiet(pitch: float) -> None:
    # scipy's as_euler warns here (an error under -W error) and drops accuracy;
    # `sandbox fk --deg` printed that warning for q2 = 90 deg on the UR5.
    T = sandbox.tables.pose_from_xyz_rpy([0.1, 0.2, 0.3], [0.3, pitch, 0.7])
    xyz, rpy = sandbox.tables.xyz_rpy_from_pose(T)
    back = sandbox.tables.pose_from_xyz_rpy(xyz, rpy)
    np.testing.assert_allclose(back, T, rtol=0, atol=1e-15)
