"""Closed-form IK (sandbox.ik.closed_form): built-in arms, singularities, errors.

The oracle is FK: every returned solution must reproduce the target
(IK_ATOL_M / IK_ATOL_RAD through sandbox.spatial.pose_error), and the
configuration a target was made from must be among the solutions.  The
Jacobian (its smallest singular value) is the independent check of the
singularity names.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import brentq

import sandbox
from sandbox import dh
from sandbox.dh import DHLink, DHRobot
from sandbox.errors import NoClosedForm, ShapeError
from sandbox.ik import closed_form as cf
from sandbox.ik._geometry import geometry
from sandbox.spatial import pose_error
from tests.tolerances import (
    IK_ATOL_M,
    IK_ATOL_RAD,
    IK_MATCH_ATOL_RAD,
    IK_SINGULAR_SIGMA,
)

CLOSED_FORM = ["ur3", "ur5", "ur10", "ur5e", "puma560", "puma560_mdh", "irb140"]
FAMILY = {
    "ur3": "ur",
    "ur5": "ur",
    "ur10": "ur",
    "ur5e": "ur",
    "puma560": "spherical-wrist",
    "puma560_mdh": "spherical-wrist",
    "irb140": "spherical-wrist",
}


def wrapped_gap(Q: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Largest joint difference modulo 2 pi, per row of Q (k,)."""
    return np.abs(np.remainder(Q - q + np.pi, 2 * np.pi) - np.pi).max(axis=-1)


def check_targets(robot: DHRobot, n_targets: int, seed: int, single: bool) -> None:
    """The issue's acceptance check on n random reachable targets."""
    rng = np.random.default_rng(seed)
    Q = dh.random_q(robot, rng, n_targets)
    T = robot.fkine(Q)
    batch = cf.analytic_batch(robot, T)
    assert np.isfinite(batch.q).all()
    sols = [batch.q[i][batch.valid[i]] for i in range(n_targets)]
    if single:
        for i in range(n_targets):
            got = cf.analytic(robot, T[i])
            assert got.shape == sols[i].shape, f"{robot.name} target {i}"
            np.testing.assert_allclose(got, sols[i], rtol=0, atol=IK_MATCH_ATOL_RAD)
    # every solution reproduces its target
    owner = np.repeat(np.arange(n_targets), [len(s) for s in sols])
    S = np.concatenate(sols)
    pos, rot = pose_error(robot.fkine(S), T[owner])
    worst = int(np.argmax(np.maximum(pos, rot)))
    assert pos.max() <= IK_ATOL_M and rot.max() <= IK_ATOL_RAD, (
        f"{robot.name}: target {owner[worst]} q={Q[owner[worst]]} solution "
        f"{S[worst]} errs {pos[worst]:.3g} m {rot[worst]:.3g} rad"
    )
    # the limits are respected
    lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
    assert np.all((S >= lo) & (S <= hi))
    # the configuration the target came from is among the solutions
    found = np.array(
        [
            len(s) > 0 and wrapped_gap(s, q).min() <= IK_MATCH_ATOL_RAD
            for s, q in zip(sols, Q, strict=True)
        ]
    )
    missed = np.flatnonzero(~found)
    assert found.mean() >= 0.999, f"{robot.name}: missed {missed[:5]} of {n_targets}"
    # no duplicates
    for s in sols:
        if len(s) > 1:
            gaps = np.abs(np.remainder(s[:, None] - s[None] + np.pi, 2 * np.pi) - np.pi)
            off_diag = gaps.max(axis=-1) + np.eye(len(s)) * 10
            assert off_diag.min() > cf.DUPLICATE_ATOL


@pytest.mark.parametrize("name", CLOSED_FORM)
def test_500_random_reachable_targets(name):
    check_targets(sandbox.load_robot(name), 500, seed=4, single=True)


@pytest.mark.slow
@pytest.mark.parametrize("name", CLOSED_FORM)
def test_10000_random_reachable_targets(name):
    check_targets(sandbox.load_robot(name), 10_000, seed=10_000, single=True)


