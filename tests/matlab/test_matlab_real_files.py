"""The constructs of the MATLAB files people really have (issue 19).

Cell arrays, opaque values (what the reader cannot compute may be used, but
not in the arm's definition), function files run as MATLAB runs them by
name, ``SE3`` poses, Corke's ``'flip'`` joints, cosmetic options accepted
with a note, and the refusals that say why.  The fixtures were written for
these tests; FK is checked against roboticstoolbox-python's own ports
(``rtb.models.DH``) where they use the same numbers.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

# roboticstoolbox-python (the oracle) is in the test extra: a missing one fails
# the run (tests/test_test_extra.py names it), never skips these checks.
import roboticstoolbox as rtb
import spatialmath as sm

from sandbox import dh
from sandbox.errors import MatlabError
from sandbox.matlab import MatlabImportWarning, load, read
from tests.tolerances import FK_ATOL_M

FIXTURES = Path(__file__).parent / "fixtures"
PI = math.pi


def quiet_read(text_or_path, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MatlabImportWarning)
        return read(text_or_path, **kw)


def rtb_fk(model, q):
    return np.asarray(model.fkine(q).A).reshape(q.shape[:-1] + (4, 4))


# -- FK against roboticstoolbox-python's own models --------------------------------
@pytest.mark.oracle
def test_flipped_jaco_matches_rtb_jaco(rng):
    arm = read(FIXTURES / "kinova_flip.m").robot
    assert [lk.flip for lk in arm.links] == [True] + [False] * 5
    model = rtb.models.DH.Jaco()
    assert [lk.isflip for lk in model.links] == [lk.flip for lk in arm.links]
    q = rng.uniform(-PI, PI, (200, 6))
    np.testing.assert_allclose(arm.fkine(q), rtb_fk(model, q), rtol=0, atol=FK_ATOL_M)


@pytest.mark.oracle
@pytest.mark.parametrize(
    ("fixture", "model"),
    [("puma560_configs.m", "Puma560"), ("puma560_rst_cells.m", "Puma560")],
)
def test_puma_matches_rtb_port_up_to_its_pedestal(fixture, model, rng):
    """rtb's Puma560 puts a pedestal into d1: a z shift at the base in SDH."""
    arm = quiet_read(FIXTURES / fixture).robot
    ref = getattr(rtb.models.DH, model)()
    pedestal = ref.links[0].d - arm.links[0].d
    assert pedestal == pytest.approx(0.67183, abs=1e-5)
    q = dh.random_q(arm, rng, 200)
    shifted = sm.SE3.Tz(pedestal).A @ arm.fkine(q)
    np.testing.assert_allclose(shifted, rtb_fk(ref, q), rtol=0, atol=FK_ATOL_M)


@pytest.mark.oracle
def test_snake_function_matches_rtb_hyper3d(rng):
    arm = read(FIXTURES / "snake_function.m").robot
    ref = rtb.models.DH.Hyper3d(N=8)
    q = rng.uniform(-PI, PI, (100, 8))
    np.testing.assert_allclose(arm.fkine(q), rtb_fk(ref, q), rtol=0, atol=FK_ATOL_M)


@pytest.mark.oracle
def test_ur5_cell_links_base_and_tool_match_spatialmath(rng):
    arm = read(FIXTURES / "ur5_cell_links.m").robot
    base = sm.SE3(0.1, -0.2, 0.5) * sm.SE3.Ry(PI / 2) * sm.SE3.Rz(PI / 6)
    tool = sm.SE3(0, 0, 0.12) * sm.SE3.Rx(PI)
    np.testing.assert_allclose(arm.base, base.A, rtol=0, atol=1e-15)
    np.testing.assert_allclose(arm.tool, tool.A, rtol=0, atol=1e-15)
    assert arm.name == "UR5 lab 6"
    assert all(lk.qlim == pytest.approx((-2 * PI, 2 * PI)) for lk in arm.links)


