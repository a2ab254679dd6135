"""IK cases of ``sandbox bench``: closed form, numeric, PyBullet, RTB.

Private to :mod:`sandbox.bench` (which re-exports :func:`ik_cases`).  Every
success rate is :func:`sandbox.ik.judge` of the answers (our FK within
tolerance, joints within limits), whatever the solver says; the PyBullet
settings are rows of :data:`sandbox.ik.pybullet_ik.SETTINGS`, and their
session lives in the caller's ``contextlib.ExitStack``.
"""

from __future__ import annotations

import importlib.util
import statistics
import time
from collections.abc import Callable
from contextlib import ExitStack
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from sandbox import dh
from sandbox.bench._timing import BenchCase, _numba_switched
from sandbox.dh import _numba
from sandbox.errors import NoClosedForm
from sandbox.ik import judge
from sandbox.tables import load_robot

#: The rows of :data:`sandbox.ik.pybullet_ik.SETTINGS` the bench times.
BENCHED_SETTINGS = ("defaults", "200 it", "200 it, damping 1e-6")
#: [m, rad] PyBullet's answers are judged at this tolerance: its IK never
#: reaches the sandbox's 1e-10 (lesson 7 measures it).
BULLET_TOL = 1e-6


def _targets(robot: dh.DHRobot, count: int, seed: int) -> npt.NDArray[np.float64]:
    return robot.fkine(dh.random_q(robot, seed, count))


def _each_target(solve: Callable[[Any], Any], targets: Any) -> Callable[[], Any]:
    """One pass of ``solve`` over all ``targets`` (a case of ``len(targets)``
    units).  Solve times vary a lot from target to target (numeric IK
    restarts, PyBullet's iteration count), so every repeat of every case
    covers the same set: a repeat over a few targets in turn would average
    over whichever ones it happened to get."""
    return lambda: [solve(t) for t in targets]


def _median_per_target(
    solve: Callable[[Any], Any], targets: Any
) -> Callable[[], float]:
    """The median over targets of one timed solve each [s] (the issue's
    "median"; the case's own figure is the mean per target of a pass)."""

    def measure() -> float:
        times = []
        for t in targets:
            start = time.perf_counter()
            solve(t)
            times.append(time.perf_counter() - start)
        return statistics.median(times)

    return measure


def _success(
    robot: dh.DHRobot,
    T: npt.NDArray[np.float64],
    answers: Callable[[], Any],
    tol: float = 1e-10,
) -> Callable[[], float]:
    """A note: the share of good answers by :func:`sandbox.ik.judge`.

    ``answers()`` returns joint vectors, or results with a ``q``, one per
    target of ``T``.
    """

    def rate() -> float:
        q = np.stack([getattr(a, "q", a) for a in answers()])
        return judge(robot, T, q, tol_pos=tol, tol_rot=tol).success_rate

    return rate


def ik_cases(
    robot_name: str = "ur5", targets: int = 200, *, sessions: ExitStack | None = None
) -> list[BenchCase]:
    """IK per target: closed form, numeric, PyBullet (defaults and tuned), RTB LM.

    Parameters
    ----------
    robot_name : str
        A built-in arm.
    targets : int
        Random reachable targets (the FK of random in-limit configurations).
    sessions : contextlib.ExitStack, optional
        Holds the PyBullet session of the PyBullet cases (closed when the
        caller's ``with`` block ends); without one those cases are left out.
    """
    from sandbox import ik

    robot = load_robot(robot_name)
    T = _targets(robot, targets, 3)
    try:
        ik.analytic(robot, T[0])
        has_closed_form = True
    except NoClosedForm:
        has_closed_form = False
    cases = _closed_form_cases(robot, T) if has_closed_form else []
    cases += _numeric_cases(robot, T, reference=not has_closed_form)
    if sessions is not None:
        cases += _bullet_ik_cases(robot, T, sessions)
    if importlib.util.find_spec("roboticstoolbox") is not None:
        cases += _rtb_ik_cases(robot, T)
    return cases


