"""``sandbox traj``: a toppra trajectory through waypoints from a CSV file."""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from sandbox.cli._common import add_robot, check_suffix, format_q, robot_from
from sandbox.errors import SandboxError
from sandbox.units import EncoderConverter, deg_from_rad


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "traj",
        help="time-optimal trajectory through waypoints (toppra), CSV and plot",
        description="Read waypoints (CSV with a header q1..qn; radians and metres, "
        "or degrees for revolute joints with --deg), plan a rest-to-rest "
        "trajectory through every one of them with toppra under per-joint "
        "velocity and acceleration limits (and jerk limits: --jmax, or the "
        "table's jmax), check the limits at dense samples, "
        "compare with stopping at every waypoint (quintic and trapezoidal "
        "baselines; with jerk limits also toppra without them and Ruckig "
        "stopping at every waypoint), and optionally write the samples as CSV "
        "(columns t,q1..qn,qd1..qdn,qdd1..qddn, SI units) and a plot.",
        epilog="Exit codes: 0 success, 1 the written samples exceed the limits "
        "(jerk: at the check rate), "
        "2 bad input (unreadable CSV, waypoints outside the joint limits, missing "
        "or bad limits, a path toppra cannot parameterize).",
    )
    add_robot(p)
    p.add_argument("waypoints", metavar="WAYPOINTS.csv", help="waypoint CSV file")
    p.add_argument(
        "--deg", action="store_true", help="revolute waypoint columns are in degrees"
    )
    _add_limit_options(p)
    _add_output_options(p)
    p.add_argument(
        "--baseline",
        choices=("quintic", "trapezoid", "ruckig"),
        help="compare with this baseline only (default: all; ruckig needs "
        'jerk limits and pip install "dh-sandbox[jerk]")',
    )
    p.add_argument(
        "--no-rests",
        action="store_true",
        help="one spline through all waypoints, no rest where a joint reverses",
    )
    _add_view_options(p)
    p.set_defaults(func=run)


def _add_limit_options(p: argparse.ArgumentParser) -> None:
    """--vmax, --amax, --jmax and --rate: what the plan must keep, and where."""
    p.add_argument(
        "--vmax",
        type=float,
        nargs="+",
        metavar="V",
        help="velocity limits: one for all joints or n values (rad/s, m/s); "
        "default the table's",
    )
    p.add_argument(
        "--amax",
        type=float,
        nargs="+",
        metavar="A",
        help="acceleration limits: one or n values (rad/s^2, m/s^2); default "
        "the table's",
    )
    p.add_argument(
        "--jmax",
        type=float,
        nargs="+",
        metavar="J",
        help="jerk limits: one or n values (rad/s^3, m/s^3); default the "
        "table's jmax if it has one for every joint, else no jerk limit",
    )
    p.add_argument(
        "--rate",
        type=float,
        metavar="HZ",
        help="sample rate of the written samples (100) and of the jerk check "
        "(1000 when not given: a 1 kHz controller)",
    )


def _add_output_options(p: argparse.ArgumentParser) -> None:
    """-o with its units and encoder columns, and --plot: what is written."""
    p.add_argument("-o", "--output", metavar="traj.csv", help="write the samples")
    p.add_argument(
        "--out-deg",
        action="store_true",
        help="write revolute columns in deg, deg/s, deg/s^2 (same column names)",
    )
    p.add_argument(
        "--counts-per-rev",
        type=float,
        metavar="N",
        help="append encoder-count columns enc1..encn (counts per motor turn)",
    )
    p.add_argument(
        "--gear-ratio",
        type=float,
        default=1.0,
        metavar="G",
        help="motor turns per joint turn, for the counts (1)",
    )
    p.add_argument(
        "--lead",
        type=float,
        metavar="L",
        help="metres per motor turn of prismatic joints, for the counts",
    )
    p.add_argument("--plot", metavar="FILE.png", help="plot q, qd, qdd to a PNG")


