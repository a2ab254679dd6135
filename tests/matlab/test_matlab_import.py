"""MATLAB definitions (fixtures written for the tests) against two references.

Each fixture in ``fixtures/`` is imported and compared on random q with
(1) the built-in table it describes (``sandbox.load_robot``), where there is
one, and (2) roboticstoolbox-python's ``DHRobot`` built from the numbers as
written in the ``.m`` file, with the toolbox's own semantics typed in here
(revolute: ``offset`` is the zero angle; prismatic: ``theta`` fixed,
``offset`` the zero extension; MathWorks: theta ignored for revolute joints,
d for prismatic ones).  Both to 1e-12.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import roboticstoolbox as rtb
import spatialmath as sm

import sandbox
from sandbox import dh
from sandbox.matlab import MatlabImportWarning, load, read
from sandbox.tables import dumps, loads
from tests.tolerances import FK_ATOL_M

SE3 = sm.SE3

FIXTURES = Path(__file__).parent / "fixtures"
DEG = math.pi / 180
PI = math.pi


def R(d=0.0, a=0.0, alpha=0.0, offset=0.0, qlim=None, mdh=False, flip=False):
    """A revolute link as the toolbox defines it."""
    cls = rtb.RevoluteMDH if mdh else rtb.RevoluteDH
    return cls(d=d, a=a, alpha=alpha, offset=offset, qlim=qlim, flip=flip)


def P(theta=0.0, a=0.0, alpha=0.0, offset=0.0, qlim=None, mdh=False):
    """A prismatic link as the toolbox defines it."""
    cls = rtb.PrismaticMDH if mdh else rtb.PrismaticDH
    return cls(theta=theta, a=a, alpha=alpha, offset=offset, qlim=qlim)


PUMA = [
    R(alpha=PI / 2, qlim=[-160 * DEG, 160 * DEG]),
    R(a=0.4318, qlim=[-45 * DEG, 225 * DEG]),
    R(d=0.15005, a=0.0203, alpha=-PI / 2, qlim=[-225 * DEG, 45 * DEG]),
    R(d=0.4318, alpha=PI / 2, qlim=[-110 * DEG, 170 * DEG]),
    R(alpha=-PI / 2, qlim=[-100 * DEG, 100 * DEG]),
    R(qlim=[-266 * DEG, 266 * DEG]),
]
UR5_ROWS = [
    (0.089159, 0, PI / 2),
    (0, -0.425, 0),
    (0, -0.39225, 0),
    (0.10915, 0, PI / 2),
    (0.09465, 0, -PI / 2),
    (0.0823, 0, 0),
]
UR5 = [R(d=d, a=a, alpha=al, qlim=[-2 * PI, 2 * PI]) for d, a, al in UR5_ROWS]
STANFORD = [
    R(d=0.412, alpha=-PI / 2, qlim=[-170 * DEG, 170 * DEG]),
    R(d=0.154, alpha=PI / 2, qlim=[-170 * DEG, 170 * DEG]),
    P(theta=-PI / 2, qlim=[12 * 0.0254, 50 * 0.0254]),
    R(alpha=-PI / 2, qlim=[-170 * DEG, 170 * DEG]),
    R(alpha=PI / 2, qlim=[-90 * DEG, 90 * DEG]),
    R(d=0.263, qlim=[-170 * DEG, 170 * DEG]),
]
PANDA_ROWS = [
    (0, 0.333, 0, 2.8973, -2.8973),
    (0, 0, -PI / 2, 1.7628, -1.7628),
    (0, 0.316, PI / 2, 2.8973, -2.8973),
    (0.0825, 0, PI / 2, -0.0698, -3.0718),
    (-0.0825, 0.384, -PI / 2, 2.8973, -2.8973),
    (0, 0, PI / 2, 3.7525, -0.0175),
    (0.088, 0, PI / 2, 2.8973, -2.8973),
]
PANDA = [
    R(a=a, d=d, alpha=al, qlim=[lo, hi], mdh=True) for a, d, al, hi, lo in PANDA_ROWS
]
ODD = [
    R(d=0.35, a=0.15, alpha=-PI / 2, offset=PI / 2, qlim=[-150 * DEG, 150 * DEG]),
    P(theta=PI / 2, alpha=PI / 2, offset=0.1, qlim=[0, 0.5]),
    P(theta=0, a=0.025, offset=-0.05, qlim=[0, 0.3]),
    R(d=0.1, alpha=-PI / 2, offset=-PI / 4 + 5 * DEG, qlim=[-150 * DEG, 150 * DEG]),
    R(qlim=[-150 * DEG, 150 * DEG]),
]
ODD_RST = [
    R(d=0.4, alpha=PI / 2),  # theta 0.3 dropped, as MATLAB does
    R(a=0.25),
    P(theta=PI / 2, alpha=PI / 2, qlim=[0, 0.4]),  # d 0.08 dropped
    R(),
]

IRB140_ROWS = [
    (0.352, 0.070, -90, 180, -180),
    (0, 0.360, 0, 100, -100),
    (0, 0, -90, 60, -220),
    (0.380, 0, 90, 200, -200),
    (0, 0, -90, 120, -120),
    (0.065, 0, 0, 400, -400),
]
IRB140 = [
    R(d=d, a=a, alpha=al * DEG, qlim=[lo * DEG, hi * DEG])
    for d, a, al, hi, lo in IRB140_ROWS
]
PUMA_MDH_ROWS = [
    (0, 0, 0),
    (0, 0, PI / 2),
    (0.15005, 0.4318, 0),
    (0.4318, 0.0203, -PI / 2),
    (0, 0, PI / 2),
    (0, 0, -PI / 2),
]
PUMA_MDH = [
    R(d=d, a=a, alpha=al, qlim=lk.qlim, mdh=True)
    for (d, a, al), lk in zip(PUMA_MDH_ROWS, PUMA, strict=True)
]
IIWA_ROWS = [
    (0, 0.36),
    (-PI / 2, 0),
    (PI / 2, 0.42),
    (PI / 2, 0),
    (-PI / 2, 0.40),
    (-PI / 2, 0),
    (PI / 2, 0.126),
]
IIWA_LIM = [2.96706, 2.0944, 2.96706, 2.0944, 2.96706, 2.0944, 3.05433]
IIWA = [
    R(alpha=al, d=d, qlim=[-lim, lim], mdh=True)
    for (al, d), lim in zip(IIWA_ROWS, IIWA_LIM, strict=True)
]

_K = math.sin(PI / 6) / math.sin(PI / 3)
JACO = [
    R(d=0.2755, alpha=PI / 2, flip=True),
    R(a=0.41, alpha=PI, offset=-PI / 2),
    R(d=-0.0098, alpha=PI / 2, offset=PI / 2),
    R(d=-(0.2073 + _K * 0.0743), alpha=PI / 3),
    R(d=-(2 * _K * 0.0743), alpha=PI / 3, offset=-PI),
    R(d=-(_K * 0.0743 + 0.1687), alpha=PI, offset=100 * DEG),
]

#: fixture -> (built-in or None, oracle links, base, tool)
CASES = {
    "puma560_configs.m": ("puma560", PUMA, None, None),
    "puma560_rst_cells.m": ("puma560", PUMA, None, None),
    "ur5_cell_links.m": (
        None,
        UR5,
        SE3.Trans(0.1, -0.2, 0.5) * SE3.Ry(PI / 2) * SE3.Rz(PI / 6),
        SE3.Tz(0.12) * SE3.Rx(PI),
    ),
    "snake_function.m": (
        None,
        [R(a=1 / 8, alpha=PI / 2) for _ in range(8)],
        None,
        None,
    ),
    "kinova_flip.m": (None, JACO, None, None),
    "rst_string_types.m": (
        None,
        [R(d=0.1, alpha=PI / 2), R(a=0.3), P(qlim=[0, 0.5]), R()],
        None,
        SE3.Tz(0.05),
    ),
    "rr_struct_lab.m": (
        None,
        [R(d=0.1, mdh=True), R(a=0.7, mdh=True)],
        SE3.Tz(0.2),
        SE3.Tx(0.45),
    ),
    "puma560_rtb10.m": ("puma560", PUMA, None, None),
    "puma560_legacy.m": ("puma560", PUMA, None, None),
    "puma560_rst.m": (
        "puma560",
        [R(d=lk.d, a=lk.a, alpha=lk.alpha) for lk in PUMA],
        None,
        None,
    ),
    "ur5_keywords.m": ("ur5", UR5, None, None),
    "ur5_function.m": ("ur5", UR5, None, None),
    "irb140_loop.m": ("irb140", IRB140, None, None),
    "puma560_mdh_vectors.m": ("puma560_mdh", PUMA_MDH, None, None),
    "iiwa14_rst.m": ("iiwa14", IIWA, None, None),
    "ur5_rst_loop.m": ("ur5", UR5, None, None),
    "stanford.m": ("stanford", STANFORD, None, None),
    "panda_mdh.m": ("panda", PANDA, None, SE3.Tz(0.107)),
    "panda_rst_mdh.m": ("panda", PANDA, None, SE3.Tz(0.107)),
    "unusual_corke.m": (
        None,
        ODD,
        SE3.Trans(0.1, -0.2, 0.3) * SE3.Rz(30, "deg"),
        SE3.Tz(0.12) * SE3.RPY(0.1, 0.2, 0.3),
    ),
    "unusual_rst.m": (None, ODD_RST, SE3.Tz(0.5) * SE3.Rz(PI / 2), SE3.Tz(0.1)),
}
#: fixtures that give values MATLAB discards (they warn)
WARNS = {"unusual_rst.m": 2}


def import_fixture(name: str):
    if name in WARNS:
        with pytest.warns(MatlabImportWarning) as record:
            result = read(FIXTURES / name)
        assert len(record) == WARNS[name]
        return result
    return read(FIXTURES / name)


def oracle(name: str):
    _, links, base, tool = CASES[name]
    return rtb.DHRobot(
        links,
        base=base if base is not None else SE3(),
        tool=tool if tool is not None else SE3(),
    )


def random_q(robot, rng, n=200):
    q = dh.random_q(robot, rng, n)
    return q


def rtb_fkine(model, q):
    return np.asarray(model.fkine(q).A).reshape(q.shape[:-1] + (4, 4))


def assert_fk(got_robot, want, q, label):
    got = got_robot.fkine(q)
    err = np.abs(got - want).max(axis=(-2, -1))
    worst = int(np.argmax(err))
    np.testing.assert_allclose(
        got,
        want,
        rtol=0,
        atol=FK_ATOL_M,
        err_msg=f"{label}: worst q = {q[worst].tolist()}, error {err[worst]:.3g}",
    )


@pytest.mark.oracle
@pytest.mark.parametrize("name", sorted(CASES))
def test_fixture_fk_matches_rtb_oracle(name, rng):
    arm = import_fixture(name).robot
    model = oracle(name)
    assert arm.n == model.n
    q = random_q(arm, rng)
    assert_fk(arm, rtb_fkine(model, q), q, f"{name} vs roboticstoolbox-python")
    # the joint kinds and limits are the file's too
    assert [lk.is_prismatic for lk in arm.links] == [
        not lk.isrevolute for lk in model.links
    ]
    for lk, ref in zip(arm.links, model.links, strict=True):
        if ref.qlim is None:
            assert lk.qlim is None
        else:
            np.testing.assert_allclose(lk.qlim, ref.qlim, rtol=0, atol=1e-15)


@pytest.mark.parametrize("name", sorted(n for n, c in CASES.items() if c[0]))
def test_fixture_fk_matches_builtin(name, rng):
    arm = import_fixture(name).robot
    builtin = sandbox.load_robot(CASES[name][0])
    assert arm.convention == builtin.convention
    assert arm.n == builtin.n
    q = random_q(builtin, rng)
    assert_fk(arm, builtin.fkine(q), q, f"{name} vs built-in {CASES[name][0]}")
    if all(lk.qlim is not None for lk in CASES[name][1]):  # the file sets limits
        np.testing.assert_allclose(arm.qlim, builtin.qlim, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", sorted(CASES))
def test_fixture_round_trips_through_a_table(name, rng, tmp_path):
    arm = import_fixture(name).robot
    back = loads(dumps(arm), "round-trip")
    assert back.links == arm.links
    assert back.convention == arm.convention
    q = random_q(arm, rng, 50)
    np.testing.assert_allclose(back.fkine(q), arm.fkine(q), rtol=0, atol=1e-15)


def test_names_and_sources():
    r = read(FIXTURES / "puma560_rtb10.m")
    assert r.variable == "p560"
    assert r.robot.name == "Puma 560"
    assert r.robot.source == "MATLAB file puma560_rtb10.m"
    assert read(FIXTURES / "ur5_rst_loop.m").robot.name == "ur5"
    r = read(FIXTURES / "ur5_function.m")  # assignin names the workspace variable
    assert (r.variable, r.robot.name) == ("ur5", "UR5")
    assert any("function 'mdl_ur5' is read as a script" in n for n in r.notes)
    assert load("arm = SerialLink(Link([0 0 1 0]));").source == "MATLAB text"


def test_dynamics_and_display_are_noted_not_silently_dropped():
    notes = read(FIXTURES / "puma560_rtb10.m").notes
    assert any("dynamics options I, r, m, Jm, G, B, Tc ignored" in n for n in notes)
    assert any("line 74: SerialLink.model3d ignored" in n for n in notes)
    notes = read(FIXTURES / "puma560_legacy.m").notes
    assert any("Link.Tc (dynamics) ignored" in n for n in notes)
    assert any("plot(...) on the arm ignored" in n for n in notes)
    assert any(
        "showdetails(...) ignored" in n for n in read(FIXTURES / "puma560_rst.m").notes
    )


def test_unusual_corke_table_is_mapped_link_by_link():
    arm = read(FIXTURES / "unusual_corke.m").robot
    a, b, c, d, e = arm.links
    # 350*mm is 0.35000000000000003 in MATLAB too: compare to 1 ulp
    assert (a.kind, b.kind, c.kind) == ("revolute", "prismatic", "prismatic")
    got = [a.theta, a.d, a.a, b.theta, b.d, c.theta, c.d, c.a]
    want = [PI / 2, 0.35, 0.15, PI / 2, 0.1, 0.0, -0.05, 0.025]
    assert got == pytest.approx(want, rel=1e-15, abs=0)
    assert d.theta == pytest.approx(-PI / 4 + 5 * DEG, abs=1e-15)
    assert e.qlim == pytest.approx((-150 * DEG, 150 * DEG))


def test_contract_entry_point_is_reachable_from_the_package():
    import subprocess
    import sys

    code = (
        "import sandbox; "
        "r = sandbox.matlab.load('a = SerialLink([Revolute(\\'a\\', 1)]);'); "
        "print(r.n, type(r).__name__)"
    )
    out = subprocess.run(
        [sys.executable, "-W", "error", "-c", code],
        capture_output=True,
        text=True,
        check=False,
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["1", "DHRobot"]
