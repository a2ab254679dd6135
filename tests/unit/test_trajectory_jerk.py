"""Jerk limits: the table field, the smoothed timing, the reports, Ruckig.

Oracles: central differences of the sampled motion (derivatives), numerical
quadrature of toppra's s(t) (the moving average), the closed-form time of a
one-joint jerk-limited rest-to-rest move (Ruckig), Franka's published limits
(the table).
"""

from __future__ import annotations

import importlib.util
import math

import numpy as np
import pytest
from scipy.integrate import quad

import sandbox
from sandbox import tables
from sandbox import trajectory as tr
from sandbox.errors import TableError, TrajectoryError
from sandbox.trajectory._jerk import _Smoothed
from tests.tolerances import (
    TRAJ_FD_STEP,
    TRAJ_JERK_FD_RTOL,
    TRAJ_RUCKIG_TIME_ATOL,
    TRAJ_WAYPOINT_ATOL,
)

#: Ruckig is the optional extra "jerk" (in the "test" extra too).
needs_ruckig = pytest.mark.skipif(
    importlib.util.find_spec("ruckig") is None,
    reason='ruckig missing: pip install "dh-sandbox[jerk]"',
)
PANDA = sandbox.load_robot("panda")
UR5 = sandbox.load_robot("ur5")
#: Franka Emika, "Robot and interface specifications", joint-space limits
#: (frankaemika.github.io/docs/control_parameters.html) [rad/s^3].
FRANKA_JERK = [7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0]
#: The brief's bounds on every 1 kHz sample of the jerk-limited plan.
V_BOUND, A_BOUND, J_BOUND = 1.001, 1.01, 1.01


def panda_waypoints(seed: int, m: int = 5, fraction: float = 0.8) -> np.ndarray:
    """Uniform in ``fraction`` of each joint's range around its middle."""
    mid = PANDA.qlim.mean(axis=1)
    half = np.diff(PANDA.qlim, axis=1)[:, 0] / 2
    rng = np.random.default_rng(seed)
    return mid + fraction * half * rng.uniform(-1, 1, (m, PANDA.n))


def usage_at_1khz(traj) -> tuple[float, float, float, bool]:
    """max |qd|/vmax, |qdd|/amax, sampled |jerk|/jmax at 1 kHz; inside qlim."""
    t, q, qd, qdd = traj.sample(1000.0)
    _, jerk = tr.sampled_jerk(t, qdd)
    inside = bool(np.all((q >= PANDA.qlim[:, 0]) & (q <= PANDA.qlim[:, 1])))
    return (
        float(np.max(np.abs(qd) / PANDA.vmax)),
        float(np.max(np.abs(qdd) / PANDA.amax)),
        float(np.max(np.abs(jerk) / PANDA.jmax)),
        inside,
    )


@pytest.fixture(scope="module")
def limited():
    wp = panda_waypoints(0)
    return wp, tr.plan(PANDA, wp, jmax="table"), tr.plan(PANDA, wp)


# -- the table field -------------------------------------------------------------
def test_panda_table_has_frankas_jerk_limits() -> None:
    np.testing.assert_array_equal(PANDA.jmax, FRANKA_JERK)
    assert [lk.jmax for lk in PANDA.links] == FRANKA_JERK
    assert "control_parameters" in PANDA.source


def test_jmax_round_trips_and_converts_declared_units() -> None:
    again = tables.loads(tables.dumps(PANDA))
    assert again == PANDA
    np.testing.assert_array_equal(again.jmax, FRANKA_JERK)
    deg = tables.loads(
        '[units]\nangle = "deg"\n[[links]]\na = 0\nalpha = 0\nd = 0\njmax = 180\n'
    )
    assert deg.jmax[0] == pytest.approx(math.pi, rel=1e-15)
    assert np.all(np.isinf(UR5.jmax))


