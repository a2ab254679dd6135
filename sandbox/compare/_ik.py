"""IK methods side by side on the same random reachable targets.

Private to :mod:`sandbox.compare` (which re-exports the public names): the
closed form, the numeric solver and PyBullet in the settings of
:data:`sandbox.ik.pybullet_ik.SETTINGS`, every answer judged the same way by
:func:`sandbox.ik.judge` (our FK within tolerance, joints within limits).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from sandbox._checks import check_rng
from sandbox.compare._fk import _samples
from sandbox.dh import DHRobot
from sandbox.ik import IK_TOL_POS, IK_TOL_ROT, IKVerdict, judge

#: The rows of :data:`sandbox.ik.pybullet_ik.SETTINGS` that :func:`ik_methods`
#: compares, as the rows are named in its table.
COMPARED_SETTINGS = (
    "defaults",
    "200 it, damping 1e-6",
    "200 it, damping 1e-6, null space",
)


def _bullet_settings() -> dict[str, Any]:
    from sandbox.ik.pybullet_ik import SETTINGS

    return {f"pybullet ({name})": SETTINGS[name] for name in COMPARED_SETTINGS}


@dataclass(frozen=True)
class IKMethodStats:
    """One IK method over N random reachable targets.

    A target counts as solved when the method's answer (for the closed form:
    its best solution) reproduces it, by our FK, within ``tol_pos`` [m] and
    ``tol_rot`` [rad] and within the joint limits (:func:`sandbox.ik.judge`).
    """

    robot: str
    method: str
    samples: int
    success_rate: float  # 0..1
    pos_median: float  # m
    pos_p95: float  # m
    rot_median: float  # rad
    rot_p95: float  # rad
    time_median: float  # s per target (batch methods: total / samples)
    tol_pos: float  # m
    tol_rot: float  # rad
    note: str = ""

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class _Run:
    """What every method of one comparison shares."""

    robot: DHRobot
    T: npt.NDArray[np.float64]  # (N, 4, 4) targets
    tol_pos: float
    tol_rot: float

    def judge(self, T: npt.ArrayLike, q: npt.ArrayLike) -> IKVerdict:
        return judge(self.robot, T, q, tol_pos=self.tol_pos, tol_rot=self.tol_rot)

    def row(
        self, method: str, v: IKVerdict, times: Sequence[float], note: str = ""
    ) -> IKMethodStats:
        pos, rot = (
            np.asarray(v.pos_err, dtype=float),
            np.asarray(v.rot_err, dtype=float),
        )
        return IKMethodStats(
            robot=self.robot.name,
            method=method,
            samples=len(pos),
            success_rate=v.success_rate,
            pos_median=float(np.median(pos)),
            pos_p95=float(np.percentile(pos, 95)),
            rot_median=float(np.median(rot)),
            rot_p95=float(np.percentile(rot, 95)),
            time_median=float(np.median(times)),
            tol_pos=self.tol_pos,
            tol_rot=self.tol_rot,
            note=note,
        )


def _timed(solve: Callable[[Any], Any], targets: Any) -> tuple[list[Any], list[float]]:
    """``solve`` on every target: the answers and the seconds each took."""
    out, times = [], []
    for t in targets:
        t0 = time.perf_counter()
        out.append(solve(t))
        times.append(time.perf_counter() - t0)
    return out, times


def _best(run: _Run, v: IKVerdict, valid: npt.NDArray[np.bool_]) -> IKVerdict:
    """Per target, the verdict of its best candidate (..., k) -> (...,).

    Best: least ``pos / tol_pos + rot / tol_rot`` among the valid
    candidates; a target without one gets infinite errors.
    """
    score = np.where(valid, v.pos_err / run.tol_pos + v.rot_err / run.tol_rot, np.inf)
    k = np.argmin(score, axis=-1)[..., None]
    has = np.take_along_axis(valid, k, -1)[..., 0]

    def pick(a: npt.NDArray) -> npt.NDArray:
        return np.take_along_axis(a, k, -1)[..., 0]

    return IKVerdict(
        np.where(has, pick(v.pos_err), np.inf),
        np.where(has, pick(v.rot_err), np.inf),
        has & pick(v.in_limits),
        has & pick(v.ok),
        run.tol_pos,
        run.tol_rot,
    )


def _closed_form_rows(run: _Run) -> list[IKMethodStats]:
    """The closed form, one target at a time and as a batch: its best solution."""
    from sandbox.ik import analytic, analytic_batch

    robot, T = run.robot, run.T
    solutions, times = _timed(lambda t: analytic(robot, t), T)
    n = robot.n
    width = max(1, max(len(s) for s in solutions))
    cand = np.zeros((len(T), width, n))  # padded with zeros, marked invalid
    valid = np.zeros((len(T), width), dtype=bool)
    for i, s in enumerate(solutions):
        cand[i, : len(s)], valid[i, : len(s)] = s, True
    single = _best(run, run.judge(T[:, None], cand), valid)
    t0 = time.perf_counter()
    out = analytic_batch(robot, T)
    per = (time.perf_counter() - t0) / len(T)
    batch = _best(run, run.judge(T[:, None], out.q), out.valid)
    return [
        run.row("analytic", single, times, "best"),
        run.row("analytic (batch)", batch, [per]),
    ]


def _numeric_rows(
    run: _Run, rng: np.random.Generator, why_no_closed_form: str
) -> list[IKMethodStats]:
    """The numeric solver, one target at a time and as a batch."""
    from sandbox.ik import numeric, numeric_batch
    from sandbox.ik.numerical import load_compiled

    robot, T = run.robot, run.T
    tol = {"tol_pos": run.tol_pos, "tol_rot": run.tol_rot}
    path = "compiled kernel" if load_compiled() else "numpy"
    res, times = _timed(lambda t: numeric(robot, t, rng=rng, **tol), T)
    single = run.judge(T, np.stack([x.q for x in res]))
    t0 = time.perf_counter()
    res = numeric_batch(robot, T, rng=rng, **tol)
    per = (time.perf_counter() - t0) / len(T)
    batch = run.judge(T, np.stack([x.q for x in res]))
    note = (
        f"{path}; no closed form: {why_no_closed_form}" if why_no_closed_form else path
    )
    return [
        run.row("numeric", single, times, note),
        run.row("numeric (batch)", batch, [per], path),
    ]


def _bullet_rows(run: _Run) -> list[IKMethodStats]:
    """PyBullet in every compared setting, from q = 0, in one session."""
    from sandbox.bullet import BulletArm
    from sandbox.ik.pybullet_ik import bullet_ik, settings

    robot, T = run.robot, run.T
    rows = []
    with BulletArm(robot, visuals=False) as arm:
        for name in COMPARED_SETTINGS:
            kw = settings(arm, name)

            def solve(t: Any, kw: dict[str, Any] = kw) -> Any:
                return bullet_ik(arm, t, tol_pos=run.tol_pos, tol_rot=run.tol_rot, **kw)

            res, times = _timed(solve, T)
            v = run.judge(T, np.stack([x.q for x in res]))
            rows.append(
                run.row(f"pybullet ({name})", v, times, "start q = 0; judged by our FK")
            )
    return rows


def ik_methods(
    robot: DHRobot,
    samples: int = 200,
    rng: np.random.Generator | int | None = None,
    *,
    tol_pos: float = IK_TOL_POS,
    tol_rot: float = IK_TOL_ROT,
    bullet: bool = True,
) -> list[IKMethodStats]:
    """Compare IK methods on the same random reachable targets.

    Targets are ``robot.fkine(q)`` with ``q`` uniform within the limits.
    Methods: the closed form (single and batch, when the arm has one),
    :func:`sandbox.ik.numeric` (single and batch), and PyBullet's
    ``calculateInverseKinematics`` in the settings of
    :data:`COMPARED_SETTINGS` (when ``bullet``), each judged by
    :func:`sandbox.ik.judge`: our FK, and the joint limits.

    Parameters
    ----------
    robot : DHRobot
    samples : int
        Number of targets N.
    rng : Generator, int or None
        Seeds the targets and the numeric restarts.
    tol_pos, tol_rot : float
        Success tolerances [m], [rad].  PyBullet's IK is best measured at
        1e-6 (lesson 7); the sandbox's own default is 1e-10.
    bullet : bool
        Include PyBullet (needs ``pybullet``).

    Returns
    -------
    list of IKMethodStats
        Times are wall-clock medians per call on this machine (batch rows:
        total time / N), so they vary with load; rerun to compare.
    """
    from sandbox.errors import NoClosedForm
    from sandbox.ik import analytic

    rng = check_rng(rng)
    Q = _samples(robot, samples, rng)
    run = _Run(robot, robot.fkine(Q), float(tol_pos), float(tol_rot))
    rows, why = [], ""
    try:
        analytic(robot, run.T[0])
    except NoClosedForm as exc:
        why = str(exc)
    if not why:
        rows += _closed_form_rows(run)
    rows += _numeric_rows(run, rng, why)
    if bullet:
        rows += _bullet_rows(run)
    return rows


def format_ik_methods(rows: list[IKMethodStats]) -> str:
    """A text table of :func:`ik_methods`."""
    if not rows:
        return "(no methods)"
    head = rows[0]
    lines = [
        f"{head.robot}: IK on {head.samples} random reachable targets, success = "
        f"within {head.tol_pos:.0e} m and {head.tol_rot:.0e} rad by our FK",
        f"{'method':<45} {'success':>8} {'pos med':>9} {'pos p95':>9} "
        f"{'rot med':>9} {'rot p95':>9} {'time med':>10}",
    ]
    for r in rows:
        lines.append(
            f"{r.method:<45} {r.success_rate:>8.1%} {r.pos_median:>9.2e} "
            f"{r.pos_p95:>9.2e} {r.rot_median:>9.2e} {r.rot_p95:>9.2e} "
            f"{r.time_median * 1e6:>8.0f}us"
        )
    return "\n".join(lines)
