"""The compiled FK and Jacobian kernels (sandbox.dh._numba) equal the numpy path.

Oracles: the numpy path itself (``SANDBOX_NUMBA=0``: sandbox.dh._chain and the
numpy code of sandbox.dh.jacobian), to the last bit, which is stronger than
the issue's 1e-13 and what lets a batch equal the loop over its elements on
either path; for the Jacobian also central finite differences of the
numpy-path FK, which shares no code with the kernel's cross products.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import sandbox
from sandbox import accel, dh
from sandbox.dh import _chain, _numba
from tests.strategies import dh_robot
from tests.tolerances import FD_STEP, JACOBIAN_FD_ATOL


@pytest.fixture
def compiled_calls(monkeypatch):
    """Counts calls of the compiled entry points (proves the kernels ran)."""
    calls = {"frames_batch": 0, "jacobian_batch": 0}
    for name in calls:
        real = getattr(_numba, name)

        def counted(*args, _real=real, _name=name):
            calls[_name] += 1
            return _real(*args)

        monkeypatch.setattr(_numba, name, counted)
    return calls


def both_paths(robot, q, monkeypatch):
    """(fkine_all, fkine, jacobian) with the numpy path, then compiled."""
    monkeypatch.setenv("SANDBOX_NUMBA", "0")
    reference = robot.fkine_all(q), robot.fkine(q), robot.jacobian(q)
    monkeypatch.setenv("SANDBOX_NUMBA", "1")
    compiled = robot.fkine_all(q), robot.fkine(q), robot.jacobian(q)
    return reference, compiled


def assert_agree(reference, compiled, what=""):
    for name, ref, got in zip(("fkine_all", "fkine", "jacobian"), reference, compiled,
                              strict=True):  # fmt: skip
        assert got.shape == ref.shape
        np.testing.assert_array_equal(got, ref, err_msg=f"{name} {what}")


def test_builtin_arms_agree(builtin_robot, monkeypatch, compiled_calls):
    # more than one chunk, not a multiple of it, and two leading axes
    monkeypatch.setattr(sandbox.dh._chain, "CHUNK", 100)
    q = dh.random_q(builtin_robot, 5, (2, 137))
    reference, compiled = both_paths(builtin_robot, q, monkeypatch)
    assert compiled_calls == {"frames_batch": 2, "jacobian_batch": 1}
    assert {"dh.frames", "dh.jacobian"} <= {k.name for k in accel.kernels()}
    assert_agree(reference, compiled, builtin_robot.name)


@given(robot=dh_robot(), seed=st.integers(0, 2**32 - 1))
def test_random_arms_agree(robot, seed):
    q = dh.random_q(robot, seed, accel.MIN_BATCH)
    with pytest.MonkeyPatch.context() as mp:
        reference, compiled = both_paths(robot, q, mp)
    assert_agree(reference, compiled, str(robot))


def test_far_angles_agree(monkeypatch):
    """Angles of many turns: the trig is numpy's in both paths."""
    robot = sandbox.load_robot("ur5")
    q = dh.random_q(robot, 6, accel.MIN_BATCH)
    q[::2] += 1e6
    reference, compiled = both_paths(robot, q, monkeypatch)
    assert_agree(reference, compiled, "far angles")


def test_a_compiled_batch_equals_the_loop(builtin_robot, monkeypatch, compiled_calls):
    """The issue-2 promise (batch == per configuration, exactly) on the
    compiled path: the loop takes the Python-float single path."""
    monkeypatch.setenv("SANDBOX_NUMBA", "1")
    q = dh.random_q(builtin_robot, 11, accel.MIN_BATCH)
    T, F, J = (
        builtin_robot.fkine(q),
        builtin_robot.fkine_all(q),
        builtin_robot.jacobian(q),
    )
    assert compiled_calls == {"frames_batch": 2, "jacobian_batch": 1}
    for i in range(len(q)):
        np.testing.assert_array_equal(T[i], builtin_robot.fkine(q[i]))
        np.testing.assert_array_equal(F[i], builtin_robot.fkine_all(q[i]))
        np.testing.assert_array_equal(J[i], builtin_robot.jacobian(q[i]))


