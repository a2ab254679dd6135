"""Lesson 11: Speed, measured on your machine.

Learning goals
--------------
1. Measure the cost of the per-link loop a first MATLAB port writes against
   one vectorized call over a whole batch of configurations.
2. See how the cost per configuration falls with the batch size, that
   "vectorized" is not always "SIMD" (which numpy functions does your build
   run on vector registers?), and why memory decides for very large batches.
3. Compare the throughput of closed-form, numeric and PyBullet IK, with the
   success rate next to each time: a fast wrong answer is not fast.

MATLAB habit being unlearned
----------------------------
``for i = 1:N, T(:,:,i) = fkine(q(i,:)); end``: calling a per-configuration
function in a loop, which costs tens of microseconds of interpreter work per
call in Python, and judging a solver by its speed without its accuracy.

Run
---
    python -m lessons.l11_speed [--out DIR] [--seed N] [--quiet] [--quick]
    sandbox lesson 11

The figures are measured now, on this machine, with the same timing code as
``sandbox bench`` (medians of repeats).  A shared machine is noisy: read the
ratios, not the last digit.
"""

from __future__ import annotations

import time

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import NullFormatter

import sandbox
from sandbox import accel, bench, dh, ik
from sandbox.lesson import Narrator
from sandbox.spatial import pose_error

#: The arm of this lesson.
ROBOT = "ur5"
#: Configurations in the loop-vs-batch comparison.
N_LOOP = 2000
#: Batch sizes of the cost curve (quick mode stops at 10 000).
BATCH_SIZES = (1, 10, 100, 1_000, 10_000, 50_000)
#: IK targets per method (quick mode: a third).
N_TARGETS = 30
#: A solve counts as a success at this accuracy [m and rad].
IK_TOL = 1e-6


def _per_config(fn, n: int, repeat: int = 5) -> float:
    """Fastest seconds per configuration of ``fn`` doing ``n`` of them.

    The fastest repeat is the one least disturbed by other processes, so the
    ratios this lesson checks hold on a busy machine too.
    """
    return bench.time_call(fn, repeat=repeat)[1] / n


def step_1_loop_versus_batch(nr: Narrator) -> None:
    nr.step("A per-link loop per configuration vs one call over the batch")
    robot = sandbox.load_robot(ROBOT)
    Q = dh.random_q(robot, nr.rng, N_LOOP)
    nr.say(
        "The first port of MATLAB code builds a 4x4 np.array per link and "
        "multiplies with np.dot, once per configuration, in a Python loop "
        "(sandbox.bench.naive_fkine).  The sandbox's fkine takes all the "
        "configurations at once: q of shape (N, 6) gives T of shape (N, 4, 4)."
    )
    loop = np.array([bench.naive_fkine(robot, q) for q in Q])
    batch = robot.fkine(Q)
    err = np.abs(loop - batch).max()
    nr.show_value("largest difference between the two", err, "m")
    nr.check(err < 1e-12, "the loop and the batch compute the same poses")
    t_loop = _per_config(lambda: [bench.naive_fkine(robot, q) for q in Q], N_LOOP)
    t_single = _per_config(lambda: [robot.fkine(q) for q in Q], N_LOOP)
    t_batch = _per_config(lambda: robot.fkine(Q), N_LOOP)
    nr.show_value("naive loop, per configuration", t_loop * 1e6, "us")
    nr.show_value("sandbox fkine called in a loop", t_single * 1e6, "us")
    nr.show_value(
        f"sandbox fkine on the whole batch (N = {N_LOOP})", t_batch * 1e9, "ns"
    )
    nr.show_value("speed-up of the batch over the naive loop", t_loop / t_batch, "x")
    nr.check(t_loop / t_batch > 5, "one batched call is more than 5x faster per pose")
    if accel.available():
        nr.say(
            f"Numba is installed: batches of {accel.MIN_BATCH} or more run a "
            "compiled loop."
        )


