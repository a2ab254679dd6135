"""The MATLAB subset: syntax, toolbox semantics, and every refusal message."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import spatialmath as sm

from sandbox.errors import MatlabError
from sandbox.matlab import FUNCTIONS, MatlabImportWarning, load, read
from sandbox.matlab._eval import Interpreter
from sandbox.matlab._parse import parse

smb = sm.base

PI = math.pi


def run(text: str) -> dict:
    """Variables after running ``text``."""
    ip = Interpreter("<t>", FUNCTIONS)
    ip.run(parse(text, "<t>"))
    return ip.vars


def value(text: str, name: str = "x") -> np.ndarray:
    return run(text)[name]


# -- syntax --------------------------------------------------------------------
@pytest.mark.parametrize(
    ("text", "want"),
    [
        ("x = [0.395 -0.435];", [[0.395, -0.435]]),
        ("x = [0.395 - 0.435];", [[0.395 - 0.435]]),
        ("x = [0.395 -0.435 + 1];", [[0.395, -0.435 + 1]]),
        ("x = [1 -2];", [[1, -2]]),
        ("x = [1 , -2];", [[1, -2]]),
        ("x = [1 - 2];", [[-1]]),
        ("x = [1 -(2)];", [[1, -2]]),
        ("x = [(1 -2)];", [[-1]]),
        ("x = [1 +2];", [[1, 2]]),
        ("a = [1 2]; x = [a' a'];", [[1, 1], [2, 2]]),
        ("x = [1 2; 3 4];", [[1, 2], [3, 4]]),
        ("x = [1 2\n 3 4];", [[1, 2], [3, 4]]),
        ("x = [\n 1 2\n 3 4\n];", [[1, 2], [3, 4]]),
        ("x = [1 ...\n 2];", [[1, 2]]),
        ("x = [1 2 % comment ]\n 3 4];", [[1, 2], [3, 4]]),
        ("x = -2^2;", [[-4]]),
        ("x = 2^-1;", [[0.5]]),
        ("x = 2*3+4/2-1;", [[7]]),
        ("x = (1:3)';", [[1], [2], [3]]),
        ("x = 1:2:7;", [[1, 3, 5, 7]]),
        ("x = 5:1;", np.zeros((1, 0))),
        ("v = [10 20 30]; x = v(end);", [[30]]),
        ("v = [10 20 30]; x = v(end-1:end);", [[20, 30]]),
        ("A = [1 2; 3 4]; x = A(2,:);", [[3, 4]]),
        ("A = [1 2; 3 4]; x = A(:, 2);", [[2], [4]]),
        ("A = [1 2; 3 4]; x = A(3);", [[2]]),
        ("x(3) = 1;", [[0, 0, 1]]),
        ("x = zeros(2); x(2, :) = [5 6];", [[0, 0], [5, 6]]),
        ("deg = pi/180; x = 90*deg;", [[PI / 2]]),
        ("mm = 1e-3; x = 150.05*mm;", [[150.05e-3]]),
        ("x = deg2rad(180) + sqrt(4);", [[PI + 2]]),
        ("x = 1 == 1 && 2 > 3;", [[0]]),
        ("x = ~[1 0];", [[0, 1]]),
        ("x = 0; for k = 1:4, x = x + k; end", [[10]]),
        ("x = 0; for k = [1 2; 3 4], x = x + k(1); end", [[3]]),  # columns
        ("if 0, x = 1; elseif 1, x = 2; else, x = 3; end", [[2]]),
        ("x = 1;\n%{\nx = 2;\n%}\n", [[1]]),
        ("x = 1.5e3 + .5 + 1.;", [[1501.5]]),
        ("x = 2.^[1 2];", [[2, 4]]),
        ("x = size(zeros(2, 3));", [[2, 3]]),
        ("x = numel([1 2 3]) + length(ones(2, 5));", [[8]]),
        ("x = max([1 5 2]) + min(3, 4) + abs(-1);", [[9]]),
        ("x = mod(-1, 3) + rem(-1, 3);", [[1]]),
        ("clear all\nx = 3;", [[3]]),
        ("x = 1; clear x\nx = 4;", [[4]]),
    ],
)
def test_expressions(text, want):
    np.testing.assert_allclose(
        value(text), np.array(want, dtype=float), rtol=0, atol=1e-15
    )


@pytest.mark.parametrize(
    ("text", "want"),
    [
        ("x = ['link' num2str(3)];", "link3"),
        ("x = sprintf('j%d_%s', 2, 'a');", "j2_a"),
        ('x = "body" + 4;', "body4"),
        ("x = 'it''s';", "it's"),
        ('x = "say ""hi""";', 'say "hi"'),
    ],
)
def test_text(text, want):
    assert value(text) == want


def test_transpose_and_string_quotes_are_told_apart():
    v = run("a = [1 2]'; b = a'; c = 'a';")
    assert v["a"].shape == (2, 1)
    assert v["b"].shape == (1, 2)
    assert v["c"] == "a"