# -- what the import keeps and says ------------------------------------------------
def test_configs_are_kept_and_cosmetics_noted():
    r = quiet_read(FIXTURES / "puma560_configs.m")
    assert list(r.configs) == ["qz", "qr", "qn"]
    assert r.configs["qr"] == pytest.approx((0, PI / 2, -PI / 2, 0, 0, 0))
    notes = "\n".join(r.notes)
    for said in (
        "SerialLink option 'manufacturer' ignored",
        "SerialLink option 'plotopt' ignored",
        "SerialLink.model3d ignored",
        "SerialLink.ikineType ignored",
        "fkine(...) on the arm ignored",
        "jtraj(...) is not run",
    ):
        assert said in notes, said
    assert read(FIXTURES / "kinova_flip.m").configs["qr"][0] == pytest.approx(1.5 * PI)


def test_workspace_rows_named_q_are_configs_but_not_limits():
    r = read(
        "qlim = [-1 1];\nqz = [0 0];\nqhome = [0.1 0.2];\nqbad = [1 2 3];\n"
        "arm = SerialLink([Link('a', 1) Link('a', 1)]);"
    )
    assert r.configs == {"qz": (0.0, 0.0), "qhome": (0.1, 0.2)}


def test_function_file_notes_local_functions_and_skipped_loops():
    r = read(FIXTURES / "snake_function.m")
    assert r.variable == "snake"
    assert any("local function 'wiggle' is not run" in n for n in r.notes)
    assert "qw" not in r.configs  # built from an opaque value


def test_rst_loop_keeps_position_limits():
    arm = read(FIXTURES / "puma560_rst_cells.m").robot
    assert arm.links[1].qlim == pytest.approx((-45 * PI / 180, 225 * PI / 180))


# -- cell arrays and SE3, construct by construct -----------------------------------
@pytest.mark.parametrize(
    ("text", "a2"),
    [
        ("c = {0.5, 'x'}; L = [Link('a', 1) Link('a', c{1})];", 0.5),
        ("c = cell(1, 2); c{2} = 0.25; L = [Link('a', 1) Link('a', c{2})];", 0.25),
        ("c = {}; c{3} = 2; L = [Link('a', 1) Link('a', numel(c))];", 3),
        ("c = cell(2, 3); L = [Link('a', 1) Link('a', size(c, 2))];", 3),
        ("c = {1 2; 3 4}; L = [Link('a', 1) Link('a', c{2, 1})];", 3),
        ("c = {1, 2}; d = [c, {5}]; L = [Link('a', 1) Link('a', d{end})];", 5),
        ("c = {}; L = [Link('a', 1) Link('a', isempty(c) + 1)];", 2),
        ("x = 2; L = [Link('a', 1) Link('a', exist('x', 'var'))];", 1),
        ("L = [Link('a', 1) Link('a', exist('nope', 'var') + 4)];", 4),
        (
            "s = sprintf('%d-%s', 3, 'b');\n"
            "L = [Link('a', 1) Link('a', strcmp(s, '3-b'))];",
            1,
        ),
        ("T = SE3.Rz(0.3); L = [Link('a', 1) Link('a', T.t(1) + 2)];", 2),
        ("T = SE3(); T.t = [1; 2; 3]; L = [Link('a', 1) Link('a', T.t(3))];", 3),
        (
            "T = SE3(1, 2, 3); U = T; U.t = [0 0 0];\n"
            "L = [Link('a', 1) Link('a', T.t(2))];",
            2,
        ),
        ("c = {Link('a', 1), Link('a', 2)}; c{2}.a = 7; L = [c{:}];", 7),
        ("L = [Link('a', 1) Link('a', norm([3 4]))];", 5),
        ("L = [Link('a', 1) Link('a', dot([1 2], [3 4]))];", 11),
        ("c = cross([1 0 0], [0 1 0]); L = [Link('a', 1) Link('a', c(3))];", 1),
        ("T = inv(transl(1, 2, 3)); L = [Link('a', 1) Link('a', -T(2, 4))];", 2),
        ("s.d = 0.5; s.e.f = 2; L = [Link('a', 1) Link('a', s.d * s.e.f)];", 1),
        ("p(3).x = 4; L = [Link('a', 1) Link('a', numel(p) + isempty(p(1).x))];", 4),
        (
            "DH = struct('a', {0.1, 0.2});\n"
            "L = [Link('a', DH(1).a) Link('a', DH(2).a)];",
            0.2,
        ),
        ("[m, n] = size(zeros(2, 3)); L = [Link('a', 1) Link('a', m * n)];", 6),
        ('t = ["x", "y"]; L = [Link(\'a\', 1) Link(\'a\', t(2) == "y")];', 1),
        ("clearvars\nL = [Link('a', 1) Link('a', str2double_free(1))];", None),
    ],
)
def test_cell_and_se3_constructs(text, a2):
    if a2 is None:  # an unknown function is still refused by name
        with pytest.raises(MatlabError, match="unknown function or variable"):
            load(text + "\narm = SerialLink(L);")
        return
    arm = load(text + "\narm = SerialLink(L);")
    assert arm.links[1].a == pytest.approx(a2)


