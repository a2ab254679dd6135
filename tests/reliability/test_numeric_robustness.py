"""No NaN ever leaves a public function: random arms at their hardest places.

Hypothesis arms (``tests/strategies.py``) and the built-in ones, at joint
limits, fully stretched (every joint at zero on a planar chain), with
zero-length links, at wrist/elbow/shoulder singularities and with targets on
(and just beyond) the workspace boundary, through FK, ``fkine_all``, the
Jacobian, both IK families, the pose helpers and trajectories.  Results must
be finite; a failure must be reported as data (``success=False`` with a
reason, zero closed-form solutions), never as NaN.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import sandbox
from sandbox import spatial
from sandbox.dh import DHLink, DHRobot
from tests.reliability._tally import tally
from tests.strategies import dh_robot, q_within

#: [m] an IK answer must reproduce its target this well to count as success
#: (the solvers' own tolerances are far tighter; this is only a sanity bound).
IK_POS_ATOL_M = 1e-6
#: [rad] same, for the orientation.
IK_ROT_ATOL_RAD = 1e-6
#: relative slack on sampled velocity/acceleration limits (trajectory.VEL_TOL
#: and ACC_TOL are 0.1% and 1%; a sampled check may land between).
LIMIT_SLACK = 0.011

CLOSED_FORM = [n for n in sandbox.list_robots() if n.startswith(("ur", "puma", "irb"))]


def finite(*arrays) -> bool:
    return all(np.all(np.isfinite(np.asarray(a, dtype=np.float64))) for a in arrays)


@st.composite
def boundary_q(draw: st.DrawFn, robot: DHRobot) -> np.ndarray:
    """q at the limits, at zero (stretched), or inside: joint by joint."""
    lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
    picks = []
    for j in range(robot.n):
        how = draw(st.sampled_from(["low", "high", "zero", "inside"]))
        if how == "low":
            picks.append(lo[j])
        elif how == "high":
            picks.append(hi[j])
        elif how == "zero" and lo[j] <= 0.0 <= hi[j]:
            picks.append(0.0)
        else:
            picks.append(draw(st.floats(lo[j], hi[j])))
    return np.array(picks)


@st.composite
def degenerate_robot(draw: st.DrawFn) -> DHRobot:
    """Zero-length links, all-parallel (planar, stretched at q = 0) axes."""
    n = draw(st.integers(1, 7))
    kind = draw(st.sampled_from(["zero", "planar", "mixed"]))
    links = []
    for _ in range(n):
        if kind == "zero":
            links.append(DHLink())
        elif kind == "planar":
            links.append(DHLink(a=draw(st.floats(0.0, 1.0))))
        else:
            links.append(
                DHLink(
                    a=draw(st.sampled_from([0.0, 1e-12, 0.3])),
                    d=draw(st.sampled_from([0.0, -1e-12, 0.2])),
                    alpha=draw(st.sampled_from([0.0, math.pi / 2, -math.pi / 2])),
                )
            )
    conv = draw(st.sampled_from(["standard", "modified"]))
    return DHRobot(links, convention=conv, name=f"degenerate{n}")


@given(st.data())
def test_fk_and_jacobian_finite_and_rigid(data):
    tally("property")
    robot = data.draw(st.one_of(dh_robot(), degenerate_robot()))
    q = data.draw(st.one_of(q_within(robot), boundary_q(robot)))
    T = robot.fkine(q)
    frames = robot.fkine_all(q)
    J = robot.jacobian(q)
    assert T.shape == (4, 4) and frames.shape == (robot.n + 1, 4, 4)
    assert J.shape == (6, robot.n)
    assert finite(T, frames, J)
    R = T[:3, :3]
    np.testing.assert_allclose(R.T @ R, np.eye(3), rtol=0, atol=1e-12)
    assert np.linalg.det(R) > 0
    np.testing.assert_array_equal(T[3], [0.0, 0.0, 0.0, 1.0])
    # the batch path agrees with the single one, at the same boundary values
    Q = np.stack([q, q])
    np.testing.assert_allclose(robot.fkine(Q)[1], T, rtol=0, atol=1e-12)
    assert finite(robot.jacobian(Q))


@given(st.data())
def test_manipulability_style_quantities_finite_at_singularities(data):
    """cond(J), pinv(J) and the pose helpers stay finite where J loses rank."""
    tally("property")
    robot = data.draw(degenerate_robot())
    q = data.draw(boundary_q(robot))
    J = robot.jacobian(q)
    s = np.linalg.svd(J, compute_uv=False)
    assert finite(s, np.linalg.pinv(J))
    T = robot.fkine(q)
    pos, rot = spatial.pose_error(T, T)
    assert finite(pos, rot) and pos == 0.0 and rot == 0.0
    assert finite(spatial.pose_error_vector(T, np.eye(4)))


@pytest.mark.parametrize("name", CLOSED_FORM)
@given(st.data())
@settings(max_examples=15)
def test_closed_form_at_singularities_and_boundary(name, data):
    import sandbox.ik as ik

    tally("property")
    robot = sandbox.load_robot(name)
    q = data.draw(boundary_q(robot))
    # singular wrist / stretched elbow / shoulder on the base axis
    for j in data.draw(st.sets(st.sampled_from([1, 2, 4]), max_size=3)):
        q[j] = 0.0
    T = robot.fkine(q)
    if data.draw(st.booleans()):  # just beyond the boundary: scale the reach up
        T = T.copy()
        T[:3, 3] *= data.draw(st.sampled_from([1.0 + 1e-9, 1.001, 2.0]))
    Q = ik.analytic(robot, T)
    assert Q.ndim == 2 and Q.shape[1] == robot.n and Q.shape[0] <= 8
    assert finite(Q)
    if len(Q):
        pos, rot = spatial.pose_error(robot.fkine(Q), T)
        assert np.all(pos < IK_POS_ATOL_M), (q, pos)
        assert np.all(rot < IK_ROT_ATOL_RAD), (q, rot)
        lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
        assert np.all((Q >= lo - 1e-12) & (Q <= hi + 1e-12))


@given(st.data())
@settings(max_examples=25)
def test_numeric_ik_never_nan(data):
    import sandbox.ik as ik

    tally("property")
    robot = data.draw(st.one_of(dh_robot(max_joints=7), degenerate_robot()))
    q = data.draw(st.one_of(q_within(robot), boundary_q(robot)))
    T = robot.fkine(q)
    how = data.draw(st.sampled_from(["reachable", "beyond", "far"]))
    if how != "reachable":
        T = T.copy()
        T[:3, 3] = T[:3, 3] * 1.5 + (0.0 if how == "beyond" else 10.0)
    q0 = data.draw(st.one_of(st.none(), boundary_q(robot)))
    r = ik.numeric(robot, T, q0=q0, rng=0, restarts=2)
    assert r.q.shape == (robot.n,)
    assert finite(r.q, r.pos_err, r.rot_err)
    lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
    assert np.all((r.q >= lo - 1e-12) & (r.q <= hi + 1e-12))
    if r.success:
        pos, rot = spatial.pose_error(robot.fkine(r.q), T)
        assert pos < IK_POS_ATOL_M and rot < IK_ROT_ATOL_RAD
    else:
        assert r.reason


PANDA = sandbox.load_robot("panda")


@st.composite
def waypoints(draw: st.DrawFn) -> np.ndarray:
    m = draw(st.integers(2, 5))
    rows = [draw(st.one_of(q_within(PANDA), boundary_q(PANDA))) for _ in range(m)]
    wp = np.array(rows)
    if draw(st.booleans()):  # a near-duplicate (but not equal) waypoint
        wp = np.vstack([wp[:1], wp[:1] + 1e-6 * np.sign(-wp[:1] + 1e-300), wp[1:]])
    return wp


@given(waypoints())
@settings(max_examples=20)
def test_trajectories_finite_and_within_limits(wp):
    import sandbox.trajectory as tr

    tally("property")
    assume(np.all(np.linalg.norm(np.diff(wp, axis=0), axis=1) > 1e-8))
    try:
        traj = tr.plan(PANDA, wp)
    except sandbox.errors.SandboxError as exc:  # a refusal is allowed, never NaN
        assert str(exc)
        return
    t, q, qd, qdd = traj.sample(200.0)
    assert finite(t, q, qd, qdd, traj.duration)
    assert traj.duration > 0
    vmax, amax = traj.vmax, traj.amax
    assert np.all(np.abs(qd) <= vmax * (1 + LIMIT_SLACK))
    assert np.all(np.abs(qdd) <= amax * (1 + LIMIT_SLACK))
    lo, hi = PANDA.qlim[:, 0], PANDA.qlim[:, 1]
    assert np.all((q >= lo - 1e-9) & (q <= hi + 1e-9))
    for base in (
        tr.quintic(PANDA, wp, vmax, amax),
        tr.trapezoid(PANDA, wp, vmax, amax),
    ):
        assert math.isfinite(base.duration) and base.duration > 0