# -- transforms against spatialmath-python (which follows Corke's toolbox) ------
@pytest.mark.parametrize(
    ("call", "want"),
    [
        ("trotx(0.3)", smb.trotx(0.3)),
        ("troty(0.3)", smb.troty(0.3)),
        ("trotz(0.3)", smb.trotz(0.3)),
        ("trotz(30, 'deg')", smb.trotz(30, unit="deg")),
        ("r2t(rotx(0.2))", smb.r2t(smb.rotx(0.2))),
        ("transl(1, 2, 3)", smb.transl(1, 2, 3)),
        ("transl([1 2 3])", smb.transl([1, 2, 3])),
        ("rpy2tr(0.1, 0.2, 0.3)", smb.rpy2tr(0.1, 0.2, 0.3)),
        ("rpy2tr([0.1 0.2 0.3])", smb.rpy2tr([0.1, 0.2, 0.3])),
        ("rpy2tr(10, 20, 30, 'deg')", smb.rpy2tr(10, 20, 30, unit="deg")),
        ("rpy2tr(0.1, 0.2, 0.3, 'xyz')", smb.rpy2tr(0.1, 0.2, 0.3, order="xyz")),
        ("rpy2tr(0.1, 0.2, 0.3, 'yxz')", smb.rpy2tr(0.1, 0.2, 0.3, order="yxz")),
        ("rpy2tr(0.1, 0.2, 0.3, 'arm')", smb.rpy2tr(0.1, 0.2, 0.3, order="xyz")),
        ("eul2tr(0.1, 0.2, 0.3)", smb.eul2tr(0.1, 0.2, 0.3)),
        ("rpy2r(0.1, 0.2, 0.3)", smb.rpy2r(0.1, 0.2, 0.3)),
    ],
)
def test_transforms_match_spatialmath(call, want):
    np.testing.assert_allclose(value(f"x = {call};"), want, rtol=0, atol=1e-15)


@pytest.mark.parametrize(
    ("call", "want"),
    [
        ("SE3()", sm.SE3()),
        ("SE3(1, 2, 3)", sm.SE3(1, 2, 3)),
        ("SE3([1 2 3])", sm.SE3([1, 2, 3])),
        ("SE3(trotx(0.2))", sm.SE3.Rx(0.2)),
        ("SE3.Rx(0.2)", sm.SE3.Rx(0.2)),
        ("SE3.Ry(20, 'deg')", sm.SE3.Ry(20, unit="deg")),
        ("SE3.Rz(0.2)", sm.SE3.Rz(0.2)),
        ("SE3.Tx(0.2) * SE3.Ty(0.3) * SE3.Tz(0.4)", sm.SE3.Trans(0.2, 0.3, 0.4)),
        ("SE3.rpy(0.1, 0.2, 0.3)", sm.SE3.RPY(0.1, 0.2, 0.3)),
        ("SE3.eul(0.1, 0.2, 0.3)", sm.SE3.Eul(0.1, 0.2, 0.3)),
        ("SE3(1, 2, 3) * SE3.Rz(0.5)", sm.SE3(1, 2, 3) * sm.SE3.Rz(0.5)),
    ],
)
def test_se3_constructors_match_spatialmath(call, want):
    got = value(f"x = {call}; y = x.T;", "y")
    np.testing.assert_allclose(got, want.A, rtol=0, atol=1e-15)


def test_rpy2tr_default_is_rz_yaw_ry_pitch_rx_roll():
    got = value("x = rpy2tr(0.1, 0.2, 0.3);")
    want = smb.trotz(0.3) @ smb.troty(0.2) @ smb.trotx(0.1)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-15)


def test_rpy2tr_without_an_order_is_noted():
    text = "r = SerialLink(Link('d', 1), 'tool', rpy2tr(0.1, 0.2, 0.3));"
    assert any(
        "rpy2tr(...) read with toolbox 10's default order 'zyx'" in n
        for n in read(text).notes
    )
    text = "r = SerialLink(Link('d', 1), 'tool', rpy2tr(0.1, 0.2, 0.3, 'zyx'));"
    assert not any("default order" in n for n in read(text).notes)
    with pytest.raises(
        MatlabError,
        match=r"rpy2tr\(\.\.\.\): give one rotation order, got \['xyz', 'zyx'\]",
    ):
        load("x = rpy2tr(1, 2, 3, 'xyz', 'zyx');")


def test_mathworks_transforms():
    got = value("x = trvec2tform([1 2 3]) * eul2tform([0.3 0.2 0.1]);")
    want = smb.transl(1, 2, 3) @ smb.trotz(0.3) @ smb.troty(0.2) @ smb.trotx(0.1)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-15)
    got = value("x = eul2tform([0.3 0.2 0.1], 'ZYZ');")
    np.testing.assert_allclose(got, smb.eul2tr(0.3, 0.2, 0.1), rtol=0, atol=1e-15)


# -- Corke semantics -------------------------------------------------------------
def test_revolute_theta_in_the_vector_is_ignored_with_a_warning():
    with pytest.warns(
        MatlabImportWarning,
        match=r"line 1: link 1 is revolute, so the toolbox ignores its theta = 0.5",
    ):
        arm = load("L = Link([0.5 0.1 0.2 0 0 0.25]);\nr = SerialLink(L);")
    assert (arm.links[0].theta, arm.links[0].d) == (0.25, 0.1)


