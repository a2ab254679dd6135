"""FK against pytransform3d's UrdfTransformManager on the generated URDF.

A second, independent URDF reader (its own XML parser, rpy convention and
chain product), in double precision: agreement to FK_ATOL_M for frames 1..n
and the tool, on every built-in arm and on hypothesis-generated arms.
"""

from __future__ import annotations

import numpy as np
import pytest
import pytransform3d.urdf as urdf_mod
from hypothesis import given
from hypothesis import strategies as st

from sandbox.dh import DHRobot, random_q
from sandbox.urdf import to_urdf
from tests.strategies import dh_robot, q_within
from tests.tolerances import FK_ATOL_M

pytestmark = pytest.mark.oracle


def _check(robot: DHRobot, qs: list[np.ndarray]) -> None:
    tm = urdf_mod.UrdfTransformManager()
    tm.load_urdf(to_urdf(robot))
    names = [f"link{i}" for i in range(1, robot.n + 1)] + ["tool0"]
    for q in qs:
        for i, value in enumerate(q):
            tm.set_joint(f"j{i + 1}", float(value))
        want = np.concatenate([robot.fkine_all(q)[1:], robot.fkine(q)[None]])
        for name, T_want in zip(names, want, strict=True):
            got = tm.get_transform(name, "base_link")
            np.testing.assert_allclose(
                got,
                T_want,
                rtol=0,
                atol=FK_ATOL_M,
                err_msg=f"{robot.name} {name} q={q}\npytransform3d:\n{got}\nours:\n"
                f"{T_want}",
            )


def test_builtin(builtin_robot: DHRobot, rng: np.random.Generator) -> None:
    _check(builtin_robot, list(random_q(builtin_robot, rng, size=20)))


@given(robot=dh_robot(), data=st.data())
def test_random_arms(robot: DHRobot, data: st.DataObject) -> None:
    _check(robot, [data.draw(q_within(robot)) for _ in range(3)])


def test_compare_reports_pytransform3d_agreement(builtin_robot: DHRobot) -> None:
    from sandbox.compare import fk_vs_pytransform3d

    res = fk_vs_pytransform3d(builtin_robot, samples=10, rng=0)
    assert res.reading == "pytransform3d" and res.samples == 10
    assert res.passed and res.pos_max <= FK_ATOL_M, res
