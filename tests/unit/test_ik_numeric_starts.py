"""The start list of numeric IK and the continuation past a limit (issue 24).

Every solver path (one target, batch, compiled) tries the same starts in the
same order (``sandbox.ik._lm_seeds``): the listed ones, then random ones that
are a pure function of a per-target key and the start's number.  A start
that stalls with a joint held at a limit just under a turn from the other
continues from that other limit (``_lm_kernels._jump``).
"""

from __future__ import annotations

import numpy as np
import pytest

import sandbox
from sandbox.bench._timing import _numba_switched
from sandbox.dh import DHLink, DHRobot, random_q
from sandbox.ik import _lm_kernels as kern
from sandbox.ik import _lm_numpy as lm
from sandbox.ik import _lm_numpy_batch as batch
from sandbox.ik import _lm_one as kone
from sandbox.ik import _lm_schedule as sched
from sandbox.ik import _lm_seeds as seeds
from sandbox.ik import judge
from sandbox.ik._lm_numpy import _Settings
from sandbox.ik.numerical import load_compiled, numeric, numeric_batch

#: A 6-joint arm with limits +-3.1 rad and the target that found the gap:
#: its solution has q4 = -2.817, and a start from the other side ends with
#: q4 held at +3.1 (0.366 rad the other way round), 0.03 m away.  Before the
#: continuation, 10 of 40 seeds failed it; now none does.
GAP_ARM = [
    (0.3349816305020089, -1.5707963267948966, 0.09655402696788729, 2.9760583360123993),
    (0.09647170406468841, 1.5707963267948966, 0.29026316441872124, 1.1822092605889445),
    (
        -0.31000852661227685,
        -1.5707963267948966,
        0.48147898062726646,
        0.5091672128183062,
    ),
    (0.09991227313227291, 0.0, 0.03524810536165068, 0.012227610774252717),
    (
        0.2710225764025075,
        -1.5707963267948966,
        -0.005838221371690433,
        -0.6687316960796315,
    ),
    (-0.178074737207795, 1.8807137846552493, 0.3621806511192496, 1.2027941388189713),
]
GAP_Q = [-1.37751688, -1.60410812, 1.66659329, -2.81666073, 1.76263167, 2.46291405]


def _gap_arm() -> DHRobot:
    links = [
        DHLink(a=a, alpha=al, d=d, theta=th, qlim=(-3.1, 3.1))
        for a, al, d, th in GAP_ARM
    ]
    return DHRobot(links, name="gap")


@pytest.mark.parametrize("numba", ["0", "1"])
def test_a_target_past_the_limit_gap_is_solved(numba, monkeypatch):
    monkeypatch.setenv("SANDBOX_NUMBA", numba)
    if numba == "1":
        assert load_compiled()  # numba is in the test extra
    robot = _gap_arm()
    T = robot.fkine(GAP_Q)
    for rng in [None, *range(20)]:
        res = numeric(robot, T, rng=rng)
        assert res.success, (rng, res.reason)
    batch = numeric_batch(robot, np.stack([T, T]))
    assert all(r.success for r in batch), [r.reason for r in batch]


def test_jump_moves_held_revolute_joints_to_the_other_limit():
    robot = _gap_arm()
    kin = kern._kin(robot)
    q = np.array(
        [[3.1, 0.0, -3.1, 1.0, 3.1 - 1e-12, 0.2], [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]]
    )
    moved = kern._jump(kin, q)
    np.testing.assert_array_equal(moved[0], [-3.1, 0.0, 3.1, 1.0, -3.1, 0.2])
    np.testing.assert_array_equal(moved[1], q[1])  # nothing held: unchanged
    assert kone._jump_one(kin, q[0].tolist()) == moved[0].tolist()
    assert kone._jump_one(kin, q[1].tolist()) is None
    # a joint that wraps (a turn or more of range) or slides never jumps
    ur5 = kern._kin(sandbox.load_robot("ur5"))  # limits +-2 pi
    assert kone._jump_one(ur5, [2 * np.pi] * 6) is None


