"""The arm model: link transforms, chain, Jacobian, conversion between conventions.

Oracles here are independent constructions: elementary rotations/translations
from scipy multiplied in the textbook order, central finite differences of FK,
and algebraic invariants of SE(3).  FK against roboticstoolbox-python lives in
tests/oracle/test_fk_rtb.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import sandbox
from sandbox import dh
from sandbox.dh import DHLink, DHRobot
from sandbox.errors import ShapeError, TableError
from tests.strategies import dh_robot
from tests.tolerances import FD_STEP, FK_ATOL_M, JACOBIAN_FD_ATOL, ROT_ATOL_RAD


def rot(axis: str, angle: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler(axis, angle).as_matrix()
    return T


def trans(axis: int, dist: float) -> np.ndarray:
    T = np.eye(4)
    T[axis, 3] = dist
    return T


@given(
    a=st.floats(-2, 2),
    alpha=st.floats(-4, 4),
    d=st.floats(-2, 2),
    theta=st.floats(-4, 4),
)
def test_sdh_is_rz_tz_tx_rx(a, alpha, d, theta):
    want = rot("z", theta) @ trans(2, d) @ trans(0, a) @ rot("x", alpha)
    np.testing.assert_allclose(
        dh.sdh_transform(a, alpha, d, theta), want, rtol=0, atol=1e-15
    )


@given(
    a=st.floats(-2, 2),
    alpha=st.floats(-4, 4),
    d=st.floats(-2, 2),
    theta=st.floats(-4, 4),
)
def test_mdh_is_rx_tx_rz_tz(a, alpha, d, theta):
    want = rot("x", alpha) @ trans(0, a) @ rot("z", theta) @ trans(2, d)
    np.testing.assert_allclose(
        dh.mdh_transform(a, alpha, d, theta), want, rtol=0, atol=1e-15
    )


def test_link_transforms_broadcast_over_leading_axes():
    a = np.linspace(0, 1, 6).reshape(2, 3)
    A = dh.sdh_transform(a, 0.3, 0.2, 0.1)
    assert A.shape == (2, 3, 4, 4)
    np.testing.assert_array_equal(A[1, 2], dh.sdh_transform(a[1, 2], 0.3, 0.2, 0.1))


def assert_se3(T: np.ndarray, what: str) -> None:
    R = T[..., :3, :3]
    np.testing.assert_allclose(
        np.swapaxes(R, -1, -2) @ R,
        np.broadcast_to(np.eye(3), R.shape),
        rtol=0,
        atol=1e-12,
        err_msg=what,
    )
    np.testing.assert_allclose(np.linalg.det(R), 1.0, rtol=0, atol=1e-12, err_msg=what)
    np.testing.assert_array_equal(
        T[..., 3, :], np.broadcast_to([0, 0, 0, 1], T.shape[:-2] + (4,))
    )


def test_fkine_shapes_and_se3(builtin_robot, rng):
    q = dh.random_q(builtin_robot, rng, (3, 4))
    T = builtin_robot.fkine(q)
    assert T.shape == (3, 4, 4, 4)
    assert builtin_robot.fkine(q[0, 0]).shape == (4, 4)
    frames = builtin_robot.fkine_all(q)
    assert frames.shape == (3, 4, builtin_robot.n + 1, 4, 4)
    assert_se3(T, builtin_robot.name)
    assert_se3(frames, builtin_robot.name)


def test_batch_equals_loop_exactly(builtin_robot, rng):
    q = dh.random_q(builtin_robot, rng, 50)
    batch_T, batch_J = builtin_robot.fkine(q), builtin_robot.jacobian(q)
    for i in range(len(q)):
        np.testing.assert_array_equal(batch_T[i], builtin_robot.fkine(q[i]))
        np.testing.assert_array_equal(batch_J[i], builtin_robot.jacobian(q[i]))


def test_fkine_all_starts_at_base_and_ends_before_tool(builtin_robot, rng):
    q = dh.random_q(builtin_robot, rng, 10)
    frames = builtin_robot.fkine_all(q)
    np.testing.assert_array_equal(
        frames[:, 0], np.broadcast_to(builtin_robot.base, (10, 4, 4))
    )
    np.testing.assert_allclose(
        frames[:, -1] @ builtin_robot.tool,
        builtin_robot.fkine(q),
        rtol=0,
        atol=FK_ATOL_M,
    )


def test_fkine_all_frame_i_is_product_of_first_i_links(builtin_robot, rng):
    q = dh.random_q(builtin_robot, rng)
    A = dh.link_transforms(builtin_robot, q)
    T = builtin_robot.base.copy()
    frames = builtin_robot.fkine_all(q)
    for i in range(builtin_robot.n):
        T = T @ A[i]
        np.testing.assert_allclose(frames[i + 1], T, rtol=0, atol=FK_ATOL_M)


def numeric_jacobian(robot: DHRobot, q: np.ndarray, h: float = FD_STEP) -> np.ndarray:
    """Central differences: v from the tool position, w from R(q+h) R(q-h)^T."""
    J = np.zeros((6, robot.n))
    for i in range(robot.n):
        dq = np.zeros(robot.n)
        dq[i] = h
        Tp, Tm = robot.fkine(q + dq), robot.fkine(q - dq)
        J[:3, i] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        J[3:, i] = Rotation.from_matrix(Tp[:3, :3] @ Tm[:3, :3].T).as_rotvec() / (2 * h)
    return J


def test_jacobian_matches_finite_differences_builtin(builtin_robot, rng):
    for q in dh.random_q(builtin_robot, rng, 20):
        np.testing.assert_allclose(
            builtin_robot.jacobian(q),
            numeric_jacobian(builtin_robot, q),
            rtol=0,
            atol=JACOBIAN_FD_ATOL,
            err_msg=f"robot={builtin_robot.name} q={q!r}",
        )


@given(robot=dh_robot(), seed=st.integers(0, 2**32 - 1))
def test_jacobian_matches_finite_differences_random(robot, seed):
    q = dh.random_q(robot, seed)
    np.testing.assert_allclose(
        robot.jacobian(q),
        numeric_jacobian(robot, q),
        rtol=0,
        atol=JACOBIAN_FD_ATOL,
        err_msg=f"{robot} q={q!r}",
    )


def test_puma560_and_its_mdh_table_are_the_same_arm(rng):
    sdh, mdh = sandbox.load_robot("puma560"), sandbox.load_robot("puma560_mdh")
    q = dh.random_q(sdh, rng, 1000)
    np.testing.assert_allclose(sdh.fkine(q), mdh.fkine(q), rtol=0, atol=FK_ATOL_M)
    # ... but their intermediate frames differ: the point of the two conventions.
    assert np.abs(sdh.fkine_all(q)[:, 1:-1] - mdh.fkine_all(q)[:, 1:-1]).max() > 0.1


def test_puma560_mdh_file_is_the_conversion_of_puma560():
    converted = dh.convert(sandbox.load_robot("puma560"), "modified")
    stored = sandbox.load_robot("puma560_mdh")
    assert stored.links == converted.links
    np.testing.assert_array_equal(stored.base, converted.base)
    np.testing.assert_array_equal(stored.tool, converted.tool)


@given(robot=dh_robot(), seed=st.integers(0, 2**32 - 1))
def test_convert_keeps_the_tool_pose_both_ways(robot, seed):
    q = dh.random_q(robot, seed, 10)
    other = "modified" if robot.convention == "standard" else "standard"
    there = dh.convert(robot, other)
    back = dh.convert(there, robot.convention)
    assert there.convention == other and back.convention == robot.convention
    np.testing.assert_allclose(there.fkine(q), robot.fkine(q), rtol=0, atol=FK_ATOL_M)
    np.testing.assert_allclose(back.fkine(q), robot.fkine(q), rtol=0, atol=FK_ATOL_M)
    np.testing.assert_allclose(
        there.jacobian(q), robot.jacobian(q), rtol=0, atol=FK_ATOL_M
    )


def test_convert_rejects_unknown_convention():
    with pytest.raises(
        TableError, match="expected 'standard' or 'modified', got 'craig'"
    ):
        dh.convert(sandbox.load_robot("ur5"), "craig")


def test_prismatic_joint_moves_along_its_axis():
    robot = sandbox.load_robot("stanford")
    q = np.array([0.3, -0.4, 0.5, 0.1, 0.2, 0.3])
    dq = np.array([0, 0, 0.1, 0, 0, 0])
    # joint 3 slides along z of frame 2 (SDH): the tool moves 0.1 m along it.
    z2 = robot.fkine_all(q)[2][:3, 2]
    moved = robot.fkine(q + dq)[:3, 3] - robot.fkine(q)[:3, 3]
    np.testing.assert_allclose(moved, 0.1 * z2, rtol=0, atol=FK_ATOL_M)
    np.testing.assert_allclose(
        robot.fkine(q + dq)[:3, :3], robot.fkine(q)[:3, :3], rtol=0, atol=ROT_ATOL_RAD
    )


def test_theta_offset_adds_to_the_joint_value():
    plain = DHRobot([DHLink(a=1.0)])
    offset = DHRobot([DHLink(a=1.0, theta=math.pi / 2)])
    np.testing.assert_allclose(
        offset.fkine([0.0]), plain.fkine([math.pi / 2]), atol=1e-15
    )


def test_manipulability_vanishes_at_the_ur5_wrist_singularity():
    ur5 = sandbox.load_robot("ur5")
    q = np.array([0.3, -1.0, 1.2, -0.5, 0.0, 0.7])  # q5 = 0: axes 4 and 6 align
    assert dh.manipulability(ur5, q) < 1e-12
    assert dh.condition_number(ur5, q) > 1e12
    q[4] = 0.8
    assert dh.manipulability(ur5, q) > 1e-3
    assert dh.condition_number(ur5, q) < 1e3


def test_random_q_is_within_limits_and_seeded(builtin_robot):
    q = dh.random_q(builtin_robot, 7, 500)
    assert q.shape == (500, builtin_robot.n)
    assert np.all(q >= builtin_robot.qlim[:, 0]) and np.all(
        q <= builtin_robot.qlim[:, 1]
    )
    np.testing.assert_array_equal(q, dh.random_q(builtin_robot, 7, 500))


def test_dhlink_doc_uses_the_textbook_terms():
    doc = DHLink.__doc__
    for term in (
        "a : float\n        Link length",
        "alpha : float\n        Link twist",
        "d : float\n        Link offset",
        "theta : float\n        Joint angle",
    ):
        assert term in doc


def test_robot_is_immutable():
    ur5 = sandbox.load_robot("ur5")
    with pytest.raises(AttributeError):
        ur5.name = "x"
    with pytest.raises(ValueError, match="read-only"):
        ur5.base[0, 0] = 2.0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"a": "0.1"}, r"DHLink.a: expected a number, got '0.1'"),
        ({"d": math.nan}, r"DHLink.d: expected a finite number, got nan"),
        (
            {"kind": "linear"},
            r"DHLink.kind: expected 'revolute' or 'prismatic', got 'linear'",
        ),
        (
            {"qlim": (1.0, -1.0)},
            r"low must not exceed high, got \(1.0, -1.0\). Are the limits reversed\?",
        ),
        ({"vmax": -1.0}, r"DHLink.vmax: expected a positive finite number, got -1.0"),
    ],
)
def test_dhlink_errors(kwargs, match):
    with pytest.raises(TableError, match=match):
        DHLink(**kwargs)


def test_robot_errors():
    with pytest.raises(TableError, match="needs at least one link"):
        DHRobot([])
    with pytest.raises(
        TableError, match=r"convention: expected 'standard' or 'modified', got 'sdh'"
    ):
        DHRobot([DHLink()], convention="sdh")
    with pytest.raises(
        ShapeError, match=r"tool needs shape \(\.\.\., 4, 4\), got \(3, 3\)"
    ):
        DHRobot([DHLink()], tool=np.eye(3))
    with pytest.raises(ShapeError, match="tool is not a rigid transform"):
        DHRobot([DHLink()], tool=np.diag([1.0, 1.0, 2.0, 1.0]))


def test_q_errors_name_the_robot_and_the_shape():
    ur5 = sandbox.load_robot("ur5")
    with pytest.raises(
        ShapeError,
        match=(
            r"q for 'UR5' needs shape \(\.\.\., 6\), got \(5,\)\. "
            r"Did you drop a joint\?"
        ),
    ):
        ur5.fkine(np.zeros(5))
    with pytest.raises(
        ShapeError, match=r"q for 'UR5' must be finite, got nan at index \(2,\)"
    ):
        ur5.fkine([0, 0, math.nan, 0, 0, 0])
    with pytest.raises(ShapeError, match="q for 'UR5' must be numbers"):
        ur5.jacobian(["a"] * 6)


@given(robot=dh_robot(), seed=st.integers(0, 2**32 - 1))
def test_fast_chain_equals_the_product_of_link_matrices(robot, seed):
    """sandbox.dh._chain reorganises the product; it must not change it."""
    q = dh.random_q(robot, seed, 7)
    want = dh.chain_by_matrices(robot, q)
    np.testing.assert_allclose(robot.fkine_all(q), want, rtol=0, atol=1e-14)
    np.testing.assert_allclose(
        robot.fkine(q), want[:, -1] @ robot.tool, rtol=0, atol=1e-14
    )
    for i in range(len(q)):
        np.testing.assert_array_equal(robot.fkine(q[i]), robot.fkine(q)[i])
        np.testing.assert_array_equal(robot.fkine_all(q[i]), robot.fkine_all(q)[i])


@pytest.mark.parametrize("numba", ["0", "1"])
def test_large_batches_are_chunked_consistently(monkeypatch, numba):
    """Chunks agree with the loop to the last bit, on either path."""
    monkeypatch.setenv("SANDBOX_NUMBA", numba)
    robot = sandbox.load_robot("ur5")
    q = dh.random_q(robot, 3, sandbox.dh._chain.CHUNK + 5)
    T = robot.fkine(q)
    np.testing.assert_array_equal(T[-5:], robot.fkine(q[-5:]))
    np.testing.assert_array_equal(T[:3], robot.fkine(q[:3]))


def test_the_link_table_holds_the_columns_once_read_only():
    """robot.table: what the fast paths read, computed once from the links."""
    robot = sandbox.load_robot("stanford")
    table = robot.table
    assert isinstance(table, dh.LinkTable) and robot.table is table
    for name in ("a", "alpha", "d", "theta"):
        np.testing.assert_array_equal(
            getattr(table, name), [getattr(lk, name) for lk in robot.links]
        )
        assert not getattr(table, name).flags.writeable
    np.testing.assert_array_equal(table.prismatic, robot.is_prismatic)
    np.testing.assert_array_equal(table.cos_alpha, np.cos(table.alpha))
    assert table.n == robot.n and table.standard and table.any_prismatic
    assert not table.any_flip and table.sign_list == (1.0,) * robot.n
    np.testing.assert_array_equal(table.base, robot.base)
    assert table.tool_is_identity == bool(np.array_equal(robot.tool, np.eye(4)))
    with pytest.raises(AttributeError):
        table.n = 3  # type: ignore[misc]