def step_2_cost_against_batch_size(nr: Narrator) -> dict[str, list[float]]:
    nr.step("Cost per configuration against batch size")
    robot = sandbox.load_robot(ROBOT)
    sizes = [n for n in BATCH_SIZES if not (nr.quick and n > 10_000)]
    compiled = f" (Numba for N >= {accel.MIN_BATCH})" if accel.available() else ""
    ours = "sandbox fkine" + compiled
    curves: dict[str, list[float]] = {
        ours: [],
        "textbook (N, n, 4, 4) product": [],
    }
    for n in sizes:
        Q = dh.random_q(robot, nr.rng, n)
        curves[ours].append(_per_config(lambda Q=Q: robot.fkine(Q), n))
        curves["textbook (N, n, 4, 4) product"].append(
            _per_config(lambda Q=Q: dh.chain_by_matrices(robot, Q), n)
        )
    table = [f"{'N':>8}  {'sandbox fkine':>14}  {'textbook product':>17}"]
    for n, fast, slow in zip(sizes, *curves.values(), strict=True):
        table.append(f"{n:>8}  {fast * 1e9:>11.0f} ns  {slow * 1e9:>14.0f} ns")
    nr.block("\n".join(table))
    nr.say(
        "One call has a fixed cost (checking the input, building arrays), so "
        "small batches pay it per configuration; large ones share it.  The "
        "textbook version builds every 4x4 link matrix and multiplies full "
        "matrices; the sandbox applies each elementary rotation to the two "
        "frame columns it changes, in chunks of 8192 rows that stay in cache."
    )
    nr.check(
        curves[ours][0] > 10 * min(curves[ours]),
        "batching makes each configuration more than 10x cheaper than N = 1",
    )
    fig = Figure(figsize=(7.0, 4.2), layout="constrained")
    ax = fig.add_subplot()
    for label, values in curves.items():
        ax.loglog(sizes, np.array(values) * 1e9, "o-", label=label)
    ax.set_xlabel("batch size N [configurations]")
    ax.set_ylabel("time per configuration [ns]")
    ax.yaxis.set_minor_formatter(NullFormatter())  # measured span: decades only
    ax.set_title(f"FK cost per configuration ({robot.name}, this machine)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    nr.save(
        fig, "fk_cost_vs_batch.png", caption="FK cost per configuration vs batch size"
    )
    return curves


def step_3_trig_inside(nr: Narrator) -> None:
    nr.step("Inside the batch: sines and cosines, and which numpy calls are SIMD")
    from sandbox.dh import cos_sin

    n = 2_000 if nr.quick else 10_000
    theta = np.ascontiguousarray(dh.random_q(sandbox.load_robot(ROBOT), nr.rng, n).T)
    nr.say(
        "Every configuration of a 6-joint arm needs 6 cosines and 6 sines.  "
        "np.cos and np.sin take the whole array at once, but a numpy build "
        "may still evaluate them one element at a time with the C library, "
        "while other functions (np.tan, here) run on SIMD registers.  The "
        "sandbox's FK takes both from one tangent of the half angle, "
        "t = tan(theta/2): cos = (1 - t^2)/(1 + t^2), sin = 2t/(1 + t^2)."
    )
    t_libm = _per_config(lambda: (np.cos(theta), np.sin(theta)), n, repeat=5)
    t_half = _per_config(lambda: cos_sin(theta), n, repeat=5)
    c, s = cos_sin(theta)
    err = max(np.abs(c - np.cos(theta)).max(), np.abs(s - np.sin(theta)).max())
    nr.show_value("np.cos + np.sin, 6 joints, per configuration", t_libm * 1e9, "ns")
    nr.show_value("one np.tan and 5 arithmetic passes (cos_sin)", t_half * 1e9, "ns")
    nr.show_value("ratio on this machine", t_libm / t_half, "x")
    nr.show_value("largest difference from np.cos / np.sin", err, "")
    nr.check(err < 4.5e-16, "the half-angle formulas agree with np.cos/np.sin to 2 ulp")
    nr.say(
        "The ratio is a property of this numpy build and this CPU (about 7x on "
        "the project's AVX-512 machine; near 1 where tan is not vectorized "
        "either).  Measure before you choose a formula for speed, and check "
        "the answer against the plain one, as here."
    )


def step_4_memory(nr: Narrator) -> None:
    nr.step("Memory: why very large batches are cut into chunks")
    robot = sandbox.load_robot(ROBOT)
    n = 20_000 if nr.quick else 50_000
    Q = dh.random_q(robot, nr.rng, n)
    out_mib = n * 16 * 8 / 2**20
    chunked = bench.peak_bytes(lambda: robot.fkine(Q)) / 2**20
    textbook = bench.peak_bytes(lambda: dh.chain_by_matrices(robot, Q)) / 2**20
    nr.show_value(f"output T for N = {n}", out_mib, "MiB")
    nr.show_value("peak memory, sandbox fkine (chunked)", chunked, "MiB")
    nr.show_value("peak memory, textbook product (all at once)", textbook, "MiB")
    nr.say(
        "The textbook version holds all N x n link matrices and every "
        "intermediate frame at once; the chunked chain needs the output plus "
        "a few small temporaries, whatever N is."
    )
    nr.check(textbook > 3 * chunked, "the one-shot product needs over 3x the memory")


def _time_per_target(solve, targets) -> tuple[float, list]:
    start = time.perf_counter()
    results = [solve(T) for T in targets]
    return (time.perf_counter() - start) / len(targets), results


