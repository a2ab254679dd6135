"""Choosing among IK solutions (sandbox.ik.select).

Oracle: FK of every returned configuration equals FK of the candidate it came
from (2*pi shifts must not move the arm), and brute force over all
combinations for the path choice.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

import sandbox
from sandbox.dh import random_q
from sandbox.errors import SandboxError, ShapeError
from sandbox.ik import select
from tests.tolerances import FK_ATOL_M

TWO_PI = 2 * math.pi


def test_wrap_into_limits_keeps_pose_and_enters_limits(builtin_robot):
    robot = builtin_robot
    q = random_q(robot, rng=1, size=50)
    revolute = ~robot.is_prismatic
    turns = np.random.default_rng(2).integers(-2, 3, size=q.shape)
    Q = q + TWO_PI * turns * revolute
    W = select.wrap_into_limits(robot, Q)
    assert np.all(select.within_limits(robot, W))
    np.testing.assert_allclose(robot.fkine(W), robot.fkine(q), rtol=0, atol=FK_ATOL_M)
    # values already inside are untouched
    np.testing.assert_array_equal(select.wrap_into_limits(robot, q), q)


def test_wrap_leaves_values_without_equivalent():
    robot = sandbox.load_robot("puma560")  # joint 5 within +-100 deg
    q = np.zeros(6)
    q[4] = 3.0  # 172 deg: no 2*pi equivalent inside
    W = select.wrap_into_limits(robot, q)
    assert W[4] == 3.0 and not select.within_limits(robot, W)


def test_keep_within_limits_counts_dropped():
    robot = sandbox.load_robot("puma560")
    Q = np.zeros((3, 6))
    Q[1, 4] = 3.0  # unusable
    Q[2, 5] = 6.0  # wraps to 6 - 2 pi
    kept, dropped = select.keep_within_limits(robot, Q)
    assert dropped == 1 and kept.shape == (2, 6)
    assert math.isclose(kept[1, 5], 6.0 - TWO_PI, abs_tol=1e-15)


def test_align_to_picks_nearest_equivalent():
    robot = sandbox.load_robot("ur5")
    ref = np.array([-3.0, 5.0, 0, 0, 0, 0])
    Q = np.array([3.0, -1.0, 0.1, 0, 0, 0])
    A = select.align_to(robot, Q, ref)
    np.testing.assert_allclose(A[:2], [3.0 - TWO_PI, -1.0 + TWO_PI], atol=1e-15)
    np.testing.assert_allclose(robot.fkine(A), robot.fkine(Q), rtol=0, atol=FK_ATOL_M)


def test_nearest_uses_weights_and_equivalents():
    robot = sandbox.load_robot("ur5")
    ref = np.zeros(6)
    Q = np.array(
        [[0.5, 0, 0, 0, 0, 0], [0, 0.4, 0, 0, 0, 0], [TWO_PI - 0.1, 0, 0, 0, 0, 0]]
    )
    np.testing.assert_allclose(
        select.nearest(robot, Q, ref), [-0.1, 0, 0, 0, 0, 0], atol=1e-15
    )
    w = [100, 1, 1, 1, 1, 1]  # moving the base is expensive
    np.testing.assert_array_equal(select.nearest(robot, Q, ref, w), Q[1])


def test_joint_distance_weighted():
    robot = sandbox.load_robot("ur5")
    d = select.joint_distance(
        robot, np.ones(6), np.zeros(6), weights=[4, 0.25, 1, 1, 1, 1]
    )
    assert math.isclose(float(d), math.sqrt(4 + 0.25 + 4), rel_tol=1e-15)


def test_nearest_raises_when_none_usable():
    robot = sandbox.load_robot("puma560")
    Q = np.zeros((1, 6))
    Q[0, 4] = 3.0
    with pytest.raises(
        SandboxError,
        match=r"nearest: no candidate within the joint limits of 'Puma 560' "
        r"\(1 dropped\)",
    ):
        select.nearest(robot, Q, np.zeros(6))


def test_bad_weights_raise():
    robot = sandbox.load_robot("ur5")
    with pytest.raises(
        SandboxError,
        match=r"weights for 'UR5': expected 6 positive finite numbers, "
        r"got \[1.0, -1.0\]",
    ):
        select.joint_distance(robot, np.zeros(6), np.zeros(6), weights=[1.0, -1.0])


def _brute_force(robot, sets, q_start):
    best, best_path = math.inf, None
    for combo in itertools.product(*[range(len(s)) for s in sets]):
        path = [q_start]
        for s, k in zip(sets, combo, strict=True):
            path.append(select.align_to(robot, s[k], path[-1]))
        cost = sum(np.linalg.norm(b - a) for a, b in itertools.pairwise(path))
        if cost < best:
            best, best_path = cost, np.array(path[1:])
    return best, best_path


def test_choose_path_matches_brute_force():
    robot = sandbox.load_robot("puma560")
    rng = np.random.default_rng(3)
    q_start = random_q(robot, rng)
    sets = [random_q(robot, rng, size=int(rng.integers(1, 4))) for _ in range(5)]
    path = select.choose_path(robot, sets, q_start)
    best, want = _brute_force(robot, sets, q_start)
    full = np.vstack([q_start, path])
    got = sum(np.linalg.norm(b - a) for a, b in itertools.pairwise(full))
    assert math.isclose(got, best, rel_tol=1e-12)
    np.testing.assert_allclose(path, want, atol=1e-12)


def test_choose_path_stays_on_branch_where_greedy_switches():
    robot = sandbox.DHRobot(
        [sandbox.DHLink(a=1.0), sandbox.DHLink(a=1.0)], name="planar2"
    )
    start = np.array([0.0, 0.5])
    A, B = np.array([0.3, 0.5]), np.array([0.0, 0.3])  # B is nearer the start
    A2, B2 = np.array([0.6, 0.5]), np.array([3.0, 0.3])
    sets = [np.array([A, B]), np.array([A2, B2])]
    # greedy: nearest to the previous configuration at each waypoint
    greedy = [select.nearest(robot, sets[0], start)]
    greedy.append(select.nearest(robot, sets[1], greedy[0]))
    np.testing.assert_array_equal(greedy, [B, A2])  # switches between branches
    path = select.choose_path(robot, sets, start)
    np.testing.assert_array_equal(path, [A, A2])  # stays on one branch, shorter


def test_choose_path_errors():
    robot = sandbox.load_robot("puma560")
    bad = np.zeros((1, 6))
    bad[0, 4] = 3.0
    with pytest.raises(
        SandboxError,
        match=r"choose_path: waypoint 1 has no IK solution within the joint "
        r"limits \(1 outside\)",
    ):
        select.choose_path(robot, [np.zeros((1, 6)), bad])
    with pytest.raises(
        ShapeError, match=r"choose_path: expected at least one waypoint, got none"
    ):
        select.choose_path(robot, [])
