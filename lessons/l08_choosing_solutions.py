"""Lesson 8: Choosing among IK solutions.

Learning goals
--------------
1. Filter closed-form solutions by the joint limits, and know that a
   revolute joint with limits wider than a turn has 2*pi-equivalent values
   that reach the same pose.
2. Pick the solution nearest the current configuration (after aligning the
   2*pi-equivalents), not the one the solver happened to list first.
3. Keep a path on one branch: along a Cartesian line, taking the first
   solution spins joints by a full turn between waypoints, while nearest-next
   and the least-motion path (Viterbi) move smoothly.

MATLAB habit being unlearned
----------------------------
Taking ``q = ikine(...)`` or ``sol(1,:)`` at every waypoint and sending it to
the robot, then wondering why a joint spins a full turn between two nearby
points.

Run
---
    python -m lessons.l08_choosing_solutions [--out DIR] [--seed N] [--quiet] [--quick]
    sandbox lesson 8
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
from matplotlib.figure import Figure

import sandbox
from sandbox import ik, spatial, units
from sandbox.ik import closed_form, select
from sandbox.lesson import Narrator

#: A Puma 560 configuration inside its limits [deg].
Q_PUMA_DEG = (20.0, 30.0, -60.0, 40.0, 50.0, 10.0)
#: The UR5's current configuration [deg] and a small move from it [deg].
Q_NOW_DEG = (30.0, -60.0, 60.0, -90.0, -90.0, 0.0)
MOVE_DEG = (3.0, -2.0, 4.0, 1.0, -2.0, 5.0)
#: The Cartesian line of the last step: start configuration [deg], tool move [m].
LINE_START_DEG = (0.0, -90.0, 90.0, -90.0, -90.0, 0.0)
LINE_MOVE_M = (0.3, 0.3, 0.0)
N_WAYPOINTS = 40
#: Two configurations closer than this are the same [rad].
SAME_ATOL = 1e-9


def step_1_joint_limits(nr: Narrator) -> None:
    nr.step("Joint limits: which solutions the robot can use")
    puma = sandbox.load_robot("puma560")
    free = sandbox.DHRobot(
        [dataclasses.replace(lk, qlim=None) for lk in puma.links], name="Puma 560"
    )
    T = puma.fkine(units.rad_from_deg(Q_PUMA_DEG))
    candidates = ik.analytic(free, T)
    kept, dropped = select.keep_within_limits(puma, candidates)
    nr.say(
        f"""The closed form of the {puma.name} without limits finds
        {len(candidates)} solutions for one target. Its real limits:"""
    )
    lo, hi = units.deg_from_rad(puma.qlim.T)
    nr.block(
        "\n".join(
            f"q{i + 1}: [{a:7.1f}, {b:6.1f}] deg"
            for i, (a, b) in enumerate(zip(lo, hi, strict=True))
        )
    )
    nr.say("sandbox.ik.select.keep_within_limits wraps each candidate into them:")
    nr.show_value("usable", len(kept))
    nr.show_value("outside the limits", dropped)
    inside = select.within_limits(puma, kept)
    nr.check(bool(np.all(inside)), "every kept solution is within the limits")
    nr.check(
        len(kept) == len(ik.analytic(puma, T)),
        "ik.analytic on the limited arm returns the same usable solutions",
    )
    verdict = ik.judge(puma, T, kept, tol_pos=1e-9, tol_rot=1e-9)
    nr.check(bool(verdict.ok.all()), "and each one still reaches the target")


def step_2_two_pi_equivalents(nr: Narrator) -> None:
    nr.step("2*pi equivalents: one solution, many joint vectors")
    ur5 = sandbox.load_robot("ur5")
    q = units.rad_from_deg(Q_NOW_DEG)
    T = ur5.fkine(q)
    sol = select.nearest(ur5, ik.analytic(ur5, T), q)  # the branch q_now is on
    lo, hi = ur5.qlim.T
    choices = []
    for value, a, b in zip(sol, lo, hi, strict=True):
        k = np.arange(-3, 4)
        options = value + 2 * np.pi * k
        choices.append(options[(options >= a) & (options <= b)])
    every = np.array(list(itertools.product(*choices)))
    nr.say(
        f"""The UR5's joints turn +-{float(units.deg_from_rad(hi[0])):g} deg, more
        than a full turn, so each angle of a solution has more than one value
        within the limits. For one solution of one target:"""
    )
    nr.show_value("values per joint", [len(c) for c in choices])
    nr.show_value("joint vectors with the same tool pose", len(every))
    verdict = ik.judge(ur5, T, every, tol_pos=1e-9, tol_rot=1e-9)
    nr.check(bool(verdict.ok.all()), f"all {len(every)} reach the same pose")
    far = every[np.argmax(np.abs(every - q).sum(axis=1))]
    aligned = select.align_to(ur5, far, q)
    nr.show_value("q_now", units.deg_from_rad(q), "deg")
    nr.show_value("its farthest equivalent", units.deg_from_rad(far), "deg")
    nr.show_value("align_to(q_now) of it", units.deg_from_rad(aligned), "deg")
    nr.check(
        np.abs(aligned - q).max() < SAME_ATOL,
        "align_to brings it back, joint by joint, to the equivalent nearest q_now",
    )


def step_3_nearest_solution(nr: Narrator) -> None:
    nr.step("The nearest solution, not the first one")
    ur5 = sandbox.load_robot("ur5")
    q_now = units.rad_from_deg(Q_NOW_DEG)
    q_goal = q_now + units.rad_from_deg(MOVE_DEG)
    T = ur5.fkine(q_goal)
    sols = ik.analytic(ur5, T)
    aligned = select.align_to(ur5, sols, q_now)
    dist = select.joint_distance(ur5, aligned, q_now)
    nr.say(
        f"""The arm is at q_now = {list(Q_NOW_DEG)} deg and the target is a
        small move away. The {len(sols)} closed-form solutions, each aligned to
        q_now, and their joint-space distance from it:"""
    )
    nr.block(
        "\n".join(
            f"solution {i + 1}: distance {d:6.3f} rad"
            + ("   <- nearest" if d == dist.min() else "")
            for i, d in enumerate(dist)
        )
    )
    best = select.nearest(ur5, sols, q_now)
    nr.show_value("select.nearest(...)", units.deg_from_rad(best), "deg")
    nr.show_value(
        "its distance from q_now", select.joint_distance(ur5, best, q_now), "rad"
    )
    nr.show_value("distance of solution 1", dist[0], "rad")
    nr.check(
        np.abs(best - q_goal).max() < SAME_ATOL,
        "the nearest solution is the small move we asked for",
    )
    nr.check(
        select.joint_distance(ur5, best, q_now) <= dist.min() + SAME_ATOL,
        "no other solution is closer",
    )


def _line(nr: Narrator):
    ur5 = sandbox.load_robot("ur5")
    q_start = units.rad_from_deg(LINE_START_DEG)
    T0 = ur5.fkine(q_start)
    m = N_WAYPOINTS // (2 if nr.quick else 1)
    s = np.linspace(0.0, 1.0, m)
    Ts = np.repeat(T0[None], m, axis=0)
    Ts[:, :3, 3] = T0[:3, 3] + s[:, None] * np.array(LINE_MOVE_M)
    return ur5, q_start, s, Ts


def step_4_along_a_line(nr: Narrator) -> None:
    nr.step("Branch consistency along a Cartesian line")
    ur5, q_start, s, Ts = _line(nr)
    sols = [ik.analytic(ur5, T) for T in Ts]
    first = np.array([x[0] for x in sols])
    greedy = [select.nearest(ur5, sols[0], q_start)]
    for x in sols[1:]:
        greedy.append(select.nearest(ur5, x, greedy[-1]))
    greedy = np.array(greedy)
    viterbi = select.choose_path(ur5, sols, q_start=q_start)
    nr.say(
        f"""The tool moves {np.linalg.norm(LINE_MOVE_M):.3f} m along a straight
        line at a fixed orientation, sampled at {len(Ts)} waypoints, from
        q = {list(LINE_START_DEG)} deg. Three ways to pick one solution per
        waypoint: the first one listed, the nearest to the previous waypoint,
        and the path of least total motion (select.choose_path, dynamic
        programming)."""
    )
    rows, stats = [], {}
    for name, P in (
        ("first solution", first),
        ("nearest-next (greedy)", greedy),
        ("choose_path (Viterbi)", viterbi),
    ):
        steps = np.abs(np.diff(np.vstack([q_start, P]), axis=0))
        motion = np.linalg.norm(np.diff(np.vstack([q_start, P]), axis=0), axis=1).sum()
        stats[name] = (steps.max(), motion)
        rows.append(
            f"{name:<24} largest joint jump {steps.max():6.3f} rad, "
            f"total motion {motion:7.3f} rad"
        )
    nr.block("\n".join(rows))
    nr.check(
        stats["first solution"][0] > np.pi,
        "taking the first solution makes a joint jump by more than half a turn",
    )
    nr.check(
        stats["nearest-next (greedy)"][0] < 0.2
        and stats["choose_path (Viterbi)"][0] < 0.2,
        "nearest-next and choose_path move every joint by less than 0.2 rad per step",
    )
    nr.check(
        stats["choose_path (Viterbi)"][1] <= stats["nearest-next (greedy)"][1] + 1e-9,
        "choose_path's total motion is never more than greedy's",
    )
    pos, _ = spatial.pose_error(ur5.fkine(viterbi), Ts)
    nr.check(pos.max() < 1e-9, "every chosen configuration is on the line")
    branch = []
    for T, q in zip(Ts, viterbi, strict=True):
        slots = closed_form.analytic_batch(ur5, T)
        gap = np.abs(np.angle(np.exp(1j * (slots.q - q)))).max(axis=-1)
        branch.append(int(np.argmin(np.where(slots.valid, gap, np.inf))))
    nr.show_value("branch slot of each chosen waypoint", np.array(branch))
    nr.check(len(set(branch)) == 1, "the chosen path stays on one branch")

    fig = Figure(figsize=(10, 6.5))
    axes = fig.subplots(2, 1, sharex=True)
    for ax, (title, P) in zip(
        axes,
        (("first solution listed", first), ("choose_path (least motion)", viterbi)),
        strict=True,
    ):
        for j in range(ur5.n):
            ax.plot(s, units.deg_from_rad(P[:, j]), "o-", ms=3, lw=2, label=f"q{j + 1}")
        ax.set(ylabel="joint angle [deg]", title=title)
        ax.grid(True, alpha=0.3)
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(handles, names, ncol=6, loc="lower center")
    fig.subplots_adjust(bottom=0.15)
    axes[1].set_xlabel("position along the line s [-]")
    fig.suptitle(f"{ur5.name}: joint values along a straight tool line")
    nr.save(fig, "branch_along_line.png", caption="First solution vs least motion")


def main(argv: list[str] | None = None) -> int:
    nr = Narrator.from_argv(argv, __file__, __doc__)
    step_1_joint_limits(nr)
    step_2_two_pi_equivalents(nr)
    step_3_nearest_solution(nr)
    step_4_along_a_line(nr)
    return nr.finish()


if __name__ == "__main__":
    raise SystemExit(main())
