"""``sandbox traj``: output, files, exit codes 0 / 1 / 2."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from sandbox.cli import main

WAYPOINTS_DEG = (
    "q1,q2,q3,q4,q5,q6\n0,-90,90,0,90,0\n45,-60,60,-30,60,20\n90,-90,100,0,90,40\n"
)


@pytest.fixture
def wp_csv(tmp_path):
    path = tmp_path / "wp.csv"
    path.write_text(WAYPOINTS_DEG)
    return path


def test_traj_writes_csv_and_prints_the_comparison(wp_csv, tmp_path, capsys) -> None:
    out = tmp_path / "traj.csv"
    rc = main(
        ["traj", "ur5", str(wp_csv), "--deg", "--vmax", "1.5", "--amax", "3",
         "--rate", "50", "-o", str(out)]
    )  # fmt: skip
    text = capsys.readouterr().out
    assert rc == 0, text
    assert "duration " in text and "max|qd|/vmax" in text
    assert "toppra / quintic = " in text and "toppra / trapezoid = " in text
    assert "(within limits)" in text
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert data.shape[1] == 1 + 3 * 6
    assert data[0, 0] == 0.0 and np.all(np.diff(data[:, 0]) > 0)
    np.testing.assert_allclose(
        data[-1, 1:7], np.radians([90, -90, 100, 0, 90, 40]), atol=1e-12
    )
    assert np.abs(data[:, 7:13]).max() <= 1.5 * (1 + 1e-3)


def test_traj_panda_defaults_to_table_limits_and_plots(tmp_path, capsys) -> None:
    wp = tmp_path / "p.csv"
    wp.write_text(
        "q1,q2,q3,q4,q5,q6,q7\n0,0,0,-1.5,0,1.5,0\n0.5,0.3,0,-2,0.2,1.8,0.3\n"
    )
    png = tmp_path / "p.png"
    rc = main(["traj", "panda", str(wp), "--plot", str(png), "--baseline", "quintic"])
    text = capsys.readouterr().out
    assert rc == 0, text
    assert "toppra / quintic" in text and "trapezoid" not in text
    assert png.stat().st_size > 1000


PANDA_WP = "q1,q2,q3,q4,q5,q6,q7\n0,0,0,-1.5,0,1.5,0\n0.5,0.3,0,-2,0.2,1.8,0.3\n"


def test_traj_panda_uses_the_tables_jerk_limits(tmp_path, capsys) -> None:
    """Franka's jmax by default, checked at 1 kHz; the file read back agrees."""
    wp = tmp_path / "p.csv"
    wp.write_text(PANDA_WP)
    out = tmp_path / "t.csv"
    rc = main(["traj", "panda", str(wp), "--rate", "1000", "-o", str(out)])
    text = capsys.readouterr().out
    assert rc == 0, text
    assert "jmax = [7500 rad/s^3, 3750 rad/s^3" in text
    assert "smoothed for jerk: window(s) " in text
    assert "max|jerk|/jmax" in text  # the jerk column of the usage table
    assert "side by side at 1000 Hz" in text
    for row in ("toppra  ", "toppra + jerk limit", "ruckig, stop at each waypoint"):
        assert f"  {row}" in text, row
    assert "jerk at 1000 Hz samples: max |jerk|/jmax = " in text
    assert "(qdd[k] - qdd[k-1]) / (t[k] - t[k-1])" in text
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    t, qdd = data[:, 0], data[:, 15:22]
    jerk = np.diff(qdd, axis=0) / np.diff(t)[:, None]
    jmax = np.array([7500, 3750, 5000, 6250, 7500, 10000, 10000.0])
    assert np.abs(jerk / jmax).max() <= 1.01
    vmax = np.array([2.175] * 4 + [2.61] * 3)
    assert np.abs(data[:, 8:15] / vmax).max() <= 1.001


