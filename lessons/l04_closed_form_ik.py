"""Lesson 4: Closed-form inverse kinematics.

Learning goals
--------------
1. Apply Pieper's criterion: a 6R arm whose last three axes meet in a point
   (or whose three middle axes are parallel) has a closed-form IK, and read
   it off the joint axes, measured.
2. Understand why the UR family has a closed form although its wrist is not
   spherical (axes 2, 3, 4 are parallel), and see all 8 solutions of one
   target, each reproducing the target to 1e-10 m.
3. Take apart the industrial (Puma) wrist: the wrist centre depends on the
   first three joints only, and every solution has a wrist-flip twin.

MATLAB habit being unlearned
----------------------------
Calling a numeric ``ikine`` for every arm and taking the one answer it
returns, when the arm has a closed form with up to eight exact answers to
choose from.

Run
---
    python -m lessons.l04_closed_form_ik [--out DIR] [--seed N] [--quiet] [--quick]
    sandbox lesson 4
"""

from __future__ import annotations

import dataclasses

import numpy as np

import sandbox
from sandbox import dh, ik, limits, plot, spatial, units
from sandbox.errors import NoClosedForm
from sandbox.ik import closed_form
from sandbox.lesson import Narrator

#: Random configurations used for the axis measurements and the statistics.
N_CONFIGS = 1000
#: The configuration whose tool pose is the pictured target [deg].
Q_TARGET_DEG = (20.0, -60.0, 80.0, -110.0, -90.0, 30.0)
#: A Puma 560 configuration inside its joint limits [deg].
Q_PUMA_DEG = (20.0, 30.0, -60.0, 40.0, 50.0, 10.0)
#: How exactly a closed-form solution must reproduce its target [m, rad].
SOLUTION_ATOL = 1e-9
#: Axes closer than this count as meeting / parallel [m or sine of an angle].
GEOMETRY_ATOL = 1e-9


