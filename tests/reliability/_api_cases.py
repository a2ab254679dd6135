"""The bad-input matrix of the Python API (docs/contract.md and each
module's main functions).

A :class:`Raises` case must raise a :class:`~sandbox.errors.SandboxError`
subclass (the given one) whose message matches; a :class:`Returns` case is a
*verdict* (an unreachable target): it must return a failure as data, finite,
never NaN and never an exception.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import sandbox
from sandbox import errors
from sandbox.dh import DHLink, DHRobot

NAN, INF = math.nan, math.inf
EYE = np.eye(4)


@dataclass(frozen=True)
class Raises:
    id: str
    call: Callable[[dict[str, Path]], Any]
    error: type[errors.SandboxError]
    match: str
    #: A known bug in a module whose owner is still at work: the case is
    #: marked ``xfail(strict=True)`` with this reason, and counted as failed.
    xfail: str = ""


@dataclass(frozen=True)
class Returns:
    id: str
    call: Callable[[dict[str, Path]], Any]
    ok: Callable[[Any], bool]  # True when the returned failure is well formed
    xfail: str = ""


def ur5() -> DHRobot:
    return sandbox.load_robot("ur5")


def panda() -> DHRobot:
    return sandbox.load_robot("panda")


def _pose(x: float, y: float, z: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def _skewed() -> np.ndarray:
    T = np.eye(4)
    T[0, 1] = 0.3  # not a rotation
    return T


def _ik():
    import sandbox.ik as ik

    return ik


def _tr():
    import sandbox.trajectory as tr

    return tr


def _plot():
    import sandbox.plot as plot

    return plot


def _urdf():
    import sandbox.urdf as urdf

    return urdf


def _matlab():
    import sandbox.matlab as matlab

    return matlab


def _bullet():
    import sandbox.bullet as bullet

    return bullet


def _pybullet_ik():
    from sandbox.ik import pybullet_ik

    return pybullet_ik


def _compare():
    import sandbox.compare as compare

    return compare


# Found by this matrix and fixed (commit f7c0f93): a robot given by name to
# ik.analytic/ik.numeric/trajectory.plan (AttributeError), Trajectory.at(NaN)
# (NaN out), sample_times(NaN) (bare ValueError), limit_usage(vmax=0)
# (divide-by-zero warning), write_csv of NaN samples ("nan" in the file) and
# numeric IK on a 1e300 m target (overflow warning).  A new known bug gets
# ``xfail="reason"`` on its case until its owner fixes it.


def _with_arm(use: Callable[[Any], Any]) -> Any:
    with _bullet().BulletArm(ur5(), visuals=False) as arm:
        return use(arm)


def _closed_arm() -> Any:
    arm = _bullet().BulletArm(ur5(), visuals=False)
    arm.close()
    return arm


def _grading():
    import sandbox.grading as grading

    return grading


def _units():
    import sandbox.units as units

    return units


def _spatial():
    import sandbox.spatial as spatial

    return spatial


#: Two Panda waypoints inside Franka's limits [rad].
WP = np.array(
    [[0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0], [0.5, 0.3, 0.0, -1.2, 0.0, 1.8, 0.3]]
)
E = errors

RAISES: list[Raises] = [
    # -- robots and tables ---------------------------------------------------------
    Raises("load-unknown", lambda f: sandbox.load_robot("ur6"), E.TableError, "ur6"),
    Raises(
        "load-missing",
        lambda f: sandbox.load_robot(f["missing"]),
        E.TableError,
        "no such file",
    ),
    Raises("load-dir", lambda f: sandbox.load_robot(f["dir"]), E.TableError, "folder"),
    Raises(
        "load-png",
        lambda f: sandbox.load_robot(f["png"]),
        E.TableError,
        "not a text file",
    ),
    Raises(
        "load-empty",
        lambda f: sandbox.load_robot(f["empty_toml"]),
        E.TableError,
        "empty",
    ),
    Raises(
        "loads-garbage",
        lambda f: sandbox.tables.loads("[[links]\na=1"),
        E.TableError,
        "TOML",
    ),
    Raises(
        "loads-reversed",
        lambda f: sandbox.tables.loads(f["reversed_toml"].read_text()),
        E.TableError,
        "qlim",
    ),
    Raises("link-string", lambda f: DHLink(a="0.3"), E.TableError, "DHLink.a"),
    Raises("link-nan", lambda f: DHLink(d=NAN), E.TableError, "DHLink.d"),
    Raises("link-inf", lambda f: DHLink(alpha=INF), E.TableError, "DHLink.alpha"),
    Raises("link-kind", lambda f: DHLink(kind="rotary"), E.TableError, "rotary"),
    Raises(
        "link-qlim-reversed", lambda f: DHLink(qlim=(1.0, -1.0)), E.TableError, "qlim"
    ),
    Raises("link-qlim-nan", lambda f: DHLink(qlim=(NAN, 1.0)), E.TableError, "qlim"),
    Raises("link-qlim-short", lambda f: DHLink(qlim=(1.0,)), E.TableError, "qlim"),
    Raises("robot-no-links", lambda f: DHRobot([]), E.TableError, "at least one"),
    Raises(
        "robot-not-links", lambda f: DHRobot([(0, 0, 0, 0)]), E.TableError, "DHLink"
    ),
    Raises(
        "robot-convention",
        lambda f: DHRobot([DHLink()], convention="sdh"),
        E.TableError,
        "sdh",
    ),
    Raises(
        "robot-base-shape",
        lambda f: DHRobot([DHLink()], base=np.eye(3)),
        E.SandboxError,
        "base",
    ),
    Raises(
        "robot-tool-skewed",
        lambda f: DHRobot([DHLink()], tool=_skewed()),
        E.SandboxError,
        "tool|rigid|orthonormal",
    ),
    Raises("load-int", lambda f: sandbox.load_robot(5), E.TableError, "got int 5"),
    Raises("load-none", lambda f: sandbox.load_robot(None), E.TableError, "NoneType"),
    Raises(
        "loads-bytes",
        lambda f: sandbox.tables.loads(b"name = 'x'"),
        E.TableError,
        "decode",
    ),
    Raises(
        "dumps-name",
        lambda f: sandbox.tables.dumps("ur5"),
        E.TableError,
        r"load_robot\('ur5'\)",
    ),
    Raises(
        "save-to-folder",
        lambda f: sandbox.tables.save(ur5(), f["dir"]),
        E.OutputError,
        "folder",
    ),
    # -- FK and Jacobian -----------------------------------------------------------
    Raises(
        "fkine-count",
        lambda f: ur5().fkine([0.0] * 5),
        E.ShapeError,
        r"\(\.\.\., 6\), got \(5,\)",
    ),
    Raises(
        "fkine-columns",
        lambda f: ur5().fkine(np.zeros((6, 3))),
        E.ShapeError,
        r"got \(6, 3\)",
    ),
    Raises("fkine-scalar", lambda f: ur5().fkine(0.0), E.ShapeError, r"got \(\)"),
    Raises("fkine-string", lambda f: ur5().fkine(["a"] * 6), E.ShapeError, "numbers"),
    Raises(
        "fkine-nan", lambda f: ur5().fkine([0, NAN, 0, 0, 0, 0]), E.ShapeError, "finite"
    ),
    Raises(
        "fkine-inf", lambda f: ur5().fkine([0, 0, INF, 0, 0, 0]), E.ShapeError, "finite"
    ),
    Raises(
        "fkine-ragged",
        lambda f: ur5().fkine([[0] * 6, [0] * 5]),
        E.ShapeError,
        "numbers|shape",
    ),
    Raises("fkine-none", lambda f: ur5().fkine(None), E.ShapeError, ""),
    Raises(
        "fkine-all-count",
        lambda f: ur5().fkine_all([0.0] * 7),
        E.ShapeError,
        r"got \(7,\)",
    ),
    Raises(
        "jacobian-count",
        lambda f: ur5().jacobian([0.0] * 5),
        E.ShapeError,
        r"got \(5,\)",
    ),
    Raises("jacobian-nan", lambda f: ur5().jacobian([NAN] * 6), E.ShapeError, "finite"),
    # -- IK ------------------------------------------------------------------------
    Raises(
        "analytic-shape",
        lambda f: _ik().analytic(ur5(), np.eye(3)),
        E.ShapeError,
        r"\(\.\.\., 4, 4\)",
    ),
    Raises(
        "analytic-nan",
        lambda f: _ik().analytic(ur5(), _pose(NAN, 0, 0)),
        E.ShapeError,
        "finite",
    ),
    Raises(
        "analytic-skewed",
        lambda f: _ik().analytic(ur5(), _skewed()),
        E.ShapeError,
        "rigid|orthonormal",
    ),
    Raises(
        "analytic-no-closed-form",
        lambda f: _ik().analytic(panda(), EYE),
        E.NoClosedForm,
        "closed-form",
    ),
    Raises(
        "numeric-shape",
        lambda f: _ik().numeric(ur5(), np.eye(3)),
        E.ShapeError,
        r"\(\.\.\., 4, 4\)",
    ),
    Raises(
        "numeric-inf",
        lambda f: _ik().numeric(ur5(), _pose(INF, 0, 0)),
        E.ShapeError,
        "finite",
    ),
    Raises(
        "numeric-q0-count",
        lambda f: _ik().numeric(ur5(), EYE, q0=[0.0] * 5),
        E.ShapeError,
        "q0",
    ),
    Raises(
        "numeric-q0-nan",
        lambda f: _ik().numeric(ur5(), EYE, q0=[NAN] * 6),
        E.ShapeError,
        "finite",
    ),
    Raises(
        "numeric-tol-negative",
        lambda f: _ik().numeric(ur5(), EYE, tol_pos=-1.0),
        E.SandboxError,
        "tol",
    ),
    Raises(
        "numeric-rng-string",
        lambda f: _ik().numeric(ur5(), EYE, rng="seed"),
        E.SandboxError,
        "rng",
    ),
    # -- a name where a robot is expected (MATLAB habit: robots by name) ----------
    Raises(
        "plot-robot-name",
        lambda f: _plot().robot("ur5", [0.0] * 6),
        E.TableError,
        r"expected a DHRobot.*load_robot\('ur5'\)",
    ),
    Raises(
        "fk-vs-bullet-name",
        lambda f: _compare().fk_vs_bullet("ur5"),
        E.TableError,
        r"expected a DHRobot",
    ),
    Raises(
        "bullet-arm-name",
        lambda f: _bullet().BulletArm("ur5"),
        E.BulletError,
        r"expected a DHRobot",
    ),
    Raises(
        "analytic-name",
        lambda f: _ik().analytic("ur5", EYE),
        E.TableError,
        r"expected a DHRobot",
    ),
    Raises(
        "numeric-name",
        lambda f: _ik().numeric("ur5", EYE),
        E.TableError,
        r"expected a DHRobot",
    ),
    Raises(
        "plan-name",
        lambda f: _tr().plan("panda", WP),
        E.TableError,
        r"expected a DHRobot",
    ),
    # -- URDF, PyBullet, MATLAB ----------------------------------------------------
    Raises(
        "to-urdf-not-robot",
        lambda f: _urdf().to_urdf("ur5"),
        E.TableError,
        r"expected a DHRobot.*load_robot\('ur5'\)",
    ),
    Raises(
        "bullet-urdf-missing",
        lambda f: _bullet().BulletArm.from_urdf(f["missing"]),
        E.BulletError,
        "missing",
    ),
    Raises(
        "bullet-urdf-png",
        lambda f: _bullet().BulletArm.from_urdf(f["png"]),
        E.BulletError,
        "robot.png",
    ),
    Raises(
        "bullet-fk-count",
        lambda f: _with_arm(lambda arm: arm.fk([0.0] * 5)),
        E.ShapeError,
        r"got \(5,\)",
    ),
    Raises(
        "bullet-set-q-nan",
        lambda f: _with_arm(lambda arm: arm.set_q([NAN] * 6)),
        E.ShapeError,
        "finite",
    ),
    Raises(
        "bullet-link-unknown",
        lambda f: _with_arm(lambda arm: arm.link_index("tool1")),
        E.BulletError,
        "tool1",
    ),
    Raises(
        "bullet-ik-name-for-robot",
        lambda f: _pybullet_ik().bullet_ik("ur5", EYE),
        E.BulletError,
        r"got str 'ur5'; call bullet_ik\(robot, T\)",
    ),
    Raises(
        "bullet-closed-session",
        lambda f: _closed_arm().fk([0.0] * 6),
        E.BulletError,
        "closed",
    ),
    Raises(
        "matlab-garbage",
        lambda f: _matlab().load("L(1) = Link([0 0 0"),
        E.MatlabError,
        r"line \d+",
    ),
    Raises(
        "matlab-string-plus-nan",
        lambda f: _matlab().load('x = "a" + NaN'),
        E.MatlabError,
        r"^(?!.*internal error)",
    ),
    Raises(
        "matlab-string-plus-inf",
        lambda f: _matlab().load('x = "a" + inf'),
        E.MatlabError,
        r"^(?!.*internal error)",
    ),
    Raises(
        "matlab-missing",
        lambda f: _matlab().load(f["missing_m"]),
        E.MatlabError,
        "missing",
    ),
    Raises("matlab-empty", lambda f: _matlab().load(""), E.MatlabError, "line"),
    # -- trajectories --------------------------------------------------------------
    Raises(
        "read-waypoints-missing",
        lambda f: _tr().read_waypoints(f["missing_csv"], ur5()),
        E.TrajectoryError,
        "missing.csv",
    ),
    Raises(
        "read-waypoints-png",
        lambda f: _tr().read_waypoints(f["png_csv"], ur5()),
        E.TrajectoryError,
        "picture.csv",
    ),
    Raises(
        "read-waypoints-dir",
        lambda f: _tr().read_waypoints(f["dir"], ur5()),
        E.TrajectoryError,
        "a_folder",
    ),
    Raises(
        "plan-one-waypoint",
        lambda f: _tr().plan(panda(), WP[:1]),
        E.TrajectoryError,
        "2 waypoints",
    ),
    Raises("plan-count", lambda f: _tr().plan(panda(), WP[:, :6]), E.SandboxError, "7"),
    Raises(
        "plan-nan",
        lambda f: _tr().plan(panda(), WP * [1, NAN, 1, 1, 1, 1, 1]),
        E.SandboxError,
        "finite",
    ),
    Raises(
        "plan-degrees",
        lambda f: _tr().plan(panda(), np.degrees(WP)),
        E.TrajectoryError,
        "limits",
    ),
    Raises(
        "plan-vmax-zero",
        lambda f: _tr().plan(panda(), WP, vmax=0.0),
        E.TrajectoryError,
        "vmax",
    ),
    Raises(
        "plan-vmax-negative",
        lambda f: _tr().plan(panda(), WP, vmax=-1.0),
        E.TrajectoryError,
        "vmax",
    ),
    Raises(
        "plan-amax-nan",
        lambda f: _tr().plan(panda(), WP, amax=NAN),
        E.TrajectoryError,
        "amax",
    ),
    Raises(
        "plan-vmax-count",
        lambda f: _tr().plan(panda(), WP, vmax=[1.0, 2.0]),
        E.TrajectoryError,
        "vmax",
    ),
    Raises(
        "plan-vmax-string",
        lambda f: _tr().plan(panda(), WP, vmax="fast"),
        E.TrajectoryError,
        "vmax",
    ),
    Raises(
        "plan-no-limits",
        lambda f: _tr().plan(ur5(), WP[:, :6]),
        E.TrajectoryError,
        "vmax|limit",
    ),
    Raises(
        "plan-jmax-negative",
        lambda f: _tr().plan(panda(), WP, jmax=-1.0),
        E.TrajectoryError,
        "jmax",
    ),
    Raises(
        "plan-jmax-table-missing",
        lambda f: _tr().plan(ur5(), WP[:, :6], 1.0, 1.0, jmax="table"),
        E.TrajectoryError,
        "no jmax in its table",
    ),
    Raises(
        "ruckig-no-jmax",
        lambda f: _tr().ruckig_stops(ur5(), WP[:, :6], 1.0, 1.0, None),
        E.TrajectoryError,
        "needs jerk limits",
    ),
    Raises(
        "quintic-one",
        lambda f: _tr().quintic(panda(), WP[:1], 1.0, 1.0),
        E.TrajectoryError,
        "2 waypoints",
    ),
    Raises(
        "trapezoid-amax-zero",
        lambda f: _tr().trapezoid(panda(), WP, 1.0, 0.0),
        E.TrajectoryError,
        "amax",
    ),
    Raises(
        "sample-rate-zero",
        lambda f: _tr().plan(panda(), WP).sample(0.0),
        E.TrajectoryError,
        "rate",
    ),
    Raises(
        "write-csv-under-file",
        lambda f: _tr().write_csv(
            f["a_file"] / "t.csv", panda(), [0.0], WP[:1], WP[:1], WP[:1]
        ),
        E.OutputError,
        "a_file.txt",
    ),
    Raises(
        "write-csv-shapes",
        lambda f: _tr().write_csv(
            f["out"] / "t.csv", panda(), [0.0, 1.0], WP[:1], WP[:1], WP[:1]
        ),
        E.SandboxError,
        "shape|rows|samples",
    ),
    Raises(
        "trajectory-at-nan",
        lambda f: _tr().plan(panda(), WP).at([NAN]),
        E.SandboxError,
        "finite",
    ),
    Raises(
        "sample-times-nan",
        lambda f: _tr().sample_times(NAN, 100.0),
        E.TrajectoryError,
        "duration",
    ),
    Raises(
        "limit-usage-zero-vmax",
        lambda f: _tr().limit_usage(
            np.array([0.0, 1.0]),
            np.ones((2, 7)),
            np.ones((2, 7)),
            np.zeros(7),
            np.ones(7),
        ),
        E.TrajectoryError,
        "vmax",
    ),
    # -- plotting ------------------------------------------------------------------
    Raises(
        "plot-robot-count",
        lambda f: _plot().robot(ur5(), [0.0] * 5),
        E.ShapeError,
        r"got \(5,\)",
    ),
    Raises(
        "plot-robot-nan",
        lambda f: _plot().robot(ur5(), [NAN] * 6),
        E.ShapeError,
        "finite",
    ),
    Raises(
        "plot-save-under-file",
        lambda f: _plot().robot(ur5(), [0.0] * 6, path=f["a_file"] / "x.png"),
        E.OutputError,
        "a_file.txt",
    ),
    Raises(
        "plot-trajectory-shapes",
        lambda f: _plot().trajectory([0.0, 1.0], WP, WP, WP[:1]),
        E.SandboxError,
        "shape|qdd",
    ),
    Raises(
        "hand-eye-shapes",
        lambda f: _compare().hand_eye(EYE, np.eye(3)),
        E.ShapeError,
        r"\(\.\.\., 4, 4\)",
    ),
    Raises(
        "hand-eye-empty",
        lambda f: _compare().hand_eye(np.zeros((0, 4, 4)), np.zeros((0, 4, 4))),
        E.ShapeError,
        "m >= 2",
    ),
    Raises(
        "write-csv-nan",
        lambda f: _tr().write_csv(
            f["out"] / "nan.csv", panda(), [0.0], WP[:1] * NAN, WP[:1], WP[:1]
        ),
        E.SandboxError,
        "finite",
    ),
    # -- grading -------------------------------------------------------------------
    Raises(
        "grade-unknown",
        lambda f: _grading().grade("link-sdhh", f["png_py"]),
        E.GradingError,
        "link-sdhh",
    ),
    Raises(
        "grade-missing",
        lambda f: _grading().grade("link-sdh", f["missing_py"]),
        E.GradingError,
        "missing.py",
    ),
    Raises(
        "grade-syntax",
        lambda f: _grading().grade("link-sdh", f["student_syntax"]),
        E.GradingError,
        "syntax",
    ),
    Raises(
        "grade-timeout",
        lambda f: _grading().grade("link-sdh", f["student_nofunc"], timeout=-1),
        E.GradingError,
        "timeout",
    ),
    Raises(
        "grade-exercise-int",
        lambda f: _grading().grade(5, f["png_py"]),
        E.GradingError,
        "exercise",
    ),
    Raises(
        "grade-seed-text",
        lambda f: _grading().grade("link-sdh", f["student_nofunc"], seed="x"),
        E.GradingError,
        "seed",
    ),
    # -- units and spatial ---------------------------------------------------------
    Raises(
        "parse-pi-code",
        lambda f: _units().parse_pi("__import__('os')"),
        E.UnitError,
        "pi",
    ),
    Raises("parse-pi-empty", lambda f: _units().parse_pi(""), E.SandboxError, ""),
    Raises(
        "length-unit",
        lambda f: _units().m_from_length(1.0, "inch"),
        E.UnitError,
        "inch",
    ),
    Raises(
        "angle-unit",
        lambda f: _units().rad_from_angle(1.0, "grad"),
        E.UnitError,
        "grad",
    ),
    Raises(
        "encoder-zero",
        lambda f: _units().EncoderConverter(counts_per_rev=0),
        E.UnitError,
        "counts",
    ),
    Raises(
        "pose-error-shape",
        lambda f: _spatial().pose_error(np.eye(3), EYE),
        E.ShapeError,
        "4, 4",
    ),
    # -- URDF import -----------------------------------------------------------------
    *[
        Raises(
            f"from-urdf-{key[5:]}",
            lambda f, key=key: _urdf().from_urdf(f[key]),
            E.UrdfError,
            match,
        )
        for key, match in (
            ("urdf_notxml", r"notxml\.urdf.*expected XML"),
            ("urdf_nojoints", "no <joint>"),
            ("urdf_cycle", "cycle"),
            ("urdf_loop", "closed loop"),
            ("urdf_missing_link", "'zz'"),
            ("urdf_branching", "one of: c, d"),
            ("urdf_floating", "joint 'free'"),
            ("urdf_only_fixed", "only fixed"),
        )
    ],
    Raises(
        "from-urdf-missing",
        lambda f: _urdf().from_urdf(f["missing_m"]),
        E.UrdfError,
        r"missing\.m",
    ),
    Raises(
        "from-urdf-convention",
        lambda f: _urdf().from_urdf(f["urdf_branching"], tip="c", convention="x"),
        E.UrdfError,
        "convention",
    ),
]


def _urdf():
    import sandbox.urdf as urdf

    return urdf


def _no_solution(Q: Any) -> bool:
    Q = np.asarray(Q)
    return Q.ndim == 2 and Q.shape[0] == 0 and Q.shape[1] == 6


def _failed_result(r: Any) -> bool:
    return (
        r.success is False
        and bool(r.reason)
        and np.all(np.isfinite(r.q))
        and math.isfinite(r.pos_err)
        and math.isfinite(r.rot_err)
    )


RETURNS: list[Returns] = [
    Returns(
        "analytic-unreachable",
        lambda f: _ik().analytic(ur5(), _pose(5, 0, 0)),
        _no_solution,
    ),
    Returns(
        "analytic-origin",
        lambda f: _ik().analytic(ur5(), _pose(0, 0, 0)),
        lambda Q: np.all(np.isfinite(np.asarray(Q))),
    ),
    Returns(
        "numeric-unreachable",
        lambda f: _ik().numeric(ur5(), _pose(5, 0, 0), rng=0),
        _failed_result,
    ),
    Returns(
        "numeric-unreachable-panda",
        lambda f: _ik().numeric(panda(), _pose(0, 0, 3), rng=0),
        _failed_result,
    ),
    Returns(
        "numeric-absurd-target",
        lambda f: _ik().numeric(ur5(), _pose(1e300, 0, 0), rng=0),
        _failed_result,
    ),
    Returns(  # a target typed in millimetres: far beyond reach, a clean verdict
        "numeric-mm-for-m",
        lambda f: _ik().numeric(ur5(), _pose(400.0, 100.0, 300.0), rng=0),
        _failed_result,
    ),
]
