"""Flipped joints (``DHLink(flip=True)``: the joint value is ``-q + offset``).

FK itself is checked against roboticstoolbox-python's ``flip=True`` in
tests/oracle/test_fk_rtb.py and against PyBullet (our URDF, axis ``0 0 -1``)
in tests/oracle/test_bullet_fk.py.  Here, with those FK as the reference:
the Jacobian against central differences (numpy and compiled paths), the
SDH <-> MDH conversion, table files, ``sandbox show``, the URDF axis, and
closed-form and numeric IK of flipped arms.
"""

from __future__ import annotations

import dataclasses
import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import sandbox
from sandbox import accel, dh, ik
from sandbox.cli import main
from sandbox.dh import DHLink, DHRobot
from sandbox.errors import TableError
from sandbox.ik import closed_form as cf
from sandbox.tables import dumps, loads
from sandbox.urdf import to_urdf
from tests.strategies import dh_robot
from tests.tolerances import (
    FK_ATOL_M,
    IK_ATOL_M,
    IK_ATOL_RAD,
    IK_MATCH_ATOL_RAD,
    JACOBIAN_FD_ATOL,
)
from tests.unit.test_dh import numeric_jacobian


def flipped(name: str, joints: set[int]) -> DHRobot:
    """Built-in ``name`` with the given joints (0-based) flipped."""
    robot = sandbox.load_robot(name)
    links = [
        dataclasses.replace(lk, flip=i in joints) for i, lk in enumerate(robot.links)
    ]
    return DHRobot(
        links,
        convention=robot.convention,
        name=f"{robot.name}_flipped",
        base=robot.base,
        tool=robot.tool,
    )


def test_flip_negates_the_joint_value_before_the_offset():
    """One revolute and one prismatic joint, by hand: -q + theta, -q + d."""
    plain = DHRobot([DHLink(a=1.0, theta=0.3), DHLink(d=0.2, kind="prismatic")])
    flip = DHRobot(
        [
            DHLink(a=1.0, theta=0.3, flip=True),
            DHLink(d=0.2, kind="prismatic", flip=True),
        ]
    )
    q = np.array([0.5, 0.1])
    np.testing.assert_array_equal(flip.fkine(q), plain.fkine(-q))
    theta, d = dh._chain.joint_values(flip.table, q)
    assert theta[0] == -0.5 + 0.3 and d[1] == -0.1 + 0.2


def test_flip_must_be_a_bool():
    with pytest.raises(TableError, match=r"DHLink.flip: expected True or False"):
        DHLink(flip="yes")  # type: ignore[arg-type]


@settings(max_examples=40)
@given(robot=dh_robot(flip=None), seed=st.integers(0, 2**32 - 1))
def test_jacobian_of_flipped_arms_matches_central_differences(robot, seed):
    q = dh.random_q(robot, seed, accel.MIN_BATCH)  # compiled when installed
    J = robot.jacobian(q)
    for k in (0, 1):
        np.testing.assert_allclose(
            J[k], numeric_jacobian(robot, q[k]), rtol=0, atol=JACOBIAN_FD_ATOL
        )
    np.testing.assert_array_equal(robot.jacobian(q[0]), robot.jacobian(q[:1])[0])
    np.testing.assert_allclose(robot.jacobian(q[:3]), J[:3], rtol=0, atol=1e-15)


@settings(max_examples=40)
@given(robot=dh_robot(flip=None), seed=st.integers(0, 2**32 - 1))
def test_convert_keeps_flip_and_the_tool_pose(robot, seed):
    other = "modified" if robot.convention == "standard" else "standard"
    there = dh.convert(robot, other)
    back = dh.convert(there, robot.convention)
    assert [lk.flip for lk in there.links] == [lk.flip for lk in robot.links]
    q = dh.random_q(robot, seed, 5)
    np.testing.assert_allclose(there.fkine(q), robot.fkine(q), rtol=0, atol=FK_ATOL_M)
    np.testing.assert_allclose(back.fkine(q), robot.fkine(q), rtol=0, atol=FK_ATOL_M)


def test_table_files_read_and_write_flip():
    robot = flipped("stanford", {1, 2})  # a flipped revolute and prismatic joint
    text = dumps(robot)
    assert text.count("flip = true") == 2
    again = loads(text)
    assert again == robot
    assert [lk.flip for lk in again.links] == [False, True, True, False, False, False]
    assert "flip" not in dumps(sandbox.load_robot("stanford"))  # default: not written


