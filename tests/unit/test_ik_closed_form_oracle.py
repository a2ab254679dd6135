"""Closed-form IK against roboticstoolbox-python's Puma 560 ``ikine_a``.

roboticstoolbox-python solves the Puma 560 in closed form (Paul & Zhang 1986
as coded by Corke) for one configuration at a time, named by its letters:
left/right arm, elbow up/down, wrist flipped or not.  Every configuration it
returns must be among ours.  Its model carries the 0.672 m pedestal as d1; our
arm is built from its own table so that the two solve the same arm.
"""

from __future__ import annotations

import numpy as np
import pytest
import roboticstoolbox as rtb

from sandbox import dh
from sandbox.dh import DHLink, DHRobot
from sandbox.ik import closed_form as cf
from sandbox.spatial import pose_error
from tests.tolerances import IK_ATOL_M, IK_ATOL_RAD, IK_MATCH_ATOL_RAD

pytestmark = pytest.mark.oracle

CONFIGS = ["lun", "ldn", "run", "rdn", "lunf", "ldnf", "runf", "rdnf"]


@pytest.fixture(scope="module")
def pumas():
    model = rtb.models.DH.Puma560()
    links = [
        DHLink(a=lk.a, alpha=lk.alpha, d=lk.d, theta=lk.offset, qlim=(-7.0, 7.0))
        for lk in model.links
    ]
    return model, DHRobot(links, name="rtb Puma560")


def test_every_rtb_configuration_is_among_ours(pumas, rng):
    model, ours = pumas
    compared = 0
    for q in dh.random_q(ours, rng, 40):
        T = ours.fkine(q)
        S = cf.analytic(ours, T)
        np.testing.assert_allclose(
            np.asarray(model.fkine(q).A), T, rtol=0, atol=1e-12
        )  # same arm
        for config in CONFIGS:
            sol = model.ikine_a(T, config=config)
            if not sol.success:
                continue
            q_rtb = np.asarray(sol.q, dtype=float)
            pos, rot = pose_error(ours.fkine(q_rtb), T)
            if pos > IK_ATOL_M or rot > IK_ATOL_RAD:
                continue  # rtb's own answer misses the target; nothing to match
            gap = np.abs(np.remainder(S - q_rtb + np.pi, 2 * np.pi) - np.pi).max(-1)
            assert gap.min() <= IK_MATCH_ATOL_RAD, (
                f"q={q.tolist()} rtb {config}={q_rtb.tolist()} not among {S}"
            )
            compared += 1
    assert compared >= 200  # the oracle really answered


@pytest.mark.parametrize("name", ["ur5", "puma560", "irb140"])
def test_no_numeric_solution_is_missing(name):
    """Completeness: Levenberg-Marquardt from random starts (scipy) finds no
    solution outside ours.  Limits are widened so that none are dropped."""
    from scipy.optimize import least_squares

    import sandbox
    from sandbox.spatial import pose_error_vector

    base = sandbox.load_robot(name)
    links = [
        DHLink(a=lk.a, alpha=lk.alpha, d=lk.d, theta=lk.theta, qlim=(-7.0, 7.0))
        for lk in base.links
    ]
    robot = DHRobot(links, convention=base.convention, name=name)
    rng = np.random.default_rng(7)
    converged = 0
    for q in dh.random_q(robot, rng, 3):
        T = robot.fkine(q)
        S = cf.analytic(robot, T)
        for q0 in rng.uniform(-np.pi, np.pi, (10, 6)):
            fit = least_squares(
                lambda x, T=T: pose_error_vector(robot.fkine(x), T),
                q0,
                method="lm",
                xtol=1e-15,
                ftol=1e-15,
            )
            pos, rot = pose_error(robot.fkine(fit.x), T)
            if pos > IK_ATOL_M or rot > IK_ATOL_RAD:
                continue  # a local minimum: no solution found
            converged += 1
            gap = np.abs(np.remainder(S - fit.x + np.pi, 2 * np.pi) - np.pi).max(-1)
            assert gap.min() <= IK_MATCH_ATOL_RAD, (
                f"numeric solution {fit.x.tolist()} of q={q.tolist()} not among {S}"
            )
    assert converged >= 8, converged  # the oracle really answered