def test_while_and_switch_run_as_matlab_runs_them():
    arm = load(
        "i = 1;\nwhile i <= 3\n  L(i) = Link('a', i);\n  i = i + 1;\nend\n"
        "kind = upper('b');\nswitch kind\n  case {'A', 'X'}\n    z = 1;\n"
        "  case 'B'\n    z = 2;\n  otherwise\n    z = 3;\nend\n"
        "switch 2\n  case 1\n    w = 0;\n  otherwise\n    w = 5;\nend\n"
        "L(1).a = z + w;\narm = SerialLink(L, 'name', strcat('a', num2str(pi, 3)));"
    )
    assert [lk.a for lk in arm.links] == [7.0, 2.0, 3.0]
    assert arm.name == "a3.14"


def test_links_in_a_cell_keep_handle_semantics():
    text = (
        "L = {Link('a', 1), Link('a', 1)};\nK = L{2};\nK.a = 4;\n"
        "arm = SerialLink([L{:}]);"
    )
    assert load(text).links[1].a == 4.0


def test_se3_base_from_pieces_and_tool_product():
    arm = load(
        "T = SE3.Ry(pi/2); T.t = [1; 0; 0];\n"
        "arm = SerialLink(Link('a', 1), 'base', T);\n"
        "arm.tool = SE3(0, 0, 0.1) * SE3.Rz(pi/4) * trotx(0.2);"
    )
    want_base = sm.SE3(1, 0, 0) * sm.SE3.Ry(PI / 2)
    want_tool = sm.SE3(0, 0, 0.1) * sm.SE3.Rz(PI / 4) * sm.SE3.Rx(0.2)
    np.testing.assert_allclose(arm.base, want_base.A, rtol=0, atol=1e-15)
    np.testing.assert_allclose(arm.tool, want_tool.A, rtol=0, atol=1e-15)


def test_flip_as_a_property_and_in_a_dh_vector():
    arm = load(
        "L(1) = Link([0 0.3 0 pi/2]);\nL(1).flip = true;\n"
        "L(2) = Link([0 0 0.2 0 1], 'flip');\narm = SerialLink(L);"
    )
    assert [lk.flip for lk in arm.links] == [True, True]
    q = np.array([0.4, 0.1])
    ref = rtb.DHRobot(
        [
            rtb.RevoluteDH(d=0.3, alpha=PI / 2, flip=True),
            rtb.PrismaticDH(a=0.2, flip=True, qlim=[0, 1]),
        ]
    )
    np.testing.assert_allclose(arm.fkine(q), ref.fkine(q).A, rtol=0, atol=FK_ATOL_M)