def test_prismatic_d_in_the_vector_is_ignored_with_a_warning():
    with pytest.warns(
        MatlabImportWarning,
        match=r"link 1 is prismatic, so the toolbox ignores its d = 0.3",
    ):
        arm = load("r = SerialLink(Link([0.5 0.3 0.2 0 1 0.05]));")
    lk = arm.links[0]
    assert (lk.kind, lk.theta, lk.d, lk.a) == ("prismatic", 0.5, 0.05, 0.2)


def test_legacy_dyn_row_has_a_mass_not_an_offset():
    r = read("r = SerialLink(Link([0 0.1 0.2 0 0 7.5 0 0 0 1 1 1 0 0 0]));")
    assert r.robot.links[0].theta == 0.0
    assert any("element 6 is the mass" in n for n in r.notes)


def test_keyword_theta_makes_a_prismatic_link_and_d_a_revolute_one():
    arm = load(
        "r = SerialLink([Link('theta', 0.2, 'offset', 0.1) Link('d', 0.3, "
        "'offset', 0.4)]);"
    )
    p, q = arm.links
    assert (p.kind, p.theta, p.d) == ("prismatic", 0.2, 0.1)
    assert (q.kind, q.theta, q.d) == ("revolute", 0.4, 0.3)


def test_prismatic_flag_and_modified_flag_on_vector_links():
    arm = load(
        "r = SerialLink([Link([0 0 1 0], 'prismatic', 'modified') Link([0 0 1 0 "
        "0], 'modified')]);"
    )
    assert arm.convention == "modified"
    assert [lk.kind for lk in arm.links] == ["prismatic", "revolute"]


def test_legacy_dh_matrix_in_serial_link():
    arm = load(
        "dh = [0 0.412 0 -pi/2 0; -pi/2 0 0 0 1];\nr = SerialLink(dh, 'modified');"
    )
    assert arm.convention == "modified"
    assert [lk.kind for lk in arm.links] == ["revolute", "prismatic"]
    assert arm.links[1].theta == -PI / 2


def test_robot_properties_qlim_offset_base_tool_links():
    arm = load(
        "L(1) = Link([0 0 1 0]); L(2) = Link([0 0 1 0]);\n"
        "r = SerialLink(L);\n"
        "r.qlim = [-1 1; -2 2];\n"
        "r.offset = [0.1 0.2];\n"
        "r.base = transl(0, 0, 1);\n"
        "r.tool = trotx(pi);\n"
        "r.name = 'two';\n"
        "r.links(2).a = 0.5;\n"
        "L(1).d = 0.25;  % a handle: the robot sees it\n"
    )
    assert arm.name == "two"
    assert [lk.qlim for lk in arm.links] == [(-1, 1), (-2, 2)]
    assert [lk.theta for lk in arm.links] == [0.1, 0.2]
    assert arm.links[1].a == 0.5
    assert arm.links[0].d == 0.25
    assert arm.base[2, 3] == 1.0
    np.testing.assert_allclose(arm.tool, smb.trotx(PI), atol=1e-15)


def test_link_array_gap_is_filled_with_default_links_and_noted():
    r = read("L(3) = Link([0 0 1 0]);\nr = SerialLink(L);")
    assert r.robot.n == 3
    assert any("gap in a Link array" in n for n in r.notes)


def test_several_robots_need_a_choice():
    text = "a = SerialLink(Link([0 0 1 0]));\nb = SerialLink(Link([0 0 2 0]));"
    with pytest.raises(
        MatlabError, match=r"line 2: several robots are defined \('a', 'b'\)"
    ):
        load(text)
    assert load(text, robot="b").links[0].a == 2.0
    with pytest.raises(
        MatlabError, match=r"no robot in variable 'c' \(robots defined: 'a', 'b'\)"
    ):
        load(text, robot="c")


# -- MathWorks semantics -----------------------------------------------------------
RST_HEAD = (
    "t = rigidBodyTree;\nb = rigidBody('b1');\nj = rigidBodyJoint('j1', 'revolute');\n"
)


def test_mathworks_revolute_theta_is_ignored_with_a_warning():
    text = (
        RST_HEAD
        + "setFixedTransform(j, [1 0 0.5 0.7], 'dh');\nb.Joint = j;\naddBody(t, b, 'base');"  # noqa: E501
    )
    with pytest.warns(
        MatlabImportWarning,
        match=r"line 4: setFixedTransform\(\.\.\., 'dh'\) on revolute joint 'j1' ignores theta = 0.7",  # noqa: E501
    ):
        arm = load(text)
    assert (arm.links[0].a, arm.links[0].d, arm.links[0].theta) == (1.0, 0.5, 0.0)


def test_mathworks_prismatic_d_is_ignored_with_a_warning():
    text = (
        "t = rigidBodyTree;\nb = rigidBody('b1');\nj = rigidBodyJoint('j1', "
        "'prismatic');\n"
        "setFixedTransform(j, [1 0 0.5 0.7], 'mdh');\nb.Joint = j;\naddBody(t, b, "
        "'base');"
    )
    with pytest.warns(
        MatlabImportWarning, match=r"on prismatic joint 'j1' ignores d = 0.5"
    ):
        arm = load(text)
    lk = arm.links[0]
    assert arm.convention == "modified"
    assert (lk.kind, lk.a, lk.d, lk.theta) == ("prismatic", 1.0, 0.0, 0.7)