def kuka_kr5() -> DHRobot:
    """KUKA KR5 arc, SDH (roboticstoolbox-python models/DH/KR5.py, from ARTE):
    negative d4 and d6, alpha6 = pi, shoulder offset a1 and elbow offset a3."""
    deg = math.pi / 180
    rows = [
        (0.18, -math.pi / 2, 0.4, (-155, 155)),
        (0.6, 0.0, 0.0, (-180, 65)),
        (0.12, math.pi / 2, 0.0, (-15, 158)),
        (0.0, -math.pi / 2, -0.62, (-350, 350)),
        (0.0, math.pi / 2, 0.0, (-130, 130)),
        (0.0, math.pi, -0.115, (-350, 350)),
    ]
    links = [
        DHLink(a=a, alpha=al, d=d, qlim=(lo * deg, hi * deg))
        for a, al, d, (lo, hi) in rows
    ]
    return DHRobot(links, name="KR5")


def test_kuka_kr5_500_targets():
    robot = kuka_kr5()
    assert cf.closed_form_family(robot) == "spherical-wrist"
    check_targets(robot, 500, seed=5, single=True)


@pytest.mark.parametrize("name", CLOSED_FORM)
def test_family_is_detected_from_geometry(name):
    robot = sandbox.load_robot(name)
    assert cf.closed_form_family(robot) == FAMILY[name]
    # renaming the arm changes nothing: detection never looks at the name
    assert cf.closed_form_family(replace(robot, name="panda")) == FAMILY[name]


def test_mdh_table_gives_the_same_solutions_as_sdh(rng):
    sdh, mdh = sandbox.load_robot("puma560"), sandbox.load_robot("puma560_mdh")
    for q in dh.random_q(sdh, rng, 50):
        T = sdh.fkine(q)
        np.testing.assert_allclose(
            cf.analytic(mdh, T), cf.analytic(sdh, T), rtol=0, atol=IK_MATCH_ATOL_RAD
        )


def test_ur5_gives_eight_solutions_for_a_generic_target():
    ur5 = sandbox.load_robot("ur5")
    q = np.array([0.1, -1.2, 1.4, -0.3, 1.5, 0.2])
    Q = cf.analytic(ur5, ur5.fkine(q))
    assert Q.shape == (8, 6)
    assert wrapped_gap(Q, q).min() <= IK_MATCH_ATOL_RAD


# -- unreachable targets --------------------------------------------------------
@pytest.mark.parametrize("name", ["ur5", "puma560", "irb140"])
def test_unreachable_target_gives_no_solution_and_no_nan(name):
    robot = sandbox.load_robot(name)
    T = np.eye(4)
    T[:3, 3] = [3.0, 0.0, 0.5]  # beyond reach
    got = cf.analytic(robot, T)
    assert got.shape == (0, 6) and got.dtype == np.float64
    info = cf.analytic_info(robot, T)
    assert info.dropped == 0
    batch = cf.analytic_batch(robot, np.stack([T, robot.fkine(np.zeros(6))]))
    assert not batch.valid[0].any() and batch.valid[1].any()
    assert np.isfinite(batch.q).all()


def test_target_inside_the_shoulder_cylinder_is_unreachable():
    # Puma: the wrist centre stays h = 0.15005 m off axis 1; closer is impossible
    puma = sandbox.load_robot("puma560")
    T = np.eye(4)
    T[:3, 3] = [0.01, 0.0, 0.3]
    assert cf.analytic(puma, T).shape == (0, 6)


# -- singular targets -------------------------------------------------------------
def smallest_singular_value(robot: DHRobot, q) -> float:
    return float(np.linalg.svd(robot.jacobian(q), compute_uv=False)[-1])


def assert_representatives(robot: DHRobot, q) -> np.ndarray:
    """Valid solutions at a singular q (limits widened: they are tested apart)."""
    T = robot.fkine(q)
    Q = cf.analytic(with_qlim(robot, [(-2 * math.pi, 2 * math.pi)] * 6), T)
    assert len(Q) >= 1 and np.isfinite(Q).all()
    pos, rot = pose_error(robot.fkine(Q), T)
    assert pos.max() <= IK_ATOL_M and rot.max() <= IK_ATOL_RAD, (pos, rot)
    return Q


