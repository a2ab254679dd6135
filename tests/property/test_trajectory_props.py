"""Properties of planned trajectories, checked independently of the planner.

* rest at both ends, on the first and last waypoint;
* every waypoint passed (to TRAJ_WAYPOINT_ATOL);
* every written sample (100 Hz and 1 kHz) and 20 001 uniform samples within
  1.001 x vmax and 1.01 x amax, and within the joint limits;
* qd equal to central differences of q, qdd to central differences of qd;
* faster than the stop-at-every-waypoint baselines on the same limits;
* with a jerk limit, also the sampled jerk at 1 kHz within 1.01 x jmax, and
  (100 Panda sets) the duration against toppra and Ruckig stopping.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import sandbox
from sandbox import trajectory as tr
from sandbox.errors import TrajectoryError
from sandbox.trajectory._common import ACC_TOL, JERK_TOL, VEL_TOL
from tests.tolerances import (
    TRAJ_FD_ATOL,
    TRAJ_FD_STEP,
    TRAJ_TIE_RTOL,
    TRAJ_WAYPOINT_ATOL,
)

UR5 = sandbox.load_robot("ur5")
PANDA = sandbox.load_robot("panda")
#: joint 3 prismatic: limits in m/s and m/s^2 mixed with rad/s
STANFORD = sandbox.load_robot("stanford")


def _box(robot: sandbox.DHRobot) -> tuple[np.ndarray, np.ndarray]:
    """Where random waypoints are drawn: +-pi for UR5 (its limits are +-2 pi),
    the middle 80% of each joint range for the others."""
    if robot.name == "UR5":
        return np.full(6, -math.pi), np.full(6, math.pi)
    lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
    return lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo)


@st.composite
def cases(draw: st.DrawFn) -> tuple[sandbox.DHRobot, np.ndarray, dict]:
    robot = draw(st.sampled_from([UR5, PANDA, STANFORD]))
    m = draw(st.integers(2, 6))
    lo, hi = _box(robot)
    unit = draw(
        st.lists(
            st.lists(st.floats(0.0, 1.0), min_size=robot.n, max_size=robot.n),
            min_size=m,
            max_size=m,
        )
    )
    wp = lo + np.array(unit) * (hi - lo)
    assume(np.all(np.abs(np.diff(wp, axis=0)).max(axis=1) > 1e-3))
    if robot is PANDA:
        limits: dict = {"jmax": draw(st.sampled_from([None, "table"]))}
    else:
        per_joint = draw(st.booleans())
        size = 6 if per_joint else 1
        limits = {
            "vmax": draw(st.lists(st.floats(0.3, 4.0), min_size=size, max_size=size)),
            "amax": draw(st.lists(st.floats(0.5, 15.0), min_size=size, max_size=size)),
            "jmax": draw(st.one_of(st.none(), st.floats(20.0, 2000.0))),
        }
    limits["rest_at_reversals"] = draw(st.booleans())
    return robot, wp, limits


def _plan(robot, wp, limits) -> tr.Trajectory:
    try:
        return tr.plan(robot, wp, **limits)
    except TrajectoryError as exc:
        # A spline overshooting a joint limit between waypoints is reported,
        # not planned: outside this property (pinned in the unit tests).
        assume("leaves the limits" not in str(exc))
        raise


# One case costs 0.1-0.3 s idle (plan, 20 001 samples, differences): the default
# run draws 10, ``-m slow`` the profile's number (40; 500 with
# HYPOTHESIS_PROFILE=slow).
@settings(max_examples=10)
@given(cases())
def test_trajectory_properties(case) -> None:
    check_trajectory_properties(case)


@pytest.mark.slow
@given(cases())
def test_trajectory_properties_profile(case) -> None:
    check_trajectory_properties(case)


def test_properties_when_a_jerk_jump_falls_on_a_grid_midpoint() -> None:
    """Found by the property above (random profile): the jerk of this Panda plan
    jumps (-303 -> +163 rad/s^3) within 1e-6 s of a grid interval's midpoint."""
    wp = np.array(
        [
            [-2.31784, -1.41024, -2.31784, -2.7716, -2.31784, 0.3595, -2.31784],
            [-2.31784, -1.41024, -2.31784, -2.7716, 2.31784, 0.3595, -2.31784],
            [-2.31784, -1.41024, -2.31784, -2.7716, 1.73838, 0.3595, -2.31784],
        ]
    )
    check_trajectory_properties(
        (PANDA, wp, {"jmax": "table", "rest_at_reversals": False})
    )


