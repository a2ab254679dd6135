"""Lesson 9: Time-optimal trajectories under joint limits.

Learning goals
--------------
1. Time the same waypoints three ways under the same per-joint velocity and
   acceleration limits (Franka's, from the Panda table): a quintic per
   segment (``jtraj``-style, stopping at every waypoint), a trapezoidal
   velocity profile per segment (``trapveltraj``-style) and toppra's
   time-optimal parameterization of one smooth path, and compare durations.
2. Check the limits at every sample, not only where the planner looked:
   toppra's default (spline) parametrizer, sampled densely, exceeds the
   limits it was given, because it re-fits a spline through toppra's
   solution; the sandbox's planner stays within 0.1 % (velocity) and 1 %
   (acceleration) at every sample.
3. Replay the trajectory in PyBullet: resetting the joints reproduces our FK
   exactly, while position-control replay lags behind by centimetres.

MATLAB habit being unlearned
----------------------------
Chaining ``jtraj`` (or ``trapveltraj``) segments that stop at every waypoint,
picking the segment times by hand, and checking the limits only at the
plotted samples, if at all.

Run
---
    python -m lessons.l09_time_optimal [--out DIR] [--seed N] [--quiet] [--quick]
    sandbox lesson 9
"""

from __future__ import annotations

import functools

import numpy as np
from matplotlib.figure import Figure

import sandbox
from sandbox import limits, plot, trajectory
from sandbox.bullet import BulletArm
from sandbox.lesson import Narrator

#: The arm; its table carries Franka's velocity and acceleration limits.
ROBOT = "panda"
#: Waypoints sampled along one smooth joint-space curve (a teach-pendant or
#: planner output): q_j(s) = mid_j + AMPLITUDE * half-range_j * sin(...).
N_WAYPOINTS = 10
#: Fraction of each joint's half range that the curve sweeps.
AMPLITUDE = 0.5
#: Cycles of the sine along the path, and each joint's phase [rad].
CYCLES = 0.75
PHASES = (0.5, 2.9, 4.1, 1.3, 5.6, 3.4, 0.2)
#: Waypoints of the "sharp corners" comparison: uniform in this fraction of
#: each joint's range around its middle, fixed seed.
CORNER_FRACTION = 0.6
CORNER_SEED = 1
#: Uniform samples on which every trajectory's limits are checked (quick: 1/4).
N_CHECK = 20001
#: The sandbox's tolerances on the limits (fractions): 0.1 % and 1 %.
VEL_TOL, ACC_TOL = trajectory.VEL_TOL, trajectory.ACC_TOL
#: Rounding slack on an exact-limit baseline (fractions of the limit).
ROUND_TOL = 1e-9
#: Replay rate [Hz] in PyBullet.
REPLAY_RATE = 100.0
#: How exactly a kinematic replay must reproduce our FK [m].
REPLAY_ATOL_M = 1e-9


def _waypoints(robot) -> np.ndarray:
    mid, half = robot.qlim.mean(axis=1), np.diff(robot.qlim, axis=1)[:, 0] / 2
    s = np.linspace(0.0, 1.0, N_WAYPOINTS)[:, None]
    return mid + AMPLITUDE * half * np.sin(2 * np.pi * CYCLES * s + np.array(PHASES))


def _corner_waypoints(robot) -> np.ndarray:
    mid, half = robot.qlim.mean(axis=1), np.diff(robot.qlim, axis=1)[:, 0] / 2
    rng = np.random.default_rng(CORNER_SEED)
    return mid + CORNER_FRACTION * half * rng.uniform(-1, 1, (6, robot.n))


@functools.lru_cache(maxsize=2)
def _plans(quick: bool) -> dict:
    """The three timings of the same waypoints (shared by the steps)."""
    robot = sandbox.load_robot(ROBOT)
    wp = _waypoints(robot)
    return {
        "robot": robot,
        "wp": wp,
        "quintic": trajectory.quintic(robot, wp),
        "trapezoid": trajectory.trapezoid(robot, wp),
        "toppra": trajectory.plan(robot, wp),
        "n_check": N_CHECK // (4 if quick else 1),
    }


