"""Lesson 5: Numeric IK and its traps.

Learning goals
--------------
1. See why a position-only objective is a trap: the optimizer reaches the
   point and leaves the orientation wherever it ends, measured in radians.
2. Measure how a single-start solver depends on its initial guess: success
   rate, and the rate of finding the solution you meant, against the distance
   of the start from it (plotted).
3. Use warm starts along a path, and full-pose Levenberg-Marquardt with
   restarts for arms without a closed form (the 7-joint Panda).

MATLAB habit being unlearned
----------------------------
Calling ``fmincon`` (or ``ikine`` with a position-only mask) on
``norm(p(q) - p_target)`` from ``q0 = zeros(1, n)`` and trusting the
"Local minimum found" message.

Run
---
    python -m lessons.l05_numeric_ik [--out DIR] [--seed N] [--quiet] [--quick]
    sandbox lesson 5
"""

from __future__ import annotations

import time

import numpy as np
from matplotlib.figure import Figure

import sandbox
from sandbox import dh, ik, plot, units
from sandbox.ik import numerical, select
from sandbox.lesson import Narrator

ROBOT = "ur5"
#: Targets per experiment (quick mode: fewer).
N_TARGETS = 50
N_TARGETS_QUICK = 12
#: Distances of the initial guess from the answer [rad, joint-space norm].
START_DISTANCES = (0.1, 0.25, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0)
#: Two configurations closer than this are the same solution [rad].
SAME_ATOL = 1e-6
#: The line of the warm-start step: start configuration [deg], tool move [m].
LINE_START_DEG = (0.0, -90.0, 90.0, -90.0, -90.0, 0.0)
LINE_MOVE_M = (0.3, 0.3, 0.0)
N_WAYPOINTS = 30


def _n(nr: Narrator) -> int:
    return N_TARGETS_QUICK if nr.quick else N_TARGETS


