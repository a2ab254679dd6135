"""The compiled FK and Jacobian kernels (sandbox._numba) equal the numpy path.

Oracles: the numpy path itself (``SANDBOX_NUMBA=0``: sandbox._chain and the
numpy code of sandbox.dh.jacobian), to 1e-13 as the issue asks; for the
Jacobian also central finite differences of the numpy-path FK, which shares
no code with the kernel's cross products; for the kernels' own sin and cos,
the C library (``math``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import sandbox
from sandbox import _numba, dh
from tests.strategies import dh_robot
from tests.tolerances import FD_STEP, JACOBIAN_FD_ATOL

pytest.importorskip("numba")

#: [m, unitless] the issue asks for 1e-13; measured a few 1e-16 (the kernels'
#: sin/cos and numpy's differ by an ulp, which the chain carries along).
NUMBA_ATOL = 1e-13
#: [unitless] the kernels' sin and cos against libm: values at most 1, so
#: one ulp of 1 (2.2e-16); measured 1.1e-16 over 2e6 angles in each of
#: |x| <= pi, 2 pi, 100, 1e5.
TRIG_ATOL = 2.3e-16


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
        np.testing.assert_allclose(
            got, ref, rtol=0, atol=NUMBA_ATOL, err_msg=f"{name} {what}"
        )


def test_builtin_arms_agree(builtin_robot, monkeypatch, compiled_calls):
    # more than one BLOCK, not a multiple of it, and two leading axes
    q = dh.random_q(builtin_robot, 5, (2, _numba.BLOCK // 2 + 37))
    reference, compiled = both_paths(builtin_robot, q, monkeypatch)
    assert compiled_calls == {"frames_batch": 2, "jacobian_batch": 1}
    assert _numba.load_seconds is not None
    assert_agree(reference, compiled, builtin_robot.name)


@given(robot=dh_robot(), seed=st.integers(0, 2**32 - 1))
def test_random_arms_agree(robot, seed):
    q = dh.random_q(robot, seed, _numba.MIN_BATCH)
    with pytest.MonkeyPatch.context() as mp:
        reference, compiled = both_paths(robot, q, mp)
    assert_agree(reference, compiled, str(robot))


def test_angles_beyond_the_trig_limit_agree(monkeypatch):
    """Angles past TRIG_LIMIT take libm inside the kernels; still 1e-13."""
    robot = sandbox.load_robot("ur5")
    q = dh.random_q(robot, 6, _numba.MIN_BATCH)
    q[::2] += 10 * _numba.TRIG_LIMIT
    reference, compiled = both_paths(robot, q, monkeypatch)
    assert_agree(reference, compiled, "far angles")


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
    q = dh.random_q(builtin_robot, 8, _numba.MIN_BATCH)
    check_against_finite_differences(builtin_robot, q, monkeypatch)
    assert compiled_calls["jacobian_batch"] == 1


@given(robot=dh_robot(), seed=st.integers(0, 2**32 - 1))
def test_jacobian_matches_finite_differences_random(robot, seed):
    q = dh.random_q(robot, seed, _numba.MIN_BATCH)
    with pytest.MonkeyPatch.context() as mp:
        check_against_finite_differences(robot, q, mp)


def test_small_batches_single_and_switch_off_use_numpy(monkeypatch):
    def refuse(*args):
        raise AssertionError("compiled path used")

    robot = sandbox.load_robot("ur5")
    for name in ("frames_batch", "jacobian_batch"):
        monkeypatch.setattr(_numba, name, refuse)
    monkeypatch.setenv("SANDBOX_NUMBA", "1")
    q = dh.random_q(robot, 1, _numba.MIN_BATCH - 1)
    robot.fkine(q), robot.fkine_all(q), robot.jacobian(q), robot.jacobian(q[0])
    monkeypatch.setenv("SANDBOX_NUMBA", "0")
    q = dh.random_q(robot, 1, _numba.MIN_BATCH)
    robot.fkine(q), robot.fkine_all(q), robot.jacobian(q)


def test_switch_off_with_environment(monkeypatch):
    monkeypatch.setenv("SANDBOX_NUMBA", "0")
    assert not _numba.available()


# -- the kernels' sin and cos ---------------------------------------------------------
def sincos(x):
    _numba._load("frames")  # compiles the helpers
    c, s = np.empty_like(x), np.empty_like(x)
    _numba._sincos(x, c, s)
    return c, s


def libm(x):
    return (
        np.array([math.cos(v) for v in x.tolist()]),
        np.array([math.sin(v) for v in x.tolist()]),
    )


@pytest.mark.parametrize("limit", [1.0, math.pi, 2 * math.pi, 100.0, 1e5])
def test_sincos_matches_the_c_library(limit):
    x = np.random.default_rng(9).uniform(-limit, limit, 200_000)
    for got, want in zip(sincos(x), libm(x), strict=True):
        np.testing.assert_allclose(got, want, rtol=0, atol=TRIG_ATOL)


def test_sincos_at_quarter_turns_and_beyond_the_limit():
    """Multiples of pi/2 (where the reduction cancels), signed zeros, and
    angles past TRIG_LIMIT (libm): the two-part pi/2 would be off by ~1e-6
    at 1e10, so these fail if the fallback loop is lost."""
    k = np.arange(-64, 65)
    x = np.concatenate([
        k * (math.pi / 2), k * (math.pi / 2) + 1e-9, [0.0, -0.0, 1e-300],
        [_numba.TRIG_LIMIT, -_numba.TRIG_LIMIT, 1e6, -3e7, 1e10, 1e300],
    ])  # fmt: skip
    for got, want in zip(sincos(x), libm(x), strict=True):
        np.testing.assert_allclose(got, want, rtol=0, atol=TRIG_ATOL)