def _ratios(sampled, robot) -> tuple[float, float]:
    """max |qd|/vmax and max |qdd|/amax over all joints and samples."""
    _, _, qd, qdd = sampled
    return (
        float(np.max(np.abs(qd) / robot.vmax)),
        float(np.max(np.abs(qdd) / robot.amax)),
    )


def step_1_the_arm_and_its_limits(nr) -> None:
    nr.step("The task: Franka's limits and ten waypoints on a smooth curve")
    p = _plans(nr.quick)
    robot, wp = p["robot"], p["wp"]
    nr.say(
        f"""The {robot.name} table carries Franka's published joint limits
        (libfranka). Every planner below gets exactly these, per joint:"""
    )
    nr.show_value("vmax", robot.vmax, "rad/s")
    nr.show_value("amax", robot.amax, "rad/s^2")
    nr.say(
        f"""The waypoints: {len(wp)} samples of one smooth joint-space curve
        (each joint sweeps {AMPLITUDE:.0%} of its half range on a sine), as a
        planner or a teach pendant would hand them over. In degrees:"""
    )
    nr.show_value("waypoints", np.rad2deg(wp), "deg", digits=3)
    nr.check(
        limits.within_limits(robot, wp).all(),
        "every waypoint is within the joint limits",
    )
    nr.check(
        np.all(np.isfinite(robot.vmax)) and np.all(np.isfinite(robot.amax)),
        "the table gives a velocity and an acceleration limit for every joint",
    )


def step_2_stop_at_every_waypoint(nr) -> None:
    nr.step("The MATLAB way: quintic or trapezoid segments, rest at each waypoint")
    p = _plans(nr.quick)
    robot = p["robot"]
    nr.say(
        """jtraj and trapveltraj move all joints in step from one waypoint to
        the next and stop there. The fairest version of them gives every
        segment the shortest duration its binding joint allows: a quintic's
        speed peaks at 15/8 dq/T and its acceleration at 10/sqrt(3) dq/T^2; a
        trapezoid accelerates at amax and cruises at vmax. Both checked at
        uniform samples and at their analytic peak instants:"""
    )
    lines, verdicts = [], []
    for kind in ("quintic", "trapezoid"):
        b = p[kind]
        sampled = b.at(np.linspace(0, b.duration, p["n_check"]))
        rv, ra = _ratios(sampled, robot)
        rep = b.report()
        lines.append(
            f"{kind:<10} duration {b.duration:6.3f} s   max|qd|/vmax {rv:.4f}   "
            f"max|qdd|/amax {ra:.4f}"
        )
        verdicts.append(
            (
                rep.within(ROUND_TOL, ROUND_TOL) and max(rv, ra) <= 1 + ROUND_TOL,
                f"{kind}: within the limits at {p['n_check']} uniform samples and "
                "at its analytic peaks",
            )
        )
        verdicts.append(
            (
                rep.max_vel_ratio > 1 - 1e-9 or rep.max_acc_ratio > 1 - 1e-9,
                f"{kind}: some segment touches a limit (its times are the shortest)",
            )
        )
    nr.block("\n".join(lines))
    for ok, claim in verdicts:
        nr.check(ok, claim)
    qb = p["quintic"]
    nr.say(
        """Both touch a limit in some segment, yet the quintic is slower: its
        bell-shaped speed reaches the limit at one instant per segment, where
        the trapezoid cruises at vmax (or accelerates at amax) for most of
        it."""
    )
    nr.check(
        p["trapezoid"].duration < qb.duration,
        "the trapezoid is faster than the quintic under the same limits",
    )
    b = p["trapezoid"]
    t, q, qd, qdd = b.sample(200.0)
    fig = plot.trajectory(
        t, q, qd, qdd, qlim=robot.qlim, vmax=robot.vmax, amax=robot.amax,
        title=f"{robot.name}: trapezoid per segment, rest at every waypoint",
    )  # fmt: skip
    nr.save(fig, "trapezoid.png", caption="Trapezoid segments with the limits drawn")