def test_table_file_flip_must_be_true_or_false():
    text = dumps(sandbox.load_robot("ur5")).replace(
        "type = ", 'flip = "yes"\ntype = ', 1
    )
    where = r"arm.toml.*links\[0\] \(joint 1\)\.flip.*true or false"
    with pytest.raises(TableError, match=where):
        loads(text, where="arm.toml")


def test_show_lists_the_flipped_joints(tmp_path, capsys):
    path = tmp_path / "arm.toml"
    sandbox.tables.save(flipped("ur5", {0, 3}), path)
    assert main(["show", str(path)]) == 0
    assert "flipped joints (move the other way: -q + theta, -q + d): 1, 4" in (
        capsys.readouterr().out
    )
    assert main(["show", str(path), "--json"]) == 0
    links = json.loads(capsys.readouterr().out)["links"]
    assert [lk["flip"] for lk in links] == [True, False, False, True, False, False]


def test_urdf_axis_of_a_flipped_joint_is_minus_z():
    root = ET.fromstring(to_urdf(flipped("stanford", {0, 2})))
    movable = [j for j in root.iter("joint") if j.get("type") != "fixed"]
    axes = [j.find("axis").get("xyz") for j in movable]
    assert axes == ["0 0 -1", "0 0 1", "0 0 -1", "0 0 1", "0 0 1", "0 0 1"]


@pytest.mark.parametrize(
    ("name", "joints"),
    [("ur5", {0, 1, 3, 4}), ("puma560", {1, 2, 5}), ("puma560_mdh", {0, 4})],
)
def test_closed_form_of_flipped_arms(name, joints):
    """Every solution reproduces the target, lies within the limits, and the
    source configuration is among them; single and batch paths agree."""
    robot = flipped(name, joints)
    q = dh.random_q(robot, 7, accel.MIN_BATCH)  # compiled batch when installed
    T = robot.fkine(q)
    batch = cf.analytic_batch(robot, T)
    qlim = robot.qlim
    for i in range(len(q)):
        sols = batch.q[i][batch.valid[i]] if i else cf.analytic(robot, T[i])
        pos, rot = sandbox.spatial.pose_error(robot.fkine(sols), T[i])
        assert pos.max() <= IK_ATOL_M and rot.max() <= IK_ATOL_RAD
        assert np.all((sols >= qlim[:, 0]) & (sols <= qlim[:, 1]))
        gap = np.abs(np.remainder(sols - q[i] + np.pi, 2 * np.pi) - np.pi)
        assert np.any(np.all(gap <= IK_MATCH_ATOL_RAD, axis=1)), f"target {i}"
    single = cf.analytic(robot, T[1])
    np.testing.assert_allclose(
        np.sort(single, axis=0),
        np.sort(batch.q[1][batch.valid[1]], axis=0),
        rtol=0,
        atol=IK_MATCH_ATOL_RAD,
    )


def test_singularity_distances_of_a_flipped_arm_use_the_joint_value():
    """Flipping joint 5 and negating q5 is the same arm at the same place."""
    plain, flip = sandbox.load_robot("ur5"), flipped("ur5", {4})
    q = np.array([0.1, -1.2, 1.4, -0.3, 0.7, 0.2])
    np.testing.assert_allclose(
        cf.singularity_distances(flip, q * [1, 1, 1, 1, -1, 1]),
        cf.singularity_distances(plain, q),
        rtol=0,
        atol=1e-15,
    )


@pytest.mark.parametrize("m", [1, 5, 100])
def test_numeric_ik_solves_a_flipped_arm(m):
    """One target (Python-float path), a few (numpy rows) and a batch
    (compiled when installed); every answer within the limits."""
    robot = flipped("panda", {0, 2, 5})
    q = dh.random_q(robot, 3, m)
    T = robot.fkine(q)
    results = [ik.numeric(robot, T[0])] if m == 1 else ik.numeric_batch(robot, T)
    for res, target in zip(results, T, strict=False):
        assert res.success
        pos, rot = sandbox.spatial.pose_error(robot.fkine(res.q), target)
        assert pos <= IK_ATOL_M and rot <= IK_ATOL_RAD  # the default tolerances
        assert np.all((res.q >= robot.qlim[:, 0]) & (res.q <= robot.qlim[:, 1]))
