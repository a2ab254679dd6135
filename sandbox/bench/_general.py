"""The "general arms" benchmark: numeric IK on arms a user might bring.

Owns the arms (:func:`general_arm`: random 6- and 7-joint standard-DH tables,
limits of +-3.1 rad or asymmetric sub-ranges such as [-2.2, 1.4]), their
targets (FK of joint vectors inside the limits, so every one is reachable)
and the cases :func:`general_arm_cases` times: our numeric solver one
target at a time and batched, and roboticstoolbox-python's compiled
``ik_LM`` (with ``slimit`` restarts) when it is installed.  Every answer is
judged by :func:`sandbox.ik.judge` (our FK within 1e-10 m / 1e-10 rad and
inside the limits), whatever the solver says about it.

Does not own the timing loop or the table (``sandbox.bench``).
"""

from __future__ import annotations

import functools
import importlib.util
import math
import time
from typing import Any

import numpy as np
import numpy.typing as npt

from sandbox import accel, dh
from sandbox.bench._timing import BenchCase, _numba_switched

#: Limits of the symmetric arms [rad]: just under a turn, so a joint has a
#: gap it cannot cross (the hard case for a solver that clips).
SYMMETRIC_LIMIT = 3.1
#: Link lengths and offsets are drawn from [-LINK_SCALE, LINK_SCALE] [m].
LINK_SCALE = 0.5


def general_arm(seed: int, n: int) -> dh.DHRobot:
    """A random n-joint standard-DH arm; odd seeds get asymmetric sub-ranges.

    Twists are +-pi/2, 0 or arbitrary; every joint is revolute.  Even seeds
    have limits of +-:data:`SYMMETRIC_LIMIT`, odd ones ``[lo, hi]`` with
    ``lo`` in [-3.1, -1] and ``hi`` in [1, 3.1].
    """
    rng = np.random.default_rng(seed)
    links = []
    for _ in range(n):
        if seed % 2:
            lim = (float(rng.uniform(-3.1, -1.0)), float(rng.uniform(1.0, 3.1)))
        else:
            lim = (-SYMMETRIC_LIMIT, SYMMETRIC_LIMIT)
        twist = [math.pi / 2, -math.pi / 2, 0.0, float(rng.uniform(-math.pi, math.pi))]
        links.append(
            dh.DHLink(
                a=float(rng.uniform(-LINK_SCALE, LINK_SCALE)),
                d=float(rng.uniform(-LINK_SCALE, LINK_SCALE)),
                alpha=float(twist[int(rng.integers(4))]),
                theta=float(rng.uniform(-math.pi, math.pi)),
                qlim=lim,
            )
        )
    return dh.DHRobot(links, name=f"general{n}-{seed}")


def general_arms(
    arms: int, targets: int, seed: int = 100
) -> list[tuple[dh.DHRobot, npt.NDArray[np.float64]]]:
    """``arms`` arms (6 and 7 joints in turn) with ``targets`` reachable targets."""
    out = []
    for k in range(arms):
        robot = general_arm(seed + k, 6 + k % 2)
        q = dh.random_q(robot, rng=seed + 1000 + k, size=targets)
        out.append((robot, robot.fkine(q)))
    return out


def _per_target(solve: Any, sets: list) -> dict[str, float]:
    """One timed pass: success rate (by the judge), median and p99 per target.

    Times are this process's CPU time (``time.process_time``): on a shared
    machine a wall-clock p99 measures the scheduler (a process put aside for
    tens of milliseconds), not the target.
    """
    from sandbox.ik import judge

    times, ok = [], []
    for robot, T in sets:
        for t in T:
            start = time.process_time()
            q = solve(robot, t)
            times.append(time.process_time() - start)
            ok.append(bool(judge(robot, t, q).ok))
    median, p99 = float(np.median(times)), float(np.percentile(times, 99))
    return {
        "success": float(np.mean(ok)),
        "median_s": median,
        "p99_s": p99,
        # a coarse clock (15.6 ms on Windows) can give a median of 0
        "p99/median": round(p99 / median, 1) if median > 0 else float("nan"),
    }


