"""The IK solutions ``sandbox teach --target`` cycles through (no window)."""

from __future__ import annotations

import numpy as np

import sandbox
from sandbox.interactive._teach import ik_solutions
from tests.tolerances import IK_ATOL_M


def test_a_ur_gets_its_eight_closed_form_branches():
    ur5 = sandbox.load_robot("ur5")
    T = ur5.fkine([0.7, -1.5, -2.0, -1.2, 1.6, -0.9])
    got = ik_solutions(ur5, T, np.zeros(6))
    np.testing.assert_array_equal(got, sandbox.ik.analytic(ur5, T))
    assert got.shape == (8, 6)


def test_an_arm_without_closed_form_gets_several_numeric_ones():
    panda = sandbox.load_robot("panda")
    T = panda.fkine([0.1, -0.5, 0.2, -2.0, 0.1, 1.5, 0.3])
    start = np.clip(np.zeros(7), panda.qlim[:, 0], panda.qlim[:, 1])
    got = ik_solutions(panda, T, start)
    assert len(got) >= 2  # a 7-joint arm reaches a pose in many ways
    for q in got:
        assert np.all((q >= panda.qlim[:, 0]) & (q <= panda.qlim[:, 1]))
        err = np.abs(panda.fkine(q)[:3, 3] - T[:3, 3]).max()
        assert err < IK_ATOL_M, f"q={q}: {err} m"
    gaps = [np.abs(a - b).max() for i, a in enumerate(got) for b in got[i + 1 :]]
    assert min(gaps) > 1e-3


def test_an_unreachable_target_has_none():
    ur5 = sandbox.load_robot("ur5")
    T = sandbox.tables.pose_from_xyz_rpy([5.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    assert ik_solutions(ur5, T, np.zeros(6)).shape == (0, 6)