def test_mathworks_joint_is_copied_when_attached():
    text = RST_HEAD + (
        "setFixedTransform(j, [1 0 0 0], 'dh');\nb.Joint = j;\n"
        "setFixedTransform(j, [2 0 0 0], 'dh');\naddBody(t, b, 'base');"
    )
    r = read(text)
    assert r.robot.links[0].a == 1.0
    assert any(
        "joint 'j1' changed after 'Joint = ' gave it to body 'b1'" in n for n in r.notes
    )


def test_mathworks_home_position_is_noted():
    text = RST_HEAD + "j.HomePosition = 0.3;\nb.Joint = j;\naddBody(t, b, 'base');"
    assert any("HomePosition ignored" in n for n in read(text).notes)


# -- refusals: every message pinned ------------------------------------------------
REFUSALS = [
    ("x = eval('1');", r"<text>, line 1: MATLAB's eval runs arbitrary code"),
    ("x = 1;\nf = @(q) q + 1;", r"line 2: function handles \('@'\) are not supported"),
    ("x = frobnicate(3);", r"line 1: unknown function or variable 'frobnicate'"),
    ("x = y + 1;", r"line 1: unknown function or variable 'y'"),
    ("mdl_puma560", r"line 1: this file calls another model file, mdl_puma560"),
    ("while 1\nend", r"line 1: the file runs more than 20000 steps"),
    ("x = 1;\nerror('bad %d', 3);", r"line 2: the file calls error\(\.\.\.\): bad 3"),
    ("x = 1;\nfunction r = f()\nend", r"line 3: no robot defined"),
    (
        "function r = f(a)\nx = a + 1;\nend",
        r"line 2: input 'a' of function 'f' is used before it is assigned",
    ),
    (
        "function f()\nx = g(1);\nL = Link('a', x);\nend\n"
        "function y = g(a)\ny = a;\nend",
        r"line 3: Link option 'a': expected a number, got a value the reader "
        r"cannot compute \(local function g\(\.\.\.\), line 2\)",
    ),
    ("function f()\nx = 1;\nend\nx = 2;", r"line 4: unexpected 'x' after the function"),
    (
        "assignin('global', 'x', 1);",
        r"assignin\(\.\.\.\) needs 'caller' or 'base' first",
    ),
    (
        "assignin('base', 'x y', 1);",
        r"assignin\(\.\.\.\): the text 'x y' is not a variable name",
    ),
    ("switch x\nend", r"line 1: unknown function or variable 'x'"),
    ("x = 1;\nswitch x\n  y = 2;\nend", r"line 3: expected 'case', 'otherwise' or"),
    ("case 1", r"line 1: 'case' without a matching 'switch'"),
    ("c = {1, 2}; x = c + 1;", r"line 1: cannot apply '\+' to a 1x2 cell array"),
    (
        "[a, b] = min(1);",
        r"line 1: multiple outputs '\[a, b\] = \.\.\.' are only read from size",
    ),
    ("s.a = 1;", r"line 1: no robot defined; .*the struct 's'"),
    (
        "x = 3; x.a = 1;",
        r"cannot set field 'a' of the number 3.0 \(structs are not supported\)",
    ),
    ("x = 2i;", r"line 1: complex number '2i'"),
    ("x = 2pi;", r"a number directly followed by a name \(write 2\*pi, not 2pi\)"),
    ("x = 'abc;", r"line 1: string starting \"'abc;\" is never closed"),
    ("x = [1 2;\n3 4;", r"line 1: '\[' is never closed"),
    ("x = (1 + 2));", r"line 1: unbalanced '\)'"),
    ("x = 1 +;", r"line 1: expected a value, got ';'"),
    ("x = 1 2;", r"line 1: unexpected the number 2.0 after a complete statement"),
    ("x = #;", r"line 1: unexpected character '#'"),
    ("%{\nx = 1;", r"line 1: block comment '%\{' is never closed"),
    ("for k = 1:3\nx = k;", r"line 1: 'for' without a matching 'end'"),
    ("if 1\nx = 1;", r"line 1: 'if' without a matching 'end'"),
    ("end", r"line 1: 'end' without a matching 'for' or 'if'"),
    (
        "x = " + "(" * 60 + "1" + ")" * 60 + ";",
        r"line 1: expression nested more than 40 levels deep",
    ),
    (
        "for k = 1:1000\nfor j = 1:1000\nend\nend",
        r"line 2: the file runs more than 20000 steps",
    ),
    (
        "x = zeros(100);\nfor k = 1:10\ny = x * x;\nend",
        r"line 3: the file computes more than 2000000 matrix elements",
    ),
    (
        "x = " + "+".join(["1"] * 400) + ";",
        r"line 1: an expression or block more than 150 levels deep",
    ),
    ("x = a" + ".b" * 300 + ";", r"more than 150 levels deep"),
    ("s = 'ab';\nfor k = 1:20, s = [s s]; end", r"line 2: a matrix of 16384 elements"),
    ("x = sprintf('%9999d', 1);", r"sprintf\(\.\.\.\): format '%9999d' is too wide"),
    ("q" * 300, r"line 1: unknown function or variable 'qqqq"),
    (
        "x = zeros(1000);",
        r"line 1: a matrix of 1000000 elements is larger than this reader allows",
    ),
    ("x = 1:1e9;", r"line 1: a matrix of 1000000000 elements is larger"),
    (
        "x = [1 2] * [3 4];",
        r"line 1: matrix product of 1x2 and 1x2: inner dimensions differ",
    ),
    ("x = [1 2] + [1 2 3];", r"line 1: '\+' of 1x2 and 1x3: sizes do not agree"),
    ("x = [1 2; 3];", r"line 1: the rows of '\[\.\.\.\]' have different lengths: 2, 1"),
    ("x = [1 2] / [1 2];", r"matrix right division '/' is not supported"),
    ("x = [1 2]; y = x(3);", r"line 1: index 3 exceeds the 2 elements"),
    ("x = [1 2]; y = x(0);", r"line 1: index 0.0 is not a positive integer"),
    (
        "x = 'a' + 1;",
        r"cannot apply '\+' to the text 'a' \(use strcmp to compare text\)",
    ),
    ("x = end;", r"line 1: 'end' used outside an index"),
    ("if 'a', x = 1; end", r"line 1: a condition must be a number, got the text 'a'"),
    (
        "x = 1;",
        r"line 1: no robot defined; expected SerialLink\(\.\.\.\) or rigidBodyTree",
    ),
    # Corke
    (
        "L = link([0 1 0 0 0]);",
        r"line 1: link\(\.\.\.\) is the toolbox 7 constructor, whose vector order is \[alpha A theta D sigma\]",  # noqa: E501
    ),
    ("r = robot(1);", r"robot\(\.\.\.\) is the toolbox 7 constructor"),
    (
        "L = Link([0 0 1]);",
        r"line 1: Link\(\[\.\.\.\]\): needs at least \[theta d a alpha\], got 3 numbers",  # noqa: E501
    ),
    ("L = Link([0 0 1 0 2]);", r"sigma \(element 5\) must be 0 or 1, got 2.0"),
    (
        "L = Link([0 0 1 0 0], 'prismatic');",
        r"sigma = 0 in the vector contradicts the 'prismatic' option",
    ),
    (
        "L = Link([0 0 1 0], 'offset', 1);",
        r"with the DH-vector syntax the toolbox ignores key/value options",
    ),
    ("L = Link('d', 1, 'theta', 2);", r"specify only one of 'd' or 'theta'"),
    (
        "L = Link('d', 1, 'speed', 2);",
        r"Link\(\.\.\.\): unknown option 'speed'; known: 'theta', 'd'",
    ),
    ("L = Link('d');", r"option 'd' needs a value"),
    ("L = Link('d', 1, 3);", r"expected an option name, got the number 3.0"),
    (
        "L = Link('d', 1, 'prismatic');",
        r"'d' fixes the extension, which makes the link revolute, but 'prismatic' was given",  # noqa: E501
    ),
    (
        "L = Link('theta', 1, 'revolute');",
        r"'theta' fixes the joint angle, which makes the link prismatic, but 'revolute' was given",  # noqa: E501
    ),
    (
        "L = Revolute('theta', 1);",
        r"Revolute\(\.\.\.\): 'theta' is the joint variable of a revolute link",
    ),
    (
        "L = Prismatic('d', 1);",
        r"Prismatic\(\.\.\.\): 'd' is the joint variable of a prismatic link",
    ),
    (
        "L = Revolute([0 0 1 0]);",
        r"Revolute\(\.\.\.\) takes options such as 'd', 'a', 'alpha', not a DH vector",
    ),
    (
        "L = Link('d', 1, 'qlim', [2 1]);",
        r"option 'qlim': low must not exceed high, got \[2.0 1.0\]. Are the limits reversed\?",  # noqa: E501
    ),
    (
        "L = Link('d', 1, 'qlim', [1 2 3]);",
        r"option 'qlim': expected \[low high\], got a 1x3 matrix",
    ),
    ("L = Link('d', 1); L.qlim = [-Inf Inf];", r"Link.qlim: expected finite limits"),
    ("L = Link('d', 1); L.sigma = 3;", r"Link.sigma: expected 0 or 1, got 3.0"),
    ("L = Link('d', 1); L.color = 3;", r"cannot set property 'color' of a Link"),
    ("L = Link('d', [1 2]);", r"Link option 'd': expected a number, got a 1x2 matrix"),
    ("L = Link('d', 1); x = L(2);", r"a Link cannot be indexed"),
    (
        "r = SerialLink(Link('d', 1)); r.base = [1 2];",
        r"SerialLink.base: expected a 4x4 homogeneous transform, got a 1x2 matrix",
    ),
    (
        "r = SerialLink(Link('d', 1)); r.tool = 2*eye(4);",
        r"SerialLink.tool: expected a homogeneous transform",
    ),
    (
        "r = SerialLink(Link('d', 1), 'colour', 1);",
        r"SerialLink\(\.\.\.\): unknown option 'colour'",
    ),
    (
        "r = SerialLink(Link('d', 1)); r.qlim = [1 2 3];",
        r"SerialLink.qlim: expected a 1x2 matrix, got a 1x3 matrix",
    ),
    (
        "r = SerialLink([Link('d', 1) Link('d', 1, 'modified')]);",
        r"the robot has mixed standard and modified DH links",
    ),
    (
        "r = SerialLink(3);",
        r"SerialLink\(\.\.\.\): expected a Link array, got the number 3.0",
    ),
    ("r = SerialLink([Link('d', 1) 2]);", r"cannot mix robot objects and numbers"),
    ("L = Link('d', 1); x = L.a(1, 2);", r"index 2 exceeds the 1 elements"),
    ("x = SE3.angvec(1, [1 0 0]);", r"line 1: SE3 pose has no property 'angvec'"),
    ("x = SE3(1, 2);", r"transl\(\.\.\.\) takes x, y, z or \[x y z\]"),
    ("x = rpy2tr(1, 2);", r"rpy2tr\(\.\.\.\) takes 3 angle\(s\), got 2"),
    ("x = rpy2tr(1, 2, 3, 'zyz');", r"rpy2tr\(\.\.\.\): unknown option 'zyz'"),
    ("x = transl(1, 2);", r"transl\(\.\.\.\) takes x, y, z or \[x y z\]"),
    # MathWorks
    (
        "j = rigidBodyJoint('j', 'floating');",
        r"rigidBodyJoint type 'floating' is not supported",
    ),
    (
        "j = rigidBodyJoint('j', 'revolute'); j.JointAxis = [1 0 0];",
        r"joint 'j': JointAxis \[1.0, 0.0, 0.0\] is not \[0 0 1\]",
    ),
    (
        "j = rigidBodyJoint('j', 'revolute'); j.Type = 'fixed';",
        r"a joint's Type is read-only",
    ),
    (
        "j = rigidBodyJoint('j', 'revolute'); setFixedTransform(j, [1 2 3 4], 'xyz');",
        r"type must be \"dh\" or \"mdh\", got 'xyz'",
    ),
    (
        "j = rigidBodyJoint('j', 'revolute'); setFixedTransform(j, [1 2 3], 'dh');",
        r"expected \[a alpha d theta\], got a 1x3 matrix",
    ),
    (
        "j = rigidBodyJoint('j', 'revolute'); setFixedTransform(j, [1 2 3 4]);",
        r"setFixedTransform\(jnt, tform\): expected a 4x4 homogeneous transform",
    ),
    (
        RST_HEAD + "b.Joint = 3;",
        r"line 4: rigidBody.Joint: expected a rigidBodyJoint, got the number 3.0",
    ),
    (
        RST_HEAD
        + "b.Joint = j;\naddBody(t, b, 'base');\nc = rigidBody('b2');\naddBody(t, c, 'base');",  # noqa: E501
        r"line 7: addBody\(\.\.\.\): parent 'base' makes a branch; only serial chains are read \(expected 'b1'\)",  # noqa: E501
    ),
    (
        RST_HEAD + "addBody(t, b, 'nowhere');",
        r"parent 'nowhere' is not in the tree \(expected 'base'\)",
    ),
    (
        RST_HEAD + "addBody(t, b, 'base');\naddBody(t, b, 'b1');",
        r"a body named 'b1' is already in the tree",
    ),
    (
        RST_HEAD
        + "setFixedTransform(j, transl(1, 0, 0));\nb.Joint = j;\naddBody(t, b, 'base');",  # noqa: E501
        r"line 4: joint 'j1': setFixedTransform\(jnt, tform\) on a moving joint has no DH row",  # noqa: E501
    ),
    (
        RST_HEAD
        + "setFixedTransform(j, [0 0 1 0], 'dh'); b.Joint = j; addBody(t, b, 'base');\n"
        "c = rigidBody('c'); addBody(t, c, 'b1');\n"
        "d = rigidBody('d'); k = rigidBodyJoint('k', 'revolute'); d.Joint = k; "
        "addBody(t, d, 'c');",
        r"line 5: fixed body 'c' sits between two joints",
    ),
    (
        RST_HEAD
        + "setFixedTransform(j, [0 0 1 0], 'dh'); b.Joint = j; addBody(t, b, 'base');\n"
        "d = rigidBody('d'); k = rigidBodyJoint('k', 'revolute');\n"
        "setFixedTransform(k, [0 0 1 0], 'mdh'); d.Joint = k; addBody(t, d, 'b1');",
        r"t: joints mix \"dh\" and \"mdh\" parameters",
    ),
    ("t = rigidBodyTree;", r"line 1: t: the rigidBodyTree has no bodies"),
    (
        "t = rigidBodyTree; b = rigidBody('b'); addBody(t, b, 'base');",
        r"the rigidBodyTree has no revolute or prismatic joints",
    ),
    (
        "t = rigidBodyTree('Colour', 1);",
        r"rigidBodyTree\(\.\.\.\): unknown option 'Colour'",
    ),
    (
        "x = loadrobot('abbIrb120');",
        r"loadrobot\(\.\.\.\) loads a MathWorks model, not a DH definition",
    ),
    ("x = importrobot('a.urdf');", r"importrobot\(\.\.\.\) reads a URDF"),
]