def test_traj_jmax_flag_and_ruckig_missing(wp_csv, capsys, monkeypatch) -> None:
    args = ["traj", "ur5", str(wp_csv), "--deg", "--vmax", "1", "--amax", "2"]
    rc = main([*args, "--jmax", "40"])
    text = capsys.readouterr().out
    assert rc == 0, text
    assert "jmax = 40 rad/s^3" in text and "max |jerk|/jmax = " in text
    monkeypatch.setitem(sys.modules, "ruckig", None)  # as if not installed
    rc = main([*args, "--jmax", "40"])
    assert rc == 0
    hint = 'needs the optional package ruckig: pip install "dh-sandbox[jerk]"'
    assert f"skipped: the Ruckig baseline {hint}" in capsys.readouterr().out
    rc = main([*args, "--jmax", "40", "--baseline", "ruckig"])
    err = capsys.readouterr().err
    assert rc == 2 and 'pip install "dh-sandbox[jerk]"' in err
    assert err.count("\n") == 1


def test_traj_encoder_columns(wp_csv, tmp_path) -> None:
    out = tmp_path / "t.csv"
    rc = main(
        ["traj", "ur5", str(wp_csv), "--deg", "--vmax", "1", "--amax", "2", "-o",
         str(out), "--counts-per-rev", "4096", "--gear-ratio", "100", "--out-deg"]
    )  # fmt: skip
    assert rc == 0
    header = out.read_text().splitlines()[0].split(",")
    assert header[-1] == "enc6" and len(header) == 1 + 4 * 6
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    np.testing.assert_allclose(data[-1, 1:7], [90, -90, 100, 0, 90, 40], atol=1e-9)
    np.testing.assert_array_equal(
        data[-1, -6:],
        np.rint(np.radians([90, -90, 100, 0, 90, 40]) * 409600 / (2 * np.pi)),
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--amax", "3"], "has no vmax in its table"),
        (["--vmax", "1", "2", "--amax", "3"], "vmax needs 1 or 6 values"),
        (["--vmax", "1", "--amax", "3", "--rate", "0"], "--rate must be a positive"),
        (["--vmax", "1", "--amax", "3", "--counts-per-rev", "-5"], "--counts-per-rev"),
        (["--vmax", "1", "--amax", "3", "--jmax", "0"], "jmax of joint 1 must be"),
        (["--vmax", "1", "--amax", "3", "--jmax", "1", "2"], "jmax needs 1 or 6"),
        (
            ["--vmax", "1", "--amax", "3", "--baseline", "ruckig"],
            "--baseline ruckig needs jerk limits: give --jmax",
        ),
    ],
)
def test_traj_bad_input_exits_2(wp_csv, capsys, args, message) -> None:
    rc = main(["traj", "ur5", str(wp_csv), "--deg", *args])
    err = capsys.readouterr().err
    assert rc == 2
    assert message in err and err.count("\n") == 1


def test_traj_waypoint_outside_limits_exits_2(wp_csv, capsys) -> None:
    rc = main(["traj", "ur5", str(wp_csv), "--vmax", "1", "--amax", "1"])  # no --deg
    err = capsys.readouterr().err
    assert rc == 2
    assert "waypoint 0, joint 2 (q2) = -90 is outside its limits" in err
    assert "degrees given as radians?" in err


def test_traj_exits_1_when_written_samples_exceed(wp_csv, capsys, monkeypatch) -> None:
    from sandbox import trajectory as tr

    real = tr.Trajectory.sample

    def too_fast(self, rate=100.0):
        t, q, qd, qdd = real(self, rate)
        return t, q, qd * 1.01, qdd

    monkeypatch.setattr(tr.Trajectory, "sample", too_fast)
    rc = main(["traj", "ur5", str(wp_csv), "--deg", "--vmax", "1", "--amax", "2"])
    assert rc == 1
    assert "(LIMITS EXCEEDED)" in capsys.readouterr().out
