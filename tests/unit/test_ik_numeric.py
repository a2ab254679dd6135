"""Numeric IK (sandbox.ik.numerical): success rates, errors, limits, naive methods.

Oracle: the public FK (``sandbox.dh.fkine``) of every returned solution,
compared with the target through ``sandbox.spatial.pose_error``.  Targets are
reachable by construction: ``fkine`` of joint vectors drawn within the limits.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import sandbox
from sandbox.dh import random_q
from sandbox.errors import SandboxError, ShapeError
from sandbox.ik.numerical import (
    load_compiled,
    numeric,
    numeric_batch,
    pinv_newton_steps,
    position_only_slsqp,
    reach_bound,
)
from sandbox.spatial import pose_error
from tests.tolerances import IK_ATOL_M, IK_ATOL_RAD

#: Required success rate on random reachable targets (issue 4).
SUCCESS_RATE = 0.999


def _check_solutions(robot, T, results):
    """Every success reproduces its target (public FK) within the limits."""
    Q = np.array([r.q for r in results])
    assert np.all(np.isfinite(Q))
    qlim = robot.qlim
    # exactly within: the solver clips every iterate into the limits
    assert np.all(Q >= qlim[:, 0]), robot.name
    assert np.all(Q <= qlim[:, 1]), robot.name
    pos, rot = pose_error(robot.fkine(Q), T)
    ok = np.array([r.success for r in results])
    assert np.all(pos[ok] <= IK_ATOL_M), f"{robot.name}: max pos {pos[ok].max()}"
    assert np.all(rot[ok] <= IK_ATOL_RAD), f"{robot.name}: max rot {rot[ok].max()}"
    for r, p, o in zip(results, pos, rot, strict=True):
        assert math.isclose(r.pos_err, p, rel_tol=0, abs_tol=1e-15)
        assert math.isclose(r.rot_err, o, rel_tol=0, abs_tol=1e-15)
        assert (r.reason == "") == r.success
    return ok


@pytest.fixture(params=["numpy", "compiled"])
def solver_path(request, monkeypatch):
    """Run a test on the numpy path and on the optional compiled kernel."""
    if request.param == "numpy":
        monkeypatch.setenv("SANDBOX_NUMBA", "0")
    else:
        from sandbox import accel

        monkeypatch.delenv("SANDBOX_NUMBA", raising=False)
        if not accel.available():
            pytest.skip("numba not installed")
    return request.param


def test_batch_success_rate_every_builtin(builtin_robot, solver_path):
    robot = builtin_robot
    q = random_q(robot, rng=11, size=300)
    T = robot.fkine(q)
    results = numeric_batch(robot, T, rng=12)
    ok = _check_solutions(robot, T, results)
    failed = [(i, r.reason) for i, r in enumerate(results) if not r.success]
    assert ok.mean() >= SUCCESS_RATE, f"{robot.name}: {failed}"


def test_single_success_every_builtin(builtin_robot, solver_path):
    if solver_path == "compiled":
        assert load_compiled()
    robot = builtin_robot
    q = random_q(robot, rng=21, size=25)
    T = robot.fkine(q)
    results = [numeric(robot, Ti, rng=22) for Ti in T]
    ok = _check_solutions(robot, T, results)
    assert ok.all(), [r.reason for r in results if not r.success]


@pytest.mark.slow
@pytest.mark.parametrize("name", sandbox.list_robots())
def test_batch_success_rate_thousands(name, solver_path):
    robot = sandbox.load_robot(name)
    q = random_q(robot, rng=31, size=5000)
    T = robot.fkine(q)
    results = numeric_batch(robot, T, rng=32)
    ok = _check_solutions(robot, T, results)
    assert ok.mean() >= SUCCESS_RATE, f"{name}: {1 - ok.mean():.4%} failed"


def test_same_seed_same_answer():
    robot = sandbox.load_robot("panda")
    T = robot.fkine(random_q(robot, rng=5))
    a, b = numeric(robot, T, rng=7), numeric(robot, T, rng=7)
    np.testing.assert_array_equal(a.q, b.q)


def test_q0_that_solves_is_returned_as_is():
    robot = sandbox.load_robot("ur5")
    q0 = np.array([0.1, -1.0, 1.2, -0.5, 1.4, 0.3])
    res = numeric(robot, robot.fkine(q0), q0)
    assert res.success and res.iterations == 0
    np.testing.assert_array_equal(res.q, q0)


def test_q0_near_a_solution_gives_that_solution():
    robot = sandbox.load_robot("ur5")
    q_true = np.array([0.1, -1.0, 1.2, -0.5, 1.4, 0.3])
    res = numeric(robot, robot.fkine(q_true), q_true + 0.05, rng=0)
    assert res.success
    np.testing.assert_allclose(res.q, q_true, rtol=0, atol=1e-8)


def test_batch_q0_per_target():
    robot = sandbox.load_robot("iiwa14")
    q = random_q(robot, rng=3, size=4)
    results = numeric_batch(robot, robot.fkine(q), q + 0.01, rng=0)
    assert all(r.success for r in results)
    for r, qi in zip(results, q, strict=True):
        # redundant arm: the solution found from a nearby start stays nearby
        assert np.abs(r.q - qi).max() < 0.1


def test_far_target_fails_at_once_with_distance_reason():
    robot = sandbox.load_robot("ur5")
    T = np.eye(4)
    T[:3, 3] = [1.5, 0.0, 0.0]
    res = numeric(robot, T)
    beyond = 1.5 - reach_bound(robot)
    assert not res.success
    assert res.iterations == 0
    assert res.reason.startswith(f"target {beyond:.3g} m beyond reach")
    assert np.all(np.isfinite(res.q)) and res.pos_err > beyond


def test_target_inside_bound_but_unreachable_fails_with_reason():
    # 1.1 m from the base: inside the triangle-inequality bound (1.19 m) but
    # beyond what UR5's geometry reaches (about 1.0 m)
    robot = sandbox.load_robot("ur5")
    T = np.eye(4)
    T[:3, 3] = [1.1, 0.0, 0.089159]
    res = numeric(robot, T, rng=0, restarts=5)
    assert not res.success
    assert res.reason.startswith(
        "no solution within 1e-10 m / 1e-10 rad after 6 starts"
    )
    assert np.all(np.isfinite(res.q))
    assert np.isfinite(res.pos_err) and res.pos_err > 0.01


def test_batch_mixes_reachable_and_unreachable():
    robot = sandbox.load_robot("stanford")
    T = robot.fkine(random_q(robot, rng=8, size=3))
    far = np.eye(4)
    far[:3, 3] = [0.0, 0.0, 10.0]
    results = numeric_batch(robot, np.concatenate([T, far[None]]), rng=1)
    assert [r.success for r in results] == [True, True, True, False]
    assert "beyond reach" in results[3].reason


def test_tolerance_is_honoured():
    robot = sandbox.load_robot("puma560")
    T = robot.fkine(random_q(robot, rng=4))
    res = numeric(robot, T, rng=0, tol_pos=1e-4, tol_rot=1e-4)
    assert res.success and res.pos_err <= 1e-4 and res.rot_err <= 1e-4


def test_prismatic_solution_within_travel():
    robot = sandbox.load_robot("stanford")
    q = random_q(robot, rng=9)
    res = numeric(robot, robot.fkine(q), rng=0)
    lo, hi = robot.qlim[2]
    assert res.success and lo <= res.q[2] <= hi


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (
            {"tol_pos": -1.0},
            r"numeric IK tol_pos: expected a positive number, got -1.0",
        ),
        ({"tol_rot": 0.0}, r"numeric IK tol_rot: expected a positive number, got 0.0"),
        ({"max_iter": 0}, r"numeric IK max_iter: expected an integer >= 1, got 0"),
        ({"restarts": -1}, r"numeric IK restarts: expected an integer >= 0, got -1"),
        ({"restarts": 2.5}, r"numeric IK restarts: expected an integer >= 0, got 2.5"),
    ],
)
def test_bad_settings_raise(kwargs, match):
    robot = sandbox.load_robot("ur5")
    with pytest.raises(SandboxError, match=match):
        numeric(robot, np.eye(4), **kwargs)


def test_bad_shapes_raise():
    robot = sandbox.load_robot("ur5")
    with pytest.raises(
        SandboxError, match=r"numeric T: expected shape \(4, 4\), got \(2, 4, 4\)"
    ):
        numeric(robot, np.stack([np.eye(4)] * 2))
    with pytest.raises(
        SandboxError, match=r"numeric_batch T: expected shape \(m, 4, 4\), got \(4, 4\)"
    ):
        numeric_batch(robot, np.eye(4))
    with pytest.raises(
        ShapeError, match=r"q0 for 'UR5' needs shape \(..., 6\), got \(5,\)"
    ):
        numeric(robot, np.eye(4), np.zeros(5))
    with pytest.raises(
        SandboxError, match=r"numeric q0: expected shape \(6,\), got \(2, 6\)"
    ):
        numeric(robot, np.eye(4), np.zeros((2, 6)))
    with pytest.raises(ShapeError, match=r"T is not a rigid transform"):
        numeric(robot, np.ones((4, 4)))


def test_contract_export():
    robot = sandbox.load_robot("ur3")
    res = sandbox.ik.numeric(robot, robot.fkine(np.full(6, 0.3)), rng=0)
    assert isinstance(res, sandbox.ik.IKResult) and res.q.shape == (6,)


def test_position_only_slsqp_misses_orientation():
    robot = sandbox.load_robot("ur5")
    q = random_q(robot, rng=14, size=2)
    T = robot.fkine(q[0])
    res = position_only_slsqp(robot, T, q[1])
    assert res.pos_err < 1e-6
    assert res.rot_err > 0.1  # the orientation was never part of the objective
    assert not res.success and "orientation was never asked for" in res.reason


def test_pinv_newton_blows_up_near_a_singularity():
    # UR5 wrist singular at q5 = 0 (axes 4 and 6 aligned)
    robot = sandbox.load_robot("ur5")
    q0 = np.array([0.1, -1.0, 1.2, -0.5, 1e-4, 0.3])
    T = robot.fkine(np.array([0.3, -1.1, 1.0, -0.4, 0.3, 0.5]))
    hist = pinv_newton_steps(robot, T, q0, 3)
    assert hist.q.shape == (4, 6) and hist.pos_err.shape == (4,)
    assert hist.cond[0] > 1e3
    assert hist.step[0] > 10.0  # rad: a "step" of many turns
    assert np.all(np.isfinite(hist.q))
    # the damped solver from the same start is fine
    assert numeric(robot, T, q0, rng=0).success


def test_pinv_newton_converges_when_well_conditioned():
    robot = sandbox.load_robot("ur5")
    q_true = np.array([0.3, -1.1, 1.0, -0.4, 1.3, 0.5])
    hist = pinv_newton_steps(robot, robot.fkine(q_true), q_true + 0.05, 6)
    assert hist.pos_err[-1] < 1e-12 and hist.rot_err[-1] < 1e-12


def test_pinv_newton_bad_steps():
    robot = sandbox.load_robot("ur5")
    with pytest.raises(
        SandboxError, match=r"pinv_newton_steps steps: expected an integer >= 0, got -1"
    ):
        pinv_newton_steps(robot, np.eye(4), np.zeros(6), -1)


def test_compiled_and_numpy_paths_agree_on_success(monkeypatch):
    from sandbox import accel

    if not accel.available():
        pytest.skip("numba not installed")
    robot = sandbox.load_robot("panda")
    T = robot.fkine(random_q(robot, rng=51, size=100))
    compiled = numeric_batch(robot, T, rng=1)
    monkeypatch.setenv("SANDBOX_NUMBA", "0")
    plain = numeric_batch(robot, T, rng=1)
    assert all(r.success for r in compiled) and all(r.success for r in plain)


def test_load_compiled_reports_the_switch(monkeypatch):
    monkeypatch.setenv("SANDBOX_NUMBA", "0")
    assert load_compiled() is False


def test_random_poses_never_nan_on_both_paths(solver_path):
    # random poses within the reach bound: many are unreachable
    robot = sandbox.load_robot("irb140")
    rng = np.random.default_rng(61)
    T = np.tile(np.eye(4), (80, 1, 1))
    T[:, :3, :3] = sandbox.spatial.random_rotation(rng, 80)
    T[:, :3, 3] = rng.uniform(-0.8, 0.8, (80, 3))
    results = numeric_batch(robot, T, rng=2, restarts=5)
    ok = _check_solutions(robot, T, results)
    assert not ok.all()  # some are unreachable, and say so
    assert all(
        r.reason.startswith(("no solution", "target")) for r in results if not r.success
    )
