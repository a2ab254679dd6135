"""Random arms written as MATLAB code in each style read back exactly.

A hypothesis-generated :class:`~sandbox.dh.DHRobot` is written out the way a
user would write it for Corke's toolbox (DH vectors, or ``Revolute``/
``Prismatic`` keywords) or for MathWorks' toolbox (a ``dhparams`` loop with
fixed bodies for base and tool), with numbers as ``repr`` and matrices
separated by spaces only (so ``[0.1 -0.2]`` must read as two elements).
Importing must give the same links, convention, base and tool, bit for bit.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sandbox.dh import DHLink, DHRobot
from sandbox.matlab import MatlabImportWarning, load
from tests.strategies import dh_robot


def f(x: float) -> str:
    return repr(float(x))


def vec(values) -> str:
    return "[" + " ".join(f(v) for v in values) + "]"


def mat(T) -> str:
    return "[" + "; ".join(" ".join(f(v) for v in row) for row in np.asarray(T)) + "]"


def corke_text(robot: DHRobot, style: str) -> str:
    mdh = robot.convention == "modified"
    lines = ["% generated for the round-trip test", "clear L"]
    for i, lk in enumerate(robot.links, start=1):
        if style == "vector":
            if lk.is_prismatic:
                row = [lk.theta, 0.0, lk.a, lk.alpha, 1, lk.d]
            else:
                row = [0.0, lk.d, lk.a, lk.alpha, 0, lk.theta]
            opts = ", 'modified'" if mdh else ""
            lines.append(f"L({i}) = Link({vec(row)}{opts});")
            if lk.qlim is not None:
                lines.append(f"L({i}).qlim = {vec(lk.qlim)};")
        else:
            cls = "Prismatic" if lk.is_prismatic else "Revolute"
            cls += "MDH" if mdh else ""
            fixed = ("theta", lk.theta) if lk.is_prismatic else ("d", lk.d)
            offset = lk.d if lk.is_prismatic else lk.theta
            qlim = "" if lk.qlim is None else f", 'qlim', {vec(lk.qlim)}"
            lines.append(
                f"L({i}) = {cls}('{fixed[0]}', {f(fixed[1])}, 'a', {f(lk.a)}, ...\n"
                f"    'alpha', {f(lk.alpha)}, 'offset', {f(offset)}{qlim});"
            )
    lines.append(
        f"arm = SerialLink(L, 'name', '{robot.name}', ...\n"
        f"    'base', {mat(robot.base)}, 'tool', {mat(robot.tool)});"
    )
    return "\n".join(lines) + "\n"


def rst_text(robot: DHRobot) -> str:
    kind = "mdh" if robot.convention == "modified" else "dh"
    rows = "\n".join(
        "    " + " ".join(f(v) for v in (lk.a, lk.alpha, lk.d, lk.theta))
        for lk in robot.links
    )
    types = " ".join("1" if lk.is_prismatic else "0" for lk in robot.links)
    lines = [
        f"dh = [\n{rows}\n];",
        f"prismatic = [{types}];",
        f"{robot.name} = rigidBodyTree;",
        "base = rigidBody('pedestal');",
        f"setFixedTransform(base.Joint, {mat(robot.base)});",
        f"addBody({robot.name}, base, 'base');",
        "parent = 'pedestal';",
        "for i = 1:size(dh, 1)",
        "    body = rigidBody(sprintf('link%d', i));",
        "    if prismatic(i), t = 'prismatic'; else, t = 'revolute'; end",
        "    jnt = rigidBodyJoint(['joint' num2str(i)], t);",
        f"    setFixedTransform(jnt, dh(i, :), '{kind}');",
    ]
    for i, lk in enumerate(robot.links, start=1):
        if lk.qlim is not None:
            lines.append(f"    if i == {i}, jnt.PositionLimits = {vec(lk.qlim)}; end")
    lines += [
        "    body.Joint = jnt;",
        f"    addBody({robot.name}, body, parent);",
        "    parent = body.Name;",
        "end",
        "tool = rigidBody('tool');",
        f"setFixedTransform(tool.Joint, {mat(robot.tool)});",
        f"addBody({robot.name}, tool, parent);",
    ]
    return "\n".join(lines) + "\n"


def matlab_rst_semantics(robot: DHRobot) -> DHRobot:
    """The arm MATLAB builds: theta dropped for revolute joints, d for prismatic."""
    links = [
        DHLink(
            a=lk.a,
            alpha=lk.alpha,
            d=0.0 if lk.is_prismatic else lk.d,
            theta=lk.theta if lk.is_prismatic else 0.0,
            kind=lk.kind,
            qlim=lk.qlim,
        )
        for lk in robot.links
    ]
    return DHRobot(
        links, robot.convention, robot.name, robot.base, robot.tool, robot.source
    )


def assert_same_arm(got: DHRobot, want: DHRobot) -> None:
    assert got.links == want.links
    assert (got.convention, got.name) == (want.convention, want.name)
    assert np.array_equal(got.base, want.base)
    assert np.array_equal(got.tool, want.tool)


@given(dh_robot(), st.sampled_from(["vector", "keyword"]))
def test_corke_code_reads_back_exactly(robot, style):
    assert_same_arm(load(corke_text(robot, style)), robot)


@given(dh_robot())
def test_mathworks_code_reads_back_with_matlabs_semantics(robot):
    want = matlab_rst_semantics(robot)
    discarded = sum(
        (lk.d if lk.is_prismatic else lk.theta) != 0.0 for lk in robot.links
    )
    text = rst_text(robot)
    if discarded:
        with pytest.warns(MatlabImportWarning) as record:
            got = load(text)
        assert len(record) == discarded
    else:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            got = load(text)
    assert_same_arm(got, want)


@pytest.mark.slow
@settings(max_examples=1000)
@given(dh_robot(), st.sampled_from(["vector", "keyword"]))
def test_corke_code_reads_back_exactly_long_run(robot, style):
    assert_same_arm(load(corke_text(robot, style)), robot)
