"""FK against roboticstoolbox-python (Corke's port of the MATLAB toolbox).

The oracle is double precision and builds its own link transforms, so
agreement to FK_ATOL_M is agreement of two independent implementations of
the same published conventions (RevoluteDH/PrismaticDH for SDH,
RevoluteMDH/PrismaticMDH for MDH; ``offset`` is our ``theta`` for revolute
and our ``d`` for prismatic joints).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import sandbox
from sandbox import dh
from sandbox.dh import DHRobot
from tests.strategies import dh_robot
from tests.tolerances import FK_ATOL_M

rtb = pytest.importorskip("roboticstoolbox")
SE3 = pytest.importorskip("spatialmath").SE3

pytestmark = pytest.mark.oracle


def rtb_model(robot: DHRobot):
    links = []
    for lk, lim in zip(robot.links, robot.qlim, strict=True):
        common = dict(a=lk.a, alpha=lk.alpha, qlim=list(lim), flip=lk.flip)
        if robot.convention == "standard":
            cls = rtb.PrismaticDH if lk.is_prismatic else rtb.RevoluteDH
        else:
            cls = rtb.PrismaticMDH if lk.is_prismatic else rtb.RevoluteMDH
        if lk.is_prismatic:
            links.append(cls(theta=lk.theta, offset=lk.d, **common))
        else:
            links.append(cls(d=lk.d, offset=lk.theta, **common))
    return rtb.DHRobot(
        links, base=SE3(robot.base, check=False), tool=SE3(robot.tool, check=False)
    )


def rtb_fkine(model, q: np.ndarray) -> np.ndarray:
    return np.asarray(model.fkine(q).A).reshape(q.shape[:-1] + (4, 4))


def test_builtin_fk_matches_rtb_on_1000_configurations(builtin_robot, rng):
    q = dh.random_q(builtin_robot, rng, 1000)
    got = builtin_robot.fkine(q)
    want = rtb_fkine(rtb_model(builtin_robot), q)
    err = np.abs(got - want).max(axis=(-2, -1))
    worst = int(np.argmax(err))
    np.testing.assert_allclose(
        got,
        want,
        rtol=0,
        atol=FK_ATOL_M,
        err_msg=f"robot={builtin_robot.name} worst q={q[worst]!r}\n"
        f"ours=\n{got[worst]}\nrtb=\n{want[worst]}",
    )


@given(robot=dh_robot(), seed=st.integers(0, 2**32 - 1))
def test_random_arm_fk_matches_rtb(robot, seed):
    q = dh.random_q(robot, seed, 20)
    np.testing.assert_allclose(
        robot.fkine(q),
        rtb_fkine(rtb_model(robot), q),
        rtol=0,
        atol=FK_ATOL_M,
        err_msg=f"{robot}",
    )


@given(
    robot=dh_robot(flip=None),
    seed=st.integers(0, 2**32 - 1),
    n_q=st.sampled_from([1, 3, 100]),
)
def test_flipped_joints_fk_matches_rtb_flip(robot, seed, n_q):
    """``flip=True`` is roboticstoolbox-python's ``flip=True``: q -> -q before
    the offset.  One configuration, a small batch (row by row) and a batch
    over the compiled threshold (Numba when installed), SDH and MDH."""
    model = rtb_model(robot)
    assert [lk.isflip for lk in model.links] == [lk.flip for lk in robot.links]
    q = dh.random_q(robot, seed, n_q)
    want = rtb_fkine(model, q)
    np.testing.assert_allclose(robot.fkine(q), want, rtol=0, atol=FK_ATOL_M)
    np.testing.assert_allclose(robot.fkine(q[0]), want[0], rtol=0, atol=FK_ATOL_M)
    # every DH frame (rtb: base, then frames 1..n, no tool), not only the tool
    theirs = np.array([np.asarray(model.fkine_all(qi).A) for qi in q[:3]])
    np.testing.assert_allclose(robot.fkine_all(q[:3]), theirs, rtol=0, atol=FK_ATOL_M)


def test_rtb_ur5_d1_differs_from_ours_by_the_known_typo():
    """RTB's UR5 carries d1 = 0.089459; Universal Robots publishes 0.089159."""
    ours = sandbox.load_robot("ur5")
    theirs = rtb.models.DH.UR5()
    assert ours.links[0].d == pytest.approx(0.089159, abs=0)
    assert theirs.links[0].d == pytest.approx(0.089459, abs=1e-12)