def step_1_position_only_is_a_trap(nr: Narrator) -> None:
    nr.step("A position-only objective leaves the orientation anywhere")
    robot = sandbox.load_robot(ROBOT)
    n = max(_n(nr) // 3, 5)
    Q = dh.random_q(robot, nr.rng, size=n)
    T = robot.fkine(Q)
    q0 = np.zeros(robot.n)
    results = [numerical.position_only_slsqp(robot, t, q0) for t in T]
    pos = np.array([r.pos_err for r in results])
    rot = np.array([r.rot_err for r in results])
    nr.say(
        f"""Minimize |p(q) - p_target|^2 with scipy's SLSQP from q0 = 0
        (sandbox.ik.numerical.position_only_slsqp) on {n} reachable targets of
        the {robot.name}, and judge the answer on the full pose:"""
    )
    nr.show_value("worst position error", pos.max(), "m")
    nr.show_value("median orientation error", np.median(rot), "rad")
    nr.show_value(
        "median orientation error", float(units.deg_from_rad(np.median(rot))), "deg"
    )
    nr.check(pos.max() < 1e-6, "the point is reached (to 1 um)")
    nr.check(
        np.median(rot) > 0.5,
        "the orientation is off by more than 0.5 rad in the median",
    )
    nr.check(not any(r.success for r in results), "none is a solution of the pose")
    full = [ik.numeric(robot, t, rng=nr.seed) for t in T]
    rot_full = np.array([r.rot_err for r in full])
    nr.say("The full 6-D pose error (sandbox.ik.numeric) on the same targets:")
    nr.show_value("worst orientation error", rot_full.max(), "rad")
    nr.check(all(r.success for r in full), "the full-pose solver solves all of them")
    fig = plot.error_histograms(
        {
            "position-only SLSQP: orientation error": rot,
            "full-pose LM: orientation error": rot_full,
        },
        xlabel="orientation error of the answer [rad]",
        title=f"{robot.name}: what the objective leaves out, {n} targets",
    )
    nr.save(fig, "position_only.png", caption="Position-only vs full-pose objective")


def step_2_sensitivity_to_the_start(nr: Narrator) -> None:
    nr.step("Sensitivity to the initial guess")
    robot = sandbox.load_robot(ROBOT)
    n = _n(nr)
    Q = dh.random_q(robot, nr.rng, size=n)
    T = robot.fkine(Q)
    nr.say(
        f"""One Levenberg-Marquardt start (restarts=0), {n} targets, starting
        at a given joint-space distance from the configuration the target was
        made from, in a random direction. 'Success' reaches the pose; 'same'
        also finds that configuration (up to 2*pi) and not another branch:"""
    )
    rows, success, same = [], [], []
    for d in START_DISTANCES:
        u = nr.rng.normal(size=Q.shape)
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        results = ik.numeric_batch(robot, T, q0=Q + d * u, restarts=0)
        ok = np.array([r.success for r in results])
        gap = np.array(
            [
                np.abs(np.angle(np.exp(1j * (r.q - q)))).max()
                for r, q in zip(results, Q, strict=True)
            ]
        )
        success.append(ok.mean())
        same.append((ok & (gap < SAME_ATOL)).mean())
        rows.append(
            f"start {d:4.2f} rad away: success {ok.mean():6.1%}, same {same[-1]:6.1%}"
        )
    nr.block("\n".join(rows))
    success, same = np.array(success), np.array(same)
    nr.check(success[0] == 1.0, "a start 0.1 rad from the answer always succeeds")
    nr.check(
        same[-1] < same[0] - 0.2,
        "from far away the solver often lands on another solution",
    )
    fig = Figure(figsize=(8, 4.8))
    ax = fig.add_subplot()
    ax.plot(START_DISTANCES, 100 * success, "o-", lw=2, label="reaches the pose")
    ax.plot(
        START_DISTANCES, 100 * same, "s-", lw=2, label="finds the intended solution"
    )
    ax.set(
        xlabel="distance of the initial guess from the answer [rad]",
        ylabel=f"share of {n} targets [%]",
        ylim=(0, 105),
        title=f"{robot.name}: single-start Levenberg-Marquardt",
    )
    ax.grid(True, alpha=0.3)
    ax.legend()
    nr.save(fig, "initial_guess.png", caption="Success against initial-guess distance")


def step_3_warm_starts_along_a_path(nr: Narrator) -> None:
    nr.step("Warm starts along a path")
    robot = sandbox.load_robot(ROBOT)
    q_start = units.rad_from_deg(LINE_START_DEG)
    T0 = robot.fkine(q_start)
    m = N_WAYPOINTS // (2 if nr.quick else 1)
    s = np.linspace(0.0, 1.0, m)
    Ts = np.repeat(T0[None], m, axis=0)
    Ts[:, :3, 3] = T0[:3, 3] + s[:, None] * np.array(LINE_MOVE_M)
    t0 = time.perf_counter()
    warm, q = [], q_start
    for T in Ts:
        r = ik.numeric(robot, T, q0=q, restarts=0)
        warm.append(r)
        q = r.q
    t_warm = time.perf_counter() - t0
    t0 = time.perf_counter()
    cold = [ik.numeric(robot, T, rng=nr.seed) for T in Ts]
    t_cold = time.perf_counter() - t0

    def jumps(results):
        P = np.vstack([q_start] + [r.q for r in results])
        return np.abs(np.diff(P, axis=0)).max()

    nr.say(
        f"""A straight tool line of {m} waypoints. Warm: each solve starts from
        the previous answer (one start). Cold: each solve starts from scratch
        (the solver's own seed table and restarts)."""
    )
    for label, res, t in (("warm", warm, t_warm), ("cold", cold, t_cold)):
        nr.show_value(f"{label}: share solved", np.mean([r.success for r in res]))
        nr.show_value(f"{label}: time per waypoint", 1e3 * t / m, "ms")
        nr.show_value(
            f"{label}: largest joint jump between waypoints", jumps(res), "rad"
        )
    nr.check(all(r.success for r in warm), "warm starts solve every waypoint")
    nr.check(jumps(warm) < 0.2, "and follow the path smoothly (< 0.2 rad per step)")
    nr.check(
        jumps(cold) > np.pi,
        "cold starts land on whichever solution they find: joints jump over pi",
    )
    aligned = [
        select.align_to(robot, r.q, w.q) for r, w in zip(cold, warm, strict=True)
    ]
    other = sum(
        np.abs(a - w.q).max() > 1e-3 for a, w in zip(aligned, warm, strict=True)
    )
    nr.show_value("cold: waypoints on another branch than the warm path", int(other))


def step_4_full_pose_lm_without_closed_form(nr: Narrator) -> None:
    nr.step("Full-pose Levenberg-Marquardt where there is no closed form")
    panda = sandbox.load_robot("panda")
    n = _n(nr) // 2
    Q = dh.random_q(panda, nr.rng, size=n)
    T = panda.fkine(Q)
    t0 = time.perf_counter()
    results = [ik.numeric(panda, t, rng=nr.seed) for t in T]
    elapsed = time.perf_counter() - t0
    pos = np.array([r.pos_err for r in results])
    rot = np.array([r.rot_err for r in results])
    nr.say(
        f"""The {panda.name} has {panda.n} joints and no closed form (lesson 4).
        sandbox.ik.numeric minimizes the full 6-D pose error with adaptive
        damping, joint limits and seeded restarts, on {n} random targets:"""
    )
    nr.show_value("share solved", np.mean([r.success for r in results]))
    nr.show_value("worst position error", pos.max(), "m")
    nr.show_value("worst orientation error", rot.max(), "rad")
    nr.show_value("time per target", 1e3 * elapsed / n, "ms")
    nr.show_value("iterations, median", np.median([r.iterations for r in results]))
    nr.check(
        np.mean([r.success for r in results]) >= 0.9,
        "at least 90% of the Panda targets are solved",
    )
    nr.check(
        all(r.pos_err < 1e-9 and r.rot_err < 1e-9 for r in results if r.success),
        "every reported success is exact to 1e-9 by our FK",
    )
    inside = select.within_limits(panda, np.array([r.q for r in results]))
    nr.check(bool(np.all(inside)), "every answer is within the Panda's joint limits")


def main(argv: list[str] | None = None) -> int:
    nr = Narrator.from_argv(argv, __file__, __doc__)
    step_1_position_only_is_a_trap(nr)
    step_2_sensitivity_to_the_start(nr)
    step_3_warm_starts_along_a_path(nr)
    step_4_full_pose_lm_without_closed_form(nr)
    return nr.finish()


if __name__ == "__main__":
    raise SystemExit(main())