@pytest.mark.parametrize("name", ["ur5", "puma560", "puma560_mdh", "irb140"])
def test_wrist_singularity(name):
    robot = sandbox.load_robot(name)
    g = geometry(robot)
    q = np.array([0.3, 0.4, -0.6, 0.5, 0.0, 0.7])
    q[4] = -g.offset[4]  # theta5 = 0
    assert "wrist" in cf.classify_singularity(robot, q)
    assert smallest_singular_value(robot, q) <= IK_SINGULAR_SIGMA
    Q = assert_representatives(robot, q)
    # a continuum of solutions: only 4 + theta6 split remain, none duplicated
    assert len(Q) <= 8


@pytest.mark.parametrize("name", ["ur5", "puma560", "irb140"])
def test_elbow_singularity(name):
    robot = sandbox.load_robot(name)
    g = geometry(robot)
    q = np.array([0.3, 0.4, 0.0, 0.5, 0.9, 0.7])
    # beta = ca2 theta3 + phi3 = 0: the planar arm is stretched
    q[2] = g.ca2 * (0.0 - g.phi3) - g.offset[2]
    assert cf.classify_singularity(robot, q) == ("elbow",)
    assert smallest_singular_value(robot, q) <= IK_SINGULAR_SIGMA
    Q = assert_representatives(robot, q)
    # the two elbow branches of the original coincide and are returned once
    assert len(Q) < 8
    assert wrapped_gap(Q, q).min() <= IK_MATCH_ATOL_RAD


def shoulder_u(robot: DHRobot, q) -> float:
    """Signed distance that vanishes at the shoulder singularity (SDH arms)."""
    frames = robot.fkine_all(q)
    point = frames[5 if geometry(robot).family == "ur" else 4][:3, 3]
    theta1 = q[0] + robot.links[0].theta
    return float(point[0] * math.cos(theta1) + point[1] * math.sin(theta1))


@pytest.mark.parametrize("name", ["ur5", "puma560", "irb140"])
def test_shoulder_singularity(name):
    robot = sandbox.load_robot(name)
    q = np.array([0.3, 0.0, 0.9, 0.5, 0.9, 0.7])

    def u_of(q2: float) -> float:
        return shoulder_u(robot, np.r_[q[0], q2, q[2:]])

    grid = np.linspace(-3.0, 3.0, 61)
    values = [u_of(x) for x in grid]
    k = next(i for i in range(60) if values[i] * values[i + 1] < 0)
    q[1] = brentq(u_of, grid[k], grid[k + 1], xtol=1e-15)
    assert "shoulder" in cf.classify_singularity(robot, q)
    assert smallest_singular_value(robot, q) <= IK_SINGULAR_SIGMA
    Q = assert_representatives(robot, q)
    if geometry(robot).h != 0:
        # the shoulder branches coincide and are returned once
        assert len(Q) <= 4
        assert wrapped_gap(Q, q).min() <= IK_MATCH_ATOL_RAD
    # (h = 0, the IRB 140: the wrist centre is on axis 1 and theta1 is free;
    # the representatives need not include the original theta1)


def test_regular_configuration_has_no_singularity_name():
    ur5 = sandbox.load_robot("ur5")
    q = np.array([0.1, -1.2, 1.4, -0.3, 1.5, 0.2])
    assert cf.classify_singularity(ur5, q) == ()
    assert smallest_singular_value(ur5, q) > 1e-2


def test_exactly_singular_everything_at_once():
    # UR5 at q = 0: stretched arm (elbow) and theta5 = 0 (wrist)
    ur5 = sandbox.load_robot("ur5")
    assert cf.classify_singularity(ur5, np.zeros(6)) == ("elbow", "wrist")
    assert_representatives(ur5, np.zeros(6))


# -- joint limits --------------------------------------------------------------------
def with_qlim(robot: DHRobot, qlim) -> DHRobot:
    links = [
        replace(lk, qlim=tuple(lim)) for lk, lim in zip(robot.links, qlim, strict=True)
    ]
    return replace(robot, links=tuple(links))


