"""With no ``rng`` given, every random function gives the same answer.

Issue 25: the same call gives bit-identical results twice in one process
(with unrelated calls, seeded and not, in between) and in two fresh
processes (different ``PYTHONHASHSEED``): numeric IK (``q``, ``success``,
``iterations``) single and batch, ``dh.random_q``, ``spatial.random_rotation``
and the ``compare`` sampling.  The rule: docs/conventions.md, "Randomness and
reproducibility".
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sandbox
from sandbox import compare, spatial
from sandbox.dh import DHLink, DHRobot, random_q
from sandbox.ik import numeric, numeric_batch
from sandbox.ik.numerical import load_compiled

ROOT = Path(__file__).resolve().parents[2]


def _arm() -> DHRobot:
    """A 6-joint arm with tight, asymmetric limits (no closed form)."""
    rows = [
        (0.1, 1.5708, 0.3, 0.2, (-2.2, 1.4)),
        (0.4, 0.0, 0.0, -0.4, (-3.1, 3.1)),
        (0.05, 1.5708, 0.1, 0.7, (-2.5, 2.0)),
        (0.0, -1.5708, 0.35, 0.0, (-3.1, 3.1)),
        (0.0, 1.5708, 0.0, 1.1, (-1.9, 2.6)),
        (0.0, 0.0, 0.1, -0.3, (-3.1, 3.1)),
    ]
    links = [
        DHLink(a=a, alpha=al, d=d, theta=th, qlim=lim) for a, al, d, th, lim in rows
    ]
    return DHRobot(links, name="tight6")


def _bits(x) -> str:
    return np.ascontiguousarray(np.asarray(x, dtype=np.float64)).tobytes().hex()


def fingerprint() -> dict[str, object]:
    """Every default-rng result, as exact bytes (hex).

    Loads the compiled kernel first when it is on (``load_compiled``), so
    the single solves take one path whatever ran before.
    """
    load_compiled()
    out: dict[str, object] = {}
    for robot in (sandbox.load_robot("panda"), _arm()):
        Q = random_q(robot, rng=3, size=6)
        T = robot.fkine(Q)
        single = [numeric(robot, t) for t in T]
        batch = numeric_batch(robot, T)
        for tag, results in (("numeric", single), ("numeric_batch", batch)):
            out[f"{robot.name} {tag}"] = [
                [_bits(r.q), r.success, r.iterations] for r in results
            ]
        out[f"{robot.name} random_q"] = _bits(random_q(robot, size=3))
    out["random_rotation"] = _bits(spatial.random_rotation(size=2))
    ur5 = sandbox.load_robot("ur5")
    out["compare samples"] = json.dumps(
        compare.fk_vs_bullet(ur5, samples=4).to_dict(), sort_keys=True
    )
    return out


def _unrelated_calls() -> None:
    """Calls that draw random numbers (and load what a batch loads)."""
    robot = sandbox.load_robot("ur5")
    gen = np.random.default_rng()
    random_q(robot, rng=gen, size=5)
    spatial.random_rotation(gen)
    T = robot.fkine(random_q(robot, rng=gen, size=80))
    numeric_batch(robot, T, rng=gen)
    numeric(robot, T[0], rng=gen)
    numeric(robot, T[1])


@pytest.mark.parametrize("numba", ["0", "1"])
def test_same_call_same_bits_in_one_process(numba, monkeypatch):
    monkeypatch.setenv("SANDBOX_NUMBA", numba)
    first = fingerprint()
    _unrelated_calls()
    assert fingerprint() == first


@pytest.mark.parametrize(
    "numba",
    # The default path (compiled) in the default run; a fresh interpreter
    # costs 3-8 s, so the pure-NumPy path's runs under -m slow (its
    # in-process twin above stays in the default run).
    [pytest.param("0", marks=pytest.mark.slow), "1"],
)
def test_same_call_same_bits_in_fresh_processes(numba, monkeypatch):
    monkeypatch.setenv("SANDBOX_NUMBA", numba)
    code = (
        "import json; from tests.reliability.test_default_rng import fingerprint; "
        "print(json.dumps(fingerprint()))"
    )
    # One child with a hash seed other than this process's (random here unless
    # PYTHONHASHSEED is set): two hash seeds, as with two children, one start
    # fewer.  The slow, pure-NumPy case starts two children.
    mine = os.environ.get("PYTHONHASHSEED")
    seeds = [s for s in ("1", "2", "3") if s != mine][: 1 if numba == "1" else 2]
    runs = []
    for hash_seed in seeds:
        env = dict(os.environ, PYTHONPATH=str(ROOT), PYTHONHASHSEED=hash_seed)
        proc = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True,
            timeout=300, env=env, check=False, cwd=ROOT,
        )  # fmt: skip
        assert proc.returncode == 0, proc.stderr
        runs.append(json.loads(proc.stdout))
    assert all(run == runs[0] for run in runs)
    here = json.loads(json.dumps(fingerprint()))  # the same JSON round trip
    assert here == runs[0]


def test_a_generator_still_gives_variety():
    robot = sandbox.load_robot("ur5")
    gen = np.random.default_rng(5)
    assert not np.array_equal(random_q(robot, rng=gen), random_q(robot, rng=gen))
    assert np.array_equal(random_q(robot, rng=9), random_q(robot, rng=9))


def test_numeric_rows_match_single_calls_on_the_same_start_list():
    """The batch tries each row's own start list: with no rng a row's key
    does not depend on the other rows (the docstring says when the answer
    itself may differ)."""
    from sandbox.ik._lm_seeds import _start_keys

    robot = _arm()
    T = robot.fkine(random_q(robot, rng=4, size=12))
    keys = _start_keys(T, None, None)
    for i in (0, 5, 11):
        assert _start_keys(T[i : i + 1], None, None)[0] == keys[i]
        assert _start_keys(T[[i, 0]], None, None)[0] == keys[i]