def step_3_time_optimal_with_toppra(nr) -> None:
    nr.step("Time-optimal: toppra on one smooth path through all waypoints")
    p = _plans(nr.quick)
    robot, traj = p["robot"], p["toppra"]
    nr.say(
        """sandbox.trajectory.plan draws one C2 spline through the waypoints
        and lets toppra find the fastest timing along it, from rest to rest.
        Then it samples every grid interval and re-plans if any limit
        is exceeded between toppra's grid points."""
    )
    nr.show_value("toppra grid points", traj.grid_size)
    nr.show_value("plans made", traj.attempts)
    nr.show_value("planning time", traj.plan_seconds, "s")
    durations = {k: p[k].duration for k in ("toppra", "trapezoid", "quintic")}
    nr.block(
        "\n".join(
            f"{k:<10} {d:6.3f} s   {d / durations['toppra']:.2f} x toppra"
            for k, d in durations.items()
        )
    )
    nr.check(
        durations["toppra"] < durations["trapezoid"] < durations["quintic"],
        "toppra < trapezoid < quintic in duration, under the same limits",
    )
    inner = np.arange(1, len(p["wp"]) - 1)
    _, _, qd_wp, _ = traj.at(traj.waypoint_times[inner])
    speed = np.max(np.abs(qd_wp) / robot.vmax, axis=1)
    rests = [int(k) for k in traj.rests if 0 < k < len(p["wp"]) - 1]
    moving = np.setdiff1d(inner, rests)
    nr.say(
        f"""Where the time goes: the baselines rest at all {inner.size} inner
        waypoints; toppra's trajectory passes through them at speed, except
        where the binding joint reverses (the planner rests there on purpose,
        since that joint has to stop anyway; {
            f"waypoints {rests}" if rests else "none on this path"
        }). Largest |qd|/vmax at each inner waypoint:"""
    )
    nr.show_value("at the inner waypoints", speed, digits=2)
    nr.check(
        moving.size > 0 and speed[moving - 1].min() > 0.1,
        f"toppra passes {moving.size} of {inner.size} inner waypoints at more "
        "than 10 % of vmax",
    )
    if rests:
        nr.check(
            np.all(speed[np.asarray(rests) - 1] < 1e-6),
            "and is at rest at the reversal waypoints",
        )
    rep = traj.report
    sampled = traj.at(np.linspace(0, traj.duration, p["n_check"]))
    rv, ra = _ratios(sampled, robot)
    nr.say(
        f"""Limits checked at every sample: the planner's own check
        ({rep.samples} samples, every grid interval at both ends), and an
        independent one at {p["n_check"]} uniform samples:"""
    )
    nr.block("\n".join(rep.lines()))
    nr.show_value("uniform samples: max |qd|/vmax", rv, digits=6)
    nr.show_value("uniform samples: max |qdd|/amax", ra, digits=6)
    nr.check(rep.within(), "the planner's check: within 0.1 % (qd) and 1 % (qdd)")
    nr.say(
        """(The figure prints a peak in red when it exceeds the limit at all;
        a red "peak 100.0%" is one of the excesses below 0.1 % that the tolerance
        allows.)"""
    )
    nr.check(
        rv <= 1 + VEL_TOL and ra <= 1 + ACC_TOL,
        "the independent uniform check: within 0.1 % (qd) and 1 % (qdd)",
    )
    nr.check(
        rep.max_vel_ratio > 0.99 or rep.max_acc_ratio > 0.99,
        "some limit is reached (> 99 %): no uniform speed-up is possible",
    )
    nr.show_value(
        "duration lost to the safety margins, at most",
        f"{1 / rep.optimality - 1:.2%}",
    )
    t, q, qd, qdd = traj.sample(200.0)
    fig = plot.trajectory(
        t, q, qd, qdd, qlim=robot.qlim, vmax=robot.vmax, amax=robot.amax,
        title=f"{robot.name}: toppra through {len(p['wp'])} waypoints",
    )  # fmt: skip
    nr.save(fig, "toppra.png", caption="toppra's time-optimal trajectory, limits drawn")

    corners = _corner_waypoints(robot)
    sharp = {
        "toppra": trajectory.plan(robot, corners).duration,
        "trapezoid": trajectory.trapezoid(robot, corners).duration,
        "quintic": trajectory.quintic(robot, corners).duration,
    }
    gain = sharp["trapezoid"] / sharp["toppra"]
    nr.say(
        f"""The gain depends on the path. With {len(corners)} random waypoints
        (sharp corners, seed {CORNER_SEED}) even the time-optimal path has to
        nearly stop at each corner, where the path turns:"""
    )
    nr.block(
        "\n".join(
            f"{k:<10} {d:6.3f} s   {d / sharp['toppra']:.2f} x toppra"
            for k, d in sharp.items()
        )
    )
    nr.check(
        gain < durations["trapezoid"] / durations["toppra"],
        f"with sharp corners the trapezoid is only {gain:.2f} x slower "
        "(less than on the smooth path)",
    )


