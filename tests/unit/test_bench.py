"""The benchmark: cases run, results are well-formed, the naive baseline is right.

No timing is asserted here (speed is measured by ``sandbox bench``, not by
tests); what is asserted is that every case computes the right thing.
"""

from __future__ import annotations

import json
import time
from contextlib import ExitStack

import numpy as np
import pytest

import sandbox
from sandbox import bench, dh
from sandbox.bench import _ik as bench_ik
from sandbox.cli import main
from tests.tolerances import FK_ATOL_M


def test_naive_fkine_is_the_same_chain(rng):
    robot = sandbox.load_robot("ur5")
    for q in dh.random_q(robot, rng, 20):
        np.testing.assert_allclose(
            bench.naive_fkine(robot, q), robot.fkine(q), rtol=0, atol=FK_ATOL_M
        )


def test_time_call_returns_ordered_figures():
    med, lo, hi = bench.time_call(lambda: sum(range(100)), repeat=3)
    assert 0 < lo <= med <= hi


def test_time_interleaved_takes_the_repeats_in_turns():
    log: list[str] = []

    def slow() -> None:
        log.append("slow")
        time.sleep(bench.MIN_REPEAT_SECONDS)  # one call fills a repeat

    timings = bench.time_interleaved([slow, lambda: log.append("fast")], repeat=3)
    assert len(timings) == 2 and all(0 < lo <= m <= hi for m, lo, hi in timings)
    timed = log[log.index("fast") + 2 :]  # after both warm-ups
    rounds = [i for i, name in enumerate(timed) if name == "slow"]
    assert len(rounds) == 3  # one slow call per repeat, with fast calls between
    assert all(timed[i + 1] == "fast" for i in rounds)


def test_machine_info_names_the_versions():
    info = bench.machine_info()
    assert info["cpus"] >= 1 and info["numpy"] == np.__version__


def test_fk_cases_compute_fk():
    robot = sandbox.load_robot("ur5")
    with ExitStack() as sessions:
        cases = bench.fk_single_cases(sessions=sessions)
        assert cases[0].reference and all(c.group == "fk single" for c in cases)
        T = cases[0].fn()
        np.testing.assert_allclose(T, robot.fkine(dh.random_q(robot, 1)), atol=0)
        names = [c.name for c in cases]
        assert sum(n.startswith("PyBullet") for n in names) == 2
        for case in cases:
            assert case.fn() is not None, case.name  # the session is open
    # without a place for the session, the PyBullet cases are left out
    assert not any(c.name.startswith("PyBullet") for c in bench.fk_single_cases())


def test_fk_batch_cases_compute_fk_and_jacobian():
    robot = sandbox.load_robot("ur5")
    cases = bench.fk_batch_cases(sizes=(100,), jacobian_sizes=(100,))
    assert cases[0].reference and sum(c.reference for c in cases) == 1
    for case in cases:
        assert case.group == "fk batch" and case.units == 100
        got = case.fn()
        Q = dh.random_q(robot, 2, 100)
        want = robot.jacobian(Q) if case.name.startswith("jacobian") else robot.fkine(Q)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-13, err_msg=case.name)
    assert {c.name.split()[0] for c in cases} == {"fkine", "jacobian"}