def check_trajectory_properties(case) -> None:
    robot, wp, limits = case
    traj = _plan(robot, wp, limits)
    vmax, amax = tr.check_limits(robot, limits.get("vmax"), limits.get("amax"))
    jmax = tr.check_jerk_limit(robot, limits.get("jmax"))
    msg = f"robot={robot.name} wp={wp.tolist()} limits={limits}"

    # rest at both ends, on the first and last waypoint
    t, q, qd, qdd = traj.sample(100.0)
    np.testing.assert_allclose(q[[0, -1]], wp[[0, -1]], atol=TRAJ_WAYPOINT_ATOL)
    np.testing.assert_allclose(qd[[0, -1]], 0.0, atol=1e-12, err_msg=msg)

    # every waypoint passed, in order
    _, q_wp, _, _ = traj.at(traj.waypoint_times)
    np.testing.assert_allclose(q_wp, wp, rtol=0, atol=TRAJ_WAYPOINT_ATOL, err_msg=msg)
    assert np.all(np.diff(traj.waypoint_times) > 0), msg

    # limits at every written sample and at 20 001 uniform samples
    dense = traj.at(np.linspace(0.0, traj.duration, 20001))
    for rate, (_ts, qs, qds, qdds) in [
        (100, (t, q, qd, qdd)),
        (1000, traj.sample(1000.0)),
        ("uniform", dense),
    ]:
        vr = np.abs(qds / vmax).max()
        ar = np.abs(qdds / amax).max()
        assert vr <= 1 + VEL_TOL, f"{msg} rate={rate}: |qd|/vmax = {vr}"
        assert ar <= 1 + ACC_TOL, f"{msg} rate={rate}: |qdd|/amax = {ar}"
        assert np.all(qs >= robot.qlim[:, 0] - 1e-9), msg
        assert np.all(qs <= robot.qlim[:, 1] + 1e-9), msg
        if jmax is not None and rate != "uniform":
            jr = np.abs(tr.sampled_jerk(_ts, qdds)[1] / jmax).max()
            assert jr <= 1 + JERK_TOL, f"{msg} rate={rate}: |jerk|/jmax = {jr}"
    # the report agrees with what we measured (it saw at least as much, up to
    # a peak of qd between its own dense samples: 3.4e-6 found on a UR5 plan
    # with vmax 0.3, 5e-6 on a smoothed one)
    slack = 1e-5
    assert traj.report.max_vel_ratio >= np.abs(dense[2] / vmax).max() - slack

    # qd is the derivative of q; qdd of qd (mid-interval, away from the jumps)
    h = TRAJ_FD_STEP
    inner = t[1:-1]
    _, qp, _, _ = traj.at(inner + h)
    _, qm, _, _ = traj.at(inner - h)
    np.testing.assert_allclose(
        (qp - qm) / (2 * h), qd[1:-1], rtol=0, atol=TRAJ_FD_ATOL, err_msg=msg
    )
    mid = 0.5 * (traj.grid_times[1:] + traj.grid_times[:-1])
    mid = mid[np.diff(traj.grid_times) > 4 * h]
    _, _, qdp, _ = traj.at(mid + h)
    _, _, qdm, _ = traj.at(mid - h)
    _, _, _, qdd_mid = traj.at(mid)
    # The jerk also jumps where the path passes a spline knot, which is no grid
    # point and can fall on a midpoint (found: 2.5e-7 s away, Panda). A central
    # difference across one jump of the jerk errs by at most h * |jump| / 4, and
    # a jerk-limited plan's jump is at most 2 * jmax.
    atol = TRAJ_FD_ATOL + (0.0 if jmax is None else h * 2 * jmax / 4)  # (n,)
    fd_err = np.abs((qdp - qdm) / (2 * h) - qdd_mid)
    assert np.all(fd_err <= atol), f"{msg}: qdd vs FD of qd off by {fd_err.max()}"


# -- against the baselines ---------------------------------------------------------
def _ratios(robot, count: int, seed: int) -> tuple[np.ndarray, np.ndarray, int]:
    """Duration ratios toppra / quintic and toppra / trapezoid on random sets.

    Sets of 3 to 7 waypoints drawn uniformly in ``_box(robot)``; UR5 with
    |qd| <= pi, |qdd| <= 2 pi, the panda with its table limits.  Sets whose
    spline leaves the joint limits are skipped and counted.
    """
    rng = np.random.default_rng(seed)
    limits = {"vmax": math.pi, "amax": 2 * math.pi} if robot is UR5 else {}
    lo, hi = _box(robot)
    vs_q, vs_t, skipped = [], [], 0
    while len(vs_t) < count:
        wp = rng.uniform(lo, hi, (int(rng.integers(3, 8)), robot.n))
        try:
            traj = tr.plan(robot, wp, **limits)
        except TrajectoryError as exc:
            assert "leaves the limits" in str(exc)
            skipped += 1
            continue
        vs_q.append(traj.duration / tr.quintic(robot, wp, **limits).duration)
        vs_t.append(traj.duration / tr.trapezoid(robot, wp, **limits).duration)
    return np.array(vs_q), np.array(vs_t), skipped


