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

from sandbox import dh
from sandbox.dh import DHLink, DHRobot
from sandbox.ik import closed_form as cf
from sandbox.spatial import pose_error
from tests.tolerances import IK_ATOL_M, IK_ATOL_RAD, IK_MATCH_ATOL_RAD

rtb = pytest.importorskip("roboticstoolbox")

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
