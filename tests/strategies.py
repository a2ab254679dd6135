"""Hypothesis strategies for DH arms and joint vectors.

Link lengths are bounded to a metre so that FK errors are comparable with
the absolute tolerances in ``tests/tolerances.py``.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st

from sandbox.dh import DHLink, DHRobot
from sandbox.tables import pose_from_xyz_rpy

lengths = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)
angles = st.floats(-math.pi, math.pi, allow_nan=False, allow_infinity=False)
#: Twists that real arms use, plus arbitrary ones.
twists = st.one_of(st.sampled_from([0.0, math.pi / 2, -math.pi / 2, math.pi]), angles)


@st.composite
def dh_link(
    draw: st.DrawFn, prismatic: bool | None = None, flip: bool | None = False
) -> DHLink:
    """One link; prismatic with probability 1/4 unless fixed; flipped when
    ``flip`` is True, half the time when it is None."""
    kind_prismatic = draw(st.integers(0, 3)) == 0 if prismatic is None else prismatic
    flipped = draw(st.booleans()) if flip is None else flip
    if kind_prismatic:
        low = draw(st.floats(-0.5, 0.5))
        return DHLink(
            a=draw(lengths),
            alpha=draw(twists),
            d=draw(lengths),
            theta=draw(angles),
            kind="prismatic",
            qlim=(low, low + 0.5),
            flip=flipped,
        )
    return DHLink(
        a=draw(lengths),
        alpha=draw(twists),
        d=draw(lengths),
        theta=draw(angles),
        kind="revolute",
        flip=flipped,
    )


@st.composite
def poses(draw: st.DrawFn) -> np.ndarray:
    xyz = [draw(lengths) for _ in range(3)]
    rpy = [draw(angles) for _ in range(3)]
    return pose_from_xyz_rpy(xyz, rpy)


@st.composite
def dh_robot(
    draw: st.DrawFn,
    min_joints: int = 1,
    max_joints: int = 8,
    convention: str | None = None,
    flip: bool | None = False,
) -> DHRobot:
    """A random arm: 1..8 joints, either convention, prismatic joints, offsets,
    and (half the time each) a base and a tool transform.  ``flip`` as for
    :func:`dh_link` (None: each joint flipped half the time)."""
    n = draw(st.integers(min_joints, max_joints))
    links = [draw(dh_link(flip=flip)) for _ in range(n)]
    conv = convention or draw(st.sampled_from(["standard", "modified"]))
    base = draw(st.one_of(st.none(), poses()))
    tool = draw(st.one_of(st.none(), poses()))
    return DHRobot(links, convention=conv, name=f"random{n}", base=base, tool=tool)


@st.composite
def q_within(draw: st.DrawFn, robot: DHRobot) -> np.ndarray:
    """A joint vector inside the robot's limits."""
    qlim = robot.qlim
    return np.array([draw(st.floats(lo, hi)) for lo, hi in qlim])


@st.composite
def general_arm(draw: st.DrawFn, min_joints: int = 6, max_joints: int = 7) -> DHRobot:
    """An arm a user might bring: standard DH, revolute joints, random
    geometry and theta offsets, and tight limits (+-3.1 rad, just under a
    turn, or an asymmetric sub-range such as [-2.2, 1.4])."""
    n = draw(st.integers(min_joints, max_joints))
    symmetric = draw(st.booleans())
    # A real arm, by construction (no filtering, so that lists of 20 arms can
    # be drawn): every link at least 5 cm long (a and d are 0 or 5-50 cm, not
    # both 0), no two consecutive joints on one axis (a link with a = 0 has a
    # twisted axis), and the first two axes twisted, so that the arm spans
    # space.  Without these bounds hypothesis shrinks to arms of zero size
    # with every axis parallel, which nobody brings.
    length = st.builds(
        lambda m, s: s * m, st.floats(0.05, 0.5), st.sampled_from([1.0, -1.0])
    )
    twisted = st.one_of(
        st.sampled_from([math.pi / 2, -math.pi / 2]),
        st.builds(lambda m, s: s * m, st.floats(0.2, math.pi - 0.2),
                  st.sampled_from([1.0, -1.0])),
    )  # fmt: skip
    links = []
    for i in range(n):
        if symmetric:
            lim = (-3.1, 3.1)
        else:
            lim = (draw(st.floats(-3.1, -1.0)), draw(st.floats(1.0, 3.1)))
        layout = draw(st.sampled_from(["a", "d", "both"]))
        a = draw(length) if layout in ("a", "both") else 0.0
        d = draw(length) if layout in ("d", "both") else 0.0
        last = i == n - 1
        alpha = draw(twisted if (i < 2 or (a == 0.0 and not last)) else twists)
        links.append(DHLink(a=a, alpha=alpha, d=d, theta=draw(angles), qlim=lim))
    return DHRobot(links, name=f"general{n}")
