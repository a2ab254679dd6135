"""Joint trajectories: a spline through waypoints, timed with toppra.

Owns: checking waypoints and limits, the geometric path (a cubic spline
through every waypoint, parameterized by chord length), its time-optimal
parameterization with toppra under per-joint velocity and acceleration limits
(rest at both ends), with jerk limits a smoothing of that timing, the
:class:`Trajectory` value (sampling, limit report),
the verification of the limits at dense samples after planning, and replay
in PyBullet.  Baselines (quintic and trapezoidal, stopping at every
waypoint; Ruckig's jerk-limited version in ``_ruckig``, all side by side in
``_sidebyside``), CSV input/output and Cartesian lines live in the private
modules ``_baselines``, ``_io`` and ``_cartesian`` of this package and are
re-exported here.

The path
--------
A natural cubic spline (C2) through every waypoint and, on each chord, two
shape points at :data:`AUX_FRACTION` from its ends: the curve stays close to
the polygon of the waypoints instead of bulging past them.  Where the
*binding* joint (the one whose own rest-to-rest time is longest) binds both
segments at a waypoint and reverses there, that joint must stop anyway and
resting is optimal for it, so the arm rests there and the stretches between
rests are planned separately (``rest_at_reversals``; measured: without it a
spline can be up to 1% slower than the trapezoidal baseline).

How the limits are made to hold *between* toppra's grid points
-----------------------------------------------------------------
toppra enforces the constraints only at its grid points.  With its default
spline parametrizer the sampled trajectory exceeds them between grid points
(measured with 6 joints, 5 random waypoints, |qd| <= pi, |qdd| <= 2 pi:
1.003 x vmax and 1.089 x amax; lesson 9 measures it on the Panda).  Here:

* the parametrizer is ``ParametrizeConstAccel`` (path acceleration constant
  on each grid interval, so the timing between grid points is exactly the one
  toppra's discretization assumes);
* the grid holds every waypoint and :data:`GRID_PER_SEGMENT` intervals per
  segment (at least :data:`GRID_MIN`, about :data:`GRID_MAX` at most);
* toppra plans with the acceleration limits shrunk by :data:`MARGIN_A`
  (0.1%) and the exact velocity limits (:data:`MARGIN_V` = 0);
* after planning the trajectory is evaluated at :data:`CHECK_PER_INTERVAL`
  points on *every* grid interval, both ends included, so both sides of each
  jump in acceleration are checked; if a ratio exceeds ``1 + VEL_TOL``
  (0.1%) or ``1 + ACC_TOL`` (1%) the margin is widened to what was observed
  and the grid refined, up to :data:`MAX_ATTEMPTS` plans.

Measured (UR5 table, |qd| <= pi, |qdd| <= 2 pi, random waypoints in
[-2, 2] rad, sampled at 20 kHz): max |qd|/vmax 1.0005 and max |qdd|/amax
1.0007 over 50 sets of 5 and 20 sets of 20 waypoints, every one planned in
one attempt.

How close to time-optimal
-------------------------
A margin m costs at most a factor ``1 / min(1 - m_v, sqrt(1 - m_a))`` in
duration (scaling the limits scales the time-optimal timing), which
:attr:`LimitReport.optimality` reports (0.9995 by default).  The grid costs
about 0.1% more: durations at 160 intervals per segment were 0.06-0.11%
longer than at 640 (10 random 5-waypoint sets), and on a straight joint line
the result is within 0.05% of the exact optimum (the trapezoid).

Jerk limits (``plan(..., jmax=...)``)
-------------------------------------
toppra's ``ParametrizeConstAccel`` timing is bang-bang: the path
acceleration is constant on each grid interval and jumps between them, so
joint accelerations jump and a controller sampling at 1 kHz reads each jump
as jump / 1 ms of jerk (measured on 100 random Panda sets: a median 1.9 x
Franka's jmax).  With ``jmax``, each rest-to-rest piece of toppra's timing
s(t) is averaged over a window of ``tau`` seconds (``_jerk``, a box FIR
filter); the path, hence every waypoint and the joint-limit check, is
toppra's, the duration grows by ``tau`` per piece, and the jerk becomes
``q_sss sd^3 + 3 q_ss sd sdd + q_s (sdd(t) - sdd(t - tau)) / tau``
(``q_s = dq/ds``), bounded.  ``tau`` starts at the largest qdd jump over
jmax (about 2 ms for Franka's limits: amax / jmax is 2 ms on every joint)
and is widened by the observed peak ratio; velocity, acceleration and the
analytic jerk are checked at the dense samples (both sides of every jump)
and the plan is redone with wider margins as before.  A sampled jerk
(:func:`sampled_jerk`, the finite difference of qdd between samples) never
exceeds the analytic peak, at any rate.

Compared (random Panda sets of 5 waypoints, Franka's limits, sampled at
1 kHz; ``python -m pytest -m slow -s -k jerk
tests/property/test_trajectory_props.py``): the smoothing costs a median
0.11% (at most 0.18%, 100 sets) of toppra's unlimited duration, its worst
samples at 1.0006 x vmax, 0.9992 x amax and 1.0000 x jmax; lowering amax to
jmax x 1 ms / 2 (as MoveIt's Panda configuration does; it bounds only the
1 kHz reading, not the jerk) costs a median 39% (20 sets), and so does
slowing toppra's plan down uniformly until its 1 kHz jerk fits (39%).
Ruckig stopping at every waypoint (:func:`ruckig_stops`) takes a median
2.3% longer than the smoothed plan (up to 3% less on some sets with sharp
corners, where its straight-ish segments beat the spline).  The method
suits jerk limits high against the accelerations: with a low one (amax /
jmax long against the motion) the window grows, the path's curvature at
speed binds, and the plan slows down until it fits, which can cost more
than stopping at every waypoint with Ruckig.

toppra is imported inside the planning function through
``sandbox.trajectory._toppra``: a plain ``import toppra`` imports ``matplotlib.pyplot``
(toppra 0.6.10), which the sandbox keeps out of the library.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from sandbox.trajectory._baselines import Baseline, quintic, trapezoid
from sandbox.trajectory._cartesian import CartesianPath, cartesian_line
from sandbox.trajectory._common import (
    ACC_TOL,
    JERK_RATE,
    JERK_TOL,
    VEL_TOL,
    LimitReport,
    check_jerk_limit,
    check_limits,
    check_waypoints,
    limit_usage,
    sample_times,
    sampled_jerk,
)
from sandbox.trajectory._io import read_waypoints, write_csv
from sandbox.trajectory._path import AUX_FRACTION
from sandbox.trajectory._plan import GRID_PER_SEGMENT, MARGIN_A, MARGIN_V, plan
from sandbox.trajectory._ruckig import RuckigBaseline, import_ruckig, ruckig_stops
from sandbox.trajectory._sidebyside import Timed, jerk_baselines
from sandbox.trajectory._toppra import ToppraSolve, import_toppra, toppra_solves
from sandbox.trajectory._value import Trajectory

if TYPE_CHECKING:
    from sandbox.dh import DHRobot

__all__ = [
    "Trajectory",
    "LimitReport",
    "check_waypoints",
    "check_limits",
    "check_jerk_limit",
    "plan",
    "limit_usage",
    "sample_times",
    "sampled_jerk",
    "Baseline",
    "quintic",
    "trapezoid",
    "RuckigBaseline",
    "ruckig_stops",
    "import_ruckig",
    "Timed",
    "jerk_baselines",
    "read_waypoints",
    "write_csv",
    "cartesian_line",
    "CartesianPath",
    "Tracking",
    "replay",
    "bench_cases",
    "toppra_solves",
    "ToppraSolve",
    "import_toppra",
    "VEL_TOL",
    "ACC_TOL",
    "JERK_TOL",
    "JERK_RATE",
    "MARGIN_V",
    "MARGIN_A",
    "AUX_FRACTION",
    "GRID_PER_SEGMENT",
]


# -- replay in PyBullet -----------------------------------------------------------
@dataclass(frozen=True)
class Tracking:
    """End-effector poses replayed in PyBullet against our FK of the same q.

    Attributes
    ----------
    mode : {"kinematic", "position"}
    t : ndarray, shape (k,)
        [s] sample times.
    pos_err, rot_err : ndarray, shape (k,)
        [m], [rad]: PyBullet's tool pose against ``robot.fkine(q)``.
    """

    mode: str
    t: npt.NDArray[np.float64]
    pos_err: npt.NDArray[np.float64]
    rot_err: npt.NDArray[np.float64]

    @property
    def max_pos_err(self) -> float:
        """[m] worst position error."""
        return float(self.pos_err.max())

    @property
    def max_rot_err(self) -> float:
        """[rad] worst rotation error."""
        return float(self.rot_err.max())


def replay(
    robot: DHRobot,
    traj: Trajectory | Baseline,
    rate: float = 240.0,
    mode: str = "kinematic",
) -> Tracking:
    """Replay a trajectory in PyBullet (DIRECT) and measure the tool's error.

    Parameters
    ----------
    robot : DHRobot
    traj : Trajectory or Baseline
    rate : float
        [Hz] samples sent to PyBullet.
    mode : {"kinematic", "position"}
        ``"kinematic"``: joints reset at every sample (checks the model, the
        error is rounding); ``"position"``: PyBullet's position controller
        steps the simulation towards each sample (it lags: gains and timing).

    Returns
    -------
    Tracking
    """
    from sandbox.bullet import BulletArm
    from sandbox.spatial import pose_error

    t, q, _, _ = traj.sample(rate)
    with BulletArm(robot) as arm:
        poses = arm.replay(t, q, mode=mode)
    pos, rot = pose_error(poses, robot.fkine(q))
    return Tracking(mode=mode, t=t, pos_err=pos, rot_err=rot)


# -- the benchmark's cases (they live in sandbox.bench) ---------------------------
def bench_cases(
    quick: bool = False,
) -> list[tuple[str, Callable[[], Any], dict[str, Any]]]:
    """Named zero-argument callables for ``sandbox bench`` to time, with notes.

    The cases are :func:`sandbox.bench.trajectory_cases` (``plan`` against
    the bare toppra solves it made, :func:`toppra_solves`), as ``(name,
    callable, notes)``; kept here for callers of this name.
    """
    from sandbox.bench import trajectory_cases

    return [(c.name, c.fn, c.extra) for c in trajectory_cases(quick=quick)]
