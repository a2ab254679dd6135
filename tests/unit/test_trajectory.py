"""Unit tests of sandbox.trajectory: gates and their messages, baselines, CSV."""

from __future__ import annotations

import logging
import math

import numpy as np
import pytest

import sandbox
from sandbox import trajectory as tr
from sandbox.errors import TrajectoryError
from sandbox.trajectory._toppra import Stretch, toppra_failure
from sandbox.units import EncoderConverter
from tests.tolerances import TRAJ_WAYPOINT_ATOL

UR5 = sandbox.load_robot("ur5")
PANDA = sandbox.load_robot("panda")
LIM = {"vmax": 1.0, "amax": 2.0}


def wp_ur5(m: int = 4, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-2.0, 2.0, (m, 6))


# -- waypoint gate ---------------------------------------------------------------
@pytest.mark.parametrize(
    ("waypoints", "match"),
    [
        ([[0.0] * 6], r"at least 2 waypoints, got 1"),
        ([[0.0] * 5, [1.0] * 5], r"need shape \(m, 6\), got \(2, 5\)"),
        ([[0.0] * 6, [0.0, math.nan, 0, 0, 0, 0]], r"waypoint 1, joint 2 \(q2\)"),
        ([[0.0] * 6, [0.0, 0, 0, 0, 0, 7.0]], r"waypoint 1, joint 6 \(q6\) = 7 is "),
        ([[0.0] * 6, [0.0] * 6, [1.0] * 6], r"waypoints 0 and 1 are equal"),
        ([["a"] * 6, [0.0] * 6], r"must be numbers"),
    ],
)
def test_waypoint_errors(waypoints: list, match: str) -> None:
    with pytest.raises(TrajectoryError, match=match):
        tr.plan(UR5, waypoints, **LIM)


def test_waypoint_outside_limits_names_joint_and_hints_degrees() -> None:
    wp = [[0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0], [0.0, 0.0, 0.0, -90.0, 0.0, 90.0, 0.0]]
    with pytest.raises(
        TrajectoryError, match=r"waypoint 1, joint 4 \(q4\) = -90 .*degrees given"
    ):
        tr.plan(PANDA, wp)


# -- limit gate ------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"vmax": [1.0, 2.0], "amax": 1.0}, r"vmax needs 1 or 6 values .* got 2"),
        ({"vmax": 1.0, "amax": -1.0}, r"amax of joint 1 must be positive"),
        ({"vmax": [1, 1, 0, 1, 1, 1], "amax": 1.0}, r"vmax of joint 3 must be"),
        ({"vmax": math.inf, "amax": 1.0}, r"vmax of joint 1 must be positive and"),
        ({"vmax": "fast", "amax": 1.0}, r"vmax must be numbers"),
        ({"amax": 1.0}, r"'UR5' has no vmax in its table .* give vmax"),
    ],
)
def test_limit_errors(kw: dict, match: str) -> None:
    with pytest.raises(TrajectoryError, match=match):
        tr.plan(UR5, wp_ur5(), **kw)


def test_table_limits_are_the_default_for_panda() -> None:
    vmax, amax = tr.check_limits(PANDA)
    np.testing.assert_array_equal(vmax, PANDA.vmax)
    np.testing.assert_array_equal(amax, PANDA.amax)


def test_bad_plan_settings() -> None:
    with pytest.raises(TrajectoryError, match=r"grid_per_segment must be a positive"):
        tr.plan(UR5, wp_ur5(), **LIM, grid_per_segment=0)
    with pytest.raises(TrajectoryError, match=r"margin_a must be in \[0, 0.5\)"):
        tr.plan(UR5, wp_ur5(), **LIM, margin_a=0.7)


def test_rate_must_be_positive() -> None:
    traj = tr.plan(UR5, wp_ur5(2), **LIM)
    with pytest.raises(TrajectoryError, match=r"rate must be a positive number"):
        traj.sample(0.0)


def test_spline_leaving_joint_limits_is_named() -> None:
    # Panda joint 4 lives in [-3.0718, -0.0698]: rising to the upper limit and
    # then staying there makes the C2 spline overshoot just after the waypoint.
    hi = -0.0698
    wp = np.zeros((3, 7))
    wp[:, 5] = 1.5
    wp[:, 3] = [-1.5, hi, hi]
    wp[:, 0] = [0.0, 1.0, 2.0]
    with pytest.raises(
        TrajectoryError,
        match=r"leaves the limits of joint 4 between waypoints 1 and 2 \(q4 = ",
    ):
        tr.plan(PANDA, wp)
    tr.plan(PANDA, wp, check_qlim=False)  # allowed when asked for


