"""Hypothesis strategy: random serial URDF chains, as text, with their joints.

Random joint axes (unit or coordinate, either sign), origins with any rpy or
right angles, fixed joints before, between and after the movable ones,
revolute, continuous and prismatic joints, and pairs made parallel (same
axis, no rotation) or intersecting (zero offset) on purpose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from hypothesis import strategies as st


@dataclass(frozen=True)
class Chain:
    text: str
    names: tuple[str, ...]  # movable joints, root to tip
    limits: tuple[tuple[float, float], ...]  # for sampling q
    tip: str


_num = st.floats(-0.5, 0.5, allow_nan=False).map(lambda v: round(v, 6))
_angle = st.floats(-math.pi, math.pi, allow_nan=False)
_right = st.integers(-2, 2).map(lambda k: k * math.pi / 2)
_xyz = st.one_of(
    st.just((0.0, 0.0, 0.0)),  # intersecting with the previous axis
    st.tuples(_num, _num, _num),
    st.tuples(_num, st.just(0.0), st.just(0.0)),
)
_rpy = st.one_of(
    st.just((0.0, 0.0, 0.0)),  # parallel to the previous axis
    st.tuples(_right, _right, _right),
    st.tuples(_angle, _angle, _angle),
)
_unit_axis = st.sampled_from(
    [(1, 0, 0), (0, 1, 0), (0, 0, 1), (-1, 0, 0), (0, -1, 0), (0, 0, -1)]
)
_free_axis = st.tuples(_num, _num, _num).filter(lambda v: np.linalg.norm(v) > 0.1)


def _text(values: tuple[float, ...]) -> str:
    return " ".join(repr(float(v)) for v in values)


def _joint(name: str, kind: str, parent: str, child: str, xyz, rpy, axis, lim) -> str:
    out = (
        f'  <joint name="{name}" type="{kind}"><parent link="{parent}"/>'
        f'<child link="{child}"/><origin xyz="{_text(xyz)}" rpy="{_text(rpy)}"/>'
    )
    if kind != "fixed":
        out += f'<axis xyz="{_text(axis)}"/>'
    if kind in ("revolute", "prismatic"):
        out += f'<limit lower="{lim[0]!r}" upper="{lim[1]!r}" effort="1" velocity="2"/>'
    return out + "</joint>\n"


@st.composite
def urdf_chain(draw: st.DrawFn, max_joints: int = 6) -> Chain:
    n = draw(st.integers(1, max_joints))
    links, joints, names, limits = ["root"], [], [], []
    kinds = st.sampled_from(["revolute", "revolute", "continuous", "prismatic"])

    def add(kind: str, axis=(0, 0, 1), lim=(0.0, 0.0)) -> str:
        name = f"{kind[0]}{len(joints)}"
        child = f"l{len(links)}"
        xyz, rpy = draw(_xyz), draw(_rpy)
        joints.append(_joint(name, kind, links[-1], child, xyz, rpy, axis, lim))
        links.append(child)
        return name

    for _ in range(n):
        for _ in range(draw(st.integers(0, 2 if len(joints) < 8 else 0))):
            add("fixed")
        kind = draw(kinds)
        axis = draw(st.one_of(_unit_axis, _free_axis))
        if kind == "prismatic":
            lim = (-0.3, 0.4)
        elif kind == "revolute":
            lim = (-3.0, 2.5)
        else:
            lim = (-2 * math.pi, 2 * math.pi)
        names.append(add(kind, axis, lim))
        limits.append(lim)
    for _ in range(draw(st.integers(0, 2))):
        add("fixed")
    body = "".join(f'  <link name="{lk}"/>\n' for lk in links)
    text = (
        '<?xml version="1.0"?>\n<robot name="random">\n'
        f"{body}{''.join(joints)}</robot>\n"
    )
    return Chain(text, tuple(names), tuple(limits), links[-1])
