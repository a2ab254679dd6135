"""Trajectory cases of ``sandbox bench``: plan against the bare toppra solves.

Private to :mod:`sandbox.bench` (which re-exports :func:`trajectory_cases`).
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Callable
from typing import Any

import numpy as np

from sandbox.bench._timing import BenchCase
from sandbox.dh import DHRobot


def trajectory_cases(quick: bool = False) -> list[BenchCase]:
    """toppra planning time against waypoints and grid; our overhead over toppra.

    Each case times a rest-to-rest trajectory for a 6-joint arm (UR5 table,
    |qd| <= pi rad/s, |qdd| <= 2 pi rad/s^2) through seeded random
    waypoints in [-2, 2] rad, on one spline (``rest_at_reversals=False``):

    * ``plan/m=<waypoints>/grid=<intervals per segment asked>`` is the whole
      of :func:`sandbox.trajectory.plan`: checks, path, toppra, the dense
      post-check, and the re-plans the post-check asks for (a coarse grid
      lets samples exceed vmax between grid points, so plan re-plans on a
      grid twice as fine with a wider margin: the notes say how many plans
      and which grids).
    * ``toppra/...`` is its like-for-like reference: the bare toppra calls
      on the same spline, the same grid(s) and the same shrunk limits as
      every plan made (:func:`sandbox.trajectory.toppra_solves`, found by
      planning once beforehand).  The difference is plan's overhead.
    * ``toppra first solve/...`` (only where plan re-planned) is toppra on the
      grid asked for alone: what the re-plan costs.

    The grid asked for is raised to at least ``GRID_MIN`` intervals and a
    multiple of 20 per segment; the notes give the grid points.  A plan case
    returns the :class:`~sandbox.trajectory.Trajectory`, a toppra case the
    last solve's ``(sd, problem_data)``.  The note ``outside toppra`` is a
    callable: the median over 3 plans of ``plan_seconds - toppra_seconds``,
    both measured inside the same call.  The first case is the group's
    reference.
    """
    from sandbox.tables import load_robot
    from sandbox.trajectory import GRID_PER_SEGMENT

    robot = load_robot("ur5")
    if quick:
        sizes = [(5, 40), (5, GRID_PER_SEGMENT)]
    else:
        sizes = [(5, 40), (5, 80), (5, GRID_PER_SEGMENT), (5, 320)]
        sizes += [(20, GRID_PER_SEGMENT), (50, GRID_PER_SEGMENT)]
    cases: list[BenchCase] = []
    for m, per_seg in sizes:
        for name, fn, notes in _cases_for(robot, m, per_seg):
            cases.append(
                BenchCase("trajectory", name, fn, reference=not cases, extra=notes)
            )
    return cases


def _cases_for(
    robot: DHRobot, m: int, per_seg: int
) -> list[tuple[str, Callable[[], Any], dict[str, Any]]]:
    """The plan case, its toppra reference and (after a re-plan) the first
    solve alone, for ``m`` random waypoints on a grid of ``per_seg``."""
    from sandbox.trajectory import ACC_TOL, VEL_TOL, Trajectory, plan, toppra_solves

    vlim, alim = np.full(6, math.pi), np.full(6, 2 * math.pi)
    wp = np.random.default_rng(m).uniform(-2.0, 2.0, (m, 6))

    def full() -> Trajectory:
        return plan(
            robot, wp, vlim, alim, grid_per_segment=per_seg, rest_at_reversals=False
        )

    def outside() -> str:
        runs = [full() for _ in range(3)]
        gap = statistics.median(r.plan_seconds - r.toppra_seconds for r in runs)
        return f"{1e3 * gap:.2f} ms"

    solves = toppra_solves(full())

    def raw(solves: Any = solves) -> Any:
        for solve in solves:
            out = solve()
        return out

    points = " + ".join(
        f"{s.grid.size} ({(s.grid.size - 1) // (m - 1)}/segment)" for s in solves
    )
    plan_notes: dict[str, Any] = {
        "timed": "plan() whole",
        "plans": len(solves),
        "grid points": points,
        "outside toppra": outside,
    }
    if len(solves) > 1:
        plan_notes["re-planned"] = (
            f"first plan reached {solves[0].vel_ratio:.4f} x vmax, "
            f"{solves[0].acc_ratio:.4f} x amax (allowed 1 + {VEL_TOL:g}, "
            f"1 + {ACC_TOL:g})"
        )
    what = "solve" if len(solves) == 1 else f"{len(solves)} solves"
    cases: list[tuple[str, Callable[[], Any], dict[str, Any]]] = [
        (f"plan/m={m}/grid={per_seg}", full, plan_notes),
        (
            f"toppra/m={m}/grid={per_seg}",
            raw,
            {
                "timed": f"bare toppra: the {what} plan made",
                "grid points": points,
                "like for like": "the same spline, grid(s) and limits as plan",
            },
        ),
    ]
    if len(solves) > 1:
        cases.append(
            (
                f"toppra first solve/m={m}/grid={per_seg}",
                solves[0],
                {
                    "timed": "bare toppra, the first plan's solve only",
                    "grid points": points.split(" + ")[0],
                },
            )
        )
    return cases
