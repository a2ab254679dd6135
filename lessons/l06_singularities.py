"""Lesson 6: Singularities.

Learning goals
--------------
1. Follow manipulability and the Jacobian condition number along a path
   through a wrist singularity, and see them reach zero and infinity.
2. Read what the Jacobian loses there: a joint motion that does not move the
   tool, and a tool motion that no joint motion produces.
3. Watch plain pseudo-inverse Newton steps blow up near the singularity while
   damped least squares stays bounded, and why the library's solver adapts
   its damping.

MATLAB habit being unlearned
----------------------------
Writing ``dq = pinv(J) * e`` (or ``J \\ e``) and trusting it everywhere,
because it works in the middle of the workspace; the "Matrix is close to
singular" warning is scrolled past, and the arm spins its wrist.

Run
---
    python -m lessons.l06_singularities [--out DIR] [--seed N] [--quiet] [--quick]
    sandbox lesson 6
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

import sandbox
from sandbox import dh, ik, plot, spatial, units
from sandbox.ik import closed_form, numerical
from sandbox.lesson import Narrator

ROBOT = "puma560"
#: The path: q5 goes from +30 to -30 deg through 0, the other joints fixed.
Q_START_DEG = (10.0, 45.0, -120.0, 30.0, 30.0, 20.0)
#: Samples along the path (odd, so that the middle one is exactly q5 = 0).
N_SAMPLES = 201
#: IK demonstration: start 1 mrad from the singularity, target 0.2 rad away.
Q5_START = 1e-3
Q5_TARGET = 0.2
Q4_CHANGE = 0.5
#: Newton iterations compared.
N_STEPS = 10
#: Fixed damping of the textbook damped-least-squares step [m or rad].
DLS_LAMBDA = 0.05


def _path() -> np.ndarray:
    qa = units.rad_from_deg(Q_START_DEG)
    qb = qa.copy()
    qb[4] = -qa[4]
    s = np.linspace(0.0, 1.0, N_SAMPLES)
    return qa + s[:, None] * (qb - qa)


def step_1_along_a_path(nr: Narrator) -> None:
    nr.step("Manipulability and condition number through a wrist singularity")
    robot = sandbox.load_robot(ROBOT)
    Q = _path()
    m = dh.manipulability(robot, Q)
    c = dh.condition_number(robot, Q)
    mid = N_SAMPLES // 2
    nr.say(
        f"""The {robot.name} moves joint 5 from {Q_START_DEG[4]:g} to
        {-Q_START_DEG[4]:g} deg with the other joints fixed. At q5 = 0 axes 4
        and 6 line up. Along the path:"""
    )
    nr.show_value("manipulability at the ends", m[[0, -1]])
    nr.show_value("manipulability at q5 = 0", m[mid])
    nr.show_value("condition number at the ends", c[[0, -1]])
    nr.show_value("condition number at q5 = 0", c[mid])
    nr.check(m[mid] < 1e-12 * m.max(), "manipulability drops to zero at q5 = 0")
    nr.check(c[mid] > 1e12 and c[[0, -1]].max() < 100, "cond(J) explodes only there")
    names = closed_form.classify_singularity(robot, Q[mid])
    nr.show_value("classify_singularity at q5 = 0", ", ".join(names))
    nr.check(names == ("wrist",), "the closed form names it a wrist singularity")
    fig = plot.path_metrics(robot, Q)
    nr.save(
        fig, "path_metrics.png", caption="Manipulability and cond(J) along the path"
    )


def step_2_what_the_jacobian_loses(nr: Narrator) -> None:
    nr.step("What the Jacobian loses at the singularity")
    robot = sandbox.load_robot(ROBOT)
    q = _path()[N_SAMPLES // 2]
    J = robot.jacobian(q)
    U, s, Vt = np.linalg.svd(J)
    nr.say(
        """The singular values of J say how much tool velocity each joint
        direction buys. At q5 = 0 the smallest one vanishes:"""
    )
    nr.show_value("singular values of J", s)
    v = Vt[-1]
    nr.say("Its right singular vector is a joint motion that moves nothing:")
    nr.show_value("null-space joint direction", v)
    moved = robot.fkine(q + 0.3 * v)
    pos, rot = spatial.pose_error(moved, robot.fkine(q))
    nr.show_value("tool change after 0.3 rad along it", max(pos, rot), "m or rad")
    nr.check(
        abs(abs(v[3]) - abs(v[5])) < 1e-9 and v[3] * v[5] < 0,
        "the null direction turns joints 4 and 6 equally and oppositely",
    )
    nr.check(max(pos, rot) < 1e-12, "turning along it leaves the tool pose unchanged")
    u = U[:, -1]
    nr.say(
        """Its left singular vector is a tool velocity [v; w] that no joint
        velocity can produce: the arm has lost one direction of motion."""
    )
    nr.show_value("unreachable tool velocity direction [v; w]", u)
    nr.check(np.abs(J.T @ u).max() < 1e-12, "J^T u = 0: no joint velocity makes it")


def step_3_pinv_vs_damped(nr: Narrator) -> None:
    nr.step("Pseudo-inverse steps blow up; damped least squares does not")
    robot = sandbox.load_robot(ROBOT)
    q0, T = _near_singular_start_and_goal(robot)
    nr.say(
        f"""Start {Q5_START:g} rad from the singularity (q5 = {Q5_START:g}) and
        ask for a pose {Q5_TARGET:g} rad away in q5 and {Q4_CHANGE:g} rad in q4.
        Plain Newton takes dq = pinv(J) e
        (sandbox.ik.numerical.pinv_newton_steps); damped least squares
        takes dq = J^T (J J^T + lambda^2 I)^-1 e with lambda = {DLS_LAMBDA:g}."""
    )
    h = numerical.pinv_newton_steps(robot, T, q0, N_STEPS)
    dls_q, dls_step, dls_rot = _dls_steps(robot, T, q0)
    nr.show_value("cond(J) at the start", h.cond[0])
    nr.show_value("first pinv step (largest joint change)", h.step[0], "rad")
    nr.show_value("first DLS step", dls_step[0], "rad")
    spin = np.abs(h.q[-1] - q0).max()
    nr.show_value("pinv: how far the joints went in the end", spin, "rad")
    nr.show_value("pinv: final rotation error", h.rot_err[-1], "rad")
    nr.show_value("DLS: final rotation error", dls_rot[-1], "rad")
    nr.check(h.step[0] > 10, "the first pseudo-inverse step turns a joint over 10 rad")
    nr.check(dls_step.max() < 1, "every damped step stays under 1 rad")
    nr.check(
        spin > 2 * np.pi,
        "pinv 'converges' to a configuration more than a full turn away",
    )
    nr.say(
        """Fixed damping bounds the step but slows convergence near the answer.
        sandbox.ik.numeric adapts lambda (Levenberg-Marquardt): large where
        the linear model is bad, small where it is good:"""
    )
    r = ik.numeric(robot, T, q0=q0)
    nr.show_value("numeric: success", r.success)
    nr.show_value("numeric: iterations", r.iterations)
    nr.show_value("numeric: rotation error", r.rot_err, "rad")
    nr.show_value("numeric: largest joint change", np.abs(r.q - q0).max(), "rad")
    nr.check(
        r.success and np.abs(r.q - q0).max() < 1.0,
        "adaptive damping reaches the target without spinning the wrist",
    )

    fig = _pinv_vs_dls_figure(robot, h, (dls_q, dls_step, dls_rot), q0, spin)
    nr.save(fig, "pinv_vs_dls.png", caption="Pseudo-inverse vs damped steps")


def _near_singular_start_and_goal(robot):
    """The start q0, Q5_START rad from the wrist singularity, and the goal
    pose T: Q5_TARGET in q5 and Q4_CHANGE further in q4."""
    q0 = units.rad_from_deg(Q_START_DEG)
    q0[4] = Q5_START
    q_goal = q0.copy()
    q_goal[3] += Q4_CHANGE
    q_goal[4] = Q5_TARGET
    return q0, robot.fkine(q_goal)


def _dls_steps(robot, T, q0):
    """N_STEPS damped least-squares steps dq = J^T (J J^T + lambda^2 I)^-1 e.

    Returns the configurations visited (q0 first), the largest joint change
    of each step [rad] and the rotation error before and after each step [rad].
    """
    q, dls_step, dls_rot = q0.copy(), [], [spatial.pose_error(robot.fkine(q0), T)[1]]
    dls_q = [q0]
    for _ in range(N_STEPS):
        e = spatial.pose_error_vector(robot.fkine(q), T)
        J = robot.jacobian(q)
        dq = J.T @ np.linalg.solve(J @ J.T + DLS_LAMBDA**2 * np.eye(6), e)
        q = q + dq
        dls_q.append(q)
        dls_step.append(np.abs(dq).max())
        dls_rot.append(spatial.pose_error(robot.fkine(q), T)[1])
    return dls_q, np.array(dls_step), np.array(dls_rot)


def _pinv_vs_dls_figure(robot, h, dls, q0, spin) -> Figure:
    """Step size, rotation error and joint travel of the two methods, per step."""
    dls_q, dls_step, dls_rot = dls
    fig = Figure(figsize=(15, 4.8))
    ax1, ax2, ax3 = fig.subplots(1, 3)
    k = np.arange(1, N_STEPS + 1)
    ax1.semilogy(k, h.step, "o-", color="#d62728", label="pinv(J) e")
    ax1.semilogy(
        k, dls_step, "s-", color="#1f77b4", label=f"DLS, lambda={DLS_LAMBDA:g}"
    )
    ax1.set(xlabel="iteration", ylabel="largest joint change [rad]", title="step size")
    ax2.semilogy(
        np.arange(N_STEPS + 1),
        np.maximum(h.rot_err, 1e-17),
        "o-",
        color="#d62728",
        label="pinv(J) e",
    )
    ax2.semilogy(np.arange(N_STEPS + 1), dls_rot, "s-", color="#1f77b4", label="DLS")
    ax2.set(xlabel="iteration", ylabel="rotation error [rad]", title="error")
    # The price of pinv's tiny error: how far the joints travel to get there.
    travel = np.abs(np.asarray(h.q) - q0).max(axis=1)
    ax3.plot(np.arange(len(travel)), travel, "o-", color="#d62728", label="pinv(J) e")
    dls_travel = np.abs(np.array(dls_q) - q0).max(axis=1)
    ax3.plot(
        np.arange(len(dls_travel)), dls_travel, "s--", color="#1f77b4", label="DLS"
    )
    ax3.annotate(
        f"pinv ends {spin:.0f} rad ({spin / (2 * np.pi):.1f} turns) away",
        (len(travel) - 1, travel[-1]), xytext=(0.08, 0.65), ha="left",
        textcoords="axes fraction", arrowprops={"arrowstyle": "->"},
    )  # fmt: skip
    ax3.set(xlabel="iteration", ylabel="largest |q - q0| [rad]", title="joint travel")
    for ax in (ax1, ax2, ax3):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="center right")
    fig.suptitle(
        f"{robot.name}: Newton steps starting {Q5_START:g} rad from q5 = 0 "
        "(pinv's small error costs a wrist spin)"
    )
    fig.subplots_adjust(left=0.06, right=0.98, bottom=0.13, top=0.85, wspace=0.3)
    return fig


def main(argv: list[str] | None = None) -> int:
    nr = Narrator.from_argv(argv, __file__, __doc__)
    step_1_along_a_path(nr)
    step_2_what_the_jacobian_loses(nr)
    step_3_pinv_vs_damped(nr)
    return nr.finish()


if __name__ == "__main__":
    raise SystemExit(main())
