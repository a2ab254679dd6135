"""The internal kernels of numeric IK (sandbox.ik._lm_kernels, _lm_columns,
_lm_one, the compiled sandbox.ik._lm_numba) against the public definitions.

Oracles: :func:`sandbox.dh.fkine`, :func:`sandbox.dh.jacobian` (itself checked
against finite differences in test_dh.py) and
:func:`sandbox.spatial.pose_error_vector` (scipy's rotation vector).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import sandbox
from sandbox.dh import DHLink, DHRobot, random_q
from sandbox.ik import _lm_columns as kcols
from sandbox.ik import _lm_kernels as kern
from sandbox.ik import _lm_numba as nb
from sandbox.ik import _lm_one as kone
from sandbox.ik import _lm_seeds as seeds
from sandbox.spatial import pose_error_vector, random_rotation
from sandbox.tables import pose_from_xyz_rpy

#: [m, rad] kernels vs public FK/Jacobian: same chain, different operation
#: order, metre-sized numbers over up to 8 links.
KERNEL_ATOL = 1e-12
#: [rad] log map near pi: the axis comes from (R + R^T)/2, accurate to about
#: sqrt(eps) * |w| when the angle is within 1e-8 of pi, so a looser bound.
LOG_NEAR_PI_ATOL = 1e-7


def _random_arms(count, seed):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        n = int(rng.integers(1, 9))
        links = [
            DHLink(
                a=rng.uniform(-1, 1),
                alpha=rng.choice([0.0, np.pi / 2, -np.pi / 2, rng.uniform(-3, 3)]),
                d=rng.uniform(-1, 1),
                theta=rng.uniform(-3, 3),
                kind="prismatic" if rng.random() < 0.25 else "revolute",
            )
            for _ in range(n)
        ]
        yield DHRobot(
            links,
            convention=str(rng.choice(["standard", "modified"])),
            base=pose_from_xyz_rpy(rng.uniform(-1, 1, 3), rng.uniform(-3, 3, 3)),
            tool=pose_from_xyz_rpy(rng.uniform(-1, 1, 3), rng.uniform(-3, 3, 3)),
        )


def _flipped_arms():
    """Random arms with every other joint flipped (joint value -q + offset)."""
    for robot in _random_arms(4, 8):
        links = [replace(lk, flip=i % 2 == 0) for i, lk in enumerate(robot.links)]
        yield replace(robot, links=links, name=f"flipped{robot.n}")


def _arms():
    return (
        [sandbox.load_robot(n) for n in sandbox.list_robots()]
        + list(_random_arms(20, 3))
        + list(_flipped_arms())
    )


@pytest.mark.parametrize("robot", _arms(), ids=lambda r: r.name or "random")
def test_fk_and_jacobian_kernels(robot):
    kin = kern._kin(robot)
    Q = random_q(robot, rng=4, size=12)
    T, J = kern._fk_jac(kin, Q)
    np.testing.assert_allclose(T, robot.fkine(Q), rtol=0, atol=KERNEL_ATOL)
    np.testing.assert_allclose(J, robot.jacobian(Q), rtol=0, atol=KERNEL_ATOL)
    for qi, Ti, Ji in zip(Q[:4], T, J, strict=False):
        T1, J1 = kone._fk_jac_one(kin, qi)
        np.testing.assert_allclose(T1, Ti, rtol=0, atol=KERNEL_ATOL)
        np.testing.assert_allclose(J1, Ji, rtol=0, atol=KERNEL_ATOL)


@pytest.mark.parametrize(
    "robot", _arms()[:12] + _arms()[-2:], ids=lambda r: r.name or "random"
)
def test_compiled_kernel_source_matches(robot):
    # _nb_eval_py is plain Python: check it without compiling it
    kin = kern._kin(robot)
    prep_args = seeds._prepare(robot).nb_args
    theta, d, prismatic, sign, a, ca, sa, twist, zoff, base, tool, standard = prep_args[
        :12
    ]
    Tt = robot.fkine(random_q(robot, rng=6))
    for qi in random_q(robot, rng=5, size=3):
        J = np.empty((6, robot.n))
        e = np.empty(6)
        E, p2, r2 = nb._nb_eval_py(
            qi, theta, d, prismatic, sign, a, ca, sa, twist, zoff, base, tool,
            standard, Tt, J, e,
        )  # fmt: skip
        T1, J1 = kone._fk_jac_one(kin, qi)
        np.testing.assert_allclose(J, J1, rtol=0, atol=KERNEL_ATOL)
        want = pose_error_vector(T1, Tt)
        np.testing.assert_allclose(e, want, rtol=0, atol=1e-9)
        assert abs(E - 0.5 * (p2 + r2)) <= 1e-15


def test_log_error_matches_scipy_including_large_angles():
    """Row, column and one-configuration kernels on the same poses."""
    rng = np.random.default_rng(7)
    T = np.tile(np.eye(4), (400, 1, 1))
    Tt = np.tile(np.eye(4), (400, 1, 1))
    T[:, :3, :3] = random_rotation(rng, 400)
    Tt[:, :3, :3] = random_rotation(rng, 400)
    T[:, :3, 3] = rng.uniform(-1, 1, (400, 3))
    want = pose_error_vector(T, Tt)
    # angles up to pi are drawn; away from pi within a few 1e-9 of scipy
    np.testing.assert_allclose(kern._log_error(T, Tt), want, rtol=0, atol=1e-9)
    got = kcols._log_error_cols(_as_cols(T), _as_cols(Tt))
    np.testing.assert_allclose(got.T, want, rtol=0, atol=1e-9)
    # the float kernel on all of them: most are beyond pi/2, its own branch
    angles = np.linalg.norm(want[:, 3:], axis=1)
    assert np.mean(angles > np.pi / 2) > 0.5
    for k in range(400):
        np.testing.assert_allclose(
            kone._log_error_one(T[k], Tt[k]), want[k], rtol=0, atol=1e-9
        )


def test_log_error_at_pi_and_zero():
    Rx_pi = np.diag([1.0, -1.0, -1.0, 1.0])
    e = kern._log_error(np.eye(4)[None], Rx_pi[None])[0]
    np.testing.assert_allclose(np.abs(e[3:]), [np.pi, 0, 0], atol=LOG_NEAR_PI_ATOL)
    e1 = kone._log_error_one(np.eye(4), Rx_pi)
    np.testing.assert_allclose(np.abs(e1[3:]), [np.pi, 0, 0], atol=LOG_NEAR_PI_ATOL)
    e0 = kone._log_error_one(np.eye(4), np.eye(4))
    np.testing.assert_array_equal(e0, np.zeros(6))


def test_spd_solve_matches_lapack():
    rng = np.random.default_rng(8)
    for n in (1, 6, 7):
        J = rng.standard_normal((kern.SPD_VECTOR_ROWS + 10, 6, n))
        H = np.swapaxes(J, 1, 2) @ J + 1e-3 * np.eye(n)
        g = rng.standard_normal((len(J), n))
        np.testing.assert_allclose(
            kern._spd_solve(H, g), np.linalg.solve(H, g[..., None])[..., 0],
            rtol=0, atol=1e-8,
        )  # fmt: skip


def _as_cols(T):
    """Poses (m, 4, 4) as the column kernels' frame columns x, y, z, p (4, 3, m)."""
    return np.ascontiguousarray(T[:, :3, :].transpose(2, 1, 0))