def _raw_toppra(robot, wp, n_check):
    """toppra with its defaults everywhere (grid, spline parametrizer)."""
    # toppra, imported the way sandbox.trajectory does it (without pyplot).
    toppra = trajectory.import_toppra()
    path = toppra.SplineInterpolator(np.linspace(0, 1, len(wp)), wp)
    constraints = [
        toppra.constraint.JointVelocityConstraint(np.c_[-robot.vmax, robot.vmax]),
        toppra.constraint.JointAccelerationConstraint(np.c_[-robot.amax, robot.amax]),
    ]
    inst = toppra.algorithm.TOPPRA(constraints, path)
    jnt = inst.compute_trajectory(0.0, 0.0)
    t = np.linspace(0, jnt.duration, n_check)
    return inst, jnt, (t, jnt(t), jnt(t, 1), jnt(t, 2))


def step_4_toppra_defaults_overshoot(nr) -> None:
    nr.step("toppra's defaults, sampled: over the limits it was given")
    p = _plans(nr.quick)
    robot, wp = p["robot"], p["wp"]
    inst, jnt, sampled = _raw_toppra(robot, wp, p["n_check"])
    nr.check(jnt is not None, "toppra's default call returned a trajectory")
    data = inst.problem_data
    grid, sd, sdd = (
        np.asarray(v) for v in (data.gridpoints, data.sd_vec, data.sdd_vec)
    )
    path = inst.path
    # What toppra constrained: qd = q'(s) sd and qdd = q''(s) sd^2 + q'(s) sdd
    # at its grid points (sdd is constant on each interval, so both ends).
    dq, ddq = path(grid, 1), path(grid, 2)
    qd_solved = dq * sd[:, None]
    sdd_ends = np.concatenate([sdd, sdd[-1:]]), np.concatenate([sdd[:1], sdd])
    qdd_solved = np.concatenate(
        [ddq * (sd**2)[:, None] + dq * u[:, None] for u in sdd_ends]
    )
    rv_solved, ra_solved = _ratios((None, None, qd_solved, qdd_solved), robot)
    t_grid = np.asarray(jnt.ss_waypoints)  # the time of each grid point
    rv_grid, ra_grid = _ratios((t_grid, None, jnt(t_grid, 1), jnt(t_grid, 2)), robot)
    rv, ra = _ratios(sampled, robot)
    nr.say(
        f"""The same waypoints through toppra with every default left as it is:
        SplineInterpolator, TOPPRA with its default grid ({grid.size} points)
        and its default spline parametrizer, compute_trajectory(0, 0). toppra
        solves for the path speed at its grid points under the limits; the
        parametrizer then fits a new cubic spline q(t) through the positions
        at the grid times, and that spline's derivatives are what a
        controller gets. Measured:"""
    )
    uniform_label = f"returned trajectory, {p['n_check']} uniform samples"
    nr.block(
        "\n".join(
            [
                f"{'':<46}max|qd|/vmax  max|qdd|/amax",
                f"{'toppra solution at its grid points':<46}{rv_solved:>12.4f}"
                f"{ra_solved:>15.4f}",
                f"{'returned trajectory at the grid points':<46}{rv_grid:>12.4f}"
                f"{ra_grid:>15.4f}",
                f"{uniform_label:<46}{rv:>12.4f}{ra:>15.4f}",
            ]
        )
    )
    slowed = jnt.duration * max(1.0, rv, np.sqrt(ra))
    ours_d = p["toppra"].duration
    nr.say(
        f"""Its duration, {jnt.duration:.3f} s, is {ours_d / jnt.duration - 1:.1%}
        shorter than the sandbox planner's {ours_d:.3f} s on paper (toppra's
        default path is a different spline through the same waypoints). Slowed
        down uniformly until it respects the limits (time scaled by max(qd
        ratio, sqrt(qdd ratio))) it would take {slowed:.3f} s."""
    )
    nr.check(
        rv_solved <= 1 + 1e-6 and ra_solved <= 1 + 1e-6,
        "toppra's own solution respects the limits at its grid points",
    )
    nr.check(
        rv > 1 + VEL_TOL or ra > 1 + ACC_TOL,
        f"the trajectory it returns exceeds a limit by more than the tolerance "
        f"(qd {100 * (rv - 1):+.2f} %, qdd {100 * (ra - 1):+.2f} %)",
    )
    nr.check(
        rv_grid > 1 + VEL_TOL or ra_grid > 1 + ACC_TOL,
        "the excess shows even at toppra's own grid points: it comes from the "
        "re-fitted spline, not from where toppra did not look",
    )
    ours = p["toppra"]
    nr.say(
        f"""The sandbox's planner avoids this with the ConstAccel parametrizer
        (path acceleration constant on each grid interval: the timing between
        grid points is exactly the one toppra's discretization assumes), a
        fine grid holding every waypoint, and the dense post-check that
        widens a safety margin when needed (here {ours.attempts} plan(s),
        margins {ours.report.margin_v:g} and {ours.report.margin_a:g})."""
    )

    # Picture: |qdd| / amax of the worst joint around the worst instant, the
    # returned trajectory against what toppra solved at its grid points.
    t, _, _, qdd = sampled
    usage = np.abs(qdd) / robot.amax
    k, j = np.unravel_index(np.argmax(usage), usage.shape)
    window = 0.05 * jnt.duration
    sel = np.abs(t - t[k]) < window
    gsel = np.abs(t_grid - t[k]) < window
    n_grid = grid.size
    solved = np.abs(qdd_solved[:, j]).reshape(2, n_grid) / robot.amax[j]
    fig = Figure(figsize=(10, 5.5), dpi=plot.DPI)
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(
        t[sel], usage[sel, j], color="#1f77b4", lw=2,
        label="returned trajectory (spline parametrizer), dense samples",
    )  # fmt: skip
    for side, marker in ((0, "^"), (1, "v")):
        ax.plot(
            t_grid[gsel], solved[side, gsel], marker, color="#ff7f0e", ms=7,
            mfc="none", mew=1.5,
            label=(
                "what toppra solved at its grid points "
                "(start / end of each interval)"
            ) if side == 0 else None,
        )  # fmt: skip
    ax.axhline(1.0, color="#d62728", ls="--", lw=1.6, label="limit amax")
    ax.axhline(1 + ACC_TOL, color="#d62728", ls=":", lw=1.2, label="limit + 1 %")
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"|qdd{j + 1}| / amax{j + 1}  [-]")
    ax.set_title(
        f"toppra defaults, joint {j + 1} around its worst sample: "
        f"{100 * usage[k, j]:.1f} % of amax"
    )
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower left", fontsize=9)
    nr.save(
        fig,
        "toppra_defaults_overshoot.png",
        caption="toppra's defaults: the re-fitted spline exceeds what toppra solved",
    )
    fig = plot.trajectory(
        *sampled, qlim=robot.qlim, vmax=robot.vmax, amax=robot.amax,
        title=f"{robot.name}: toppra with its defaults (peaks in red exceed a limit)",
    )  # fmt: skip
    nr.save(fig, "toppra_defaults.png", caption="toppra's defaults: peaks over 100 %")