def _closed_form_cases(
    robot: dh.DHRobot, T: npt.NDArray[np.float64]
) -> list[BenchCase]:
    from sandbox import ik
    from sandbox.ik.closed_form import analytic_batch

    def single(t: Any) -> Any:
        return ik.analytic(robot, t)

    return [
        BenchCase(
            "ik",
            "closed form, all solutions (single)",
            _each_target(single, T),
            units=len(T),
            unit="target",
            reference=True,
            extra={"median_per_target_s": _median_per_target(single, T)},
        ),
        *_closed_form_batch_cases(robot, T, analytic_batch),
    ]


def _numeric_cases(
    robot: dh.DHRobot, T: npt.NDArray[np.float64], reference: bool
) -> list[BenchCase]:
    from sandbox import ik
    from sandbox.ik import numerical

    # With Numba installed the solver has a compiled kernel; load it first so
    # that the single solve is timed on the same path as the batch.
    path = "Numba" if numerical.load_compiled() else "numpy"

    def single(t: Any) -> Any:
        return ik.numeric(robot, t, rng=0)

    def batch() -> Any:
        return ik.numeric_batch(robot, T, rng=0)

    return [
        BenchCase(
            "ik",
            f"numeric LM (single, {path})",
            _each_target(single, T),
            units=len(T),
            unit="target",
            reference=reference,
            extra={
                "median_per_target_s": _median_per_target(single, T),
                "success": _success(robot, T, _each_target(single, T)),
            },
        ),
        BenchCase(
            "ik",
            f"numeric LM, batch of {len(T)} ({path})",
            batch,
            units=len(T),
            unit="target",
            extra={"success": _success(robot, T, batch)},
        ),
    ]


def _closed_form_batch_cases(
    robot: Any, T: Any, analytic_batch: Any, large: int = 10_000
) -> list[BenchCase]:
    """analytic_batch on the bench's targets and on ``large`` targets, numpy
    path and (if installed, for batches it would take) the compiled loop on
    one thread: the two sizes separate the fixed cost from the per-target
    cost."""
    batches = [T, _targets(robot, large, 4)] if large > len(T) else [T]
    cases = []
    for batch in batches:
        m = len(batch)
        paths = [("numpy", False)]
        if _numba.available() and m >= _numba.MIN_BATCH:
            paths.append(("Numba, 1 thread", True))
        for label, on in paths:

            def run(batch: Any = batch, on: bool = on) -> Any:
                with _numba_switched(on):
                    return analytic_batch(robot, batch)

            cases.append(
                BenchCase(
                    "ik",
                    f"closed form, batch of {m} ({label})",
                    run,
                    units=m,
                    unit="target",
                    extra={"N": m, "path": "Numba" if on else "numpy"}
                    | ({"threads": 1} if on else {}),
                )
            )
    return cases


