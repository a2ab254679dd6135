"""Lesson 7: PyBullet's inverse kinematics and its silent traps.

Learning goals
--------------
1. Measure ``calculateInverseKinematics`` with its defaults, tuned
   (iterations, threshold, ``IK_DLS`` with a small ``jointDamping``) and with
   null-space limits, against the sandbox's closed-form and numeric solvers:
   success rate at 1e-6, median errors and time per target.
2. Recognise the silent traps: the answer depends on the joint state reset
   before the call; one null-space list of the wrong length switches all four
   off without a word; answers lie outside the joint limits; an unreachable
   target still gets an answer.
3. Know that PyBullet's stopping test is the position residual only, so a
   small threshold does not buy orientation accuracy, and a position-only
   call leaves the orientation to chance.

MATLAB habit being unlearned
----------------------------
Trusting an IK call that returns a joint vector as having solved the pose
(as ``ikine`` with its defaults invites), without computing the FK of the
answer and comparing it with the target.

Run
---
    python -m lessons.l07_pybullet_ik [--out DIR] [--seed N] [--quiet] [--quick]
    sandbox lesson 7
"""

from __future__ import annotations

import functools
import time

import numpy as np

import sandbox
from sandbox import dh, ik, limits, plot, spatial
from sandbox.bullet import BulletArm, pb
from sandbox.errors import BulletError
from sandbox.ik import pybullet_ik
from sandbox.lesson import Narrator

#: Random reachable targets for the statistics (quick mode: a fifth).
N_TARGETS = 100
#: Success: our FK of the answer within this of the target [m and rad].
SUCCESS_TOL = 1e-6
#: The PyBullet settings compared, rows of the sandbox's one table
#: (sandbox.ik.pybullet_ik.SETTINGS), as the lesson's table names them.
VARIANTS = {
    f"PyBullet {name}": name
    for name in ("defaults", "200 it", "200 it, damping 1e-6", "200 it, null space")
}
#: Iterations and residual threshold of the "tuned" calls.
TUNED = pybullet_ik.SETTINGS["200 it"]
TUNED_ITER, TUNED_THRESHOLD = TUNED["max_iter"], TUNED["threshold"]
#: The small joint damping of the tuned IK_DLS call (PyBullet's default: 0.5).
SMALL_DAMPING = pybullet_ik.SETTINGS["200 it, damping 1e-6"]["joint_damping"]
#: Panda targets for the joint-limit count (quick mode: a fifth).
N_LIMIT_TARGETS = 100
#: A target no arm here can reach [m].
FAR_POINT = (3.0, 0.0, 0.5)


def _targets(robot, rng, n):
    Q = dh.random_q(robot, rng, size=n)
    return Q, robot.fkine(Q)


def _raw(arm, T, **kwargs):
    """A bare ``calculateInverseKinematics`` call (no wrapper), as an array."""
    pos = T[:3, 3].tolist()
    orn = spatial.quat_xyzw_from_matrix(T[:3, :3]).tolist()
    out = pb.calculateInverseKinematics(
        arm.body, arm.ee_index, pos, orn, physicsClientId=arm.client, **kwargs
    )
    return np.asarray(out, dtype=np.float64)


def _outside(robot, q) -> np.ndarray:
    return ~limits.within_limits(robot, np.atleast_2d(q))


def _judged(robot, T, q) -> tuple[float, float, bool]:
    """Our judge of answers q for target T: worst errors, all good?"""
    v = ik.judge(robot, T, q, tol_pos=SUCCESS_TOL, tol_rot=SUCCESS_TOL)
    return float(np.max(v.pos_err)), float(np.max(v.rot_err)), bool(np.all(v.ok))


@functools.lru_cache(maxsize=2)
def _statistics(seed: int, quick: bool) -> dict:
    """Every method on the same UR5 targets: errors and time per target."""
    robot = sandbox.load_robot("ur5")
    n = N_TARGETS // (5 if quick else 1)
    _, Ts = _targets(robot, np.random.default_rng(seed), n)
    tol = {"tol_pos": SUCCESS_TOL, "tol_rot": SUCCESS_TOL}
    rows: dict[str, dict] = {}

    def measure(name, solve):
        pos, rot, ok, sec = np.empty(n), np.empty(n), np.empty(n, bool), np.empty(n)
        for k, T in enumerate(Ts):
            t0 = time.perf_counter()
            pos[k], rot[k], ok[k] = _judged(robot, T, solve(T))
            sec[k] = time.perf_counter() - t0
        rows[name] = {"pos": pos, "rot": rot, "sec": sec, "success": ok.mean()}

    with BulletArm(robot, visuals=False) as arm:
        for name, key in VARIANTS.items():
            kwargs = pybullet_ik.settings(arm, key)

            def solve(T, kwargs=kwargs):
                return pybullet_ik.bullet_ik(arm, T, **tol, **kwargs).q

            measure(name, solve)

    def analytic(T):
        sols = ik.analytic(robot, T)  # judged all: the worst of up to 8
        return sols if len(sols) else np.full((1, robot.n), np.nan)

    measure("ours: closed form (all branches)", analytic)
    measure("ours: numeric LM", lambda T: ik.numeric(robot, T, rng=seed).q)
    return {"n": n, "rows": rows}