def test_limits_drop_solutions_and_say_how_many(rng):
    ur5 = sandbox.load_robot("ur5")
    qlim = np.array(ur5.qlim)
    qlim[0] = (-math.pi / 2, math.pi / 2)
    qlim[2] = (0.0, math.pi)  # elbow up only
    limited = with_qlim(ur5, qlim)
    dropped_any = False
    for q in dh.random_q(limited, rng, 100):
        T = ur5.fkine(q)
        full = cf.analytic(ur5, T)
        info = cf.analytic_info(limited, T)
        assert np.all((info.q >= qlim[:, 0]) & (info.q <= qlim[:, 1]))
        # the kept ones are exactly the full solutions whose equivalents fit
        fits = [
            all(
                any(lo <= x + 2 * math.pi * k <= hi for k in (-1, 0, 1))
                for x, (lo, hi) in zip(s, qlim, strict=True)
            )
            for s in full
        ]
        assert len(info.q) == sum(fits)
        assert info.dropped == len(full) - sum(fits)
        dropped_any |= info.dropped > 0
        assert wrapped_gap(info.q, q).min() <= IK_MATCH_ATOL_RAD
    assert dropped_any


def test_angles_are_moved_into_the_limits_by_2pi():
    ur5 = sandbox.load_robot("ur5")
    qlim = np.array(ur5.qlim)
    qlim[5] = (2.0, 2.0 + 2 * math.pi)  # no value in (-pi, 2) is allowed
    limited = with_qlim(ur5, qlim)
    q = np.array([0.1, -1.2, 1.4, -0.3, 1.5, 2.5])
    Q = cf.analytic(limited, ur5.fkine(q))
    assert len(Q) == 8
    assert np.all((Q[:, 5] >= 2.0) & (Q[:, 5] <= 2.0 + 2 * math.pi))
    pos, rot = pose_error(ur5.fkine(Q), ur5.fkine(q))
    assert pos.max() <= IK_ATOL_M and rot.max() <= IK_ATOL_RAD


def test_batch_reports_dropped_like_single(rng):
    puma = sandbox.load_robot("puma560")
    T = puma.fkine(dh.random_q(puma, rng, 200))
    batch = cf.analytic_batch(puma, T)
    single = [cf.analytic_info(puma, t).dropped for t in T]
    assert batch.dropped.tolist() == single
    assert sum(single) > 0


def test_batch_keeps_leading_axes(rng):
    ur5 = sandbox.load_robot("ur5")
    T = ur5.fkine(dh.random_q(ur5, rng, (2, 3)))
    out = cf.analytic_batch(ur5, T)
    assert out.q.shape == (2, 3, 8, 6)
    assert out.valid.shape == (2, 3, 8) and out.dropped.shape == (2, 3)


# -- errors ----------------------------------------------------------------
def test_seven_joints_has_no_closed_form():
    with pytest.raises(
        NoClosedForm,
        match=r"'Panda' \(7 joints\) has no closed-form IK.*Use sandbox\.ik\.numeric\.",
    ):
        cf.analytic(sandbox.load_robot("panda"), np.eye(4))


def test_prismatic_joint_has_no_closed_form():
    with pytest.raises(
        NoClosedForm,
        match=r"'Stanford arm' has no closed-form IK here: joint 3 is prismatic",
    ):
        cf.closed_form_family(sandbox.load_robot("stanford"))


def test_non_parallel_axes_are_named():
    ur5 = sandbox.load_robot("ur5")
    links = list(ur5.links)
    links[1] = replace(links[1], alpha=0.3)
    bent = replace(ur5, links=tuple(links), name="bent")
    with pytest.raises(
        NoClosedForm,
        match=r"'bent' has no closed-form IK here: .*not the UR layout \(axes 2 and 3 "
        r"are not parallel \(alpha2 = 0\.3 rad, need 0 or pi\)",
    ):
        cf.analytic(bent, np.eye(4))


def test_offset_wrist_is_named():
    puma = sandbox.load_robot("puma560")
    links = list(puma.links)
    links[3] = replace(links[3], a=0.1)
    odd = replace(puma, links=tuple(links), name="odd")
    with pytest.raises(
        NoClosedForm,
        match=r"no spherical wrist \(axes 4 and 5 do not meet \(a4 = 0\.1 m, need 0\)",
    ):
        cf.closed_form_family(odd)


def test_a_twist_typed_with_too_few_digits_is_rejected():
    puma = sandbox.load_robot("puma560")
    links = list(puma.links)
    links[0] = replace(links[0], alpha=1.5707963)
    rounded = replace(puma, links=tuple(links), name="rounded")
    with pytest.raises(NoClosedForm, match=r"alpha1 = 1\.5707963 rad, need \+-pi/2"):
        cf.closed_form_family(rounded)