REFUSALS += [
    (
        "function [a, 3] = f()\nend",
        r"line 1: expected an output name, got the number 3.0",
    ),
    ("function 3\nend", r"line 1: expected a function name, got the number 3.0"),
    (
        "3 = x;",
        r"line 1: the left side of '=' must be a name, an indexed name or a field",
    ),
    (
        "for 3 = 1:2\nend",
        r"line 1: expected a loop variable after 'for', got the number 3.0",
    ),
    (
        "for (k = 1:2\nend",
        r"line 1: '\(' is never closed",
    ),
    ("y = 1; x = y{1};", r"brace indexing '\{\.\.\.\}' needs a cell array, got the"),
    ("x = y.(n);", r"line 1: dynamic field names '\.\(name\)' are not supported"),
    ("x = 1 + else;", r"line 1: unexpected keyword 'else' in an expression"),
    (
        "x = [1 'a'];",
        r"line 1: text in '\[\.\.\.\]' can only be joined with other text",
    ),
    (
        "for k = 1:2\n" * 41 + "end\n" * 41,
        r"line 4\d: (blocks|expression) nested more than 40 levels deep",
    ),
    ("x = " + "-" * 45 + "1;", r"expression nested more than 40 levels deep"),
    ("b = rigidBody('a', 'b');", r"rigidBody\(\.\.\.\) takes one name"),
    ("b = rigidBody(3);", r"rigidBody name: expected text, got the number 3.0"),
    ("j = rigidBodyJoint();", r"rigidBodyJoint\(\.\.\.\) takes a name and a type"),
    (
        "setFixedTransform(3, eye(4));",
        r"setFixedTransform\(\.\.\.\) takes a rigidBodyJoint, then",
    ),
    (
        "j = rigidBodyJoint('j', 'revolute'); setFixedTransform(j, [1 2 Inf 4], 'dh');",
        r"setFixedTransform\(\.\.\.\): the DH parameters must be finite",
    ),
    (
        "t = rigidBodyTree; addBody(t, 3, 'base');",
        r"addBody\(\.\.\.\) takes a rigidBodyTree",
    ),
    (
        "j = rigidBodyJoint('j', 'revolute'); j.JointAxis = [0 1];",
        r"JointAxis: expected \[x y z\]",
    ),
    (
        "j = rigidBodyJoint('j', 'revolute'); j.HomePosition = 'a';",
        r"HomePosition: expected a number",
    ),
    (
        "j = rigidBodyJoint('j', 'revolute'); j.Colour = 1;",
        r"cannot set property 'Colour' of a rigidBodyJoint",
    ),
    (
        "j = rigidBodyJoint('j', 'revolute'); x = j.Colour;",
        r"rigidBodyJoint has no property 'Colour'",
    ),
    (
        "x = r2t(eye(4));",
        r"r2t\(\.\.\.\)/rotm2tform\(\.\.\.\) takes one 3x3 rotation matrix",
    ),
    ("x = t2r(eye(3));", r"t2r\(\.\.\.\) takes one 4x4 transform"),
    ("x = trvec2tform([1 2]);", r"trvec2tform\(\.\.\.\) takes one \[x y z\] vector"),
    ("x = eul2tform(1);", r"eul2tform\(\.\.\.\) takes one \[a b c\] vector"),
    (
        "x = eul2tform([1 2 3], 'XYX');",
        r"sequence must be 'ZYX', 'ZYZ' or 'XYZ', got 'XYX'",
    ),
    ("x = SE3.Tx(1, 2);", r"SE3.Tx\(\.\.\.\) takes one distance"),
    ("x = trotx(Inf);", r"trotx\(\.\.\.\): angles must be finite"),
    ("x = rpy2tr([1 Inf 2]);", r"rpy2tr\(\.\.\.\): angles must be finite"),
    ("x = transl([1 Inf 2]);", r"transl\(\.\.\.\): the translation must be finite"),
    ("x = sqrt(1, 2);", r"sqrt\(\.\.\.\) takes 1 arguments, got 2"),
    ("x = sqrt('a');", r"sqrt\(\.\.\.\) needs numbers, got the text 'a'"),
    ("x = zeros(-1);", r"zeros\(\.\.\.\) takes one or two non-negative integer sizes"),
    ("x = atan2([1 2], [1 2 3]);", r"atan2\(\.\.\.\): sizes do not agree"),
    ("x = sum([]);", r"sum\(\.\.\.\) of an empty matrix is not supported"),
    ("x = num2str([1 2]);", r"num2str\(\.\.\.\) of a matrix is not supported"),
    ("x = sprintf(1);", r"sprintf\(\.\.\.\) needs a format text first"),
    (
        "x = 1; x(1, 2, 3) = 1;",
        r"indexing with more than two subscripts is not supported",
    ),
    ("x = [1 2; 3 4]; x(7) = 1;", r"cannot grow a matrix by a linear index"),
    ("x = [1 2]; x(1:3) = [1 2];", r"cannot put a 1x2 matrix into 3 elements"),
    ("x = 'abc'; y = x(1);", r"indexing into text is not supported"),
    ("x = 1 : 'a';", r"range end: expected a number, got the text 'a'"),
    ("for k = 'ab'\nend", r"'for' over the text 'ab' is not supported"),
    ("x = -'a';", r"cannot apply unary '-' to the text 'a'"),
    (
        "L = Link('d', 1); L(2) = 3;",
        r"L\(i\) = \.\.\. needs one Link, got the number 3.0",
    ),
    (
        "L = [Link('d', 1) Link('d', 2)]; x = L.a;",
        r"reading 'a' of a whole Link array is not supported",
    ),
    (
        "L = [Link('d', 1) Link('d', 2)]; x = L(1, 2, 3);",
        r"a Link array takes one index",
    ),
    (
        "r = SerialLink(Link('d', 1)); r.offset = [1 2];",
        r"SerialLink.offset: expected 1 numbers",
    ),
    (
        "r = SerialLink(Link('d', 1)); r.links = 3;",
        r"SerialLink.links: expected Links, got the number 3.0",
    ),
    (
        "r = SerialLink(Link('d', 1)); r.name = 3;",
        r"SerialLink.name: expected text, got the number 3.0",
    ),
    ("r = SerialLink();", r"SerialLink\(\) needs the links"),
    ("r = SerialLink(Link('d', 1)); x = r * r;", r"cannot apply '\*' to a SerialLink"),
    (
        "r = SerialLink(Link('d', 1)); x = [r r];",
        r"a SerialLink cannot be put in '\[\.\.\.\]' with other values",
    ),
    (
        "x = SerialLink(Link('d', 1)); y(2) = x;",
        r"a SerialLink cannot be stored in an array",
    ),
    ("L = Link('d', 1, 'sym');", r"Link option 'sym' is not supported"),
    ("L = Link([0 0 1 0], 'fixed');", r"Link option 'fixed' is not supported"),
    ("L = Link([0 Inf 1 0]);", r"the DH vector must be finite numbers"),
    ("L = Link('d', 1); L.flip = 2;", r"Link.flip: expected true or false, got 2.0"),
    ("L = Link('d', 1, 'qlim', [-Inf 0]);", r"option 'qlim': expected finite limits"),
    (
        "L = Link('d', 1); r = SerialLink(L); M = Link('d', 1); M.mdh = 1;\n"
        "r.links = [L M];",
        r"line 1: r: the robot has mixed standard and modified DH links",
    ),
]