def step_1_accuracy_and_time(nr) -> None:
    nr.step("Defaults vs tuned vs null space vs our solvers, on the same targets")
    stats = _statistics(nr.seed, nr.quick)
    rows, n = stats["rows"], stats["n"]
    nr.say(
        f"""{n} random reachable UR5 targets (the FK of random configurations
        within the limits). Every answer is judged by our FK, because
        PyBullet reports no error (sandbox.ik.judge): a success is within
        {SUCCESS_TOL:g} m and {SUCCESS_TOL:g} rad, and within the limits.
        PyBullet's defaults are 20 iterations, a residual threshold of 1e-4 m
        and joint damping 0.5 (IK_DLS); the start state is reset to zeros
        before every call. Times are per target on this machine, judging the
        answer with our FK included."""
    )
    lines = [
        f"{'method':<36}{'success':>8}{'median |dp| m':>15}{'median |dR| rad':>17}"
        f"{'median time':>13}"
    ]
    for name, row in rows.items():
        lines.append(
            f"{name:<36}{row['success']:>8.0%}{np.median(row['pos']):>15.1e}"
            f"{np.median(row['rot']):>17.1e}{1e6 * np.median(row['sec']):>10.0f} us"
        )
    nr.block("\n".join(lines))
    d = rows["PyBullet defaults"]
    t = rows["PyBullet 200 it"]
    dls = rows["PyBullet 200 it, damping 1e-6"]
    ns = rows["PyBullet 200 it, null space"]
    ours = rows["ours: closed form (all branches)"], rows["ours: numeric LM"]
    nr.check(
        d["success"] < 0.1 and np.median(d["pos"]) > 1e-3,
        f"PyBullet's defaults almost never solve the pose (median error "
        f"{np.median(d['pos']):.2g} m)",
    )
    nr.check(
        t["success"] < dls["success"],
        "more iterations alone help less than a small joint damping",
    )
    nr.check(
        dls["success"] > 0.5,
        f"damping {SMALL_DAMPING:g} solves most targets ({dls['success']:.0%})",
    )
    nr.check(
        np.median(ns["pos"]) > np.median(dls["pos"]),
        "null-space mode is less accurate than plain DLS with small damping",
    )
    nr.check(
        all(row["success"] == 1.0 for row in ours),
        "our closed form (every branch) and numeric LM solve every target",
    )
    nr.say(
        """Small damping makes DLS a near Gauss-Newton step, which converges
        in a few iterations; damping 0.5 shortens every step so much that 20
        (or 200) iterations do not get there. The closed form is exact by
        construction and returns all solutions; our LM is slower per call
        but never stops short of the tolerance."""
    )
    fig = plot.error_histograms(
        {name: row["pos"] for name, row in rows.items()},
        xlabel="tool position error of the answer, by our FK [m]",
        title=f"UR5, {n} random reachable targets",
    )
    nr.save(fig, "position_errors.png", caption="Position error of every IK method")
    fig = plot.error_histograms(
        {name: row["rot"] for name, row in rows.items()},
        xlabel="tool rotation error of the answer, by our FK [rad]",
        title=f"UR5, {n} random reachable targets",
    )
    nr.save(fig, "rotation_errors.png", caption="Rotation error of every IK method")