def test_toppra_failure_becomes_trajectory_error(monkeypatch, caplog) -> None:
    """toppra's failure (None plus a log warning) is a TrajectoryError, quietly."""
    from sandbox.trajectory._toppra import import_toppra

    algo = import_toppra().algorithm  # without pulling in matplotlib.pyplot

    def failing(self, sd_start, sd_end, return_data=False):
        logging.getLogger(
            "toppra.algorithm.reachabilitybased.reachability_algorithm"
        ).warning("The initial velocity is not controllable.")
        K = np.zeros((len(self.gridpoints), 2))
        K[:7] = np.nan
        self.problem_data.K = K
        self.problem_data.return_code = (
            algo.ParameterizationReturnCode.FailUncontrollable
        )

    monkeypatch.setattr(algo.TOPPRA, "compute_parameterization", failing)
    caplog.set_level(logging.DEBUG)
    with pytest.raises(
        TrajectoryError,
        match=r"toppra could not parameterize the path .*FailUncontrollable.*: no "
        r"path velocity .* at grid point 6 of \d+ \(path position .*between "
        r"waypoints 0 and 1\)",
    ):
        tr.plan(UR5, wp_ur5(3), **LIM)
    warned = [
        r
        for r in caplog.records
        if r.name.startswith("toppra") and r.levelno >= logging.WARNING
    ]
    assert not warned


def test_zero_path_velocity_is_an_error() -> None:
    """Tiny limits: toppra 'succeeds' with sd = 0 inside the path (it stalls)."""
    with pytest.raises(
        TrajectoryError, match=r"zero path velocity at grid point \d+ of \d+"
    ):
        tr.plan(UR5, [[0.0] * 6, [1.0] * 6], vmax=1e-30, amax=1e-30)


def test_failure_message_names_where() -> None:
    class Data:
        return_code = "FailUncontrollable"
        K = np.array([[0.0, 1.0], [np.nan, np.nan], [0.0, 1.0]])

    grid = np.array([0.0, 0.5, 1.0])
    err = toppra_failure(Data(), grid, Stretch(0, np.array([0.0, 1.0]), None))
    assert isinstance(err, TrajectoryError)
    assert "at grid point 1 of 3 (path position 0.5, between waypoints 0 and 1)" in (
        str(err)
    )


# -- planning basics ---------------------------------------------------------------
def test_straight_line_equals_the_trapezoid() -> None:
    """On a straight joint line toppra's optimum is the synchronised trapezoid."""
    wp = [[0.0] * 6, [1.0, -1.0, 1.0, 0.0, 0.5, 0.0]]
    traj = tr.plan(UR5, wp, **LIM)
    base = tr.trapezoid(UR5, wp, **LIM)
    assert base.duration == pytest.approx(1.5)  # 1/1 + 1/2 (V + A/V)
    # Margins (0.05% v, 0.2% a) and the grid cost at most 0.2% here.
    assert base.duration <= traj.duration <= base.duration * 1.002


def test_rest_and_waypoints_and_report() -> None:
    wp = wp_ur5(5)
    traj = tr.plan(UR5, wp, **LIM)
    t, q, qd, qdd = traj.sample(200.0)
    assert t[0] == 0.0 and t[-1] == traj.duration
    np.testing.assert_allclose(qd[[0, -1]], 0.0, atol=1e-12)
    _, q_wp, _, _ = traj.at(traj.waypoint_times)
    np.testing.assert_allclose(q_wp, wp, rtol=0, atol=TRAJ_WAYPOINT_ATOL)
    assert np.all(np.diff(traj.waypoint_times) > 0)
    rep = traj.report
    assert rep.within()
    assert rep.vel_ratio.shape == (6,) and rep.acc_time.shape == (6,)
    assert 0.99 < rep.optimality <= 1.0
    assert len(rep.lines()) == 7
    assert traj.toppra_seconds <= traj.plan_seconds


def test_sample_times_end_exactly() -> None:
    t = tr.sample_times(1.005, 100.0)
    assert t[-1] == 1.005 and t[-2] == pytest.approx(1.0)
    t = tr.sample_times(1.0, 100.0)
    assert t.size == 101 and t[-1] == 1.0