def test_random_starts_are_within_limits_and_the_same_on_both_kernels():
    robot = sandbox.load_robot("panda")
    kin = seeds._prepare(robot).kin
    T = robot.fkine(random_q(robot, rng=1, size=20))
    keys = seeds._start_keys(T, None, None)
    k = np.arange(20) % 7 + 17
    Q = seeds._random_starts(kin, keys, k)
    assert np.all((Q >= kin.lo) & (Q <= kin.hi))
    for i in range(20):
        assert seeds._random_start_one(kin, int(keys[i]), int(k[i])) == Q[i].tolist()
    # many draws of one target: uniform within the limits (mean, spread)
    many = seeds._random_starts(kin, np.repeat(keys[:1], 4000), np.arange(4000))
    span = kin.hi - kin.lo
    np.testing.assert_allclose(many.mean(axis=0), kin.mid, atol=0.03 * span.max())
    np.testing.assert_allclose(many.std(axis=0), span / np.sqrt(12), rtol=0.05)


def test_start_keys_of_a_row_do_not_depend_on_the_other_rows():
    """Python-int hashing (few rows) and numpy hashing (many) agree."""
    robot = sandbox.load_robot("ur5")
    T = robot.fkine(random_q(robot, rng=2, size=30))
    q0 = random_q(robot, rng=3, size=30)
    for q in (None, q0):
        many = seeds._start_keys(T, q, None)
        for i in (0, 13, 29):
            one = seeds._start_keys(
                T[i : i + 1], None if q is None else q[i : i + 1], None
            )
            assert one[0] == many[i]
    assert len(set(seeds._start_keys(T, None, None).tolist())) == 30
    # -0.0 and 0.0 are the same target
    Tz = T[:1].copy()
    Tz[0, 0, 3] = 0.0
    Tn = Tz.copy()
    Tn[0, 0, 3] = -0.0
    assert seeds._start_keys(Tz, None, None) == seeds._start_keys(Tn, None, None)
    # a seed gives key i to row i, with or without the other rows
    assert seeds._start_keys(T, None, 5)[0] == seeds._start_keys(T[:1], None, 5)[0]
    assert np.array_equal(
        seeds._start_keys(T, None, 5)[:8], seeds._start_keys(T[:8], None, 5)
    )


def test_compiled_batch_rows_equal_single_calls(monkeypatch):
    """numeric_batch's Notes: with the compiled kernel and no rng, row i is
    bit for bit the one-target call."""
    monkeypatch.delenv("SANDBOX_NUMBA", raising=False)
    assert load_compiled()
    robot = _gap_arm()
    T = robot.fkine(random_q(robot, rng=8, size=70))
    batch = numeric_batch(robot, T)
    for i in range(0, 70, 7):
        one = numeric(robot, T[i])
        np.testing.assert_array_equal(one.q, batch[i].q)
        assert (one.success, one.iterations) == (batch[i].success, batch[i].iterations)


# -- the numpy one-target schedule: probe, then best first (sandbox.ik._lm_schedule)
def _planar() -> DHRobot:
    """A 2R planar arm: it reaches points of its plane, never a tilted pose."""
    return DHRobot(
        [DHLink(a=0.5, qlim=(-3.1, 3.1)), DHLink(a=0.4, qlim=(-3.1, 3.1))],
        name="planar",
    )


def _tilted_out_of_plane() -> np.ndarray:
    """A pose within the planar arm's reach, rotated 90 deg out of its plane."""
    T = np.eye(4)
    T[:3, :3] = [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]  # Rx(90 deg)
    T[:3, 3] = [0.6, 0.2, 0.0]
    return T


def _missed_by_first_start(robot, count=40):
    """Targets on ``robot`` that the first start of the list does not solve."""
    prep = seeds._prepare(robot)
    settings = _Settings(1e-10, 1e-10, 30, 40)
    out = []
    for T in robot.fkine(random_q(robot, rng=11, size=count)):
        first = seeds._listed_starts(prep, T[None], None, 41)[0, 0]
        if not sched._OneTarget(prep, T, settings, first).run(first.tolist()):
            out.append(T)
    return prep, settings, out