@pytest.mark.parametrize(("text", "match"), REFUSALS)
def test_refusals_name_the_line_and_construct(text, match):
    with pytest.raises(MatlabError, match=match):
        load(text)


def test_every_refusal_names_a_line():
    for text, _ in REFUSALS:
        with pytest.raises(MatlabError, match=r"^<text>, line \d+: "):
            load(text)


def test_file_errors_name_the_file(tmp_path):
    path = tmp_path / "arm.m"
    path.write_text("L = Link([0 0 1 0]);\nx = eval('2');\n", encoding="utf-8")
    with pytest.raises(MatlabError, match=r"arm\.m, line 2: MATLAB's eval runs"):
        load(path)
    with pytest.raises(MatlabError, match=r"missing\.m, line 0: no such file"):
        load(str(tmp_path / "missing.m"))


def test_utf8_bom_and_crlf_are_read(tmp_path):
    path = tmp_path / "arm.m"
    path.write_bytes(
        b"\xef\xbb\xbf% arm\r\n"
        b"r = SerialLink(Link([0 0 1 0]), ...\r\n 'name', 'x');\r\n"
    )
    assert load(path).name == "x"


def test_latin1_file_is_read(tmp_path):
    path = tmp_path / "arm.m"
    path.write_bytes(
        "% Gr\xfc\xdfe\nr = SerialLink(Link([0 0 1 0]), 'name', 'M\xfcller');\n".encode(
            "latin-1"
        )
    )
    assert load(path).name == "M\u00fcller"


def test_the_reader_never_calls_python_eval_or_exec():
    import ast
    import importlib

    package = Path(importlib.import_module("sandbox.matlab").__file__).parent
    names = ["sandbox.matlab"]
    names += [f"sandbox.matlab.{path.stem}" for path in package.glob("_*.py")]
    assert len(names) > 5, names
    for name in names:
        module = importlib.import_module(name)
        tree = ast.parse(Path(module.__file__).read_text(encoding="utf-8"))
        called = {
            node.func.id
            for node in ast.walk(tree)
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
        }
        assert not called & {"eval", "exec", "compile", "__import__"}, name


def test_a_gap_in_the_evaluator_still_names_the_line(monkeypatch):
    import sandbox.matlab as matlab

    def broken(ip, args, line):
        raise KeyError("boom")

    monkeypatch.setitem(matlab.FUNCTIONS, "sqrt", broken)
    with pytest.raises(
        MatlabError, match=r"<text>, line 2: internal error of the reader \(KeyError"
    ):
        load("x = 1;\ny = sqrt(4);")


def test_non_text_input_is_refused():
    with pytest.raises(
        MatlabError, match=r"<text>, line 0: expected a path or MATLAB text, got int"
    ):
        load(3)