def test_zero_length_upper_arm_is_named():
    links = [
        DHLink(alpha=math.pi / 2, d=0.3),
        DHLink(a=0.0),
        DHLink(alpha=-math.pi / 2, a=0.1),
        DHLink(alpha=math.pi / 2, d=0.4),
        DHLink(alpha=-math.pi / 2),
        DHLink(),
    ]
    with pytest.raises(NoClosedForm, match=r"zero length \(a2 = 0 m"):
        cf.closed_form_family(DHRobot(links, name="stub"))


def test_unnamed_arm_is_called_this_arm():
    links = [DHLink(a=1.0)] * 6
    with pytest.raises(NoClosedForm, match=r"^this arm has no closed-form IK here"):
        cf.closed_form_family(DHRobot(links))


def test_a_stack_of_targets_is_refused_by_the_single_call():
    ur5 = sandbox.load_robot("ur5")
    with pytest.raises(
        ShapeError,
        match=r"T for analytic needs shape \(4, 4\), got \(2, 4, 4\)\. Use analytic_b",
    ):
        cf.analytic(ur5, np.stack([np.eye(4)] * 2))


def test_a_3x3_target_is_refused():
    with pytest.raises(
        ShapeError, match=r"^T needs shape \(\.\.\., 4, 4\), got \(3, 3\)$"
    ):
        cf.analytic(sandbox.load_robot("ur5"), np.eye(3))


def test_a_non_rigid_target_is_refused():
    T = np.eye(4)
    T[0, 0] = 2.0
    with pytest.raises(
        ShapeError, match=r"T is not a rigid transform: its rotation is not orthonormal"
    ):
        cf.analytic(sandbox.load_robot("ur5"), T)
    with pytest.raises(ShapeError, match=r"T is not a rigid transform"):
        cf.analytic_batch(sandbox.load_robot("ur5"), T[None])


def test_a_nan_target_is_refused():
    T = np.eye(4)
    T[0, 3] = np.nan
    with pytest.raises(ShapeError, match=r"T must be finite, got NaN or inf"):
        cf.analytic(sandbox.load_robot("puma560"), T)


def test_classify_takes_one_configuration():
    with pytest.raises(
        ShapeError, match=r"q for classify_singularity needs shape \(6,\), got \(2, 6\)"
    ):
        cf.classify_singularity(sandbox.load_robot("ur5"), np.zeros((2, 6)))


def test_public_names_resolve_through_sandbox_ik():
    assert sandbox.ik.analytic is cf.analytic
    assert sandbox.ik.analytic_batch is cf.analytic_batch


def test_a_target_of_strings_is_refused():
    with pytest.raises(ShapeError, match=r"^T must be a 4x4 array of numbers"):
        cf.analytic(sandbox.load_robot("ur5"), "eye(4)")


def test_info_names_the_family():
    info = cf.analytic_info(sandbox.load_robot("irb140"), np.eye(4))
    assert info.family == "spherical-wrist" and info.q.shape[1] == 6


@pytest.mark.parametrize("name", ["ur5", "puma560_mdh"])
def test_distances_along_a_path_find_the_singularity_the_jacobian_sees(name):
    robot = sandbox.load_robot(name)
    g = geometry(robot)
    start = np.array([0.3, 0.4, -0.6, 0.5, 0.5, 0.7])
    stop = start.copy()
    start[4], stop[4] = 0.5 - g.offset[4], -0.5 - g.offset[4]  # theta5 crosses 0
    path = np.linspace(start, stop, 21)
    dist = cf.singularity_distances(robot, path)
    assert dist.shape == (21, 3)
    sigma = np.linalg.svd(robot.jacobian(path), compute_uv=False)[:, -1]
    assert np.argmin(dist[:, 2]) == np.argmin(sigma) == 10
    assert cf.classify_singularity(robot, path[10]) == ("wrist",)
    for q, d in zip(path, dist, strict=True):
        named = cf.classify_singularity(robot, q)
        assert named == tuple(
            n for n, x in zip(cf.SINGULARITIES, d, strict=True) if x <= cf.SINGULAR_ATOL
        )
