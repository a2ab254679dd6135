"""The benchmark behind ``sandbox bench``: speed measured side by side, honestly.

Every case runs in this one process, so that ratios compare like with like
on a shared and noisy machine.  Each case is timed ``repeat`` times (each time
over enough calls to last a few milliseconds), the cases of a group taking
their repeats in turns (:func:`time_interleaved`), and reported as the
**median** with the spread (min..max of the repeats).
Groups (FK single, FK batch, IK, trajectories) name a reference case and print
the ratio of every case to it.

Owns the cases and the timing; prints nothing (the CLI and lesson 11 render
the :class:`BenchResult` rows).  Optional peers (roboticstoolbox-python,
Numba) are measured when installed and reported as absent otherwise.
"""

from __future__ import annotations

import importlib.metadata
import importlib.util
import math
import os
import platform
import statistics
import time
import tracemalloc
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from sandbox import accel, dh
from sandbox.errors import NoClosedForm
from sandbox.tables import load_robot

__all__ = [
    "BenchCase",
    "BenchResult",
    "time_call",
    "time_interleaved",
    "machine_info",
    "fk_single_cases",
    "fk_batch_cases",
    "ik_cases",
    "trajectory_cases",
    "run",
    "naive_fkine",
    "peak_bytes",
]

#: Seconds one timed repeat should last at least (amortises timer overhead).
MIN_REPEAT_SECONDS = 0.005


@dataclass(frozen=True)
class BenchResult:
    """One measured case.

    Attributes
    ----------
    group, name : str
        Where it belongs and what it is.
    seconds : float
        Median time per unit of work (one call, one configuration, one target).
    spread : tuple of float
        (fastest, slowest) repeat, per unit of work [s].
    unit : str
        What one unit of work is ("call", "configuration", "target").
    ratio : float
        ``seconds`` divided by the group's reference case (1.0 for it).
    extra : dict
        Case-specific figures: success rate, peak memory, compile time, ...
    """

    group: str
    name: str
    seconds: float
    spread: tuple[float, float]
    unit: str
    ratio: float = 1.0
    extra: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class BenchCase:
    """A callable to time: ``fn()`` does ``units`` units of work."""

    group: str
    name: str
    fn: Callable[[], Any]
    units: int = 1
    unit: str = "call"
    reference: bool = False
    extra: dict[str, Any] = field(default_factory=dict)


def time_call(fn: Callable[[], Any], repeat: int = 7) -> tuple[float, float, float]:
    """Median, fastest and slowest time of one call of ``fn`` [s].

    Calls are grouped so that one repeat lasts at least
    :data:`MIN_REPEAT_SECONDS`; the first call (warm-up: caches, lazy imports,
    JIT) is not timed.
    """
    fn()
    start = time.perf_counter()
    fn()
    once = max(time.perf_counter() - start, 1e-9)
    number = max(1, int(MIN_REPEAT_SECONDS / once))
    samples = []
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        samples.append((time.perf_counter() - start) / number)
    return statistics.median(samples), min(samples), max(samples)


def time_interleaved(
    fns: list[Callable[[], Any]], repeat: int = 7
) -> list[tuple[float, float, float]]:
    """:func:`time_call` for several functions, their repeats taken in turns.

    Round r times repeat r of every function before repeat r + 1 of any, so a
    swing in the machine's load falls on all of them alike and the ratios
    between them stay fair (one block per function would give the whole
    swing to one of them).
    """
    numbers = []
    for fn in fns:
        fn()  # warm-up, not timed
        start = time.perf_counter()
        fn()
        once = max(time.perf_counter() - start, 1e-9)
        numbers.append(max(1, int(MIN_REPEAT_SECONDS / once)))
    samples: list[list[float]] = [[] for _ in fns]
    for _ in range(repeat):
        for fn, number, out in zip(fns, numbers, samples, strict=True):
            start = time.perf_counter()
            for _ in range(number):
                fn()
            out.append((time.perf_counter() - start) / number)
    return [(statistics.median(x), min(x), max(x)) for x in samples]


