"""sandbox.accel: the one switch of the compiled paths and its registry.

What is checked: the environment variable's values, the one threshold, that
the registry reports what really ran (Numba's own dispatcher statistics),
and that numeric IK takes the same path whatever ran before it in the
process (a fresh interpreter, nothing loaded, must still use the kernel).
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sandbox
from sandbox import accel, dh

HAS_NUMBA = importlib.util.find_spec("numba") is not None
REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(
    ("value", "on"), [(None, True), ("1", True), ("0", False), (" 0 ", False)]
)
def test_the_switch_reads_sandbox_numba(monkeypatch, value, on):
    if value is None:
        monkeypatch.delenv(accel.ENV_VAR, raising=False)
    else:
        monkeypatch.setenv(accel.ENV_VAR, value)
    assert accel.ENV_VAR == "SANDBOX_NUMBA"
    assert accel.enabled() is on
    assert accel.available() is (on and HAS_NUMBA)


def test_one_threshold_for_every_batch(monkeypatch):
    monkeypatch.setenv(accel.ENV_VAR, "1")
    assert not accel.wanted(accel.MIN_BATCH - 1)
    assert accel.wanted(accel.MIN_BATCH) is HAS_NUMBA
    monkeypatch.setenv(accel.ENV_VAR, "0")
    assert not accel.wanted(10**6)
    assert sandbox.ik.numerical.COMPILED_MIN_BATCH == accel.MIN_BATCH


@pytest.mark.skipif(not HAS_NUMBA, reason="numba not installed")
def test_the_registry_reports_what_ran(monkeypatch):
    monkeypatch.setenv(accel.ENV_VAR, "1")
    robot = sandbox.load_robot("ur5")
    robot.jacobian(dh.random_q(robot, 1, accel.MIN_BATCH))
    loaded = {k.name: k for k in accel.kernels()}
    assert loaded["dh.jacobian"].family == "FK+Jacobian"
    assert loaded["dh.jacobian"].seconds > 0
    # Numba's statistics: the dispatcher really holds a compiled signature
    assert loaded["dh.jacobian"].dispatchers[0].signatures
    report = accel.report()
    assert report.startswith("FK+Jacobian ")
    assert report.split(";")[0].endswith(("from cache", "compiled now"))
    assert sandbox.bench.numba_kernels() == report


@pytest.mark.skipif(not HAS_NUMBA, reason="numba not installed")
def test_numeric_takes_the_compiled_kernel_in_a_fresh_process():
    """Nothing compiled has run before: numeric() must load its kernel itself
    (it used to take the kernel only if an earlier batch had loaded it)."""
    code = (
        "import sandbox, sandbox.ik.numerical as nm\n"
        "used = []\n"
        "real = nm._solve_compiled\n"
        "nm._solve_compiled = lambda *a: used.append(1) or real(*a)\n"
        "r = sandbox.load_robot('ur5')\n"
        "res = nm.numeric(r, r.fkine([0.1, -1.0, 1.2, -0.5, 1.4, 0.3]), rng=0)\n"
        "print(res.success, len(used), sandbox.accel.report().split(' ')[0:2])\n"
    )
    env = {**os.environ, "PYTHONPATH": str(REPO), accel.ENV_VAR: "1"}
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env=env,
        check=True,
        timeout=600,
    ).stdout.split()
    assert out[:2] == ["True", "1"]
    assert "numeric" in out[2]


def test_numeric_keeps_the_numpy_path_when_switched_off(monkeypatch):
    import sandbox.ik.numerical as nm

    def refuse(*args):
        raise AssertionError("compiled path used")

    monkeypatch.setenv(accel.ENV_VAR, "0")
    monkeypatch.setattr(nm, "_solve_compiled", refuse)
    robot = sandbox.load_robot("ur5")
    q = np.array([0.1, -1.0, 1.2, -0.5, 1.4, 0.3])
    assert nm.numeric(robot, robot.fkine(q), rng=0).success
    assert not nm.load_compiled()