def _n(nr: Narrator, n: int) -> int:
    return max(n // 10, 20) if nr.quick else n


def _axes(robot, Q):
    """Joint axes (points, unit directions) in the world, each (..., 6, 3)."""
    F = dh.convert(robot, "standard").fkine_all(Q)[..., :-1, :, :]
    return F[..., :3, 3], F[..., :3, 2]


def _meeting_residual(points, dirs):
    """Distance [m] from the point nearest to all the lines to the farthest line."""
    P = np.eye(3) - dirs[..., :, None] * dirs[..., None, :]  # (..., k, 3, 3)
    A = P.sum(axis=-3)
    b = np.einsum("...kij,...kj->...i", P, points)
    x = np.linalg.solve(A, b[..., None])[..., 0]
    dist = np.linalg.norm(
        np.einsum("...kij,...kj->...ki", P, x[..., None, :] - points), axis=-1
    )
    return dist.max(axis=-1)


def _branch_names(family, slots):
    """Names of closed-form branch slots (order of sandbox.ik.closed_form)."""
    second, third = ("wrist", "elbow") if family == "ur" else ("elbow", "wrist")
    return [
        f"{j + 1}: shoulder {'+-'[j // 4]}, {second} {'+-'[(j // 2) % 2]}, "
        f"{third} {'+-'[j % 2]}"
        for j in slots
    ]


def _fk_errors(robot, solutions, T):
    pos, rot = spatial.pose_error(robot.fkine(solutions), T)
    return pos, rot


def step_1_pieper_criterion(nr: Narrator) -> None:
    nr.step("Pieper's criterion: which arms have a closed form")
    nr.say(
        """Pieper (1968): a 6R arm has a closed-form IK when three consecutive
        axes meet in a point or are parallel. sandbox decides the family from
        the geometry of the table, never from the arm's name:"""
    )
    lines = []
    families = {}
    for name in sandbox.list_robots():
        robot = sandbox.load_robot(name)
        try:
            families[name] = closed_form.closed_form_family(robot)
            lines.append(f"{name:<12} {families[name]}")
        except NoClosedForm as exc:
            families[name] = None
            lines.append(f"{name:<12} none: {str(exc).split(': ', 1)[-1]}")
    nr.block("\n".join(lines))
    nr.check(
        families["puma560"] == families["irb140"] == "spherical-wrist"
        and all(families[u] == "ur" for u in ("ur3", "ur5", "ur10", "ur5e"))
        and families["panda"] is None,
        "Puma and IRB 140 have a spherical wrist, the URs their own family, "
        f"the {sandbox.load_robot('panda').n}-joint Panda none",
    )
    nr.check(
        families["puma560_mdh"] == families["puma560"],
        "the MDH table of the Puma gives the same family (geometry, not notation)",
    )

    n = _n(nr, N_CONFIGS)
    puma, ur5 = sandbox.load_robot("puma560"), sandbox.load_robot("ur5")
    p_pts, p_dirs = _axes(puma, dh.random_q(puma, nr.rng, size=n))
    u_pts, u_dirs = _axes(ur5, dh.random_q(ur5, nr.rng, size=n))
    puma_wrist = _meeting_residual(p_pts[:, 3:], p_dirs[:, 3:])
    ur_wrist = _meeting_residual(u_pts[:, 3:], u_dirs[:, 3:])
    nr.say(
        f"""Measured on {n} random configurations: the distance from the point
        nearest to axes 4, 5 and 6 to the farthest of them (zero when they
        meet)."""
    )
    nr.show_value("Puma 560: axes 4-6, worst", puma_wrist.max(), "m")
    nr.show_value("UR5: axes 4-6, smallest", ur_wrist.min(), "m")
    nr.check(puma_wrist.max() < GEOMETRY_ATOL, "the Puma's wrist axes meet in a point")
    nr.check(ur_wrist.min() > 0.01, "the UR5's wrist axes never meet (> 1 cm apart)")


def step_2_why_the_ur_has_one(nr: Narrator) -> None:
    nr.step("Why the UR family has a closed form anyway")
    ur5 = sandbox.load_robot("ur5")
    n = _n(nr, N_CONFIGS)
    Q = dh.random_q(ur5, nr.rng, size=n)
    _, dirs = _axes(ur5, Q)
    cross = max(
        np.linalg.norm(np.cross(dirs[:, 1], dirs[:, 2]), axis=-1).max(),
        np.linalg.norm(np.cross(dirs[:, 2], dirs[:, 3]), axis=-1).max(),
    )
    nr.say(
        """The UR's three middle axes (2, 3, 4) are parallel at every
        configuration: the other case of Pieper's criterion. Joint 1 follows
        from the constant offset of the point where axes 5 and 6 meet, joint 5
        from the angle of the tool axis to the parallel axes, joint 6 from
        their direction seen from the tool, and joints 2-4 from a planar 3R
        arm (Hawkins 2013)."""
    )
    nr.show_value("max |z2 x z3|, |z3 x z4|", cross)
    nr.check(cross < GEOMETRY_ATOL, "axes 2, 3 and 4 of the UR5 stay parallel")

    counts = np.zeros(9, dtype=int)
    worst_pos = worst_rot = 0.0
    found_original = 0
    for q in Q:
        T = ur5.fkine(q)
        sols = ik.analytic(ur5, T)
        counts[len(sols)] += 1
        if len(sols):
            pos, rot = _fk_errors(ur5, sols, T)
            worst_pos, worst_rot = max(worst_pos, pos.max()), max(worst_rot, rot.max())
            wrapped = limits.wrap_to_pi(sols - q)
            found_original += bool(np.any(np.abs(wrapped).max(axis=1) < 1e-6))
    nr.say(
        f"""sandbox.ik.analytic on {n} targets made by FK from random
        configurations. How many solutions each target has:"""
    )
    shares = {k: counts[k] / n for k in range(9) if counts[k]}
    nr.block("\n".join(f"{k} solutions: {share:6.1%}" for k, share in shares.items()))
    nr.show_value("worst FK error of any solution", worst_pos, "m")
    nr.show_value("worst rotation error", worst_rot, "rad")
    nr.check(
        worst_pos < SOLUTION_ATOL and worst_rot < SOLUTION_ATOL,
        f"every solution reproduces its target to {SOLUTION_ATOL:g} m and rad",
    )
    nr.check(counts[0] == 0 and counts.nonzero()[0].max() <= 8, "1 to 8 per target")
    nr.check(
        found_original == n,
        "the configuration a target was made from is always among the solutions",
    )
    nr.check(
        counts[8] / n > 0.5, "most random targets have all 8 solutions (as published)"
    )


def step_3_all_eight_pictured(nr: Narrator) -> None:
    nr.step("All 8 solutions of one target")
    ur5 = sandbox.load_robot("ur5")
    T = ur5.fkine(units.rad_from_deg(Q_TARGET_DEG))
    sols = ik.analytic(ur5, T)
    slots = closed_form.analytic_batch(ur5, T)
    labels = _branch_names("ur", np.flatnonzero(slots.valid))
    nr.say(
        f"""The target the UR5 reaches at q = {list(Q_TARGET_DEG)} deg. The closed
        form has three binary choices, so eight branches (sandbox.ik.closed_form
        numbers them 4 i_shoulder + 2 i_wrist + i_elbow):"""
    )
    nr.check(
        np.allclose(slots.q[slots.valid], sols, rtol=0, atol=1e-12),
        "analytic() returns the valid branch slots of analytic_batch(), in order",
    )
    pos, _ = _fk_errors(ur5, sols, T)
    nr.block(
        "\n".join(
            f"{label:<34} |dp| = {e:.1e} m"
            for label, e in zip(labels, pos, strict=True)
        )
    )
    distinct = len({tuple(np.round(np.angle(np.exp(1j * s)), 6)) for s in sols})
    nr.check(
        len(sols) == 8 and distinct == 8, "eight distinct solutions for one target"
    )
    nr.check(pos.max() < SOLUTION_ATOL, "each one puts the tool on the target")
    fig = plot.ik_solutions(ur5, T, sols, labels=labels)
    nr.save(fig, "ur5_eight_solutions.png", caption="UR5: all 8 solutions of a target")


def step_4_the_industrial_wrist(nr: Narrator) -> None:
    nr.step("The Puma / industrial wrist: position first, orientation second")
    puma = sandbox.load_robot("puma560")
    n = _n(nr, N_CONFIGS)
    q = units.rad_from_deg(Q_PUMA_DEG)
    Q = np.repeat(q[None], n, axis=0)
    Q[:, 3:] = dh.random_q(puma, nr.rng, size=n)[:, 3:]
    centre = dh.convert(puma, "standard").fkine_all(Q)[:, 4, :3, 3]
    spread = np.linalg.norm(centre - centre[0], axis=-1).max()
    nr.say(
        f"""With a spherical wrist the wrist centre is a function of joints 1-3
        only. Keep q1..q3 of q = {list(Q_PUMA_DEG)} deg and draw {n} random
        wrists:"""
    )
    nr.show_value("spread of the wrist centre", spread, "m")
    nr.check(spread < GEOMETRY_ATOL, "the wrist centre does not move with q4..q6")

    T = puma.fkine(q)
    free = sandbox.DHRobot(
        [dataclasses.replace(lk, qlim=None) for lk in puma.links], name="Puma 560"
    )
    sols = ik.analytic(free, T)
    nr.say(
        """So IK splits: joints 1-3 place the wrist centre (shoulder left/right,
        elbow up/down), joints 4-6 orient the tool. Ignoring the joint limits
        this target has:"""
    )
    nr.show_value("solutions", len(sols))
    twins = 0
    for sol in sols:
        flip = sol.copy()
        flip[3], flip[4], flip[5] = sol[3] + np.pi, -sol[4], sol[5] + np.pi
        gap = np.abs(np.angle(np.exp(1j * (sols - flip)))).max(axis=1)
        twins += bool(np.any(gap < 1e-9))
    nr.show_value("solutions whose wrist-flip twin is also a solution", twins)
    nr.check(len(sols) == 8, "without limits the Puma reaches this target 8 ways")
    nr.check(
        twins == len(sols),
        "every solution has a wrist-flip twin (q4 + pi, -q5, q6 + pi)",
    )
    info = closed_form.analytic_info(puma, T)
    slots = closed_form.analytic_batch(free, T)
    lo, hi = units.deg_from_rad(puma.qlim[3])
    nr.say(f"The real Puma's limits (q4 in [{lo:g}, {hi:g}] deg, ...) remove some:")
    nr.show_value("solutions within the limits", len(info.q))
    nr.show_value("solutions dropped by the limits", info.dropped)
    kept_original = np.any(
        np.abs(np.angle(np.exp(1j * (info.q - q)))).max(axis=1) < 1e-9
    )
    nr.check(
        len(info.q) + info.dropped == len(sols) and kept_original,
        "kept + dropped = all solutions, and the original configuration is kept",
    )
    wrist_singular = q.copy()
    wrist_singular[4] = 0.0
    names = closed_form.classify_singularity(puma, wrist_singular)
    nr.say("At q5 = 0 axes 4 and 6 line up and the two twins merge:")
    nr.show_value("classify_singularity(q with q5 = 0)", ", ".join(names) or "none")
    nr.check("wrist" in names, "q5 = 0 is a wrist singularity")
    far = np.eye(4)
    far[:3, 3] = [3.0, 0.0, 0.0]
    nr.show_value("solutions for a target 3 m away", len(ik.analytic(puma, far)))
    nr.check(len(ik.analytic(puma, far)) == 0, "an unreachable target has 0 solutions")
    labels = _branch_names("spherical-wrist", np.flatnonzero(slots.valid))
    fig = plot.ik_solutions(free, T, sols, labels=labels)
    nr.save(fig, "puma_solutions.png", caption="Puma 560: all 8 solutions (no limits)")


def main(argv: list[str] | None = None) -> int:
    nr = Narrator.from_argv(argv, __file__, __doc__)
    step_1_pieper_criterion(nr)
    step_2_why_the_ur_has_one(nr)
    step_3_all_eight_pictured(nr)
    step_4_the_industrial_wrist(nr)
    return nr.finish()


if __name__ == "__main__":
    raise SystemExit(main())