def _add_view_options(p: argparse.ArgumentParser) -> None:
    """--html, --gui (with --screenshot/--frames) and --video: watch it move."""
    from sandbox.cli.teach import add_gui_options

    p.add_argument(
        "--html",
        metavar="FILE.html",
        help="write an interactive 3D page of the motion (plotly, works offline: "
        'time slider, play/pause); needs pip install "dh-sandbox[interactive]"',
    )
    p.add_argument(
        "--gui",
        action="store_true",
        help="play the trajectory at real time in PyBullet's GUI (needs a display)",
    )
    p.add_argument(
        "--video",
        metavar="FILE.gif",
        help="write a GIF of the motion at real time (PyBullet's TinyRenderer, "
        "no display needed)",
    )
    add_gui_options(p)


def _check_views(args: argparse.Namespace) -> None:
    """Refuse bad view options before planning (no plotly, no display)."""
    from sandbox.cli.teach import check_gui_options

    if (args.screenshot is not None or args.frames is not None) and not args.gui:
        raise SandboxError("--screenshot/--frames are for the GUI: add --gui")
    check_gui_options(args)
    if args.video is not None:
        check_suffix("--video", args.video, ".gif")
    if args.html is not None:
        from sandbox.interactive import require_plotly

        check_suffix("--html", args.html, ".html")
        require_plotly("sandbox traj --html")
    if args.gui:
        from sandbox.interactive import require_display

        require_display("traj")


def _views(args: argparse.Namespace, robot, t: np.ndarray, q: np.ndarray) -> None:
    """Write the page and the GIF, then play in the GUI, as asked."""
    if args.html is None and args.video is None and not args.gui:
        return
    import sandbox.interactive as view

    if args.html is not None:
        print(f"wrote {view.trajectory_page(robot, t, q, args.html)}")
    if args.video is not None:
        print(f"wrote {view.video(robot, t, q, args.video)}")
    if args.gui:
        print("playing in PyBullet's GUI (looping); close the window to quit")
        sys.stdout.flush()
        shot = view.play(robot, t, q, frames=args.frames, screenshot=args.screenshot)
        if shot is not None:
            print(f"wrote {shot}")


def _limits(values: list[float] | None) -> float | list[float] | None:
    if values is None:
        return None
    return values[0] if len(values) == 1 else values


def _encoder(
    args: argparse.Namespace, prismatic: np.ndarray
) -> EncoderConverter | None:
    if args.counts_per_rev is None:
        return None
    if not (math.isfinite(args.counts_per_rev) and args.counts_per_rev > 0):
        raise SandboxError(
            f"--counts-per-rev must be positive, got {args.counts_per_rev}"
        )
    if not (math.isfinite(args.gear_ratio) and args.gear_ratio > 0):
        raise SandboxError(f"--gear-ratio must be positive, got {args.gear_ratio}")
    if prismatic.any() and args.lead is None:
        raise SandboxError("the robot has prismatic joints: give --lead (m per turn)")
    if args.lead is not None and not (math.isfinite(args.lead) and args.lead > 0):
        raise SandboxError(f"--lead must be positive, got {args.lead}")
    lead = np.where(prismatic, args.lead if args.lead else np.nan, np.nan)
    return EncoderConverter(
        counts_per_rev=args.counts_per_rev, gear_ratio=args.gear_ratio, lead=lead
    )


def _fmt_limits(robot, values: np.ndarray, unit: str) -> str:
    """``1.5 rad/s (85.9 deg/s) for all joints`` or the list."""
    rot, lin = f"rad/{unit}", f"m/{unit}"
    if np.all(values == values[0]) and not robot.is_prismatic.any():
        deg = float(deg_from_rad(values[0]))
        return f"{values[0]:g} {rot} ({deg:.1f} deg/{unit}) for all joints"
    shown = [
        f"{v:g} {lin if p else rot}"
        for v, p in zip(values, robot.is_prismatic, strict=True)
    ]
    return "[" + ", ".join(shown) + "]"