@pytest.mark.parametrize("rows", [12, kcols.FEW_ROWS], ids=["few", "many"])
@pytest.mark.parametrize("robot", _arms(), ids=lambda r: r.name or "random")
def test_column_kernels_match_public_fk_and_jacobian(robot, rows):
    """Both forms of the column FK (4x4 link products for few rows, frame
    column updates for many)."""
    kin = kern._kin(robot)
    Q = random_q(robot, rng=4, size=rows)
    F, J = kcols._fk_jac_cols(kin, np.ascontiguousarray(Q.T))
    np.testing.assert_allclose(F, _as_cols(robot.fkine(Q)), rtol=0, atol=KERNEL_ATOL)
    np.testing.assert_allclose(
        J, robot.jacobian(Q).transpose(2, 1, 0), rtol=0, atol=KERNEL_ATOL
    )


def test_column_log_error_at_pi():
    e = kcols._log_error_cols(
        _as_cols(np.eye(4)[None]), _as_cols(np.diag([1.0, -1, -1, 1])[None])
    )
    np.testing.assert_allclose(np.abs(e[3:, 0]), [np.pi, 0, 0], atol=LOG_NEAR_PI_ATOL)


@pytest.mark.parametrize("name", ["panda", "stanford", "puma560"])
def test_limit_step_holds_blocked_joints_and_solves_for_the_free_ones(name):
    """The active-set step by its definition: a joint whose step leaves its
    limits ends on the limit; the others solve the damped normal equations
    (J_f^T J_f + lam I) h_f = J_f^T (e - J_b d_b) for the error left; rows
    that stay inside keep their step.  The one-configuration kernel agrees."""
    robot = sandbox.load_robot(name)
    kin = kern._kin(robot)
    rng = np.random.default_rng(9)
    q = random_q(robot, rng=10, size=50)
    big = rng.uniform(-1.5, 1.5, q.shape)  # many steps leave the limits
    J = robot.jacobian(q)
    e = rng.standard_normal((50, 6))
    lam = rng.uniform(1e-6, 1e-1, 50)
    JtJ = np.swapaxes(J, 1, 2) @ J
    H = JtJ + lam[:, None, None] * np.eye(robot.n)
    g = np.einsum("rkj,rk->rj", J, e)
    lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
    # a joint that cannot wrap around its limits: prismatic, or under a turn
    bounded = robot.is_prismatic | (hi - lo < 2 * np.pi)
    # most rows blocked (all rows solved), then few (the blocked ones gathered)
    mixed = np.where(np.arange(50)[:, None] < 12, big, 0.02 * big)
    for h, most in ((big, True), (mixed, False)):
        got = kcols._limit_step_cols(kin, q.T, h.T, H.transpose(1, 2, 0), g.T).T
        blocked = bounded & ((q + h < lo) | (q + h > hi))
        rows = blocked.any(axis=1).sum()
        assert 0 < rows < len(q)  # both kinds of rows occur
        assert (2 * rows > len(q)) == most, rows  # the branch this h is for
        for r in range(len(q)):
            b, f = blocked[r], ~blocked[r]
            if not b.any():
                np.testing.assert_array_equal(got[r], h[r])
                continue
            np.testing.assert_allclose(
                (q[r] + got[r])[b], np.clip(q[r] + h[r], lo, hi)[b], rtol=0, atol=1e-12
            )
            Jf = J[r][:, f]
            rhs = Jf.T @ (e[r] - J[r][:, b] @ got[r][b])
            lhs = (Jf.T @ Jf + lam[r] * np.eye(f.sum())) @ got[r][f]
            np.testing.assert_allclose(lhs, rhs, rtol=0, atol=1e-9)
            one = kone._limit_step_one(
                kin, q[r].tolist(), h[r].tolist(), JtJ[r], g[r], lam[r]
            )
            np.testing.assert_allclose(one, got[r], rtol=0, atol=1e-9)
    h = big
    far = q + 3.0 * h
    projected = kcols._project_cols(kin, far.T).T
    np.testing.assert_array_equal(projected, kern._project(kin, far))