def step_5_ik_throughput(nr: Narrator) -> None:
    nr.step("IK throughput, with the success rate next to the time")
    robot = sandbox.load_robot(ROBOT)
    count = N_TARGETS // 3 if nr.quick else N_TARGETS
    q_true = dh.random_q(robot, nr.rng, count)
    targets = robot.fkine(q_true)
    rows = [
        *_closed_form_rows(robot, targets),
        _numeric_row(robot, targets, nr.seed),
        *_bullet_rows(robot, targets),
    ]
    nr.block(
        "\n".join(
            f"{name:<36} {t * 1e6:9.1f} us per target   success {rate:6.1%}"
            for name, t, rate in rows
        )
    )
    by_name = {name: (t, rate) for name, t, rate in rows}
    nr.check(
        by_name["closed form, all 8 (single)"][1] == 1.0,
        "every closed-form solution reproduces its target",
    )
    nr.check(
        by_name["numeric LM (ours)"][1] >= 0.95,
        "our numeric IK reaches 1e-6 on at least 95% of the targets",
    )
    nr.check(
        by_name["PyBullet defaults"][1] < 0.5,
        "PyBullet's default settings reach 1e-6 on fewer than half",
    )
    nr.say(
        "Judge a solver by time *and* success: PyBullet's defaults are quick "
        "because they stop after 20 iterations at a 0.1 mm position residual "
        "and never look at the orientation (lesson 7)."
    )
    fig = _throughput_figure(robot, rows)
    nr.save(fig, "ik_throughput.png", caption="IK time per target, with success rates")


def _reaches(robot, q, T) -> bool:
    """Does ``q`` put the tool at ``T`` within IK_TOL (metres and radians)?"""
    pos, rot = pose_error(robot.fkine(q), T)
    return bool(pos < IK_TOL and rot < IK_TOL)


def _closed_form_rows(robot, targets) -> list[tuple[str, float, float]]:
    """(name, seconds per target, success rate) of the closed form, one
    target at a time and as one batch; a target succeeds when it has
    solutions and every one of them reaches it."""
    from sandbox.ik.closed_form import analytic_batch

    t, sols = _time_per_target(lambda T: ik.analytic(robot, T), targets)
    rate = np.mean(
        [
            len(s) > 0 and all(_reaches(robot, q, T) for q in s)
            for s, T in zip(sols, targets, strict=True)
        ]
    )
    start = time.perf_counter()
    analytic_batch(robot, targets)
    t_batch = (time.perf_counter() - start) / len(targets)
    return [
        ("closed form, all 8 (single)", t, rate),
        ("closed form, batch", t_batch, rate),
    ]


def _numeric_row(robot, targets, seed) -> tuple[str, float, float]:
    """(name, seconds per target, success rate) of our Levenberg-Marquardt IK."""
    t, res = _time_per_target(lambda T: ik.numeric(robot, T, rng=seed), targets)
    return ("numeric LM (ours)", t, np.mean([r.success for r in res]))


def _bullet_rows(robot, targets) -> list[tuple[str, float, float]]:
    """(name, seconds per target, success rate) of PyBullet's IK, with its
    default settings and with a tight damped least-squares setting."""
    from sandbox.bullet import BulletArm
    from sandbox.ik.pybullet_ik import bullet_ik

    settings = {
        "PyBullet defaults": {},
        "PyBullet DLS, damping 1e-6, 200 it": {
            "max_iter": 200,
            "threshold": 1e-12,
            "joint_damping": 1e-6,
        },
    }
    rows = []
    with BulletArm(robot, visuals=False) as arm:
        q0 = np.zeros(robot.n)
        for name, extra in settings.items():
            t, res = _time_per_target(
                lambda T, extra=extra: bullet_ik(
                    arm, T, q0, robot=robot, tol_pos=IK_TOL, tol_rot=IK_TOL, **extra
                ),
                targets,
            )
            rows.append((name, t, np.mean([r.success for r in res])))
    return rows


def _throughput_figure(robot, rows) -> Figure:
    """Time per target (log scale) of each solver, its success rate beside it."""
    fig = Figure(figsize=(8.0, 4.2), layout="constrained")
    ax = fig.add_subplot()
    names = [r[0] for r in rows]
    ax.barh(names, [r[1] * 1e6 for r in rows], color="tab:blue")
    for i, (_, t, rate) in enumerate(rows):
        ax.text(t * 1e6, i, f"  {rate:.0%} ok", va="center")
    ax.set_xscale("log")
    ax.set_xlim(right=4 * max(r[1] for r in rows) * 1e6)  # room for the labels
    # Decades only: the measured times set the span, and on a short one the
    # minor labels (3e2, 4e2) touch.  The bars span over a decade.
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("time per target [us] (log scale)")
    ax.set_title(f"IK on {robot.name}: time and success at {IK_TOL:g} m / rad")
    ax.invert_yaxis()
    return fig


def main(argv: list[str] | None = None) -> int:
    nr = Narrator.from_argv(argv, __file__, __doc__)
    step_1_loop_versus_batch(nr)
    step_2_cost_against_batch_size(nr)
    step_3_trig_inside(nr)
    step_4_memory(nr)
    step_5_ik_throughput(nr)
    return nr.finish()


if __name__ == "__main__":
    raise SystemExit(main())