def test_name_value_arguments_and_post_definition_use():
    r = read(
        "arm = SerialLink(Link('a', 1), 'name', 'one');\nfigure(Name=\"x\")\n"
        "T = arm.fkine(0).T;\nfor k = 1:size(T, 1)\n  disp(T(k, :))\nend\n"
        "x = T(1, 4) + 1;\nif x > 0\n  y = 1;\nend"
    )
    assert r.variable == "arm"
    assert any("loop over a value the reader cannot compute" in n for n in r.notes)
    assert any("'if' on a value the reader cannot compute" in n for n in r.notes)


def test_a_skipped_block_makes_what_it_sets_opaque():
    with pytest.raises(
        MatlabError,
        match=r"line 6: Link option 'a': expected a "
        r"number, got a value the reader cannot compute \(set in a "
        r"block the reader skipped, line 3\)",
    ):
        load(
            "r0 = SerialLink(Link('a', 1));\nq = r0.ikine(eye(4));\n"
            "if q(1) > 0\n  len = 2;\nend\nL = Link('a', len);\narm = SerialLink(L);"
        )


# -- refusals that say why ----------------------------------------------------------
REFUSALS = [
    ("syms a1 a2 real\narm = SerialLink(Link('a', a1));", r"line 1: symbolic models"),
    ("a = sym('a');", r"line 1: symbolic models are not supported \('sym'\)"),
    ("mdl_puma560;\np8 = SerialLink(p560);", r"calls another model file, mdl_puma560"),
    (
        "a = SerialLink(Link('a', 1));\nb = SerialLink(Link('a', 2));",
        r"line 2: several robots are defined \('a', 'b'\)",
    ),
    (
        "r0 = SerialLink(Link('a', 1));\nT = r0.fkine(0);\n"
        "L = Link('d', T.t(3));\narm = SerialLink(L);",
        r"line 3: Link option 'd': expected a number, got a value the reader "
        r"cannot compute \(fkine\(\.\.\.\) of the arm, line 2\)",
    ),
    (
        "r0 = SerialLink(Link('a', 1));\nr0.base = jtraj(0, 1, 5);",
        r"line 2: SerialLink.base: expected a 4x4 homogeneous transform, got a value "
        r"the reader cannot compute \(jtraj\(\.\.\.\), line 2\)",
    ),
    (
        "t = rigidBodyTree;\nq = homeConfiguration(t);\nif q(1) > 0\n"
        "  addBody(t, rigidBody('b'), 'base');\nend",
        r"line 3: 'if' on a value the reader cannot compute .*: the block calls "
        r"addBody\(\.\.\.\), which builds the arm",
    ),
    (
        "r0 = SerialLink(Link('a', 1));\nq = r0.ikine(eye(4));\nx = q && 1;",
        r"line 3: a condition on a value the reader cannot compute \(ikine",
    ),
    (
        "s.nrotors = 4;\ns.g = 9.81;",
        r"line 2: no robot defined; .*\(the file defines the struct 's', which is "
        r"not an arm\)",
    ),
    ("s.a = 1; x = s.b;", r"line 1: the struct has no field 'b'"),
    ("[a, b] = max([1 2]);", r"line 1: multiple outputs '\[a, b\] = \.\.\.' are only"),
    (
        "function r = mdl_x(N)\nfor i = 1:N\nend\nend",
        r"line 2: input 'N' of function 'mdl_x' is used before it is assigned",
    ),
    ("c = {1, 2}; x = [c, 3];", r"line 1: cannot join cell arrays and other values"),
    ("c = {1, 2}; x = c{5};", r"line 1: index 5 exceeds the 2 elements"),
    ("T = SE3(); T.t = [1 2];", r"line 1: SE3.t: expected \[x; y; z\], got a 1x2"),
    ("T = SE3() + 1;", r"line 1: '\+' of an SE3 pose is not supported"),
    (
        "L = Link('a', 1);\nclear L\nr = SerialLink(L);",
        r"line 3: unknown variable 'L': 'clear' at line 2 removed it",
    ),
]


@pytest.mark.parametrize(("text", "match"), REFUSALS)
def test_refusals_say_why(text, match):
    with pytest.raises(MatlabError, match=match):
        load(text)