@pytest.mark.parametrize(
    ("value", "match"),
    [
        ("0.0", r"links\[0\] \(joint 1\).jmax: expected a positive number"),
        ('"fast"', r"links\[0\] \(joint 1\).jmax: expected a number"),
    ],
)
def test_bad_jmax_in_a_table(value: str, match: str) -> None:
    with pytest.raises(TableError, match=match):
        tables.loads(f"[[links]]\na = 0\nalpha = 0\nd = 0\njmax = {value}\n")


@pytest.mark.parametrize(
    ("robot", "jmax", "match"),
    [
        (UR5, "table", r"'UR5' has no jmax in its table .* give jmax"),
        (PANDA, [1.0, 2.0], r"jmax needs 1 or 7 values"),
        (PANDA, -5.0, r"jmax of joint 1 must be positive"),
        (PANDA, "tabel", r"jmax must be numbers, 'table' or None"),
    ],
)
def test_bad_jmax_argument(robot, jmax, match: str) -> None:
    wp = [[0.0] * robot.n, [0.5] * robot.n]
    wp = np.clip(wp, robot.qlim[:, 0], robot.qlim[:, 1])
    with pytest.raises(TrajectoryError, match=match):
        tr.plan(robot, wp, vmax=1.0, amax=1.0, jmax=jmax)


# -- the definition of sampled jerk ----------------------------------------------
def test_sampled_jerk_is_the_finite_difference_of_qdd() -> None:
    t = [0.0, 0.001, 0.002, 0.0025]
    qdd = [[0.0, 1.0], [0.0, 1.0], [15.0, 1.0], [15.0, 0.0]]
    tj, jerk = tr.sampled_jerk(t, qdd)
    np.testing.assert_array_equal(tj, t[1:])
    np.testing.assert_allclose(
        jerk, [[0.0, 0.0], [15000.0, 0.0], [0.0, -2000.0]], rtol=1e-12
    )
    with pytest.raises(TrajectoryError, match=r"must increase strictly"):
        tr.sampled_jerk([0.0, 0.0], [[1.0], [2.0]])


# -- the smoothed timing ---------------------------------------------------------
def test_moving_average_equals_the_quadrature_of_toppras_s(limited) -> None:
    _, traj, raw = limited
    base = raw._pieces[0]
    sm = _Smoothed.of(base, 0.05, 0.0)  # a wide window, to see the average
    T = float(base.ts[-1])

    def s_of(u: float) -> float:
        if u <= 0:
            return 0.0
        if u >= T:
            return float(base.grid[-1])
        i = int(np.searchsorted(base.ts, u, side="right") - 1)
        dt = u - base.ts[i]
        return float(base.grid[i] + base.sd[i] * dt + 0.5 * base.us[i] * dt**2)

    times = np.array([0.0, 0.01, 0.7, 1.234, T - 0.01, T + 0.03, T + 0.05])
    want = [quad(s_of, t - 0.05, t, points=base.ts, limit=400)[0] / 0.05 for t in times]
    got = sm.path_state(times)[0]
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)


def test_smoothed_derivatives_match_central_differences(limited) -> None:
    """qd, qdd and jerk of the smoothed piece are the derivatives of its q."""
    _, traj, _ = limited
    piece = traj._pieces[0]
    h = TRAJ_FD_STEP * 100  # the jerk's stencil needs a wider step
    br = piece.breaks
    wide = np.flatnonzero(np.diff(br) > 10 * h)
    pick = np.random.default_rng(3).choice(wide, 40, replace=False)
    t = 0.5 * (br[pick] + br[pick + 1])  # mid-interval: the jerk is smooth
    q, qd, qdd, jerk = piece.evaluate_state(t)
    qp, qdp, qddp, _ = piece.evaluate_state(t + h)
    qm, qdm, qddm, _ = piece.evaluate_state(t - h)
    scale = {
        "qd": PANDA.vmax, "qdd": PANDA.amax, "jerk": PANDA.jmax,
    }  # fmt: skip
    checks = (
        ("qd", qd, (qp - qm) / (2 * h)),
        ("qdd", qdd, (qdp - qdm) / (2 * h)),
        ("jerk", jerk, (qddp - qddm) / (2 * h)),
    )
    for name, got, want in checks:
        err = np.abs(got - want) / scale[name]
        assert np.median(err) < TRAJ_JERK_FD_RTOL, (name, float(np.median(err)))