def test_quick_fk_run_and_json(capsys):
    code = main(["bench", "--quick", "--only", "fk", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0
    names = [r["name"] for r in data["results"]]
    assert "sandbox fkine (public API)" in names
    assert any("N=10000" in n for n in names)
    assert any(n.startswith("jacobian batch N=10000") for n in names)
    for r in data["results"]:
        assert r["seconds"] > 0 and r["spread"][0] <= r["seconds"] <= r["spread"][1]


@pytest.mark.slow
def test_full_quick_run(capsys):
    assert main(["bench", "--quick"]) == 0
    out = capsys.readouterr().out
    for group in ("fk single", "fk batch", "ik", "trajectory"):
        assert f"\n{group}\n" in out


def test_single_target_cases_solve_every_target_once_per_call():
    seen: list[int] = []
    each = bench_ik._each_target(seen.append, [1, 2, 3])
    each(), each()
    assert seen == [1, 2, 3, 1, 2, 3]
    median = bench_ik._median_per_target(seen.append, [4, 5])()
    assert median > 0 and seen[-2:] == [4, 5]


def test_bullet_ik_cases_pair_the_wrapper_with_the_raw_call():
    # Like for like: the raw calculateInverseKinematics case gets the same
    # target, seed and settings as the bullet_ik case, so the same answer.
    robot = sandbox.load_robot("ur5")
    T = robot.fkine(dh.random_q(robot, 3, 6))
    with ExitStack() as sessions:
        cases = bench_ik._bullet_ik_cases(robot, T, sessions)
        names = [c.name for c in cases]
        assert names[::2] == [f"PyBullet {k}" for k in bench_ik.BENCHED_SETTINGS]
        assert names[1::2] == [n + ", raw call" for n in names[::2]]
        for wrapped, raw in zip(cases[::2], cases[1::2], strict=True):
            assert "bullet_ik" in wrapped.extra["timed"]
            assert "calculateInverseKinematics alone" in raw.extra["timed"]
            assert wrapped.units == raw.units == len(T)
            for res, out in zip(wrapped.fn(), raw.fn(), strict=True):  # same targets
                np.testing.assert_array_equal(res.q, np.asarray(out))  # 6 dofs
            assert wrapped.extra["success"]() == raw.extra["success"]()
        rates = {c.name: c.extra["success"]() for c in cases}
    # PyBullet's defaults never reach 1e-6 (tests/oracle/test_pybullet_ik.py)
    assert rates["PyBullet defaults"] == 0.0


def test_ik_cases_success_is_the_judge(monkeypatch):
    # The numeric cases report what sandbox.ik.judge says of their answers,
    # not the solver's own claim: a judge that rejects everything shows 0.
    import sandbox.bench._ik as mod
    from sandbox.ik import IKVerdict

    cases = {c.name: c for c in bench.ik_cases(targets=4)}
    numeric = [c for n, c in cases.items() if n.startswith("numeric LM")]
    assert len(numeric) == 2 and all(c.extra["success"]() == 1.0 for c in numeric)

    def reject(robot, T, q, **kw):
        no = np.zeros(len(q), dtype=bool)
        return IKVerdict(np.zeros(len(q)), np.zeros(len(q)), no, no, 1, 1)

    monkeypatch.setattr(mod, "judge", reject)
    assert all(c.extra["success"]() == 0.0 for c in numeric)


def test_closed_form_batch_cases_time_the_path_they_name(monkeypatch):
    # Both sizes, numpy and (when installed) the compiled loop, which the
    # name and extra["threads"] report; each case returns the batch result.
    from sandbox import accel
    from sandbox.ik import closed_form as cf

    robot = sandbox.load_robot("ur5")
    T = robot.fkine(dh.random_q(robot, 3, 70))
    used = []

    def spy(g, M):
        used.append(len(M))
        return solve_batch(g, M)

    if accel.available():
        from sandbox.ik import _closed_form_numba

        solve_batch = _closed_form_numba.solve_batch
        monkeypatch.setattr(_closed_form_numba, "solve_batch", spy)
    cases = bench_ik._closed_form_batch_cases(robot, T, cf.analytic_batch, large=100)
    paths = ["numpy"] + (["Numba, 1 thread"] if accel.available() else [])
    assert [c.name for c in cases] == [
        f"closed form, batch of {m} ({p})" for m in (70, 100) for p in paths
    ]
    for case in cases:
        used.clear()
        out = case.fn()
        assert out.q.shape == (case.units, 8, 6) and out.valid.any(axis=-1).all()
        compiled = case.extra["path"] != "numpy"
        assert used == ([case.units] if compiled else [])
        assert case.extra.get("threads") == (1 if compiled else None)


def test_general_arm_cases_time_both_paths_and_report_the_tail(monkeypatch):
    """The "ik general arms" group: our single solver (the compiled path when
    Numba is in use, and then the numpy path too), the batch, and rtb's
    ik_LM; every target reachable (FK of in-limit joints), success by the
    judge, and median, p99 and their ratio per target."""
    from sandbox import accel
    from sandbox.bench import _general
    from sandbox.ik import numerical

    for k, (robot, T) in enumerate(_general.general_arms(2, 6, seed=100)):
        # the targets are the FK of joint vectors inside the limits
        q = dh.random_q(robot, rng=100 + 1000 + k, size=6)
        assert np.all((q >= robot.qlim[:, 0]) & (q <= robot.qlim[:, 1]))
        np.testing.assert_array_equal(T, robot.fkine(q))
        assert robot.n == 6 + k % 2
    compiled_on = []
    real = numerical._solve_near

    def spy(prep, T, q0, keys, settings, *, one):
        compiled_on.append(accel.enabled())
        return real(prep, T, q0, keys, settings, one=one)

    monkeypatch.setattr(numerical, "_solve_near", spy)
    cases = _general.general_arm_cases(2, 6)
    single = ["numeric LM (single)"]
    if accel.available():  # numba is in the test extra: both paths side by side
        single.append("numeric LM (single, numpy path)")
    names = [*single, "numeric LM (batch per arm)"]
    names.append("roboticstoolbox ets.ik_LM (C++, slimit 100)")
    assert [c.name for c in cases] == [f"{n}, 2 arms x 6" for n in names]
    for case in cases[: len(single)]:
        compiled_on.clear()
        notes = {k: v() for k, v in case.extra.items() if callable(v)}
        assert notes["success"] == 1.0
        assert 0 < notes["median_s"] <= notes["p99_s"]
        assert notes["p99/median"] == round(notes["p99_s"] / notes["median_s"], 1)
        # each case runs the path its note names
        assert set(compiled_on) == {case.extra["path"] == "Numba"}