def _summary(name: str, r: np.ndarray) -> str:
    p = np.percentile(r, [0, 5, 50, 95, 100])
    ties = ((r >= 1) & (r <= 1 + TRAJ_TIE_RTOL)).sum()
    return (
        f"{name}: faster in {(r < 1).sum()} of {r.size}, tied in {ties}; ratio "
        f"min {p[0]:.3f}, 5% {p[1]:.3f}, median {p[2]:.3f}, 95% {p[3]:.3f}, "
        f"max {p[4]:.4f}"
    )


@pytest.mark.parametrize("robot", [UR5, PANDA], ids=["ur5", "panda"])
def test_faster_than_baselines_quick(robot) -> None:
    vs_q, vs_t, skipped = _ratios(robot, 20, seed=11)
    print(_summary(f"{robot.name} vs quintic", vs_q))
    print(_summary(f"{robot.name} vs trapezoid", vs_t), f"(skipped {skipped})")
    assert np.all(vs_q < 1)
    # Never slower than stopping at every waypoint (beyond toppra's grid),
    # strictly faster in most sets; the rest are ties (see TRAJ_TIE_RTOL).
    assert vs_t.max() <= 1 + TRAJ_TIE_RTOL
    assert (vs_t < 1).sum() >= 16


@pytest.mark.slow
@pytest.mark.parametrize("robot", [UR5, PANDA], ids=["ur5", "panda"])
def test_faster_than_baselines_100(robot) -> None:
    vs_q, vs_t, skipped = _ratios(robot, 100, seed=2026)
    print(_summary(f"{robot.name} vs quintic", vs_q))
    print(_summary(f"{robot.name} vs trapezoid", vs_t), f"(skipped {skipped})")
    assert (vs_q < 1).sum() >= 95
    assert (vs_t <= 1 + TRAJ_TIE_RTOL).sum() >= 95
    assert (vs_t < 1).sum() >= 80


# -- the numbers quoted in the docs (python -m pytest -m slow -s -k measured) ----
@pytest.mark.slow
def test_measured_limits_at_20khz() -> None:
    """The README's measured setup: 6 joints, |qd| <= pi, |qdd| <= 2 pi, 20 kHz."""
    v, a = math.pi, 2 * math.pi
    rng = np.random.default_rng(0)
    for m, count in ((5, 50), (20, 20)):
        vr, ar, attempts = [], [], []
        for _ in range(count):
            traj = tr.plan(UR5, rng.uniform(-2.0, 2.0, (m, 6)), v, a)
            T = traj.duration
            _, _, qd, qdd = traj.at(np.linspace(0.0, T, int(20000 * T) + 1))
            vr.append(np.abs(qd).max() / v)
            ar.append(np.abs(qdd).max() / a)
            attempts.append(traj.attempts)
        print(
            f"m={m}: {count} sets, max |qd|/vmax {max(vr):.5f}, max |qdd|/amax "
            f"{max(ar):.5f}, plans per set {np.bincount(attempts)[1:].tolist()}"
        )
        assert max(vr) <= 1 + VEL_TOL and max(ar) <= 1 + ACC_TOL


@pytest.mark.slow
def test_measured_grid_cost() -> None:
    """Duration at the default grid against a 4x finer one (one spline)."""
    rng = np.random.default_rng(1)
    ratios = []
    for _ in range(10):
        wp = rng.uniform(-2.0, 2.0, (5, 6))
        kw = {"vmax": math.pi, "amax": 2 * math.pi, "rest_at_reversals": False}
        coarse = tr.plan(UR5, wp, **kw)
        fine = tr.plan(UR5, wp, **kw, grid_per_segment=4 * tr.GRID_PER_SEGMENT)
        ratios.append(coarse.duration / fine.duration)
    print(f"duration at grid {tr.GRID_PER_SEGMENT} / at 4x: {np.round(ratios, 5)}")
    assert 0.999 < min(ratios) and max(ratios) < 1.002