def test_at_clips_to_the_duration() -> None:
    traj = tr.plan(UR5, wp_ur5(3), **LIM)
    t, q, _, _ = traj.at([-1.0, traj.duration + 5])
    np.testing.assert_allclose(q, traj.waypoints[[0, -1]], atol=TRAJ_WAYPOINT_ATOL)
    assert t[0] == 0.0 and t[1] == traj.duration


# -- baselines -------------------------------------------------------------------
def test_quintic_segment_duration_is_the_binding_limit() -> None:
    wp = [[0.0] * 6, [1.0, 0.5, 0, 0, 0, 0]]
    # velocity-bound: 15/8 * 1 / 1 = 1.875 > sqrt(10/sqrt(3) * 1 / 10)
    b = tr.quintic(UR5, wp, vmax=1.0, amax=10.0)
    assert b.duration == pytest.approx(15 / 8)
    rep = b.report(rate=10000.0)
    assert rep.vel_ratio[0] == pytest.approx(1.0, abs=1e-9)
    assert rep.vel_ratio[1] == pytest.approx(0.5, abs=1e-9)
    # acceleration-bound
    b = tr.quintic(UR5, wp, vmax=100.0, amax=1.0)
    assert b.duration == pytest.approx(math.sqrt(10 / math.sqrt(3)))
    assert b.report(rate=10000.0).acc_ratio[0] == pytest.approx(1.0, abs=1e-9)


def test_trapezoid_cruise_and_triangle() -> None:
    wp = [[0.0] * 6, [2.0, 0, 0, 0, 0, 0]]
    b = tr.trapezoid(UR5, wp, vmax=1.0, amax=1.0)  # V = 2, A = 2: cruise
    assert b.duration == pytest.approx(3.0)
    rep = b.report()
    assert rep.max_vel_ratio == pytest.approx(1.0, abs=1e-9)
    assert rep.max_acc_ratio == pytest.approx(1.0, abs=1e-9)
    b = tr.trapezoid(UR5, wp, vmax=10.0, amax=1.0)  # triangle: 2 sqrt(2)
    assert b.duration == pytest.approx(2 * math.sqrt(2))
    assert b.report().max_vel_ratio == pytest.approx(math.sqrt(2) / 10, abs=1e-9)


@pytest.mark.parametrize("kind", ["quintic", "trapezoid"])
def test_baselines_stop_at_every_waypoint(kind: str) -> None:
    wp = wp_ur5(4)
    b = getattr(tr, kind)(UR5, wp, **LIM)
    t, q, qd, _ = b.at(b.waypoint_times)
    np.testing.assert_allclose(q, wp, atol=1e-12)
    np.testing.assert_allclose(qd, 0.0, atol=1e-12)
    assert b.report().within(vel_tol=1e-9, acc_tol=1e-9)
    # q continuous, qd from a finite difference
    t, q, qd, _ = b.sample(1000.0)
    h = 1e-6
    _, qp, _, _ = b.at(t[1:-1] + h)
    _, qm, _, _ = b.at(t[1:-1] - h)
    np.testing.assert_allclose((qp - qm) / (2 * h), qd[1:-1], atol=1e-5)


# -- CSV -------------------------------------------------------------------------
def test_csv_round_trip_and_contract_header(tmp_path) -> None:
    path = tmp_path / "wp.csv"
    path.write_text("q1,q2,q3,q4,q5,q6\n0,0,0,0,0,0\n\n90,-45,0,0,0,10\n")
    wp = tr.read_waypoints(path, UR5, deg=True)
    np.testing.assert_allclose(wp[1, :2], [math.pi / 2, -math.pi / 4])
    traj = tr.plan(UR5, wp, **LIM)
    out = tr.write_csv(tmp_path / "traj.csv", UR5, *traj.sample(50.0))
    lines = out.read_text().splitlines()
    assert lines[0] == ",".join(
        ["t"] + [f"{p}{j}" for p in ("q", "qd", "qdd") for j in range(1, 7)]
    )
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    t, q, qd, qdd = traj.sample(50.0)
    np.testing.assert_array_equal(data[:, 0], t)
    np.testing.assert_array_equal(data[:, 1:7], q)
    np.testing.assert_array_equal(data[:, 13:19], qdd)