def _jerk_limit(args: argparse.Namespace, robot) -> float | list[float] | None:
    """--jmax, else the table's jmax if every joint has one, else None."""
    if args.jmax is not None:
        return _limits(args.jmax)
    return list(robot.jmax) if np.all(np.isfinite(robot.jmax)) else None


def _print_plan(robot, traj, wp: np.ndarray, source: str) -> None:
    rep = traj.report
    print(f"{robot.name}: {wp.shape[0]} waypoints from {source}")
    print(f"  vmax = {_fmt_limits(robot, traj.vmax, 's')}")
    print(f"  amax = {_fmt_limits(robot, traj.amax, 's^2')}")
    if traj.jmax is not None:
        print(f"  jmax = {_fmt_limits(robot, traj.jmax, 's^3')}")
    how = f"toppra, ConstAccel, {traj.grid_size} grid points"
    if traj.jmax is not None:
        windows = ", ".join(f"{1000 * w:.2f}" for w in traj.windows)
        how += f", smoothed for jerk: window(s) {windows} ms"
    print(
        f"duration {traj.duration:.4f} s  ({how}, {traj.attempts} plan(s), "
        f"{1000 * traj.plan_seconds:.1f} ms)"
    )
    times = " ".join(f"{v:.3f}" for v in traj.waypoint_times)
    print(f"waypoint times [s]: {times}")
    if len(traj.rests) > 2:
        print(
            f"at rest at waypoints {list(traj.rests)} "
            "(the binding joint reverses there)"
        )
    print(f"limit usage at {rep.samples} checked samples:")
    for line in rep.lines():
        print("  " + line)
    if rep.jerk_definition:
        print(f"  ({rep.jerk_definition})")
    print(
        f"margins {100 * rep.margin_v:.2f}% (v) / {100 * rep.margin_a:.2f}% (a): at "
        f"least {100 * rep.optimality:.2f}% of toppra's optimum on this path"
    )


def _print_jerk_baselines(
    robot, wp, traj, rate: float, only: str | None, rests: bool
) -> None:
    """toppra unlimited, this plan and Ruckig stopping, at the check rate."""
    from sandbox import trajectory as tr

    if only == "ruckig":
        tr.import_ruckig()  # missing extra: exit 2, naming it
    rows = tr.jerk_baselines(
        robot, wp, traj.vmax, traj.amax, traj.jmax, rate=rate,
        rest_at_reversals=rests, limited=traj,
    )  # fmt: skip
    if only == "ruckig":
        rows = [rows[0], rows[2]]
    print(f"side by side at {rate:g} Hz (peak usage of each limit, all joints):")
    print(
        f"  {'timing':<31}{'duration [s]':>13}{'|qd|/vmax':>11}{'|qdd|/amax':>12}"
        f"{'|jerk|/jmax':>13}{'compute [ms]':>14}"
    )
    for row in rows:
        if row.report is None:
            print(f"  {row.name:<31} skipped: {row.note}")
            continue
        r = row.report
        print(
            f"  {row.name:<31}{row.duration:>13.4f}{r.max_vel_ratio:>11.4f}"
            f"{r.max_acc_ratio:>12.4f}{r.max_jerk_ratio:>13.4f}"
            f"{1000 * row.compute_seconds:>14.2f}"
        )


