"""sandbox.ik.judge: an IK answer is good by our FK and the joint limits.

Checked against targets built at a known distance from the answer's pose (a
translation of d metres, a rotation of a known angle about a known axis),
and against hand-placed joint values on and past the limits.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import sandbox
from sandbox.errors import ShapeError
from sandbox.ik import IKVerdict, judge
from sandbox.limits import LIMIT_ATOL

UR5 = sandbox.load_robot("ur5")
PUMA = sandbox.load_robot("puma560")
Q = np.array([0.3, -1.1, 1.0, -0.4, 1.3, 0.5])


def _moved(T: np.ndarray, d: float, angle: float) -> np.ndarray:
    """T translated by d [m] along world x and turned by angle [rad] about
    its own z axis: position error d, rotation error |angle|."""
    c, s = math.cos(angle), math.sin(angle)
    Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    out = T.copy()
    out[:3, :3] = T[:3, :3] @ Rz
    out[0, 3] += d
    return out


def test_errors_are_the_distances_to_the_target():
    T = _moved(UR5.fkine(Q), 0.003, 0.2)
    v = judge(UR5, T, Q, tol_pos=1e-2, tol_rot=0.1)
    assert isinstance(v, IKVerdict)
    assert float(v.pos_err) == pytest.approx(0.003, abs=1e-12)
    assert float(v.rot_err) == pytest.approx(0.2, abs=1e-12)
    assert bool(v.in_limits) and not bool(v.ok)  # rotation beyond 0.1 rad
    assert bool(v.close) is False


@pytest.mark.parametrize(
    ("d", "angle", "ok"),
    [(0.0, 0.0, True), (5e-11, 5e-11, True), (2e-10, 0.0, False), (0.0, 2e-10, False)],
)
def test_default_tolerances_are_1e10(d, angle, ok):
    v = judge(UR5, _moved(UR5.fkine(Q), d, angle), Q)
    assert bool(v.ok) is ok and v.tol_pos == 1e-10 and v.tol_rot == 1e-10


def test_limits_count_and_nan_is_not_ok():
    q3 = PUMA.qlim[2, 1]  # on the limit: within
    on = np.array([0.0, 0.0, q3, 0.0, 0.0, 0.0])
    past = on + [0, 0, 2 * LIMIT_ATOL + 1e-9, 0, 0, 0]
    nan = np.full(6, math.nan)
    T = PUMA.fkine(on)
    v = judge(PUMA, T, [on, past, nan], tol_pos=1e-6, tol_rot=1e-6)
    assert v.ok.tolist() == [True, False, False]
    assert v.in_limits.tolist() == [True, False, False]
    assert v.close.tolist() == [True, True, False]  # the pose of `past` is close
    assert np.isinf(v.pos_err[2]) and np.isinf(v.rot_err[2])
    assert v.success_rate == pytest.approx(1 / 3)


def test_broadcasts_candidates_against_targets():
    Qs = sandbox.dh.random_q(UR5, 1, 4)  # four targets
    T = UR5.fkine(Qs)
    cand = np.stack([Qs, Qs + 0.1], axis=1)  # (4, 2, 6): right and wrong
    v = judge(UR5, T[:, None], cand)
    assert v.ok.shape == (4, 2)
    assert v.ok[:, 0].all() and not v.ok[:, 1].any()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"tol_pos": 0.0}, r"tol_pos: expected a positive number \[m\]"),
        ({"tol_rot": math.nan}, r"tol_rot: expected a positive number \[rad\]"),
    ],
)
def test_bad_tolerances(kwargs, match):
    with pytest.raises(ShapeError, match=match):
        judge(UR5, UR5.fkine(Q), Q, **kwargs)


def test_bad_q_shape():
    with pytest.raises(ShapeError, match=r"needs shape \(\.\.\., 6\)"):
        judge(UR5, UR5.fkine(Q), Q[:5])