def _version(dist: str) -> str:
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine_info() -> dict[str, Any]:
    """The machine and library versions the figures were measured on."""
    blas = "unknown"
    try:
        config = np.show_config(mode="dicts")
        blas_info = config.get("Build Dependencies", {}).get("blas", {})
        blas = f"{blas_info.get('name', '?')} {blas_info.get('version', '')}".strip()
    except (TypeError, AttributeError):  # older numpy without mode="dicts"
        pass
    return {
        "cpu": _cpu_model(),
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "blas": blas,
        "scipy": _version("scipy"),
        "pybullet": _version("pybullet"),
        "toppra": _version("toppra"),
        "numba": _version("numba"),
        "roboticstoolbox-python": _version("roboticstoolbox-python"),
        "numba_kernel": "on" if accel.available() else "off",
    }


# -- FK ------------------------------------------------------------------------------
def naive_fkine(robot: dh.DHRobot, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """The seed material's per-link loop: a fresh 4x4 ``np.array`` and ``np.dot``.

    What a first MATLAB-to-Python port looks like (SDH, revolute joints); kept
    as the baseline the vectorized chain is measured against.
    """
    T = np.eye(4)
    for link, qi in zip(robot.links, np.asarray(q, dtype=float), strict=True):
        th = qi + link.theta
        ct, st = math.cos(th), math.sin(th)
        ca, sa = math.cos(link.alpha), math.sin(link.alpha)
        A = np.array(
            [
                [ct, -st * ca, st * sa, link.a * ct],
                [st, ct * ca, -ct * sa, link.a * st],
                [0.0, sa, ca, link.d],
                [0.0, 0.0, 0.0, 1.0],
            ]
        )
        T = np.dot(T, A)
    return T


@contextmanager
def _numba_switched(on: bool) -> Iterator[None]:
    old = os.environ.get(accel.ENV_VAR)
    os.environ[accel.ENV_VAR] = "1" if on else "0"
    try:
        yield
    finally:
        if old is None:
            del os.environ[accel.ENV_VAR]
        else:
            os.environ[accel.ENV_VAR] = old


def fk_single_cases(robot_name: str = "ur5") -> list[BenchCase]:
    """FK of one configuration: ours, the naive loop, PyBullet, RTB."""
    robot = load_robot(robot_name)
    q = dh.random_q(robot, 1)
    cases = [
        BenchCase(
            "fk single",
            "sandbox fkine (public API)",
            lambda: robot.fkine(q),
            reference=True,
        ),
        BenchCase(
            "fk single",
            "naive per-link np.array + np.dot",
            lambda: naive_fkine(robot, q),
        ),
    ]
    cases += _bullet_fk_cases(robot, q)
    if importlib.util.find_spec("roboticstoolbox") is not None:
        import roboticstoolbox as rtb

        model = rtb.DHRobot(
            [
                rtb.RevoluteDH(a=lk.a, alpha=lk.alpha, d=lk.d, offset=lk.theta)
                for lk in robot.links
            ]
        )
        ets = model.ets()
        cases.append(
            BenchCase(
                "fk single",
                "roboticstoolbox DHRobot.fkine (SE3)",
                lambda: model.fkine(q),
            )
        )
        cases.append(
            BenchCase(
                "fk single",
                "roboticstoolbox ets().eval (compiled)",
                lambda: ets.eval(q),
            )
        )
    return cases


def _bullet_fk_cases(robot: dh.DHRobot, q: npt.NDArray[np.float64]) -> list[BenchCase]:
    import pybullet as pb

    from sandbox.bullet import BulletArm

    arm = BulletArm(robot, visuals=False).__enter__()
    cid, body, joints, ee = arm.client, arm.body, list(arm.joint_indices), arm.ee_index
    values = [float(v) for v in q]

    def reset_each() -> Any:
        for j, v in zip(joints, values, strict=True):
            pb.resetJointState(body, j, v, physicsClientId=cid)
        return pb.getLinkState(
            body, ee, computeForwardKinematics=1, physicsClientId=cid
        )

    multi = [[v] for v in values]

    def reset_multi() -> Any:
        pb.resetJointStatesMultiDof(body, joints, multi, physicsClientId=cid)
        return pb.getLinkState(
            body, ee, computeForwardKinematics=1, physicsClientId=cid
        )

    return [
        BenchCase(
            "fk single",
            "PyBullet resetJointState x n + getLinkState",
            reset_each,
            extra={"session": arm},
        ),
        BenchCase(
            "fk single",
            "PyBullet resetJointStatesMultiDof + getLinkState",
            reset_multi,
            extra={"session": arm},
        ),
    ]


def fk_batch_cases(
    robot_name: str = "ur5",
    sizes: tuple[int, ...] = (100, 10_000, 1_000_000),
    jacobian_sizes: tuple[int, ...] = (10_000,),
) -> list[BenchCase]:
    """FK (tool pose) and Jacobian of N configurations at once, numpy path and
    (if installed) Numba; the compiled kernels run on one thread."""
    robot = load_robot(robot_name)
    cases: list[BenchCase] = []
    paths = [("numpy", False)] + ([("numba", True)] if accel.available() else [])
    work = [("fkine", robot.fkine, N) for N in sizes]
    work += [("jacobian", robot.jacobian, N) for N in jacobian_sizes]
    for what, fn, N in work:
        Q = dh.random_q(robot, 2, N)
        for label, on in paths:

            def run(
                Q: npt.NDArray[np.float64] = Q,
                on: bool = on,
                fn: Callable[[Any], Any] = fn,
            ) -> Any:
                with _numba_switched(on):
                    return fn(Q)

            cases.append(
                BenchCase(
                    "fk batch",
                    f"{what} batch N={N} ({label})",
                    run,
                    units=N,
                    unit="configuration",
                    reference=(what == "fkine" and N == sizes[0] and not on),
                    extra={"N": N, "path": label} | ({"threads": 1} if on else {}),
                )
            )
    return cases


def peak_bytes(fn: Callable[[], Any]) -> int:
    """Peak memory [bytes] allocated (and seen by tracemalloc) while ``fn`` runs."""
    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


# -- IK ------------------------------------------------------------------------------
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


def ik_cases(robot_name: str = "ur5", targets: int = 200) -> list[BenchCase]:
    """IK per target: closed form, numeric, PyBullet (defaults and tuned), RTB LM."""
    from sandbox import ik
    from sandbox.ik import numerical
    from sandbox.ik.closed_form import analytic_batch
    from sandbox.spatial import pose_error

    robot = load_robot(robot_name)
    T = _targets(robot, targets, 3)
    cases: list[BenchCase] = []
    try:
        ik.analytic(robot, T[0])
        has_closed_form = True
    except NoClosedForm:
        has_closed_form = False
    if has_closed_form:
        cases.append(
            BenchCase(
                "ik",
                "closed form, all solutions (single)",
                _each_target(lambda t: ik.analytic(robot, t), T),
                units=len(T),
                unit="target",
                reference=True,
                extra={
                    "median_per_target_s": _median_per_target(
                        lambda t: ik.analytic(robot, t), T
                    )
                },
            )
        )
        cases += _closed_form_batch_cases(robot, T, analytic_batch)

    def success_rate(results: list[Any]) -> float:
        return float(np.mean([r.success for r in results]))

    # With Numba installed the solver has a compiled kernel; load it first so
    # that the single solve is timed on the same path as the batch.
    path = "Numba" if numerical.load_compiled() else "numpy"

    def numeric_single(t: Any) -> Any:
        return ik.numeric(robot, t, rng=0)

    cases.append(
        BenchCase(
            "ik",
            f"numeric LM (single, {path})",
            _each_target(numeric_single, T),
            units=len(T),
            unit="target",
            reference=not has_closed_form,
            extra={
                "median_per_target_s": _median_per_target(numeric_single, T),
                "success": lambda: success_rate(
                    [ik.numeric(robot, t, rng=0) for t in T]
                ),
            },
        )
    )
    cases.append(
        BenchCase(
            "ik",
            f"numeric LM, batch of {targets} ({path})",
            lambda: ik.numeric_batch(robot, T, rng=0),
            units=targets,
            unit="target",
            extra={"success": lambda: success_rate(ik.numeric_batch(robot, T, rng=0))},
        )
    )
    cases += _bullet_ik_cases(robot, T, pose_error)
    if importlib.util.find_spec("roboticstoolbox") is not None:
        cases += _rtb_ik_cases(robot, T)
    return cases


#: PyBullet IK settings the bench times: name -> bullet_ik keywords.
_BULLET_IK_SETTINGS: dict[str, dict[str, Any]] = {
    "defaults (20 it, 1e-4)": {},
    "200 it, threshold 1e-12": {"max_iter": 200, "threshold": 1e-12},
    "DLS, jointDamping 1e-6, 200 it": {
        "max_iter": 200,
        "threshold": 1e-12,
        "joint_damping": 1e-6,
    },
}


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
        if accel.wanted(m):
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


def _bullet_ik_cases(robot: Any, T: Any, pose_error: Any) -> list[BenchCase]:
    """PyBullet IK per target: our wrapper and the bare call, same settings.

    ``PyBullet <settings>`` times :func:`sandbox.ik.pybullet_ik.bullet_ik`
    whole: checks, joint reset, ``calculateInverseKinematics``, our FK of the
    answer, its pose error and the limit check.  ``PyBullet <settings>, raw
    call`` times ``calculateInverseKinematics`` alone, the target position
    and quaternion prepared beforehand, with the same seed (zeros, given as
    ``currentPositions``, so no reset is needed: the body's state does not
    change the answer), iterations, threshold and damping.  Both success
    rates are judged the same way: our FK within 1e-6 m and 1e-6 rad, inside
    the joint limits.
    """
    import pybullet as pb

    from sandbox.bullet import BulletArm
    from sandbox.ik.pybullet_ik import DEFAULT_MAX_ITER, DEFAULT_THRESHOLD, bullet_ik
    from sandbox.spatial import quat_xyzw_from_matrix

    arm = BulletArm(robot, visuals=False).__enter__()
    cid, body, ee, dof = arm.client, arm.body, arm.ee_index, len(arm.dof_indices)
    where = list(arm.arm_in_dofs)
    q0 = np.zeros(robot.n)
    seed = [0.0] * dof
    tol = 1e-6
    qlim = robot.qlim
    targets = [
        (t[:3, 3].tolist(), quat_xyzw_from_matrix(t[:3, :3]).tolist()) for t in T
    ]

    def judged(q: npt.NDArray[np.float64]) -> float:
        """Share of answers (rows of q) within tolerance by our FK, in limits."""
        pos, rot = pose_error(robot.fkine(q), T)
        inside = np.all((q >= qlim[:, 0]) & (q <= qlim[:, 1]), axis=-1)
        return float(np.mean((pos <= tol) & (rot <= tol) & inside))

    cases: list[BenchCase] = []
    for name, kw in _BULLET_IK_SETTINGS.items():

        def solve(t: Any, kw: dict[str, Any] = kw) -> Any:
            return bullet_ik(
                arm,
                t,
                q0,
                robot=robot,
                tol_pos=tol,
                tol_rot=tol,
                **kw,
            )

        def rate(solve: Any = solve) -> float:
            return float(np.mean([solve(t).success for t in T]))

        raw_kw: dict[str, Any] = {
            "maxNumIterations": kw.get("max_iter", DEFAULT_MAX_ITER),
            "residualThreshold": kw.get("threshold", DEFAULT_THRESHOLD),
        }
        if "joint_damping" in kw:
            raw_kw["jointDamping"] = [kw["joint_damping"]] * dof

        def raw(target: Any, raw_kw: dict[str, Any] = raw_kw) -> Any:
            pos, orn = target
            return pb.calculateInverseKinematics(
                body,
                ee,
                pos,
                orn,
                currentPositions=seed,
                physicsClientId=cid,
                **raw_kw,
            )

        def raw_rate(raw: Any = raw) -> float:
            out = np.array([raw(tg) for tg in targets], dtype=np.float64)
            return judged(out[:, where])

        # the raw call takes the same targets as (position, quaternion) pairs
        for label, fn, inputs, success, timed in (
            ("", solve, T, rate, "bullet_ik: reset + IK + our FK check"),
            (
                ", raw call",
                raw,
                targets,
                raw_rate,
                "calculateInverseKinematics alone, same seed",
            ),
        ):
            cases.append(
                BenchCase(
                    "ik",
                    f"PyBullet {name}{label}",
                    _each_target(fn, inputs),
                    units=len(inputs),
                    unit="target",
                    extra={
                        "success": success,
                        "session": arm,
                        "success_tol": "1e-6 m / 1e-6 rad",
                        "timed": timed,
                    },
                )
            )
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

    def rate() -> float:
        from sandbox.spatial import pose_error

        ok = 0
        for t in T:
            q = solve(t)[0]
            pos, rot = pose_error(robot.fkine(q), t)
            ok += bool(pos < 1e-10 and rot < 1e-10)
        return ok / len(T)

    return [
        BenchCase(
            "ik",
            "roboticstoolbox ets.ik_LM (C++, tol 1e-24 squared)",
            _each_target(solve, T),
            units=len(T),
            unit="target",
            extra={"success": rate},
        )
    ]


# -- trajectories -------------------------------------------------------------------
def trajectory_cases(quick: bool = False) -> list[BenchCase]:
    """toppra planning time against waypoints and grid; our overhead over toppra."""
    from sandbox import trajectory

    cases: list[BenchCase] = []
    for name, fn, notes in trajectory.bench_cases(quick=quick):
        cases.append(
            BenchCase("trajectory", name, fn, reference=not cases, extra=notes)
        )
    return cases


# -- running -------------------------------------------------------------------------
def _evaluate_extra(case: BenchCase) -> dict[str, Any]:
    out = {}
    for key, value in case.extra.items():
        if key == "session":
            continue
        out[key] = value() if callable(value) else value
    return out


def run(
    quick: bool = False,
    progress: Callable[[str], None] | None = None,
    groups: tuple[str, ...] = ("fk single", "fk batch", "ik", "trajectory"),
) -> tuple[dict[str, Any], list[BenchResult]]:
    """Run the benchmark; return (machine info, results in group order).

    ``quick`` uses fewer repeats, drops N = 1 000 000 and uses fewer IK targets
    (under 30 s here); the full run takes a few minutes.
    """
    repeat = 3 if quick else 7
    builders: dict[str, Callable[[], list[BenchCase]]] = {
        "fk single": fk_single_cases,
        "fk batch": lambda: fk_batch_cases(
            sizes=(100, 10_000) if quick else (100, 10_000, 1_000_000)
        ),
        "ik": lambda: ik_cases(targets=50 if quick else 200),
        "trajectory": lambda: trajectory_cases(quick=quick),
    }
    info = machine_info()
    results: list[BenchResult] = []
    for group in groups:
        cases = builders[group]()
        sessions = {
            id(c.extra["session"]): c.extra["session"]
            for c in cases
            if "session" in c.extra
        }
        try:
            if progress:
                progress(f"{group}: {len(cases)} cases, {repeat} rounds in turns")
            timings = time_interleaved([c.fn for c in cases], repeat=repeat)
            measured = []
            for case, (med, lo, hi) in zip(cases, timings, strict=True):
                if progress:
                    progress(f"{group}: {case.name}")
                extra = _evaluate_extra(case)
                if case.unit == "configuration" and case.extra.get("N", 0) >= 10_000:
                    extra["peak_MiB"] = round(peak_bytes(case.fn) / 2**20, 1)
                measured.append(
                    (case, med / case.units, (lo / case.units, hi / case.units), extra)
                )
        finally:
            for arm in sessions.values():
                arm.close()
        ref = next((m for c, m, _, _ in measured if c.reference), measured[0][1])
        for case, per_unit, spread, extra in measured:
            results.append(
                BenchResult(
                    group, case.name, per_unit, spread, case.unit, per_unit / ref, extra
                )
            )
    kernels = numba_kernels()
    if kernels:
        info["numba_kernels"] = kernels
    return info, results


def numba_kernels() -> str:
    """The compiled kernels loaded so far: seconds to load each family, and
    whether it came from Numba's on-disk cache or was compiled now (the first
    run on a machine, or after the source changed); see
    :func:`sandbox.accel.report`.  "" without Numba."""
    return accel.report()
