"""The compiled closed-form IK batch repeats the numpy batch (issue 10).

Both run the same operations, but numpy's SIMD ``arctan2`` and ``hypot``
differ from libm's (which the compiled loop and :func:`analytic` call) by an
ulp on some inputs.  Away from singularities that stays below 1e-13; near one
it is amplified by the conditioning, about 1 / distance (measured: error x
distance <= 4e-15 on 60 000 targets, 1.1e-14 on one random arm where two
singularities are near).  On the wrist singularity (q5 = 0) the free angle is
the arctangent of rounding noise, so the numpy batch picks another, equally
valid, representative (and can disagree with its own single-target path).
So: the compiled batch equals :func:`analytic_info` to 1e-13 on every target;
it equals the numpy batch to ``max(1e-13, 3e-14 / distance)`` with identical
slots off the exact singularity; on it, every solution of both batch paths
reproduces the target.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import sandbox
from sandbox import accel, dh
from sandbox.dh import DHLink, DHRobot
from sandbox.ik import closed_form as cf
from sandbox.spatial import pose_error
from tests.property.test_ik_closed_form_props import closed_form_arm
from tests.tolerances import IK_ATOL_M, IK_ATOL_RAD

pytest.importorskip("numba")

from sandbox.ik import _closed_form_numba  # noqa: E402

#: [rad] the issue asks for 1e-13.
NUMBA_ATOL = 1e-13
#: [rad x distance] the ulp difference amplified near a singularity (module
#: docstring); 3x the worst found (1.08e-14, test_a_found_arm_agrees: two
#: singularities 0.024 and 0.028 away compound; 4e-15 on 60 000 targets of
#: the built-in arms).
CONDITIONED_ATOL = 3e-14
CLOSED_FORM_ARMS = ["ur3", "ur5", "ur10", "ur5e", "puma560", "puma560_mdh", "irb140"]
N_REGULAR, N_SINGULAR, N_FAR = 300, 100, 100


def targets(robot, seed):
    """Regular targets, then wrist-singular ones (q5 = 0), then 10 m away."""
    q = dh.random_q(robot, seed, N_REGULAR + N_SINGULAR + N_FAR)
    q[N_REGULAR : N_REGULAR + N_SINGULAR, 4] = 0.0
    T = robot.fkine(q)
    T[N_REGULAR + N_SINGULAR :, :3, 3] += 10.0
    return T


def both_paths(robot, T, monkeypatch):
    monkeypatch.setenv("SANDBOX_NUMBA", "0")
    reference = cf.analytic_batch(robot, T)
    monkeypatch.setenv("SANDBOX_NUMBA", "1")
    return reference, cf.analytic_batch(robot, T)


def check_agree(robot, T, monkeypatch):
    ref, got = both_paths(robot, T, monkeypatch)
    assert got.q.shape == ref.q.shape and got.valid.dtype == bool
    regular = np.r_[0:N_REGULAR, N_REGULAR + N_SINGULAR : len(T)]
    np.testing.assert_array_equal(got.valid[regular], ref.valid[regular])
    np.testing.assert_array_equal(got.dropped[regular], ref.dropped[regular])
    dist = cf.singularity_distances(robot, ref.q[regular]).min(axis=-1)
    atol = np.maximum(NUMBA_ATOL, CONDITIONED_ATOL / np.maximum(dist, 1e-300))
    err = np.abs(got.q[regular] - ref.q[regular]).max(axis=-1)
    assert (err <= atol).all(), f"worst {err.max():.3g} at slot distance {dist}"
    assert not got.valid[N_REGULAR + N_SINGULAR :].any()
    for k in range(len(T)):
        single = cf.analytic_info(robot, T[k])
        np.testing.assert_allclose(
            got.q[k][got.valid[k]], single.q, rtol=0, atol=NUMBA_ATOL
        )
        assert got.dropped[k] == single.dropped
    for k in range(N_REGULAR, N_REGULAR + N_SINGULAR):
        for out in (ref, got):
            Q = out.q[k][out.valid[k]]
            if len(Q):
                pos, rot = pose_error(robot.fkine(Q), T[k])
                assert pos.max() <= IK_ATOL_M and rot.max() <= IK_ATOL_RAD


@pytest.mark.parametrize("name", CLOSED_FORM_ARMS)
def test_builtin_arms_agree(name, monkeypatch):
    robot = sandbox.load_robot(name)
    check_agree(robot, targets(robot, 10), monkeypatch)
    assert "ik.closed_form" in [k.name for k in accel.kernels()]  # it really ran


@settings(max_examples=8)
@given(robot=closed_form_arm(), seed=st.integers(0, 2**32 - 1))
def test_random_arms_of_both_families_agree(robot, seed):
    with pytest.MonkeyPatch.context() as mp:
        check_agree(robot, targets(robot, seed), mp)


def test_a_found_arm_agrees(monkeypatch):
    # Found by hypothesis: a UR layout with a tilted base where one target has
    # the elbow and the wrist both ~0.025 from singular; numpy's arctan2 ulp
    # then grows to 4.5e-13 (error x distance 1.08e-14), before and after the
    # one-arctangent-per-pair identities alike.
    rows = [
        (0.08194946773476519, 1.5707963267948966, 0.0, 1.0),
        (
            0.5429972452929126,
            3.141592653589793,
            0.0351993250678852,
            0.24738594779999712,
        ),
        (0.5, 3.141592653589793, 0.0, 0.0),
        (0.3, 4.71238898038469, -0.14446456572258046, 0.0),
        (0.0, -1.5707963267948966, 0.0, 0.0),
        (-0.26090159632044424, 0.0, 0.0, 0.0),
    ]
    c, s = -0.9904796851137996, 0.1376589749230636
    base = np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])
    links = [DHLink(a=a, alpha=al, d=d, theta=th) for a, al, d, th in rows]
    robot = DHRobot(links, convention="standard", name="ur", base=base)
    check_agree(robot, targets(robot, 0), monkeypatch)


def test_small_batches_and_switch_off_use_numpy(monkeypatch):
    def refuse(*args):
        raise AssertionError("compiled path used")

    robot = sandbox.load_robot("ur5")
    monkeypatch.setattr(_closed_form_numba, "solve_batch", refuse)
    monkeypatch.setenv("SANDBOX_NUMBA", "1")
    cf.analytic_batch(robot, targets(robot, 1)[: accel.MIN_BATCH - 1])
    monkeypatch.setenv("SANDBOX_NUMBA", "0")
    cf.analytic_batch(robot, targets(robot, 1))