def test_jerk_limited_plan_respects_every_limit_at_1khz(limited) -> None:
    wp, traj, raw = limited
    rv, ra, rj, inside = usage_at_1khz(traj)
    assert rv <= V_BOUND and ra <= A_BOUND and rj <= J_BOUND, (rv, ra, rj)
    assert inside
    _, _, rj_raw, _ = usage_at_1khz(raw)
    assert rj_raw > 1.5, rj_raw  # toppra alone jumps: the limit is not vacuous
    assert traj.report.within() and traj.sampled_report().within()
    assert raw.duration < traj.duration < 1.01 * raw.duration


def test_jerk_limited_plan_passes_every_waypoint_and_rests_at_the_ends(
    limited,
) -> None:
    wp, traj, _ = limited
    _, q, qd, qdd = traj.at(traj.waypoint_times)
    np.testing.assert_allclose(q, wp, rtol=0, atol=TRAJ_WAYPOINT_ATOL)
    assert np.all(np.diff(traj.waypoint_times) > 0)
    for k in (0, -1):
        np.testing.assert_allclose(qd[k], 0.0, atol=1e-12)
        np.testing.assert_allclose(qdd[k], 0.0, atol=1e-9)
    assert traj.waypoint_times[0] == 0.0
    assert traj.waypoint_times[-1] == pytest.approx(traj.duration, abs=1e-9)


def test_reports_carry_jerk_and_its_definition(limited) -> None:
    _, traj, raw = limited
    rep = traj.sampled_report(1000.0)
    assert (
        "1000 Hz" in rep.jerk_definition and "qdd[k] - qdd[k-1]" in rep.jerk_definition
    )
    assert rep.lines()[0].endswith("max|jerk|/jmax  at t [s]")
    assert len(rep.lines()) == 1 + PANDA.n
    assert "d3q/dt3" in traj.report.jerk_definition
    plain = raw.sampled_report(1000.0)  # no jmax: the peak, without a ratio
    assert plain.jerk_ratio is None and math.isnan(plain.max_jerk_ratio)
    assert "max|jerk| [/s^3]" in plain.lines()[0]
    assert raw.report.jerk_peak is None  # toppra's own check: jerk unbounded


# -- Ruckig ----------------------------------------------------------------------
@needs_ruckig
def test_ruckig_one_joint_move_takes_the_closed_form_time() -> None:
    """Rest to rest over d with cruise: T = d/v + v/a + a/j (jerk-limited)."""
    d = 2.0
    wp = np.zeros((2, 7))
    wp[:, 3] = -1.5
    wp[:, 5] = 1.5
    wp[1, 0] = d
    b = tr.ruckig_stops(PANDA, wp)
    v, a, j = PANDA.vmax[0], PANDA.amax[0], PANDA.jmax[0]
    assert d >= v**2 / a + v * a / j  # long enough to cruise
    assert b.duration == pytest.approx(d / v + v / a + a / j, abs=TRAJ_RUCKIG_TIME_ATOL)
    rep = b.report(1000.0)
    assert rep.max_jerk_ratio <= 1 + 1e-9 and rep.within()