def step_5_replay_in_pybullet(nr) -> None:
    nr.step("Replay in PyBullet: reset joints vs position control")
    p = _plans(nr.quick)
    robot, traj = p["robot"], p["toppra"]
    t, q, _, _ = traj.sample(REPLAY_RATE)
    T_ours = robot.fkine(q)
    with BulletArm(robot, visuals=False) as arm:
        T_kin = arm.replay(t, q, mode="kinematic")
        T_pos = arm.replay(t, q, mode="position")
    err_kin = np.linalg.norm(T_kin[:, :3, 3] - T_ours[:, :3, 3], axis=1)
    err_pos = np.linalg.norm(T_pos[:, :3, 3] - T_ours[:, :3, 3], axis=1)
    nr.say(
        f"""The trajectory sampled at {REPLAY_RATE:g} Hz ({t.size} samples)
        replayed on the URDF generated from the table. "kinematic" resets the
        joints to every sample; "position" steps the simulation at 240 Hz with
        POSITION_CONTROL motors (URDF effort limits, default gains) towards
        each sample. Tool position error against our FK:"""
    )
    nr.show_value("kinematic replay, max", err_kin.max(), "m")
    nr.show_value("position control, median", np.median(err_pos), "m")
    nr.show_value("position control, max", err_pos.max(), "m")
    nr.show_value("position control, at the end", err_pos[-1], "m")
    nr.check(
        err_kin.max() < REPLAY_ATOL_M,
        f"kinematic replay reproduces our FK at every sample (< {REPLAY_ATOL_M:g} m)",
    )
    nr.check(
        err_pos.max() > 1e3 * max(err_kin.max(), 1e-15) and err_pos.max() > 1e-3,
        "position-control replay lags behind by more than a millimetre",
    )
    nr.say(
        """So check a plan kinematically (resetJointState), and treat
        position-control replay as a simulation of a controller: its error
        is the controller's tracking, not the plan's (bullet3 issues 2333,
        2140)."""
    )
    fig = plot.along_path(
        t,
        {
            "kinematic replay error [m]": np.maximum(err_kin, 1e-17),
            "POSITION_CONTROL replay error [m]": err_pos,
        },
        xlabel="t [s]",
        logy=["kinematic replay error [m]", "POSITION_CONTROL replay error [m]"],
        title=f"{robot.name}: tool position error of the replay in PyBullet",
    )
    nr.save(fig, "replay_error.png", caption="Tracking error of the PyBullet replay")


def main(argv: list[str] | None = None) -> int:
    nr = Narrator.from_argv(argv, __file__, __doc__)
    step_1_the_arm_and_its_limits(nr)
    step_2_stop_at_every_waypoint(nr)
    step_3_time_optimal_with_toppra(nr)
    step_4_toppra_defaults_overshoot(nr)
    step_5_replay_in_pybullet(nr)
    return nr.finish()


if __name__ == "__main__":
    raise SystemExit(main())