def test_csv_degrees_and_encoder_counts(tmp_path) -> None:
    robot = sandbox.load_robot("stanford")  # joint 3 prismatic
    lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
    wp = np.stack([lo + 0.3 * (hi - lo), lo + 0.6 * (hi - lo)])
    traj = tr.plan(robot, wp, vmax=1.0, amax=2.0)
    t, q, qd, qdd = traj.sample(20.0)
    enc = EncoderConverter(
        counts_per_rev=4096, gear_ratio=100, lead=[np.nan, np.nan, 0.01] + [np.nan] * 3
    )
    out = tr.write_csv(tmp_path / "t.csv", robot, t, q, qd, qdd, deg=True, encoder=enc)
    header = out.read_text().splitlines()[0].split(",")
    assert header[-6:] == [f"enc{j}" for j in range(1, 7)]
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    np.testing.assert_allclose(data[:, 1], np.degrees(q[:, 0]), rtol=1e-14)
    np.testing.assert_allclose(data[:, 3], q[:, 2], rtol=0)  # prismatic stays m
    np.testing.assert_allclose(data[:, 8], np.degrees(qd[:, 1]), rtol=1e-14)
    np.testing.assert_array_equal(data[:, -6:], enc.counts_from_q(q))


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("", r"empty file; expected a header row q1,q2,q3,q4,q5,q6"),
        ("q1,q2,q3\n1,2,3\n", r"line 1: expected the header q1,q2,q3,q4,q5,q6"),
        ("q1,q2,q3,q4,q5,q6\n0,0,0,0,0\n", r"line 2: expected 6 values, got 5"),
        ("q1,q2,q3,q4,q5,q6\n0,0,0,0,0,0\n0,0,x,0,0,0\n", r"line 3, column q3: .*'x'"),
        ("q1,q2,q3,q4,q5,q6\n0,0,0,nan,0,0\n", r"line 2, column q4: expected a fin"),
    ],
)
def test_csv_errors_name_file_line_column(tmp_path, text: str, match: str) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(TrajectoryError, match=r"bad\.csv.*" + match):
        tr.read_waypoints(path, UR5)


def test_csv_missing_file(tmp_path) -> None:
    with pytest.raises(TrajectoryError, match=r"cannot read waypoints file .*nope"):
        tr.read_waypoints(tmp_path / "nope.csv", UR5)


def test_write_csv_checks_shapes(tmp_path) -> None:
    with pytest.raises(TrajectoryError, match=r"qd needs shape \(2, 6\), got \(2, 5\)"):
        tr.write_csv(
            tmp_path / "x.csv", UR5, [0, 1], np.zeros((2, 6)), np.zeros((2, 5)),
            np.zeros((2, 6)),
        )  # fmt: skip


def test_bench_cases_run() -> None:
    cases = tr.bench_cases(quick=True)
    names = [n for n, _, _ in cases]
    assert names == [
        "plan/m=5/grid=40",
        "toppra/m=5/grid=40",
        "toppra first solve/m=5/grid=40",
        f"plan/m=5/grid={tr.GRID_PER_SEGMENT}",
        f"toppra/m=5/grid={tr.GRID_PER_SEGMENT}",
    ]
    by_name = {n: (fn, notes) for n, fn, notes in cases}
    traj = by_name[f"plan/m=5/grid={tr.GRID_PER_SEGMENT}"][0]()
    assert traj.report.within() and traj.attempts == 1
    sd, _ = by_name[f"toppra/m=5/grid={tr.GRID_PER_SEGMENT}"][0]()
    # like for like: the same grid, and the same answer as plan's toppra call
    assert sd is not None and sd.size == traj.grid_size
    np.testing.assert_allclose(sd, traj._pieces[0].sd, rtol=0, atol=1e-12)
    notes = by_name[f"plan/m=5/grid={tr.GRID_PER_SEGMENT}"][1]
    assert notes["plans"] == 1 and notes["grid points"] == "641 (160/segment)"
    assert notes["outside toppra"]().endswith(" ms")


def test_bench_toppra_case_replays_every_plan_made() -> None:
    # grid=40 is raised to 60 intervals per segment (GRID_MIN) and samples
    # exceed vmax between its grid points, so plan re-plans; the toppra case
    # makes the same two solves and ends with plan's answer.
    by_name = {n: (fn, notes) for n, fn, notes in tr.bench_cases(quick=True)}
    traj = by_name["plan/m=5/grid=40"][0]()
    log = traj._attempt_log
    assert traj.attempts == len(log) == 2 and traj.report.within()
    assert log[0][:3] == (40, tr.MARGIN_V, tr.MARGIN_A) and log[1][0] == 80
    assert log[0][3] > 1 + tr.VEL_TOL  # why it re-planned
    assert log[1][1:] == (
        traj.report.margin_v,
        traj.report.margin_a,
        traj.report.max_vel_ratio,
        traj.report.max_acc_ratio,
    )
    sd, _ = by_name["toppra/m=5/grid=40"][0]()
    assert sd.size == traj.grid_size == 321
    np.testing.assert_allclose(sd, traj._pieces[0].sd, rtol=0, atol=1e-12)
    first, _ = by_name["toppra first solve/m=5/grid=40"][0]()
    assert first.size == 241
    notes = by_name["plan/m=5/grid=40"][1]
    assert notes["plans"] == 2
    assert notes["grid points"] == "241 (60/segment) + 321 (80/segment)"
    assert "first plan reached 1.00" in notes["re-planned"]
    assert by_name["toppra/m=5/grid=40"][1]["grid points"] == notes["grid points"]