@needs_ruckig
def test_ruckig_rests_at_every_waypoint_and_names_the_extra() -> None:
    wp = panda_waypoints(1, m=4)
    b = tr.ruckig_stops(PANDA, wp)
    _, q, qd, _ = b.at(b.waypoint_times)
    np.testing.assert_allclose(q, wp, rtol=0, atol=1e-9)
    np.testing.assert_allclose(qd, 0.0, atol=1e-9)
    assert b.compute_seconds > 0 and b.kind == "ruckig"
    with pytest.raises(TrajectoryError, match=r"needs jerk limits"):
        tr.ruckig_stops(UR5, [[0.0] * 6, [1.0] * 6], 1.0, 1.0, None)


@needs_ruckig
def test_side_by_side_rows(limited) -> None:
    wp, traj, raw = limited
    rows = tr.jerk_baselines(PANDA, wp, limited=traj)
    assert [r.name for r in rows] == [
        "toppra", "toppra + jerk limit", "ruckig, stop at each waypoint",
    ]  # fmt: skip
    assert rows[0].duration == raw.duration and rows[1].duration == traj.duration
    assert rows[0].report.max_jerk_ratio > 1.5
    assert rows[1].report.within() and rows[2].report.within()
    assert all(r.compute_seconds > 0 for r in rows)


def test_trapezoid_report_reads_its_jumps_as_jump_over_one_sample() -> None:
    """A jump of qdd between two 1 kHz samples reads as jump / 1 ms."""
    wp = [[0, 0, 0, -1.5, 0, 1.5, 0], [1, 0, 0, -1.5, 0, 1.5, 0]]
    cruise = tr.trapezoid(PANDA, wp)  # +a, 0 (cruise), -a: jumps of amax
    rep = cruise.report(1000.0, jmax=PANDA.jmax)
    assert rep.jerk_peak[0] == pytest.approx(PANDA.amax[0] / 1e-3, rel=1e-9)
    assert rep.max_jerk_ratio == pytest.approx(2.0, rel=1e-9)
    wp[1][0] = 0.1  # a triangle: +a straight to -a, twice the jump
    tri = tr.trapezoid(PANDA, wp).report(1000.0)
    assert tri.jerk_peak[0] == pytest.approx(2 * PANDA.amax[0] / 1e-3, rel=1e-9)


@needs_ruckig
def test_ruckig_segment_outside_the_joint_limits_is_refused(monkeypatch) -> None:
    """Ruckig ignores position limits: its extrema are checked here."""
    from types import SimpleNamespace

    from sandbox.trajectory import _ruckig

    real = _ruckig._segment

    def overshooting(*args):
        traj = real(*args)
        extrema = [SimpleNamespace(min=b.min, max=b.max) for b in traj.position_extrema]
        extrema[1].max = 1.9  # joint 2's upper limit is 1.7628 rad
        return SimpleNamespace(duration=traj.duration, position_extrema=extrema)

    monkeypatch.setattr(_ruckig, "_segment", overshooting)
    with pytest.raises(
        TrajectoryError,
        match=r"segment from waypoint 0 to 1 takes joint 2 to \[.*, 1\.9\], outside "
        r"its limits \[-1\.7628, 1\.7628\] \(Ruckig ignores position limits\)",
    ):
        tr.ruckig_stops(PANDA, panda_waypoints(2, m=3))


def test_a_low_jerk_limit_slows_the_plan_down_until_it_fits() -> None:
    """amax / jmax = 67 ms: the window alone cannot do it (prismatic joint 3)."""
    robot = sandbox.load_robot("stanford")
    wp = [
        [0, 0, 0.4, 0, 0, 0],
        [0.5, 0.3, 0.9, 0.2, 0.1, 0],
        [1, -0.2, 0.5, 0.5, -0.4, 0.3],
    ]
    kw = {"vmax": 1.0, "amax": 2.0, "rest_at_reversals": False}
    traj = tr.plan(robot, wp, **kw, jmax=30.0)
    rep = traj.sampled_report(1000.0)
    assert rep.within(), rep.lines()
    assert traj.attempts > 1 and traj.report.margin_a > 0.1  # it slowed down
    assert traj.duration > 1.2 * tr.plan(robot, wp, **kw).duration