def step_2_the_start_state(nr) -> None:
    nr.step("Trap 1: the answer depends on what was reset before")
    robot = sandbox.load_robot("panda")
    _, T = _targets(robot, nr.rng, 1)
    T = T[0]
    starts = dh.random_q(robot, nr.rng, size=3)
    with BulletArm(robot, visuals=False) as arm:
        answers = []
        for q in starts:
            arm.set_q(q)  # whatever the program did before
            answers.append(_raw(arm, T, maxNumIterations=TUNED_ITER))
        arm.set_q(starts[1])
        again = _raw(arm, T, maxNumIterations=TUNED_ITER)
        wrapped = []
        for q in starts:
            arm.set_q(q)
            wrapped.append(pybullet_ik.bullet_ik(arm, T, np.zeros(robot.n)).q)
    answers, wrapped = np.array(answers), np.array(wrapped)
    spread = np.abs(answers - answers[0]).max()
    pos, rot = spatial.pose_error(robot.fkine(answers), T)
    nr.say(
        """The same Panda target, the same call, after three different
        resetJointState histories. calculateInverseKinematics starts from the
        body's current joint state unless currentPositions is given:"""
    )
    nr.block(
        "\n".join(
            f"after reset {i + 1}: q = {np.round(a, 2)}  |dp| = {p:.1e} m"
            + ("  (outside the limits)" if out else "")
            for i, (a, p, out) in enumerate(
                zip(answers, pos, _outside(robot, answers), strict=True)
            )
        )
    )
    nr.show_value("largest difference between the answers", spread, "rad")
    nr.say(
        """Each stopped once the position was within the default threshold
        (1e-4 m), wherever it had started."""
    )
    nr.check(spread > 1e-2, "three histories, three different answers")
    nr.check(
        np.array_equal(again, answers[1]),
        "the same history gives the same answer (it is the state, not chance)",
    )
    nr.say(
        """sandbox.ik.pybullet_ik.bullet_ik resets the joints to an explicit
        start (here zeros) and passes currentPositions, so the history no
        longer matters:"""
    )
    nr.show_value(
        "bullet_ik, largest difference", np.abs(wrapped - wrapped[0]).max(), "rad"
    )
    nr.check(
        np.array_equal(wrapped, np.repeat(wrapped[:1], len(wrapped), axis=0)),
        "with an explicit start, every history gives the same answer",
    )


def step_3_list_lengths(nr) -> None:
    nr.step("Trap 2: one list one element short switches the null space off")
    robot = sandbox.load_robot("panda")
    _, T = _targets(robot, nr.rng, 1)
    T = T[0]
    with BulletArm(robot, visuals=False) as arm:
        ns = pybullet_ik.null_space_from_limits(arm)
        lists = {
            "lowerLimits": ns.lower.tolist(),
            "upperLimits": ns.upper.tolist(),
            "jointRanges": ns.ranges.tolist(),
            "restPoses": ns.rest.tolist(),
        }
        short = {**lists, "restPoses": lists["restPoses"][:-1]}
        common = {"maxNumIterations": TUNED_ITER}
        arm.set_q(np.zeros(robot.n))
        plain = _raw(arm, T, **common)
        with_ns = _raw(arm, T, **common, **lists)
        with_short = _raw(arm, T, **common, **short)
        try:
            pybullet_ik.bullet_ik(
                arm, T, null_space=pybullet_ik.NullSpace(ns.lower, ns.upper,
                ns.ranges, ns.rest[:-1])
            )  # fmt: skip
            message = ""
        except BulletError as exc:
            message = str(exc)
    nr.say(
        f"""The four null-space lists (lowerLimits, upperLimits, jointRanges,
        restPoses) must each have one value per movable joint ({robot.n}).
        Three calls on one Panda target from the same start: without them,
        with all four, and with restPoses one value short ({robot.n - 1}):"""
    )
    nr.block(
        "\n".join(
            f"{name:<28} q = {np.round(q, 3)}"
            for name, q in (
                ("no null space", plain),
                ("null space, all four right", with_ns),
                ("restPoses one short", with_short),
            )
        )
    )
    nr.check(
        not np.array_equal(with_ns, plain), "the null-space lists change the answer"
    )
    nr.check(
        np.array_equal(with_short, plain),
        "one short list: bit for bit the answer without any null space (no error, "
        "no warning)",
    )
    nr.say("The wrapper's NullSpace checks the lengths and refuses instead:")
    nr.block(message)
    nr.check("silently ignore" in message, "sandbox raises BulletError naming it")