def test_attempt_log_of_a_one_plan_trajectory() -> None:
    traj = tr.plan(UR5, wp_ur5(3), **LIM)
    assert traj.attempts == len(traj._attempt_log) == 1
    k, mv, ma, rv, ra = traj._attempt_log[0]
    assert (k, mv, ma) == (tr.GRID_PER_SEGMENT, tr.MARGIN_V, tr.MARGIN_A)
    assert (rv, ra) == (traj.report.max_vel_ratio, traj.report.max_acc_ratio)


def test_rest_where_the_binding_joint_reverses() -> None:
    # Joint 1 binds both segments and reverses at waypoint 1; joint 2 does not.
    wp = [
        [0.0] * 6,
        [2.0, 0.5, 0, 0, 0, 0],
        [0.5, 1.0, 0, 0, 0, 0],
        [1.5, 1.2, 0, 0, 0, 0],
    ]
    traj = tr.plan(UR5, wp, **LIM)
    assert traj.rests == (0, 1, 2, 3)
    _, _, qd, _ = traj.at(traj.waypoint_times)
    np.testing.assert_allclose(qd, 0.0, atol=1e-12)
    # Without rests one spline carries joint 1 past its extreme: slower here.
    smooth = tr.plan(UR5, wp, **LIM, rest_at_reversals=False)
    assert smooth.rests == (0, 3)
    _, _, qd, _ = smooth.at(smooth.waypoint_times[1:-1])
    assert np.abs(qd).max() > 0.1
    assert smooth.duration > traj.duration
    _, q, _, _ = smooth.sample(1000.0)
    assert q[:, 0].max() > 2.0 + 1e-3  # overshoot past the waypoint value


def test_import_leaves_pyplot_alone() -> None:
    """toppra imports matplotlib.pyplot; the sandbox keeps it out, even planning."""
    import subprocess
    import sys

    code = (
        "import sys, sandbox.trajectory as tr, sandbox.cli.traj, sandbox; "
        "print('matplotlib.pyplot' in sys.modules, 'toppra' in sys.modules); "
        "tr.plan(sandbox.load_robot('ur5'), [[0.0] * 6, [1.0] * 6], 1.0, 1.0); "
        "print('matplotlib.pyplot' in sys.modules, 'toppra' in sys.modules)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.split()
    assert out == ["False", "False", "False", "True"]


def test_values_are_frozen() -> None:
    traj = tr.plan(UR5, wp_ur5(3), **LIM)
    with pytest.raises(AttributeError):
        traj.duration = 1.0  # type: ignore[misc]
    with pytest.raises(ValueError, match="read-only"):
        traj.waypoints[0, 0] = 1.0
    base = tr.trapezoid(UR5, wp_ur5(3), **LIM)
    with pytest.raises(ValueError, match="read-only"):
        base.segment_durations[0] = 0.0


def test_toppra_solves_rerun_the_plans_solves() -> None:
    traj = tr.plan(UR5, wp_ur5(3), **LIM, rest_at_reversals=False)
    solves = tr.toppra_solves(traj)
    assert len(solves) == traj.attempts
    sd, _ = solves[-1]()
    np.testing.assert_allclose(sd, traj._pieces[0].sd, rtol=0, atol=1e-12)
    assert solves[-1].grid.size == traj.grid_size
    # several rest-to-rest pieces: no single spline to re-run
    rests = tr.plan(
        UR5, [[0.0] * 6, [2.0, 0.5, 0, 0, 0, 0], [0.5, 1.0, 0, 0, 0, 0]], **LIM
    )
    assert len(rests.rests) == 3
    with pytest.raises(TrajectoryError, match="planned as one piece"):
        tr.toppra_solves(rests)