@given(robot=dh_robot(flip=None), seed=st.integers(0, 2**32 - 1))
def test_the_link_step_twins_give_the_same_bits(robot, seed):
    """The compiled kernels' link step (``_numba._link_py``, run here as plain
    Python, no Numba needed) and the loop body of ``_chain.frames_single``
    are written twice on purpose: every frame the same to the last bit."""
    q = dh.random_q(robot, seed)
    table = robot.table
    rows = _chain.frames_single(table, q)
    theta, d = _chain.joint_values(table, q)
    c, s = _chain.cos_sin(theta)
    d = np.broadcast_to(d, theta.shape)
    T = _numba._base_pose_py(table.base)
    got = np.empty((robot.n + 1, 4, 4))
    _numba._store_py(got[0], T)
    for i, link in enumerate(table.constants):
        T = _numba._link_py(T, c[i], s[i], d[i], link, table.standard)
        _numba._store_py(got[i + 1], T)
    want = np.array([_chain.as_matrix(row) for row in rows])
    np.testing.assert_array_equal(got, want, err_msg=str(robot))


def numeric_jacobian(robot, q, h=FD_STEP):
    """Central differences of the numpy-path FK, for a batch q (N, n)."""
    J = np.empty(q.shape[:-1] + (6, robot.n))
    R_T = np.swapaxes(robot.fkine(q)[..., :3, :3], -1, -2)
    for i in range(robot.n):
        dq = np.zeros(robot.n)
        dq[i] = h
        Tp, Tm = robot.fkine(q + dq), robot.fkine(q - dq)
        J[..., :3, i] = (Tp[..., :3, 3] - Tm[..., :3, 3]) / (2 * h)
        W = (Tp[..., :3, :3] - Tm[..., :3, :3]) / (2 * h) @ R_T  # dR/dq R^T = [w]x
        J[..., 3:, i] = np.stack([W[..., 2, 1], W[..., 0, 2], W[..., 1, 0]], axis=-1)
    return J


def check_against_finite_differences(robot, q, monkeypatch):
    monkeypatch.setenv("SANDBOX_NUMBA", "0")
    want = numeric_jacobian(robot, q)
    monkeypatch.setenv("SANDBOX_NUMBA", "1")
    np.testing.assert_allclose(
        robot.jacobian(q), want, rtol=0, atol=JACOBIAN_FD_ATOL, err_msg=str(robot)
    )


def test_jacobian_matches_finite_differences_builtin(
    builtin_robot, monkeypatch, compiled_calls
):
    q = dh.random_q(builtin_robot, 8, accel.MIN_BATCH)
    check_against_finite_differences(builtin_robot, q, monkeypatch)
    assert compiled_calls["jacobian_batch"] == 1


@given(robot=dh_robot(), seed=st.integers(0, 2**32 - 1))
def test_jacobian_matches_finite_differences_random(robot, seed):
    q = dh.random_q(robot, seed, accel.MIN_BATCH)
    with pytest.MonkeyPatch.context() as mp:
        check_against_finite_differences(robot, q, mp)


def test_small_batches_single_and_switch_off_use_numpy(monkeypatch):
    def refuse(*args):
        raise AssertionError("compiled path used")

    robot = sandbox.load_robot("ur5")
    for name in ("frames_batch", "jacobian_batch"):
        monkeypatch.setattr(_numba, name, refuse)
    monkeypatch.setenv("SANDBOX_NUMBA", "1")
    q = dh.random_q(robot, 1, accel.MIN_BATCH - 1)
    robot.fkine(q), robot.fkine_all(q), robot.jacobian(q), robot.jacobian(q[0])
    monkeypatch.setenv("SANDBOX_NUMBA", "0")
    q = dh.random_q(robot, 1, accel.MIN_BATCH)
    robot.fkine(q), robot.fkine_all(q), robot.jacobian(q)


def test_switch_off_with_environment(monkeypatch):
    monkeypatch.setenv("SANDBOX_NUMBA", "0")
    assert not accel.available()


def test_the_bench_reports_how_each_kernel_family_was_loaded(monkeypatch):
    from sandbox import bench

    monkeypatch.setenv("SANDBOX_NUMBA", "1")
    robot = sandbox.load_robot("ur5")
    robot.fkine(dh.random_q(robot, 2, accel.MIN_BATCH))
    report = bench.numba_kernels()
    assert report.startswith("FK+Jacobian ")
    assert report.split(";")[0].endswith(("from cache", "compiled now"))