@dataclass(frozen=True)
class _BulletBench:
    """One PyBullet session and the targets every PyBullet case solves."""

    arm: Any  # an open sandbox.bullet.BulletArm
    robot: dh.DHRobot
    T: npt.NDArray[np.float64]  # (N, 4, 4)
    # the same targets as (position, quaternion xyzw) lists, for the bare call
    targets: tuple[tuple[list[float], list[float]], ...]

    def wrapper_case(self, name: str, kw: dict[str, Any]) -> BenchCase:
        """``bullet_ik`` whole: checks, joint reset, the call, our judge."""
        from sandbox.ik.pybullet_ik import bullet_ik

        q0 = np.zeros(self.robot.n)

        def solve(t: Any) -> Any:
            return bullet_ik(
                self.arm, t, q0, robot=self.robot, tol_pos=BULLET_TOL,
                tol_rot=BULLET_TOL, **kw,
            )  # fmt: skip

        return self._case(
            f"PyBullet {name}",
            _each_target(solve, self.T),
            "bullet_ik: reset + IK + our FK check",
        )

    def raw_case(self, name: str, kw: dict[str, Any]) -> BenchCase:
        """``calculateInverseKinematics`` alone, same seed and keywords."""
        from sandbox.bullet import pb
        from sandbox.ik.pybullet_ik import pybullet_keywords

        arm = self.arm
        call = pybullet_keywords(arm, **kw)
        seed = [0.0] * len(arm.dof_indices)
        where = list(arm.arm_in_dofs)

        def raw(target: Any) -> Any:
            pos, orn = target
            return pb.calculateInverseKinematics(
                arm.body, arm.ee_index, pos, orn, currentPositions=seed,
                physicsClientId=arm.client, **call,
            )  # fmt: skip

        def answers() -> Any:
            return np.array([raw(tg) for tg in self.targets])[:, where]

        return self._case(
            f"PyBullet {name}, raw call",
            _each_target(raw, self.targets),
            "calculateInverseKinematics alone, same seed",
            answers,
        )

    def _case(
        self, name: str, fn: Callable[[], Any], timed: str, answers: Any = None
    ) -> BenchCase:
        success = _success(self.robot, self.T, answers or fn, BULLET_TOL)
        return BenchCase(
            "ik",
            name,
            fn,
            units=len(self.T),
            unit="target",
            extra={
                "success": success,
                "success_tol": f"{BULLET_TOL:g} m / {BULLET_TOL:g} rad",
                "timed": timed,
            },
        )


def _bullet_ik_cases(
    robot: dh.DHRobot, T: npt.NDArray[np.float64], sessions: ExitStack
) -> list[BenchCase]:
    """PyBullet IK per target: our wrapper and the bare call, same settings.

    ``PyBullet <settings>`` times :func:`sandbox.ik.pybullet_ik.bullet_ik`
    whole: checks, joint reset, ``calculateInverseKinematics``, our FK of the
    answer, its pose error and the limit check.  ``PyBullet <settings>, raw
    call`` times ``calculateInverseKinematics`` alone, the target position
    and quaternion prepared beforehand, with the same seed (zeros, given as
    ``currentPositions``, so no reset is needed: the body's state does not
    change the answer) and the same keywords
    (:func:`sandbox.ik.pybullet_ik.pybullet_keywords`).  Both success rates
    are :func:`sandbox.ik.judge` at :data:`BULLET_TOL`.
    """
    from sandbox.bullet import BulletArm
    from sandbox.ik.pybullet_ik import settings
    from sandbox.spatial import quat_xyzw_from_matrix

    arm = sessions.enter_context(BulletArm(robot, visuals=False))
    targets = tuple(
        (t[:3, 3].tolist(), quat_xyzw_from_matrix(t[:3, :3]).tolist()) for t in T
    )
    bench = _BulletBench(arm, robot, T, targets)
    cases: list[BenchCase] = []
    for name in BENCHED_SETTINGS:
        kw = settings(arm, name)
        cases += [bench.wrapper_case(name, kw), bench.raw_case(name, kw)]
    return cases


def _rtb_ik_cases(robot: Any, T: Any) -> list[BenchCase]:
    import roboticstoolbox as rtb

    if robot.convention != "standard" or robot.is_prismatic.any():
        return []
    model = rtb.DHRobot(
        [
            rtb.RevoluteDH(
                a=lk.a, alpha=lk.alpha, d=lk.d, offset=lk.theta, qlim=list(lim)
            )
            for lk, lim in zip(robot.links, robot.qlim, strict=True)
        ]
    )
    ets = model.ets()

    def solve(t: Any) -> Any:
        # Its tol bounds the *squared* residual: 1e-24 is a 1e-12 error.
        return ets.ik_LM(t, tol=1e-24, slimit=100)

    def answers() -> list[Any]:
        return [solve(t)[0] for t in T]

    return [
        BenchCase(
            "ik",
            "roboticstoolbox ets.ik_LM (C++, tol 1e-24 squared)",
            _each_target(solve, T),
            units=len(T),
            unit="target",
            extra={"success": _success(robot, T, answers)},
        )
    ]