def test_column_projection_wraps_only_where_an_equivalent_fits():
    """Past hi, a joint has a 2*pi-equivalent inside only from lo + 2 pi on:
    on either side of that edge (and of hi - 2 pi, and just past a limit by
    rounding) the column projection's shortcuts agree with the row one."""
    robot = DHRobot([DHLink(a=0.3, qlim=(-3.1, 3.0)), DHLink(a=0.2, qlim=(-1, 2))])
    kin = kern._kin(robot)
    lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
    offsets = np.array([-1e-6, -1e-11, 0.0, 1e-11, 1e-6, 0.05])
    q = np.concatenate(
        [
            np.stack([lo[0] + 2 * np.pi + offsets, np.full(6, 0.5)], axis=1),
            np.stack([hi[0] - 2 * np.pi - offsets, np.full(6, 0.5)], axis=1),
            np.stack([np.full(6, 0.1), hi[1] + np.abs(offsets) * 1e-4], axis=1),
        ]
    )
    for row in range(len(q)):  # one row at a time: each shortcut is per call
        got = kcols._project_cols(kin, q[row : row + 1].T.copy()).T
        np.testing.assert_array_equal(got, kern._project(kin, q[row : row + 1]))
    shifted = kcols._project_cols(kin, q[4:5].T.copy())[0, 0]
    assert shifted == pytest.approx(q[4, 0] - 2 * np.pi)  # the equivalent fits


def test_column_spd_solve_matches_lapack():
    rng = np.random.default_rng(8)
    for m in (5, kern.SPD_VECTOR_ROWS + 10):
        J = rng.standard_normal((7, 6, m))
        H = np.einsum("ikr,jkr->ijr", J, J) + 1e-3 * np.eye(7)[:, :, None]
        g = rng.standard_normal((7, m))
        want = np.linalg.solve(H.transpose(2, 0, 1), g.T[..., None])[..., 0]
        np.testing.assert_allclose(
            kcols._spd_solve_cols(H, g).T, want, rtol=0, atol=1e-8
        )
