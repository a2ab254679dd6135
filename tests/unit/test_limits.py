"""sandbox.limits: the joint-limit test, 2*pi equivalents and the reach bound.

Checked against their definitions: hand-made limits with values placed on,
just inside and just outside them; brute-force searches over the integers
``k`` of ``q + 2 pi k``; ``math.remainder`` (the exact IEEE remainder) for
wrapping; FK of random in-limit configurations and arms built to attain the
reach bound.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from sandbox import limits
from sandbox.dh import DHLink, DHRobot
from sandbox.errors import ShapeError
from tests.strategies import dh_robot, q_within
from tests.tolerances import FK_ATOL_M

TAU = 2.0 * math.pi
ATOL = limits.LIMIT_ATOL
#: [rad] a wrapped or shifted angle against an exact reference: a few ulp of
#: the 2*pi multiples added (|k| <= 8 here, values up to ~50 rad).
ANGLE_ATOL = 1e-13


def _arm(*qlims, prismatic=()):
    links = [
        DHLink(a=0.3, kind="prismatic" if j in prismatic else "revolute", qlim=lim)
        for j, lim in enumerate(qlims)
    ]
    return DHRobot(links, name="test")


ARM = _arm((-1.0, 2.0), (-4.0, 4.0), (0.1, 0.5), prismatic=(2,))


# -- the joint-limit test ----------------------------------------------------
@pytest.mark.parametrize(
    ("q", "want"),
    [
        ([-1.0, 4.0, 0.5], True),  # exactly on limits: inclusive
        ([2.0 + ATOL / 2, -4.0 - ATOL / 2, 0.1 - ATOL / 2], True),  # within slack
        ([2.0 + 2 * ATOL, 0.0, 0.3], False),
        ([0.0, -4.0 - 2 * ATOL, 0.3], False),
        ([0.0, 0.0, 0.5 + 2 * ATOL], False),  # prismatic, metres
        ([0.0, math.nan, 0.3], False),  # NaN is within nothing
    ],
)
def test_within_limits_definition(q, want):
    assert bool(limits.within_limits(ARM, q)) is want


def test_within_limits_batch_shape_and_atol():
    q = np.zeros((2, 3, 3)) + [0.0, 0.0, 0.3]
    q[1, 2, 0] = 2.5
    got = limits.within_limits(ARM, q)
    assert got.shape == (2, 3)
    assert got.tolist() == [[True] * 3, [True, True, False]]
    assert limits.within_limits(ARM, q, atol=0.6).all()
    mask = limits.outside_limits(ARM, q)
    assert mask.shape == (2, 3, 3) and np.argwhere(mask).tolist() == [[1, 2, 0]]


def test_exact_limits_with_atol_zero():
    assert not limits.within_limits(ARM, [2.0 + 1e-15, 0, 0.3], atol=0.0)
    assert limits.within_limits(ARM, [2.0, 0, 0.3], atol=0.0)


def test_joints_outside_names_joints_from_one():
    assert limits.joints_outside(ARM, [3.0, 0.0, 0.6]) == (1, 3)
    assert limits.joints_outside(ARM, [0.0, 0.0, 0.3]) == ()


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: limits.within_limits(ARM, [0.0, 0.0]), r"needs shape \(\.\.\., 3\)"),
        (lambda: limits.within_limits(ARM, 0.0), r"got \(\)"),
        (lambda: limits.within_limits(ARM, ["a", 0, 0]), "must be numbers"),
        (lambda: limits.within_limits(ARM, [0, 0, 0], atol=-1), "atol"),
        (lambda: limits.within_limits(ARM, [0, 0, 0], atol=math.inf), "atol"),
        (lambda: limits.joints_outside(ARM, np.zeros((2, 3))), "one configuration"),
        (
            lambda: limits.nearest_equivalent(ARM, [0, 0, 0], [0, 0]),
            r"q_ref for 'test'",
        ),
    ],
)
def test_bad_input(call, match):
    with pytest.raises(ShapeError, match=match):
        call()


# -- wrap_to_pi ------------------------------------------------------------------
@given(st.floats(-50.0, 50.0))
def test_wrap_to_pi_is_the_ieee_remainder(x):
    got = float(limits.wrap_to_pi(np.array(x)))
    want = math.remainder(x, TAU)  # exact, in [-pi, pi]
    assert -math.pi <= got <= math.pi
    # +-pi are the same angle: compare on the circle
    assert abs(math.remainder(got - want, TAU)) <= ANGLE_ATOL, (x, got, want)


@given(st.floats(-3.14159, 3.14159))
def test_wrap_to_pi_leaves_principal_angles_bitwise(x):
    assert float(limits.wrap_to_pi(np.array(x))) == x


def test_wrap_to_pi_in_place():
    x = np.array([4.0, -4.0])
    out = limits.wrap_to_pi(x, out=x)
    assert out is x
    np.testing.assert_allclose(x, [4.0 - TAU, TAU - 4.0], rtol=0, atol=ANGLE_ATOL)


# -- shift into limits ---------------------------------------------------------------
KS = np.arange(-8, 9)


def _equivalents_inside(x, lo, hi):
    c = x + TAU * KS
    return c[(c >= lo - ATOL) & (c <= hi + ATOL)]


ranges = st.tuples(st.floats(-7.0, 7.0), st.floats(0.0, 9.0)).map(
    lambda t: (t[0], t[0] + t[1])
)


@given(ranges, st.floats(-30.0, 30.0))
def test_shift_into_range_against_brute_force(rng_lohi, x):
    lo, hi = rng_lohi
    # An equivalent within rounding (ANGLE_ATOL) of an edge of the slack is
    # in or out by the rounding of x +- 2 pi k (x = -2e-284 with lo = hi =
    # 1e-12: x is out, x + 2 pi - 2 pi = 0.0 is in): no exact verdict.
    c = x + TAU * KS
    assume(np.all(np.abs(c - (lo - ATOL)) > ANGLE_ATOL))
    assume(np.all(np.abs(c - (hi + ATOL)) > ANGLE_ATOL))
    shifted, fits = limits.shift_into_range(np.array([x]), [lo], [hi])
    inside = _equivalents_inside(x, lo, hi)
    assert bool(fits[0]) is (len(inside) > 0)
    if not len(inside):
        assert shifted[0] == x  # unchanged
        return
    if lo - ATOL <= x <= hi + ATOL:
        want = min(max(x, lo), hi)  # inside stays (clipped onto the limit)
    elif x < lo:
        want = inside.min()  # nearest the broken limit
    else:
        want = inside.max()
    assert lo <= shifted[0] <= hi
    assert abs(shifted[0] - min(max(want, lo), hi)) <= ANGLE_ATOL


@given(ranges, st.lists(st.floats(-30.0, 30.0), min_size=3, max_size=3))
def test_row_twin_gives_the_same_bits(rng_lohi, xs):
    lo, hi = rng_lohi
    bounds = [(lo, hi), (-1.0, 1.0), (lo, hi)]
    row = list(xs)
    ok = limits.shift_row_into_range(row, [0, 2], bounds)
    shifted, fits = limits.shift_into_range(np.array(xs)[[0, 2]], [lo, lo], [hi, hi])
    assert ok is bool(fits.all())
    if ok:
        assert [row[0], row[2]] == shifted.tolist()
        assert row[1] == xs[1]  # not listed: untouched


def test_shift_into_limits_keeps_prismatic_and_reports_whole_configuration():
    robot = _arm((-1.0, 1.0), (-4.0, 4.0), (0.1, 0.5), prismatic=(2,))
    q, inside = limits.shift_into_limits(robot, [[5.5, 7.0, 0.3], [0.0, 0.0, 0.6]])
    np.testing.assert_allclose(q[0], [5.5 - TAU, 7.0 - TAU, 0.3], rtol=0, atol=1e-15)
    assert q[1].tolist() == [0.0, 0.0, 0.6]  # prismatic: no equivalents
    assert inside.tolist() == [True, False]
    _, inside = limits.shift_into_limits(robot, [3.0, 0.0, 0.3])  # 3 - 2 pi < -1
    assert not inside


def test_shift_into_limits_keeps_the_pose():
    robot = DHRobot(
        [DHLink(a=0.4, alpha=0.5, d=0.1, qlim=(-1.0, 2.0)) for _ in range(3)],
        name="pose",
    )
    q = np.array([1.0 + TAU, -0.5 - 2 * TAU, 1.5 + TAU])
    shifted, inside = limits.shift_into_limits(robot, q)
    assert inside
    np.testing.assert_allclose(
        robot.fkine(shifted), robot.fkine(q), rtol=0, atol=FK_ATOL_M
    )


@settings(max_examples=200)
@given(
    st.lists(ranges, min_size=2, max_size=2),
    st.lists(st.floats(-20.0, 20.0), min_size=2, max_size=2),
    st.lists(st.floats(-20.0, 20.0), min_size=2, max_size=2),
)
def test_nearest_equivalent_against_brute_force(lims, qs, refs):
    robot = _arm(*lims)
    got = limits.nearest_equivalent(robot, qs, refs)
    for j, ((lo, hi), x, r) in enumerate(zip(lims, qs, refs, strict=True)):
        inside = _equivalents_inside(x, lo, hi)
        if not len(inside):
            assert got[j] == x
            continue
        dist = np.abs(inside - r)
        # the chosen one is (to rounding) as near as the nearest of all
        assert abs(got[j] - r) <= dist.min() + ANGLE_ATOL, (lo, hi, x, r, got[j])
        assert lo - ATOL <= got[j] <= hi + ATOL
        assert abs(math.remainder(got[j] - x, TAU)) <= ANGLE_ATOL


def test_nearest_equivalent_reference_outside_the_limits():
    # limits +-2 pi, reference far above: the largest equivalent inside
    robot = _arm((-TAU, TAU))
    got = limits.nearest_equivalent(robot, [-0.5], [100.0])
    np.testing.assert_allclose(got, [TAU - 0.5], rtol=0, atol=1e-15)


def test_nearest_equivalent_broadcasts_a_batch():
    robot = _arm((-TAU, TAU), (-TAU, TAU))
    got = limits.nearest_equivalent(robot, [[3.0, 3.0], [-3.0, 0.0]], [-3.0, 3.0])
    want = [[3.0 - TAU, 3.0], [-3.0, 0.0]]
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-15)


# -- reach -----------------------------------------------------------------------
@settings(max_examples=60, deadline=None)
@given(st.data())
def test_reach_bound_holds_for_random_in_limit_configurations(data):
    robot = data.draw(dh_robot())
    bound = limits.reach_bound(robot)
    q = np.array([data.draw(q_within(robot)) for _ in range(4)])
    frames = robot.fkine_all(q)[..., :3, 3]
    tool = robot.fkine(q)[..., :3, 3]
    base = robot.base[:3, 3]
    dist = np.linalg.norm(
        np.concatenate([frames, tool[:, None]], axis=1) - base, axis=-1
    )
    assert np.all(dist <= bound + FK_ATOL_M), (robot, q, dist.max(), bound)
    # never looser than the sum |a| + |d| (+ travel) + |tool| bound
    loose = np.linalg.norm(robot.tool[:3, 3]) + sum(
        abs(lk.a) + max(abs(lk.d + lo), abs(lk.d + hi)) if lk.is_prismatic
        else abs(lk.a) + abs(lk.d)
        for lk, (lo, hi) in zip(robot.links, robot.qlim, strict=True)
    )  # fmt: skip
    assert bound <= loose + 1e-15


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_reach_bound_is_attained(convention):
    # one link with a = 0.3 and d = 0.4: the tool is always 0.5 m away
    one = DHRobot([DHLink(a=0.3, alpha=0.7, d=0.4)], convention=convention)
    assert limits.reach_bound(one) == pytest.approx(0.5, abs=1e-15)
    d = np.linalg.norm(one.fkine(np.array([[0.0], [1.0]]))[:, :3, 3], axis=-1)
    np.testing.assert_allclose(d, 0.5, rtol=0, atol=FK_ATOL_M)
    # a stretched planar arm plus a tool along x: sum of lengths
    planar = DHRobot(
        [DHLink(a=a) for a in (0.5, 0.3, 0.2)],
        convention=convention,
        tool=np.array([[1, 0, 0, 0.1], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]]),
    )
    reached = np.linalg.norm(planar.fkine(np.zeros(3))[:3, 3])
    assert limits.reach_bound(planar) == pytest.approx(1.1, abs=1e-15)
    assert reached == pytest.approx(1.1, abs=FK_ATOL_M)


def test_reach_bound_prismatic_travel_and_base():
    # d = 0.1 plus q in [0.2, 0.5]: 0.6 m at the far limit, whatever the base
    base = np.eye(4)
    base[:3, 3] = [5.0, -2.0, 1.0]
    robot = DHRobot(
        [DHLink(d=0.1, kind="prismatic", qlim=(0.2, 0.5))], base=base, name="slide"
    )
    assert limits.reach_bound(robot) == pytest.approx(0.6, abs=1e-15)
    p = robot.fkine(np.array([0.5]))[:3, 3]
    assert np.linalg.norm(p - base[:3, 3]) == pytest.approx(0.6, abs=FK_ATOL_M)
    # travel below zero: the farthest limit counts
    neg = DHRobot([DHLink(d=0.1, kind="prismatic", qlim=(-0.9, 0.2))])
    assert limits.reach_bound(neg) == pytest.approx(0.8, abs=1e-15)


def test_beyond_reach_reason_wording():
    # three significant digits each
    assert limits.beyond_reach_reason(2.0, 1.25) == (
        "target 0.75 m beyond reach (2 m from the base, reach at most 1.25 m)"
    )
    assert limits.beyond_reach_reason(3.14159, 1.0) == (
        "target 2.14 m beyond reach (3.14 m from the base, reach at most 1 m)"
    )


@pytest.mark.parametrize("method", ["numeric", "analytic"])
def test_solvers_and_cli_give_the_one_beyond_reach_sentence(method, capsys):
    """The numeric solver and ``sandbox ik`` (analytic: its own distance test)
    word a far target with :func:`limits.beyond_reach_reason`."""
    from sandbox import ik, load_robot
    from sandbox.cli import main

    robot = load_robot("ur5")
    T = np.eye(4)
    T[:3, 3] = [3.0, 0.0, 0.0]
    dist = float(np.linalg.norm(T[:3, 3] - robot.base[:3, 3]))
    want = limits.beyond_reach_reason(dist, limits.reach_bound(robot))
    if method == "numeric":
        assert ik.numeric(robot, T, rng=0).reason == want
    args = ["ik", "ur5", "--xyz", "3", "0", "0", "--rpy", "0", "0", "0"]
    assert main([*args, "--method", method]) == 1
    assert f"{method}: unreachable: {want}" in capsys.readouterr().out
