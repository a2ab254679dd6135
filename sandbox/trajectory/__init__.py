"""Joint trajectories: a spline through waypoints, timed with toppra.

Owns: checking waypoints and limits, the geometric path (a cubic spline
through every waypoint, parameterized by chord length), its time-optimal
parameterization with toppra under per-joint velocity and acceleration limits
(rest at both ends), the :class:`Trajectory` value (sampling, limit report),
the verification of the limits at dense samples after planning, and replay
in PyBullet.  Baselines (quintic and trapezoidal, stopping at every
waypoint), CSV input/output and Cartesian lines live in
the private modules ``_baselines``, ``_io`` and ``_cartesian`` of this
package and are re-exported here.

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
(REFERENCE.md: 1.003 x vmax and 1.089 x amax).  Here:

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
    VEL_TOL,
    LimitReport,
    check_limits,
    check_waypoints,
    limit_usage,
    sample_times,
)
from sandbox.trajectory._io import read_waypoints, write_csv
from sandbox.trajectory._plan import (
    AUX_FRACTION,
    GRID_PER_SEGMENT,
    MARGIN_A,
    MARGIN_V,
    ToppraSolve,
    plan,
    toppra_solves,
)
from sandbox.trajectory._toppra import import_toppra
from sandbox.trajectory._value import Trajectory

if TYPE_CHECKING:
    from sandbox.dh import DHRobot

__all__ = [
    "Trajectory",
    "LimitReport",
    "check_waypoints",
    "check_limits",
    "plan",
    "limit_usage",
    "sample_times",
    "Baseline",
    "quintic",
    "trapezoid",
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