def test_the_probe_takes_the_steps_of_the_one_start_iteration():
    """Side by side (columns) or alone (floats), a start takes the same steps:
    after 4 iterations q and E agree to rounding, and a probed start continued
    on floats ends as the same start run alone does (same iterations, same
    verdict, the same q to rounding)."""
    robot = _gap_arm()
    prep = seeds._prepare(robot)
    settings = _Settings(1e-10, 1e-10, 30, 40)
    T = robot.fkine(GAP_Q)
    starts = seeds._listed_starts(prep, T[None], None, 8)[0]
    Q, E, states, conv, spent = batch._probe(prep, T, starts, settings, 4)
    assert spent == 4 * len(starts) and not conv.any()
    target = T[:3].ravel().tolist()
    for row, start in enumerate(starts):
        q, E_row, _, it = lm._lm_leg(prep.kin, target, start.tolist(), settings.tol2, 4)
        assert it == 4 and states[row].it == 4
        np.testing.assert_allclose(Q[row], q, rtol=0, atol=1e-10)
        np.testing.assert_allclose(E[row], E_row, rtol=1e-8)
        tol2 = settings.tol2
        alone = lm._lm_leg(prep.kin, target, start.tolist(), tol2, 30)
        on = lm._lm_leg(prep.kin, target, Q[row].tolist(), tol2, 30, states[row])
        assert (on[2], on[3] + 4) == (alone[2], alone[3])
        np.testing.assert_allclose(on[0], alone[0], rtol=0, atol=1e-8)


def test_the_probe_keeps_to_max_iter():
    """A start probed for 4 iterations has max_iter - 4 left, and with
    max_iter below 4 the probe is that short: the numpy path spends what the
    compiled one does on a target no start solves."""
    # the probe skips the progress check, so none may fall inside it
    assert sched.PROBE_ITER < lm.PROGRESS_EVERY
    planar, T = _planar(), _tilted_out_of_plane()
    for max_iter in (1, 2, 3, 5, 30):
        res = {}
        for numba in ("0", "1"):
            with _numba_switched(numba == "1"):
                res[numba] = numeric(planar, T, restarts=16, max_iter=max_iter)
        assert not res["0"].success and not res["1"].success
        assert res["0"].iterations <= 17 * 2 * 16 * max_iter  # 17 starts, 2 legs
        if max_iter <= 3:  # every start spends max_iter exactly on both paths
            assert res["0"].iterations == res["1"].iterations, max_iter


def test_a_target_the_first_start_misses_is_probed_then_continued_best_first(
    monkeypatch,
):
    robot = _gap_arm()
    prep, settings, missed = _missed_by_first_start(robot, count=120)
    assert len(missed) >= 30  # the arm has hard targets (about 4 in 10)
    probed, continued = [], []
    real_probe, real_run = sched._probe, sched._OneTarget.run

    def probe(*args):
        out = real_probe(*args)
        probed.append(out)
        return out

    def run(self, q, state=None):
        continued.append((q, state))
        return real_run(self, q, state)

    monkeypatch.setattr(sched, "_probe", probe)
    monkeypatch.setattr(sched._OneTarget, "run", run)
    checked = ordered = 0
    for T in missed:
        probed.clear()
        continued.clear()
        key = seeds._start_keys(T[None], None, None)[0]
        q, ok, iters, used = sched._solve_one(prep, T, None, key, settings)
        assert ok and judge(robot, T, q).ok  # judged by the public FK
        ((Q, E, states, conv, spent),) = probed  # one probe, of the next 16 starts
        assert len(Q) == sched.PROBE_STARTS and iters >= spent
        if conv.any():
            continue
        # after the first start, the probed rows in order of their error,
        # each going on from where the probe left it
        order = np.argsort(E, kind="stable")
        after = continued[1 : 1 + len(order)]
        for (q_run, state), row in zip(after, order, strict=False):
            assert q_run == Q[row].tolist()
            assert state == states[row]
        checked += len(after) >= 1
        ordered += len(after) >= 2
    # seen on many targets, and past the first row (mostly the best row solves)
    assert checked >= 10 and ordered >= 1, (checked, ordered)


@pytest.mark.parametrize("numba", ["0", "1"])
def test_the_schedule_runs_every_start_of_the_list_once(numba, monkeypatch):
    """However the starts are ordered, a target that nothing solves tries
    1 + restarts of them (the reason's count), alone and in batches of 2 and
    of 12 (past TAIL_ROWS: the batch's second phase, then the one-target
    solver resuming each target)."""
    monkeypatch.setenv("SANDBOX_NUMBA", numba)
    planar, T = _planar(), _tilted_out_of_plane()
    assert 12 > sched.TAIL_ROWS
    for restarts in (0, 1, 2, 5, 17, 40):
        results = [numeric(planar, T, restarts=restarts)]
        for m in (2, 12):
            results += numeric_batch(planar, np.stack([T] * m), restarts=restarts)
        for r in results:
            assert not r.success
            starts = "1 start " if restarts == 0 else f"{restarts + 1} starts "
            assert f"after {starts}(best" in r.reason, (restarts, r.reason)
