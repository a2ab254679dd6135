"""The compiled FK kernel repeats the numpy path (sandbox._chain) exactly."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sandbox import _numba, dh
from tests.strategies import dh_robot

pytest.importorskip("numba")

#: [m, unitless] the issue asks for 1e-13; in practice the two agree bitwise.
NUMBA_ATOL = 1e-13


def both_paths(robot, q, monkeypatch):
    monkeypatch.setenv("SANDBOX_NUMBA", "0")
    reference = robot.fkine_all(q), robot.fkine(q), robot.jacobian(q)
    monkeypatch.setenv("SANDBOX_NUMBA", "1")
    compiled = robot.fkine_all(q), robot.fkine(q), robot.jacobian(q)
    return reference, compiled


def test_builtin_arms_agree(builtin_robot, monkeypatch):
    q = dh.random_q(builtin_robot, 5, _numba.MIN_BATCH * 3)
    reference, compiled = both_paths(builtin_robot, q, monkeypatch)
    assert _numba.load_seconds is not None  # the kernel really ran
    for ref, got in zip(reference, compiled, strict=True):
        np.testing.assert_allclose(got, ref, rtol=0, atol=NUMBA_ATOL)


@given(robot=dh_robot(), seed=st.integers(0, 2**32 - 1))
def test_random_arms_agree(robot, seed):
    q = dh.random_q(robot, seed, _numba.MIN_BATCH)
    with pytest.MonkeyPatch.context() as mp:
        reference, compiled = both_paths(robot, q, mp)
    for ref, got in zip(reference, compiled, strict=True):
        np.testing.assert_allclose(got, ref, rtol=0, atol=NUMBA_ATOL)


def test_switch_off_with_environment(monkeypatch):
    monkeypatch.setenv("SANDBOX_NUMBA", "0")
    assert not _numba.available()
