"""Closed-form IK on hypothesis-generated arms of both families, both conventions.

Arms are drawn with random link lengths and offsets, random twist signs
(and equivalent spellings such as 3 pi / 2 for -pi / 2), random theta offsets,
a random base and a random tool.  Modified-DH arms are written directly in
Craig's rows (with a random ``a0, alpha0``), not produced by
``sandbox.dh.convert``.  The oracle is FK of every returned solution.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, given
from hypothesis import strategies as st

from sandbox import dh
from sandbox.dh import DHLink, DHRobot
from sandbox.ik import closed_form as cf
from sandbox.ik._geometry import GEOMETRY_ATOL
from sandbox.spatial import pose_error
from sandbox.tables import pose_from_xyz_rpy
from tests.tolerances import IK_ATOL_M, IK_ATOL_RAD, IK_MATCH_ATOL_RAD

PI = math.pi
perpendicular = st.sampled_from([PI / 2, -PI / 2, 3 * PI / 2])
parallel = st.sampled_from([0.0, PI, -PI])
any_twist = st.floats(-PI, PI)
offset = st.floats(-0.3, 0.3)
link = st.tuples(st.floats(0.1, 0.8), st.sampled_from([1.0, -1.0])).map(
    lambda t: t[0] * t[1]
)
theta = st.floats(-PI, PI)
targets_per_arm = 12


@st.composite
def pose(draw: st.DrawFn) -> np.ndarray:
    xyz = [draw(st.floats(-0.5, 0.5)) for _ in range(3)]
    rpy = [draw(theta) for _ in range(3)]
    return pose_from_xyz_rpy(xyz, rpy)


@st.composite
def sdh_rows(draw: st.DrawFn, family: str) -> list[tuple[float, float, float]]:
    """(a, alpha, d) of the six SDH rows of an arm of ``family``."""
    if family == "ur":
        alpha = [draw(perpendicular), draw(parallel), draw(parallel)]
        alpha += [draw(perpendicular), draw(perpendicular), draw(any_twist)]
        a = [draw(offset), draw(link), draw(link), draw(offset), 0.0, draw(offset)]
        d = [draw(offset) for _ in range(6)]
    else:
        alpha = [draw(perpendicular), draw(parallel), draw(any_twist)]
        alpha += [draw(perpendicular), draw(perpendicular), draw(any_twist)]
        a = [draw(offset), draw(link), draw(offset), 0.0, 0.0, draw(offset)]
        d = [draw(offset), draw(offset), draw(offset), draw(link), 0.0, draw(offset)]
        # the forearm of the planar 2R arm must not vanish
        assume(math.hypot(a[2], d[3] * math.sin(alpha[2])) > 0.05)
    return list(zip(a, alpha, d, strict=True))


@st.composite
def closed_form_arm(draw: st.DrawFn) -> DHRobot:
    family = draw(st.sampled_from(["ur", "spherical-wrist"]))
    convention = draw(st.sampled_from(["standard", "modified"]))
    rows = draw(sdh_rows(family))
    thetas = [draw(theta) for _ in range(6)]
    base, tool = draw(pose()), draw(pose())
    if convention == "standard":
        links = [
            DHLink(a=a, alpha=al, d=d, theta=t)
            for (a, al, d), t in zip(rows, thetas, strict=True)
        ]
    else:
        # Craig's row i holds a_{i-1}, alpha_{i-1}: shift the SDH (a, alpha)
        # down one row, start with an arbitrary a0, alpha0, and put the last
        # Tx(a6) Rx(alpha6) in front of the tool.
        first = (draw(offset), draw(any_twist))
        shifted = [first] + [(a, al) for a, al, _ in rows[:-1]]
        links = [
            DHLink(a=a, alpha=al, d=d, theta=t)
            for (a, al), (_, _, d), t in zip(shifted, rows, thetas, strict=True)
        ]
        a6, alpha6, _ = rows[-1]
        tool = dh.sdh_transform(a6, alpha6, 0.0, 0.0) @ tool
    return DHRobot(links, convention=convention, name=family, base=base, tool=tool)


@given(closed_form_arm(), st.integers(0, 2**32 - 1))
def test_every_solution_reproduces_the_target_and_the_origin_is_found(robot, seed):
    family = cf.closed_form_family(robot)
    sdh = dh.convert(robot, "standard")
    # a UR layout with a4 = d5 = 0 also has a spherical wrist, tried first
    both = max(abs(sdh.links[3].a), abs(sdh.links[4].d)) <= GEOMETRY_ATOL
    assert family == robot.name or (both and family == "spherical-wrist")
    Q = dh.random_q(robot, seed, targets_per_arm)
    T = robot.fkine(Q)
    batch = cf.analytic_batch(robot, T)
    for q, t, bq, bvalid in zip(Q, T, batch.q, batch.valid, strict=True):
        S = cf.analytic(robot, t)
        assert np.isfinite(S).all() and 1 <= len(S) <= cf.MAX_SOLUTIONS
        np.testing.assert_allclose(bq[bvalid], S, rtol=0, atol=IK_MATCH_ATOL_RAD)
        pos, rot = pose_error(robot.fkine(S), t)
        assert pos.max() <= IK_ATOL_M, f"q={q.tolist()} pos={pos}"
        assert rot.max() <= IK_ATOL_RAD, f"q={q.tolist()} rot={rot}"
        if cf.classify_singularity(robot, q, atol=1e-5):
            continue  # a representative stands for the original there
        gap = np.abs(np.remainder(S - q + PI, 2 * PI) - PI).max(axis=-1)
        assert gap.min() <= IK_MATCH_ATOL_RAD, f"q={q.tolist()} not among {S}"


@given(closed_form_arm(), st.integers(0, 2**32 - 1))
def test_random_poses_never_raise_and_solutions_are_exact(robot, seed):
    rng = np.random.default_rng(seed)
    T = np.array(
        [
            pose_from_xyz_rpy(rng.uniform(-1.5, 1.5, 3), rng.uniform(-PI, PI, 3))
            for _ in range(8)
        ]
    )
    batch = cf.analytic_batch(robot, T)
    assert np.isfinite(batch.q).all()
    for t, valid in zip(T, batch.valid, strict=True):
        S = cf.analytic(robot, t)
        assert len(S) == valid.sum()
        if len(S):
            pos, rot = pose_error(robot.fkine(S), t)
            assert pos.max() <= IK_ATOL_M and rot.max() <= IK_ATOL_RAD


@given(closed_form_arm(), st.integers(0, 2**32 - 1))
def test_the_other_convention_gives_the_same_solutions(robot, seed):
    other = dh.convert(
        robot, "modified" if robot.convention == "standard" else "standard"
    )
    for q in dh.random_q(robot, seed, 4):
        T = robot.fkine(q)
        np.testing.assert_allclose(
            cf.analytic(other, T), cf.analytic(robot, T), rtol=0, atol=IK_MATCH_ATOL_RAD
        )