def _notes(measure: Any) -> dict[str, Any]:
    """The case's notes from one measurement, made when first asked for."""
    once = functools.cache(measure)
    keys = ("success", "median_s", "p99_s", "p99/median")
    return {key: functools.partial(lambda k: once()[k], key) for key in keys}


def _rtb_solver() -> Any:
    """roboticstoolbox-python's ``ets().ik_LM``, one model per arm (cached)."""
    import roboticstoolbox as rtb

    models: dict[int, Any] = {}

    def solve(robot: dh.DHRobot, t: Any) -> Any:
        ets = models.get(id(robot))
        if ets is None:
            ets = rtb.DHRobot(
                [
                    rtb.RevoluteDH(
                        a=lk.a, alpha=lk.alpha, d=lk.d, offset=lk.theta, qlim=list(lim)
                    )
                    for lk, lim in zip(robot.links, robot.qlim, strict=True)
                ]
            ).ets()
            models[id(robot)] = ets
        # Its tol bounds the *squared* residual: 1e-24 is a 1e-12 error.
        return ets.ik_LM(t, tol=1e-24, slimit=100)[0]

    return solve


def _one_at_a_time(name: str, solve: Any, sets: list, reference: bool = False) -> Any:
    """A case that solves every target of ``sets`` with ``solve(robot, T)``,
    one at a time; its notes give the success rate, median and p99."""
    return BenchCase(
        "ik general arms",
        name,
        lambda: [solve(r, t) for r, T in sets for t in T],
        units=sum(len(T) for _, T in sets),
        unit="target",
        reference=reference,
        extra=_notes(lambda: _per_target(solve, sets)),
    )


def general_arm_cases(arms: int = 6, targets: int = 200) -> list[Any]:
    """Numeric IK on :func:`general_arms`: ours (single, batch) and rtb ik_LM.

    Each case's time is per target over all arms; its notes give the success
    rate and the median and 99th percentile of one timed pass (CPU time),
    and their ratio.  With the compiled kernel in use, the numpy path's
    one-target solver is timed too, next to it.
    """
    from sandbox import ik

    sets = general_arms(arms, targets)
    total = arms * targets

    def ours(robot: dh.DHRobot, t: Any) -> Any:
        return ik.numeric(robot, t).q

    def batch_success() -> float:
        ok = [
            ik.judge(robot, T, np.array([r.q for r in ik.numeric_batch(robot, T)])).ok
            for robot, T in sets
        ]
        return float(np.mean(np.concatenate(ok)))

    def ours_numpy(robot: dh.DHRobot, t: Any) -> Any:
        with _numba_switched(False):
            return ik.numeric(robot, t).q

    label = f"{arms} arms x {targets}"
    compiled = accel.available()
    single = _one_at_a_time(f"numeric LM (single), {label}", ours, sets, reference=True)
    single.extra["path"] = "Numba" if compiled else "numpy"
    cases = [single]
    if compiled:  # the numpy path too: users without Numba get it
        numpy_single = _one_at_a_time(
            f"numeric LM (single, numpy path), {label}", ours_numpy, sets
        )
        numpy_single.extra["path"] = "numpy"
        cases.append(numpy_single)
    cases += [
        BenchCase(
            "ik general arms",
            f"numeric LM (batch per arm), {label}",
            lambda: [ik.numeric_batch(r, T) for r, T in sets],
            units=total,
            unit="target",
            extra={"success": batch_success},
        ),
    ]
    if importlib.util.find_spec("roboticstoolbox") is not None:
        name = f"roboticstoolbox ets.ik_LM (C++, slimit 100), {label}"
        cases.append(_one_at_a_time(name, _rtb_solver(), sets))
    return cases