def step_4_limits_and_no_solution(nr) -> None:
    nr.step("Trap 3: answers outside the joint limits, and no 'no solution'")
    robot = sandbox.load_robot("panda")
    m = N_LIMIT_TARGETS // (5 if nr.quick else 1)
    _, Ts = _targets(robot, nr.rng, m)
    with BulletArm(robot, visuals=False) as arm:
        ns = pybullet_ik.null_space_from_limits(arm)
        lists = {
            "lowerLimits": ns.lower.tolist(),
            "upperLimits": ns.upper.tolist(),
            "jointRanges": ns.ranges.tolist(),
            "restPoses": ns.rest.tolist(),
        }
        plain, limited = [], []
        for T in Ts:
            arm.set_q(ns.rest)
            plain.append(_raw(arm, T, maxNumIterations=TUNED_ITER))
            arm.set_q(ns.rest)
            limited.append(_raw(arm, T, maxNumIterations=TUNED_ITER, **lists))
        far = np.eye(4)
        far[:3, 3] = FAR_POINT
        arm.set_q(ns.rest)
        q_far = _raw(arm, far)
        res_far = pybullet_ik.bullet_ik(arm, far, ns.rest)
    out_plain = _outside(robot, np.array(plain)).mean()
    out_limited = _outside(robot, np.array(limited)).mean()
    nr.say(
        f"""{m} random reachable Panda targets (its datasheet limits, e.g. q4
        in [{robot.qlim[3, 0]:.3g}, {robot.qlim[3, 1]:.3g}] rad). PyBullet
        never clamps its answer; the null-space term only pushes away from
        the limits:"""
    )
    nr.show_value("answers outside the limits, no null space", f"{out_plain:.0%}")
    nr.show_value("answers outside the limits, null space", f"{out_limited:.0%}")
    nr.check(out_plain > 0.2, "without a null space many answers break a limit")
    nr.check(
        0 < out_limited < out_plain,
        "the null space reduces that, but does not guarantee the limits",
    )
    err_far = float(np.linalg.norm(robot.fkine(q_far)[:3, 3] - np.array(FAR_POINT)))
    nr.say(
        f"""A target {np.linalg.norm(FAR_POINT):.2f} m from the base, far out
        of reach: PyBullet still returns a joint vector, with no flag."""
    )
    nr.show_value("PyBullet's answer", q_far, "rad", digits=3)
    nr.show_value("its tool is this far from the target", err_far, "m")
    nr.check(
        np.all(np.isfinite(q_far)) and err_far > 1.0,
        "PyBullet answers an unreachable target as if it were solved",
    )
    nr.show_value("bullet_ik success", res_far.success)
    nr.block(res_far.reason)
    res_num = ik.numeric(robot, far, rng=nr.seed)
    nr.show_value("sandbox.ik.numeric reason", res_num.reason)
    nr.check(
        not res_far.success and not res_num.success,
        "the sandbox's wrapper and solver say it is not solved, and why",
    )


def step_5_position_only_residual(nr) -> None:
    nr.step("Trap 4: the stopping test looks at position only")
    stats = _statistics(nr.seed, nr.quick)
    dls = stats["rows"]["PyBullet 200 it, damping 1e-6"]
    robot = sandbox.load_robot("ur5")
    n = stats["n"]
    _, Ts = _targets(robot, np.random.default_rng(nr.seed), n)
    with BulletArm(robot, visuals=False) as arm:
        pos_only = [pybullet_ik.bullet_ik(arm, T, position_only=True) for T in Ts]
        damped = pybullet_ik.settings(arm, "200 it, damping 1e-6")
        pos_only_tuned = [
            pybullet_ik.bullet_ik(arm, T, position_only=True, **damped) for T in Ts
        ]
    ok = (dls["pos"] < SUCCESS_TOL) & np.isfinite(dls["rot"])
    pos_med, rot_med = np.median(dls["pos"][ok]), np.median(dls["rot"][ok])
    nr.say(
        f"""PyBullet stops iterating when the *position* distance falls below
        residualThreshold; the orientation error is never tested. In the
        damped runs of step 1 (threshold {TUNED_THRESHOLD:g}), on the targets
        whose position converged:"""
    )
    nr.show_value("median position error", pos_med, "m")
    nr.show_value("median rotation error", rot_med, "rad")
    nr.check(
        rot_med > 1e3 * pos_med,
        "the position is exact to rounding while the orientation lags by orders "
        "of magnitude: the loop stopped on position",
    )
    rot_only = np.array([r.rot_err for r in pos_only])
    rot_only_t = np.array([r.rot_err for r in pos_only_tuned])
    pos_only_t = np.array([r.pos_err for r in pos_only_tuned])
    nr.say(
        """Without targetOrientation (a position-only call) the orientation is
        whatever the iteration ends at, even when the position is solved:"""
    )
    nr.show_value("position-only, tuned: median position error", np.median(pos_only_t),
                  "m")  # fmt: skip
    nr.show_value("position-only, tuned: median rotation error", np.median(rot_only_t),
                  "rad")  # fmt: skip
    nr.show_value("position-only, defaults: median rotation error",
                  np.median(rot_only), "rad")  # fmt: skip
    nr.check(
        np.median(pos_only_t) < SUCCESS_TOL and np.median(rot_only_t) > 0.1,
        "position-only: the point is reached, the orientation is left to chance",
    )
    fig = plot.error_histograms(
        {
            "full pose, DLS small damping": dls["rot"],
            "position only, DLS small damping": rot_only_t,
            "position only, defaults": rot_only,
        },
        xlabel="tool rotation error of the answer [rad]",
        title="UR5: what the position-only stopping test leaves",
    )
    nr.save(fig, "position_only.png", caption="Orientation left by position-only IK")


def main(argv: list[str] | None = None) -> int:
    nr = Narrator.from_argv(argv, __file__, __doc__)
    step_1_accuracy_and_time(nr)
    step_2_the_start_state(nr)
    step_3_list_lengths(nr)
    step_4_limits_and_no_solution(nr)
    step_5_position_only_residual(nr)
    return nr.finish()


if __name__ == "__main__":
    raise SystemExit(main())
