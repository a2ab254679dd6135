"""Trajectories replayed in PyBullet: the tool follows our FK along a line.

Kinematic replay (joints reset at every sample) checks the whole chain
trajectory -> joint samples -> PyBullet's model -> tool pose against our FK;
position-control replay shows how far PyBullet's motor model lags behind
(reported, loosely bounded: it measures PyBullet's gains, not our maths).
"""

from __future__ import annotations

import numpy as np
import pytest

import sandbox
from sandbox import trajectory as tr

pytestmark = pytest.mark.oracle

#: [m], [rad] kinematic replay through BulletArm's exact (COM) fields:
#: double precision, a chain of a few products (see FK_ATOL_M); 1e-12 would
#: do, 1e-10 leaves room for the float32 link-frame reading being chosen.
REPLAY_EXACT_ATOL = 1e-10
#: [m] position-control replay at 240 Hz: PyBullet's default gains lag the
#: command; measured 1.4 cm (UR5, 1.33 s line) and 3.1 cm (panda, 0.58 s).
REPLAY_POSITION_BOUND_M = 0.1

CASES = [
    ("ur5", [0.3, -1.2, 1.4, -1.8, -1.57, 0.2], {"vmax": 1.0, "amax": 2.0}),
    ("panda", [0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785], {}),
]


def _line(name: str, q0: list[float], limits: dict):
    robot = sandbox.load_robot(name)
    A = robot.fkine(q0)
    B = A.copy()
    B[:3, 3] += [0.15, 0.2, -0.1]
    c, s = np.cos(0.4), np.sin(0.4)
    B[:3, :3] = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ A[:3, :3]
    path = tr.cartesian_line(robot, A, B, n_points=30, q_start=q0)
    assert path.ok, path.problems()
    return robot, path, tr.plan(robot, path.q, **limits)


@pytest.mark.parametrize(("name", "q0", "limits"), CASES, ids=[c[0] for c in CASES])
def test_cartesian_line_replayed_kinematically(name, q0, limits) -> None:
    robot, path, traj = _line(name, q0, limits)
    track = tr.replay(robot, traj, rate=240.0, mode="kinematic")
    _, q, _, _ = traj.sample(240.0)
    dev = path.line_deviation(robot, q)
    print(
        f"{name}: {traj.duration:.3f} s, {track.t.size} samples; PyBullet vs FK "
        f"max {track.max_pos_err:.2e} m / {track.max_rot_err:.2e} rad; tool off "
        f"the straight line by at most {dev.max():.2e} m"
    )
    assert track.t.size == q.shape[0]
    assert track.max_pos_err < REPLAY_EXACT_ATOL, track.pos_err.argmax()
    assert track.max_rot_err < REPLAY_EXACT_ATOL, track.rot_err.argmax()
    assert dev.max() < 1e-3


@pytest.mark.parametrize(("name", "q0", "limits"), CASES, ids=[c[0] for c in CASES])
def test_cartesian_line_replayed_with_position_control(name, q0, limits) -> None:
    robot, _, traj = _line(name, q0, limits)
    track = tr.replay(robot, traj, rate=240.0, mode="position")
    print(
        f"{name}: position control lags by at most {track.max_pos_err:.3e} m, "
        f"{track.max_rot_err:.3e} rad (final sample {track.pos_err[-1]:.2e} m)"
    )
    assert np.all(np.isfinite(track.pos_err))
    assert track.pos_err[0] < REPLAY_EXACT_ATOL  # starts where it was reset
    assert 0 < track.max_pos_err < REPLAY_POSITION_BOUND_M