def run(args: argparse.Namespace) -> int:
    from sandbox import trajectory as tr

    robot = robot_from(args)
    _check_views(args)
    rate = 100.0 if args.rate is None else args.rate
    check_rate = tr.JERK_RATE if args.rate is None else args.rate
    if not (math.isfinite(rate) and rate > 0):
        raise SandboxError(f"--rate must be a positive number of Hz, got {rate}")
    encoder = _encoder(args, robot.is_prismatic)
    wp = tr.read_waypoints(args.waypoints, robot, deg=args.deg)
    vmax, amax = _limits(args.vmax), _limits(args.amax)
    jmax = _jerk_limit(args, robot)
    if args.baseline == "ruckig" and jmax is None:
        raise SandboxError(
            f"--baseline ruckig needs jerk limits: give --jmax ({robot.name!r} "
            "has no jmax in its table)"
        )
    traj = tr.plan(
        robot, wp, vmax, amax, jmax=jmax, rest_at_reversals=not args.no_rests
    )
    _print_plan(robot, traj, wp, args.waypoints)
    _print_stop_baselines(robot, wp, traj, args.baseline)
    if traj.jmax is not None and args.baseline in (None, "ruckig"):
        _print_jerk_baselines(
            robot, wp, traj, check_rate, args.baseline, not args.no_rests
        )
    t, q, qd, qdd = traj.sample(rate)
    written = tr.limit_usage(t, qd, qdd, traj.vmax, traj.amax)
    checked = traj.sampled_report(check_rate)
    ok = written.within() and checked.within()
    if args.output:
        path = tr.write_csv(
            args.output, robot, t, q, qd, qdd, deg=args.out_deg, encoder=encoder
        )
        print(f"wrote {path} ({t.size} samples at {rate:g} Hz)")
    if args.plot:
        _plot(args.plot, robot, traj, (t, q, qd, qdd))
    _print_checks(checked, written, traj, check_rate, ok)
    print(f"end q = {format_q(robot, q[-1])}")
    _views(args, robot, t, q)
    return 0 if ok else 1


def _print_stop_baselines(robot, wp: np.ndarray, traj, only: str | None) -> None:
    """The quintic and trapezoidal baselines (or the one asked for) against toppra."""
    from sandbox import trajectory as tr

    kinds = (
        (only,)
        if only in ("quintic", "trapezoid")
        else ("quintic", "trapezoid")
        if only is None
        else ()
    )
    for kind in kinds:
        base = getattr(tr, kind)(robot, wp, traj.vmax, traj.amax)
        ratio = traj.duration / base.duration
        verdict = "faster" if ratio < 1 else "not faster"
        print(
            f"baseline {kind} (stop at every waypoint): {base.duration:.4f} s; "
            f"toppra / {kind} = {ratio:.3f} ({verdict})"
        )


def _plot(path: str, robot, traj, samples: tuple[np.ndarray, ...]) -> None:
    """--plot: q, qd, qdd (and the sampled jerk) against their limits."""
    from sandbox import plot
    from sandbox import trajectory as tr

    t, q, qd, qdd = samples
    written_plot = plot.trajectory(
        t,
        q,
        qd,
        qdd,
        qlim=robot.qlim,
        vmax=traj.vmax,
        amax=traj.amax,
        prismatic=robot.is_prismatic,
        title=f"{robot.name}: toppra through {traj.waypoints.shape[0]} waypoints",
        path=path,
        jerk=tr.sampled_jerk(t, qdd)[1],
        jmax=traj.jmax,
    )
    print(f"wrote {written_plot}")


def _print_checks(checked, written, traj, check_rate: float, ok: bool) -> None:
    """The jerk at the check rate and the limit usage of the written samples."""
    jerk_line = (
        f"max |jerk|/jmax = {checked.max_jerk_ratio:.4f}"
        if traj.jmax is not None
        else "peak |jerk| = "
        + ", ".join(f"{v:.4g}" for v in np.asarray(checked.jerk_peak))
        + " (no jerk limit)"
    )
    print(f"jerk at {check_rate:g} Hz samples: {jerk_line}")
    print(f"  ({checked.jerk_definition})")
    print(
        f"written samples: max |qd|/vmax = {written.max_vel_ratio:.4f}, max "
        f"|qdd|/amax = {written.max_acc_ratio:.4f} "
        + ("(within limits)" if ok else "(LIMITS EXCEEDED)")
    )
