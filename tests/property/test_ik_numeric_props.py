"""Properties of numeric IK on built-in and hypothesis-generated arms.

Whenever ``success``: ``fkine(res.q)`` reproduces the target within the
tolerances and ``res.q`` is within ``qlim``.  Always: finite values, a reason
exactly when not successful.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import sandbox
from sandbox.ik.numerical import load_compiled, numeric, numeric_batch
from sandbox.spatial import pose_error
from tests.strategies import dh_robot, q_within
from tests.tolerances import IK_ATOL_M, IK_ATOL_RAD

BUILTINS = {name: sandbox.load_robot(name) for name in sandbox.list_robots()}


def _holds(robot, T, res):
    assert np.all(np.isfinite(res.q)) and res.q.shape == (robot.n,)
    assert np.isfinite(res.pos_err) and np.isfinite(res.rot_err)
    assert (res.reason == "") == res.success
    qlim = robot.qlim
    assert np.all(res.q >= qlim[:, 0]) and np.all(res.q <= qlim[:, 1])
    pos, rot = pose_error(robot.fkine(res.q), T)
    assert float(pos) == res.pos_err and float(rot) == res.rot_err
    if res.success:
        assert res.pos_err <= IK_ATOL_M and res.rot_err <= IK_ATOL_RAD


def _solved(name, q):
    robot = BUILTINS[name]
    T = robot.fkine(q)
    res = numeric(robot, T, rng=0)
    _holds(robot, T, res)
    assert res.success, f"{name} q={q.tolist()}: {res.reason}"


@settings(max_examples=30)
@given(data=st.data(), name=st.sampled_from(sorted(BUILTINS)))
def test_builtin_reachable_targets_are_solved(data, name):
    _solved(name, data.draw(q_within(BUILTINS[name])))


@pytest.mark.parametrize("numba", ["0", "1"])
def test_a_nearly_stretched_elbow_is_solved(numba, monkeypatch):
    """Found by the property above: 2e-3 rad from the stretched iiwa elbow the
    last digits come linearly, and the start that gets close needs about 130
    iterations (it was given up at 120, 2.7e-10 m from the target)."""
    monkeypatch.setenv("SANDBOX_NUMBA", numba)
    if numba == "1":
        assert load_compiled()  # single solves take the compiled kernel from now
    _solved("iiwa14", np.array([0.0, 0.0, 0.0, 2.0**-9, 0.0, 1.0, 0.0]))


@pytest.mark.parametrize("numba", ["0", "1"])
def test_a_singular_target_is_polished_to_the_tolerance(numba, monkeypatch):
    """Found by the property above: a Stanford target with q1 = q2 = q4 = 0
    (shoulder and wrist singular) where LM stops at 1.06e-10 m; the bounded
    least-squares polish of the near miss finishes it."""
    monkeypatch.setenv("SANDBOX_NUMBA", numba)
    q = np.array([0.0, 0.0, 0.3125, 0.0, 0.0625, 0.0])
    _solved("stanford", q)
    from sandbox.ik import numerical

    monkeypatch.setattr(numerical, "POLISH_FROM", 0.0)  # no polish: the old miss
    robot = BUILTINS["stanford"]
    assert not numeric(robot, robot.fkine(q), rng=0).success


@pytest.mark.parametrize("numba", ["0", "1"])
def test_a_nearly_singular_ur_wrist_is_solved(numba, monkeypatch):
    """Found by the property above: UR10 with q5 = 1e-6 (wrist axes 4 and 6
    almost aligned), where LM and a 200-evaluation polish stopped at 1.08e-9 m;
    the solution is approached only linearly, and the polish needs more room."""
    monkeypatch.setenv("SANDBOX_NUMBA", numba)
    q = np.array([0.0, 0.0, 0.0, 4.0, 1e-6, 0.0])
    _solved("ur10", q)
    from sandbox.ik import numerical

    monkeypatch.setattr(numerical, "POLISH_MAX_NFEV", 200)  # the old budget
    robot = BUILTINS["ur10"]
    assert not numeric(robot, robot.fkine(q), rng=0).success


@settings(max_examples=25)
@given(data=st.data(), robot=dh_robot(min_joints=1, max_joints=8))
def test_random_arms_hold_the_contract(data, robot):
    q = data.draw(q_within(robot))
    T = robot.fkine(q)
    res = numeric(robot, T, rng=1, restarts=10)
    _holds(robot, T, res)


@settings(max_examples=15)
@given(data=st.data(), robot=dh_robot(min_joints=6, max_joints=7))
def test_random_arms_batch_equals_contract(data, robot):
    Q = np.array([data.draw(q_within(robot)) for _ in range(4)])
    T = robot.fkine(Q)
    results = numeric_batch(robot, T, rng=2, restarts=10)
    for Ti, res in zip(T, results, strict=True):
        _holds(robot, Ti, res)


@settings(max_examples=20)
@given(
    name=st.sampled_from(sorted(BUILTINS)),
    xyz=st.lists(st.floats(-5.0, 5.0), min_size=3, max_size=3),
)
def test_arbitrary_targets_never_nan(name, xyz):
    robot = BUILTINS[name]
    T = np.eye(4)
    T[:3, 3] = xyz
    res = numeric(robot, T, rng=3, restarts=3)
    _holds(robot, T, res)