# -- jerk-limited plans: 100 Panda sets at 1 kHz -----------------------------------
def _jerk_study(count: int, seed: int) -> dict:
    """The jerk-limited plan on random Panda sets, against its two baselines.

    Sets of 5 waypoints uniform in the middle 80% of each joint's range (as
    the README's numbers).  Every 1 kHz sample of the jerk-limited plan is
    checked against 1.001 x vmax, 1.01 x amax, 1.01 x jmax and the joint
    limits; returns the worst ratios and the duration ratios.
    """
    rng = np.random.default_rng(seed)
    lo, hi = _box(PANDA)
    worst = np.zeros(3)
    vs_toppra, vs_ruckig, vs_trap, raw_jerk = [], [], [], []
    for _ in range(count):
        wp = rng.uniform(lo, hi, (5, PANDA.n))
        raw = tr.plan(PANDA, wp)
        traj = tr.plan(PANDA, wp, jmax="table")
        t, q, qd, qdd = traj.sample(1000.0)
        _, jerk = tr.sampled_jerk(t, qdd)
        ratios = [
            np.abs(qd / PANDA.vmax).max(),
            np.abs(qdd / PANDA.amax).max(),
            np.abs(jerk / PANDA.jmax).max(),
        ]
        worst = np.maximum(worst, ratios)
        assert np.all((q >= PANDA.qlim[:, 0]) & (q <= PANDA.qlim[:, 1])), wp
        _, q_wp, _, _ = traj.at(traj.waypoint_times)
        np.testing.assert_allclose(q_wp, wp, rtol=0, atol=TRAJ_WAYPOINT_ATOL)
        vs_toppra.append(traj.duration / raw.duration)
        raw_jerk.append((raw.sampled_report(1000.0).jerk_peak / PANDA.jmax).max())
        vs_ruckig.append(traj.duration / tr.ruckig_stops(PANDA, wp).duration)
        vs_trap.append(traj.duration / tr.trapezoid(PANDA, wp).duration)
    print(
        f"{count} Panda sets: worst at 1 kHz |qd|/vmax {worst[0]:.5f}, |qdd|/amax "
        f"{worst[1]:.5f}, |jerk|/jmax {worst[2]:.5f}; duration / toppra median "
        f"{np.median(vs_toppra):.5f} (max {max(vs_toppra):.5f}), / Ruckig "
        f"stopping median {np.median(vs_ruckig):.4f} (max {max(vs_ruckig):.4f}), "
        f"/ trapezoid median {np.median(vs_trap):.4f}; toppra alone: 1 kHz "
        f"|jerk|/jmax median {np.median(raw_jerk):.2f} (min {min(raw_jerk):.2f})"
    )
    assert worst[0] <= 1 + VEL_TOL and worst[1] <= 1 + ACC_TOL
    assert worst[2] <= 1 + JERK_TOL
    return {"toppra": np.array(vs_toppra), "ruckig": np.array(vs_ruckig)}


def test_jerk_limited_panda_quick() -> None:
    r = _jerk_study(3, seed=2026)
    # Within 1% of toppra's unlimited plan; it may even be a little shorter
    # where toppra's own plan needed a re-plan with a wider margin.
    assert np.all((r["toppra"] > 0.998) & (r["toppra"] < 1.01)), r


@pytest.mark.slow
def test_jerk_limited_panda_100() -> None:
    r = _jerk_study(100, seed=2026)
    assert np.all(r["toppra"] > 0.998) and np.median(r["toppra"]) < 1.005
    assert np.median(r["ruckig"]) < 1


@pytest.mark.slow
def test_measured_jerk_alternatives() -> None:
    """The two simpler ways to meet jmax at 1 kHz, against the smoothing.

    * "lowered amax" (MoveIt's Panda configuration): toppra with amax cut to
      jmax * 1 ms / 2, so a jump from -amax to +amax between two 1 kHz
      samples reads as at most jmax (true jerk still unbounded);
    * "slowed down": toppra's plan stretched uniformly in time by the
      smallest factor (found by iteration) that brings its 1 kHz sampled
      jerk within jmax (accelerations scale by 1 / factor^2).
    """
    rng = np.random.default_rng(2026)
    lo, hi = _box(PANDA)
    rate = 1000.0
    lowered, slowed, smoothed = [], [], []
    for _ in range(20):
        wp = rng.uniform(lo, hi, (5, PANDA.n))
        raw = tr.plan(PANDA, wp)
        smoothed.append(tr.plan(PANDA, wp, jmax="table").duration / raw.duration)
        low = tr.plan(PANDA, wp, amax=np.minimum(PANDA.amax, PANDA.jmax / rate / 2))
        assert low.sampled_report(rate).jerk_peak.max() > 0
        jr = (low.sampled_report(rate).jerk_peak / PANDA.jmax).max()
        assert jr <= 1 + JERK_TOL, jr
        lowered.append(low.duration / raw.duration)
        lam = 1.0
        for _ in range(40):
            ts = tr.sample_times(raw.duration * lam, rate)
            qdd = raw.at(ts / lam)[3] / lam**2
            ratio = np.abs(tr.sampled_jerk(ts, qdd)[1] / PANDA.jmax).max()
            if ratio <= 1:
                break
            lam *= max(1.001, math.sqrt(ratio))
        slowed.append(lam)
    print(
        f"20 Panda sets, duration / toppra's unlimited plan, median: smoothed "
        f"{np.median(smoothed):.4f}, lowered amax {np.median(lowered):.3f}, "
        f"slowed down {np.median(slowed):.3f}"
    )
    assert np.median(smoothed) < min(np.median(lowered), np.median(slowed))
