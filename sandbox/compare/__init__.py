"""Handwritten FK against independent oracles: statistics and reports.

Owns the agreement statistics between :meth:`DHRobot.fkine` /
:meth:`DHRobot.fkine_all` and

* PyBullet on the URDF from :func:`sandbox.urdf.to_urdf`, through either
  reading of ``getLinkState`` (exact centre-of-mass fields 0/1, or the
  single-precision link-frame fields 4/5; see :mod:`sandbox.bullet`);
* pytransform3d's ``UrdfTransformManager`` on the same URDF (double
  precision, a different parser and a different chain product);
* a *vendor* URDF whose frames differ from the DH frames by constant
  transforms (:func:`compare_vendor`): this is how a published DH table is
  checked against a manufacturer's model.

Does not own the sessions (:mod:`sandbox.bullet`) or the CLI
(:mod:`sandbox.cli.compare`).  Every result says which oracle and which
reading it used, and carries its own tolerance and verdict.

Reproduce the numbers quoted here with ``sandbox compare ROBOT --samples N``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from sandbox._checks import check_rng
from sandbox.dh import DHRobot, check_robot, random_q
from sandbox.errors import SandboxError, ShapeError
from sandbox.spatial import (
    check_pose,
    invert_pose,
    orthonormalize,
    pose_error,
    rpy_from_matrix,
)

__all__ = [
    "FKAgreement",
    "VendorComparison",
    "fk_vs_bullet",
    "fk_vs_pytransform3d",
    "fk_agreement",
    "compare_vendor",
    "format_agreement",
    "format_vendor",
    "READINGS",
    "IKMethodStats",
    "ik_methods",
    "format_ik_methods",
]

#: What each reading is, in the words a report prints.
READINGS = {
    "bullet-exact": "PyBullet getLinkState COM fields 0/1 (double; COM = link frame)",
    "bullet-f32": "PyBullet getLinkState link-frame fields 4/5 (single precision)",
    "pytransform3d": "pytransform3d UrdfTransformManager (double)",
}

#: Verdict tolerances [m, rad] per reading.  Double-precision oracles agree
#: with our FK to about 1e-15 on the built-in arms (``sandbox compare``), so
#: 1e-12 leaves three orders of margin and still catches any real mistake;
#: float32 fields are rounded to about 3e-8 m / 3.5e-7 rad, bounded by 1e-6.
TOLERANCES = {
    "bullet-exact": (1e-12, 1e-12),
    "bullet-f32": (1e-6, 1e-6),
    "pytransform3d": (1e-12, 1e-12),
}

#: [m, rad] a vendor URDF matches a DH table when, after removing the constant
#: base/tool offsets, every frame agrees to this: vendor files write numbers
#: such as pi/2 with 12 digits (1.57079632679, off by 5e-12) and may be read
#: through float32 fields.
VENDOR_TOL = (1e-6, 1e-6)


def _samples(robot: DHRobot, samples: int, rng: np.random.Generator) -> npt.NDArray:
    check_robot(robot)
    if not isinstance(samples, (int, np.integer)) or isinstance(samples, bool):
        raise SandboxError(f"samples: expected a positive integer, got {samples!r}")
    if samples < 1:
        raise SandboxError(f"samples: expected a positive integer, got {samples!r}")
    return random_q(robot, rng, size=int(samples))


@dataclass(frozen=True)
class FKAgreement:
    """How well our FK agrees with one oracle over random configurations.

    Positions are compared in metres, orientations by the angle of the
    relative rotation in radians, over frames 1..n and the tool at every
    sample.
    """

    robot: str
    reading: str  # a key of READINGS
    samples: int
    pos_max: float  # m
    pos_median: float  # m
    rot_max: float  # rad
    rot_median: float  # rad
    worst_q: tuple[float, ...]  # configuration of the largest position error
    worst_frame: str  # "link3", "tool0"
    pos_tol: float  # m
    rot_tol: float  # rad

    @property
    def passed(self) -> bool:
        """True when both maxima are within the tolerances."""
        return self.pos_max <= self.pos_tol and self.rot_max <= self.rot_tol

    @property
    def description(self) -> str:
        return READINGS[self.reading]

    def to_dict(self) -> dict:
        out = asdict(self)
        out.update(passed=self.passed, description=self.description)
        return out


def _ours(robot: DHRobot, Q: npt.NDArray) -> npt.NDArray:
    """Frames 1..n and the tool for every sample, shape (m, n+1, 4, 4)."""
    return np.concatenate([robot.fkine_all(Q)[:, 1:], robot.fkine(Q)[:, None]], axis=1)


def _agreement(
    robot: DHRobot, reading: str, Q: npt.NDArray, theirs: npt.NDArray
) -> FKAgreement:
    pos, rot = pose_error(theirs, _ours(robot, Q))  # (m, n+1) each
    k, f = np.unravel_index(int(np.argmax(pos)), pos.shape)
    names = [f"link{i}" for i in range(1, robot.n + 1)] + ["tool0"]
    pos_tol, rot_tol = TOLERANCES[reading]
    return FKAgreement(
        robot=robot.name,
        reading=reading,
        samples=len(Q),
        pos_max=float(pos.max()),
        pos_median=float(np.median(pos)),
        rot_max=float(rot.max()),
        rot_median=float(np.median(rot)),
        worst_q=tuple(float(v) for v in Q[k]),
        worst_frame=names[f],
        pos_tol=pos_tol,
        rot_tol=rot_tol,
    )


def fk_vs_bullet(
    robot: DHRobot,
    samples: int = 100,
    rng: np.random.Generator | int | None = None,
    exact: bool = True,
) -> FKAgreement:
    """Our FK against PyBullet on the generated URDF.

    Parameters
    ----------
    robot : DHRobot
        The arm.
    samples : int
        Number of random configurations inside ``robot.qlim``.
    rng : Generator, int or None
        Random source or seed.
    exact : bool
        True: COM fields 0/1 (``"bullet-exact"``); False: the single-precision
        link-frame fields 4/5 (``"bullet-f32"``).

    Returns
    -------
    FKAgreement
        Over frames 1..n and ``tool0``.

    Examples
    --------
    >>> import sandbox
    >>> res = fk_vs_bullet(sandbox.load_robot("ur5"), samples=5, rng=0)
    >>> res.passed, res.pos_max < 1e-14
    (True, True)
    """
    from sandbox.bullet import BulletArm

    Q = _samples(robot, samples, check_rng(rng))
    with BulletArm(robot, visuals=False) as arm:
        theirs = np.stack(
            [
                np.concatenate(
                    [arm.link_frames(q, exact), arm.fk(q, exact=exact)[None]]
                )
                for q in Q
            ]
        )
    return _agreement(robot, "bullet-exact" if exact else "bullet-f32", Q, theirs)


def fk_vs_pytransform3d(
    robot: DHRobot, samples: int = 100, rng: np.random.Generator | int | None = None
) -> FKAgreement:
    """Our FK against pytransform3d's ``UrdfTransformManager`` on our URDF.

    Same parameters as :func:`fk_vs_bullet`.  pytransform3d clips joint values
    to the URDF limits; the samples lie inside them.
    """
    from pytransform3d.urdf import UrdfTransformManager

    from sandbox.urdf import to_urdf

    Q = _samples(robot, samples, check_rng(rng))
    tm = UrdfTransformManager()
    tm.load_urdf(to_urdf(robot, visuals=False))  # kinematics only, as for PyBullet
    names = [f"link{i}" for i in range(1, robot.n + 1)] + ["tool0"]
    theirs = np.empty((len(Q), robot.n + 1, 4, 4))
    for k, q in enumerate(Q):
        for i, value in enumerate(q):
            tm.set_joint(f"j{i + 1}", float(value))
        for f, name in enumerate(names):
            theirs[k, f] = tm.get_transform(name, "base_link")
    return _agreement(robot, "pytransform3d", Q, theirs)


def fk_agreement(
    robot: DHRobot, samples: int = 100, rng: np.random.Generator | int | None = None
) -> list[FKAgreement]:
    """All three readings on the same configurations (one seed for all)."""
    seed = int(check_rng(rng).integers(2**63))
    return [
        fk_vs_bullet(robot, samples, seed, exact=True),
        fk_vs_bullet(robot, samples, seed, exact=False),
        fk_vs_pytransform3d(robot, samples, seed),
    ]


def format_agreement(rows: list[FKAgreement]) -> str:
    """A text table of agreement rows, with the verdict of each."""
    name = rows[0].robot if rows else ""
    samples = rows[0].samples if rows else 0
    lines = [
        f"{name}: handwritten FK vs oracles, {samples} random configurations, "
        "frames 1..n and tool0",
        f"{'oracle / reading':<66} {'pos max [m]':>11} {'pos med':>9} "
        f"{'rot max [rad]':>13} {'rot med':>9} {'tol':>7}  verdict",
    ]
    for r in rows:
        lines.append(
            f"{r.description:<66} {r.pos_max:>11.2e} {r.pos_median:>9.1e} "
            f"{r.rot_max:>13.2e} {r.rot_median:>9.1e} {r.pos_tol:>7.0e}  "
            f"{'ok' if r.passed else 'FAIL'}"
        )
    for r in rows:
        if not r.passed:
            q = ", ".join(f"{v:.6f}" for v in r.worst_q)
            lines.append(f"  worst ({r.reading}): {r.worst_frame} at q = [{q}]")
    return "\n".join(lines)


# -- a vendor URDF against a DH table ----------------------------------------------
def _mean_pose(T: npt.NDArray) -> npt.NDArray:
    """The chordal mean of poses, shape (4, 4) from (m, 4, 4)."""
    out = np.eye(4)
    out[:3, :3] = orthonormalize(T[:, :3, :3].mean(axis=0))
    out[:3, 3] = T[:, :3, 3].mean(axis=0)
    return out


def hand_eye(A: npt.NDArray, D: npt.NDArray) -> npt.NDArray:
    """Solve ``D_i X = X A_i`` for the constant pose X (Park & Martin 1994).

    Parameters
    ----------
    A, D : ndarray, shape (m, 4, 4)
        Relative motions seen in the two frames (m >= 2, non-parallel axes).

    Returns
    -------
    X : ndarray, shape (4, 4)

    Notes
    -----
    Rotation: ``R_X a_i = d_i`` for the rotation vectors ``a_i, d_i`` of
    ``A_i, D_i``, solved by Kabsch (SVD).  Translation: the stacked linear
    system ``(R_Di - I) t_X = R_X t_Ai - t_Di`` by least squares.

    References
    ----------
    F. C. Park and B. J. Martin, "Robot sensor calibration: solving AX = XB on
    the Euclidean group", IEEE Trans. Robotics and Automation 10(5), 1994.
    """
    from scipy.spatial.transform import Rotation

    A, D = check_pose(A, "A"), check_pose(D, "D")
    if A.ndim != 3 or A.shape != D.shape or len(A) < 2:
        raise ShapeError(
            f"hand_eye: A and D need the same shape (m, 4, 4) with m >= 2, got "
            f"{A.shape} and {D.shape}"
        )
    a = Rotation.from_matrix(A[:, :3, :3]).as_rotvec()
    d = Rotation.from_matrix(D[:, :3, :3]).as_rotvec()
    H = d.T @ a  # sum of d_i a_i^T
    U, _, Vt = np.linalg.svd(H)
    S = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt)) or 1.0])
    R = U @ S @ Vt
    lhs = (D[:, :3, :3] - np.eye(3)).reshape(-1, 3)
    rhs = (np.einsum("ij,mj->mi", R, A[:, :3, 3]) - D[:, :3, 3]).reshape(-1)
    t = np.linalg.lstsq(lhs, rhs, rcond=None)[0]
    X = np.eye(4)
    X[:3, :3], X[:3, 3] = R, t
    return X


@dataclass(frozen=True)
class VendorComparison:
    """A DH table against a vendor URDF, up to constant base and tool offsets.

    The model is ``T_vendor_ee(q) = T_base @ robot.fkine(q) @ T_tool`` and,
    for the child link of vendor joint k, ``T_vendor_k(q) = T_base @
    fkine_all(q)[k] @ frame_offsets[k-1]``, with the same joint values.
    """

    robot: str
    urdf: str
    ee_link: str
    reading: str
    samples: int
    frame_names: tuple[str, ...]
    raw_pos_max: float  # m, ee before removing any offset
    raw_rot_max: float  # rad
    T_base: npt.NDArray[np.float64] = field(repr=False)  # (4, 4)
    T_tool: npt.NDArray[np.float64] = field(repr=False)  # (4, 4)
    frame_offsets: npt.NDArray[np.float64] = field(repr=False)  # (n, 4, 4)
    ee_pos_spread: float  # m, max after removing the offsets
    ee_rot_spread: float  # rad
    frame_pos_spread: tuple[float, ...]  # m, per frame
    frame_rot_spread: tuple[float, ...]  # rad
    pos_tol: float = VENDOR_TOL[0]
    rot_tol: float = VENDOR_TOL[1]

    @property
    def passed(self) -> bool:
        """True when the ee and every frame agree after removing the offsets."""
        pos = max((self.ee_pos_spread, *self.frame_pos_spread))
        rot = max((self.ee_rot_spread, *self.frame_rot_spread))
        return pos <= self.pos_tol and rot <= self.rot_tol

    def to_dict(self) -> dict:
        out = asdict(self)
        out.update(passed=self.passed, description=READINGS[self.reading])
        return out


def compare_vendor(
    robot: DHRobot,
    urdf: str | Path,
    ee_link: str,
    samples: int = 50,
    rng: np.random.Generator | int | None = None,
    exact: bool = False,
) -> VendorComparison:
    """Check a DH table against a vendor URDF with a named end-effector link.

    Parameters
    ----------
    robot : DHRobot
        The DH table, with the same joint count, order, zero and direction as
        the URDF's movable joints between its root and ``ee_link``.
    urdf : str or Path
        The vendor file (``pybullet_data:`` prefix accepted).
    ee_link : str
        The URDF link compared with ``robot.fkine`` (e.g. ``"panda_link8"``).
    samples : int
        Random configurations used for the spread (the offsets are estimated
        on as many separate small motions).
    rng : Generator, int or None
        Random source or seed.
    exact : bool
        Read PyBullet's exact COM fields with the inertial frame removed
        (True) or the single-precision link-frame fields (False, default: the
        reading every URDF reader can reproduce).

    Returns
    -------
    VendorComparison

    Raises
    ------
    SandboxError
        When the joint counts differ.

    Notes
    -----
    The base and tool offsets come from the hand-eye equation: with
    ``D_i = T_d(q_i)^-1 T_d(q_i')`` and ``A_i`` the same for the vendor pose,
    ``D_i T_tool = T_tool A_i`` (:func:`hand_eye`); then ``T_base`` is the
    mean of ``T_v T_tool^-1 T_d^-1``.  With ``T_base`` known, each frame's
    offset is the mean of ``fkine_all^-1 T_base^-1 T_v``.  The *spread* is
    the largest pose error left after removing them: zero up to rounding when
    the table describes the same kinematics, large when a joint turns the
    other way (an alpha sign) or has another zero.
    """
    from sandbox.bullet import BulletArm

    rng = check_rng(rng)
    Q = _samples(robot, samples, rng)
    Qa = _samples(robot, samples, rng)
    Qb = Qa + rng.uniform(-0.4, 0.4, size=Qa.shape)
    with BulletArm.from_urdf(urdf, ee_link=ee_link) as arm:
        if arm.n != robot.n:
            raise SandboxError(
                f"URDF {str(urdf)!r} has {arm.n} movable joints up to {ee_link!r}, "
                f"expected {robot.n} as in {robot.name!r}. Is ee_link right?"
            )
        names = tuple(arm.link_names[i + 1] for i in arm.frame_indices)
        reading = "bullet-exact" if exact else "bullet-f32"

        def vendor_ee(QQ: npt.NDArray) -> npt.NDArray:
            return np.stack([arm.fk(q, exact=exact) for q in QQ])

        Va, Vb, V = vendor_ee(Qa), vendor_ee(Qb), vendor_ee(Q)
        Vf = np.stack([arm.link_frames(q, exact=exact) for q in Q])
    Td, Tdf = robot.fkine(Q), robot.fkine_all(Q)[:, 1:]
    raw_pos, raw_rot = pose_error(V, Td)
    T_tool = hand_eye(
        invert_pose(Va) @ Vb, invert_pose(robot.fkine(Qa)) @ robot.fkine(Qb)
    )
    T_base = _mean_pose(V @ invert_pose(T_tool) @ invert_pose(Td))
    ee_pos, ee_rot = pose_error(T_base @ Td @ T_tool, V)
    offsets = np.stack(
        [_mean_pose(invert_pose(T_base @ Tdf[:, k]) @ Vf[:, k]) for k in range(robot.n)]
    )
    f_pos, f_rot = pose_error(T_base @ Tdf @ offsets, Vf)  # (m, n)
    return VendorComparison(
        robot=robot.name,
        urdf=str(urdf),
        ee_link=ee_link,
        reading=reading,
        samples=len(Q),
        frame_names=names,
        raw_pos_max=float(raw_pos.max()),
        raw_rot_max=float(raw_rot.max()),
        T_base=T_base,
        T_tool=T_tool,
        frame_offsets=offsets,
        ee_pos_spread=float(ee_pos.max()),
        ee_rot_spread=float(ee_rot.max()),
        frame_pos_spread=tuple(float(v) for v in f_pos.max(axis=0)),
        frame_rot_spread=tuple(float(v) for v in f_rot.max(axis=0)),
    )


def _xyz_rpy_text(T: npt.NDArray) -> str:
    def clean(v: float, digits: int) -> str:
        text = f"{v:.{digits}f}"  # no "-0.000000" in print
        return text[1:] if text.startswith("-") and float(text) == 0 else text

    xyz = ", ".join(clean(v, 6) for v in T[:3, 3])
    rpy = ", ".join(clean(math.degrees(v), 3) for v in rpy_from_matrix(T[:3, :3]))
    return f"xyz = [{xyz}] m, rpy = [{rpy}] deg"


def format_vendor(v: VendorComparison) -> str:
    """A text report of :func:`compare_vendor`."""
    lines = [
        f"{v.robot} (DH table) vs {v.urdf} up to {v.ee_link!r}, {v.samples} random "
        "configurations",
        f"reading: {READINGS[v.reading]}",
        f"before removing offsets: ee differs by up to {v.raw_pos_max:.3e} m, "
        f"{v.raw_rot_max:.3e} rad",
        "constant base offset T_base (URDF world <- DH base): "
        + _xyz_rpy_text(v.T_base),
        f"constant tool offset T_tool (DH tool <- {v.ee_link}): "
        + _xyz_rpy_text(v.T_tool),
        f"{'frame':<8} {'URDF link':<22} {'offset (DH frame <- URDF link)':<68} "
        f"{'spread [m]':>10} {'[rad]':>10}",
    ]
    for k, name in enumerate(v.frame_names):
        lines.append(
            f"{k + 1:<8} {name:<22} {_xyz_rpy_text(v.frame_offsets[k]):<68} "
            f"{v.frame_pos_spread[k]:>10.2e} {v.frame_rot_spread[k]:>10.2e}"
        )
    lines.append(
        f"{'tool':<8} {v.ee_link:<22} {'(T_tool above)':<68} "
        f"{v.ee_pos_spread:>10.2e} {v.ee_rot_spread:>10.2e}"
    )
    verdict = "agree" if v.passed else "DO NOT agree"
    lines.append(
        f"verdict: after removing constant offsets the frames {verdict} "
        f"(tolerance {v.pos_tol:.0e} m, {v.rot_tol:.0e} rad)"
    )
    return "\n".join(lines)


# -- IK methods side by side (appended by the numeric-IK work, issue 4) ----------
#: PyBullet settings compared by :func:`ik_methods`: name -> bullet_ik keywords.
#: "tuned" is what REFERENCE.md found to work best (IK_DLS, tiny damping).
BULLET_IK_SETTINGS: dict[str, dict[str, Any]] = {
    "pybullet (defaults)": {},
    "pybullet (200 it, damping 1e-6)": {
        "max_iter": 200,
        "threshold": 1e-12,
        "joint_damping": 1e-6,
    },
    "pybullet (200 it, damping 1e-6, null space)": {
        "max_iter": 200,
        "threshold": 1e-12,
        "joint_damping": 1e-6,
        "null_space": "limits",
    },
}


@dataclass(frozen=True)
class IKMethodStats:
    """One IK method over N random reachable targets.

    A target counts as solved when the method's answer (for the closed form:
    its best solution) reproduces it, by our FK, within ``tol_pos`` [m] and
    ``tol_rot`` [rad] and within the joint limits.
    """

    robot: str
    method: str
    samples: int
    success_rate: float  # 0..1
    pos_median: float  # m
    pos_p95: float  # m
    rot_median: float  # rad
    rot_p95: float  # rad
    time_median: float  # s per target (batch methods: total / samples)
    tol_pos: float  # m
    tol_rot: float  # rad
    note: str = ""

    def to_dict(self) -> dict:
        return asdict(self)


def _stats(robot, method, pos, rot, ok, times, tol_pos, tol_rot, note=""):
    pos, rot = np.asarray(pos, dtype=float), np.asarray(rot, dtype=float)
    return IKMethodStats(
        robot=robot.name,
        method=method,
        samples=len(pos),
        success_rate=float(np.mean(ok)),
        pos_median=float(np.median(pos)),
        pos_p95=float(np.percentile(pos, 95)),
        rot_median=float(np.median(rot)),
        rot_p95=float(np.percentile(rot, 95)),
        time_median=float(np.median(times)),
        tol_pos=tol_pos,
        tol_rot=tol_rot,
        note=note,
    )


def ik_methods(
    robot: DHRobot,
    samples: int = 200,
    rng: np.random.Generator | int | None = None,
    *,
    tol_pos: float = 1e-10,
    tol_rot: float = 1e-10,
    bullet: bool = True,
) -> list[IKMethodStats]:
    """Compare IK methods on the same random reachable targets.

    Targets are ``robot.fkine(q)`` with ``q`` uniform within the limits.
    Methods: the closed form (single and batch, when the arm has one),
    :func:`sandbox.ik.numeric` (single and batch), and PyBullet's
    ``calculateInverseKinematics`` in the settings of
    :data:`BULLET_IK_SETTINGS` (when ``bullet``), each judged by our FK.

    Parameters
    ----------
    robot : DHRobot
    samples : int
        Number of targets N.
    rng : Generator, int or None
        Seeds the targets and the numeric restarts.
    tol_pos, tol_rot : float
        Success tolerances [m], [rad].  REFERENCE.md measured PyBullet at
        1e-6; the sandbox's own default is 1e-10.
    bullet : bool
        Include PyBullet (needs ``pybullet``).

    Returns
    -------
    list of IKMethodStats
        Times are wall-clock medians per call on this machine (batch rows:
        total time / N), so they vary with load; rerun to compare.
    """
    import time
    from dataclasses import replace

    from sandbox.errors import NoClosedForm
    from sandbox.ik import analytic, analytic_batch, numeric, numeric_batch

    rng = check_rng(rng)
    Q = _samples(robot, samples, rng)
    T = robot.fkine(Q)
    qlim = robot.qlim
    rows = []

    def inside(q):
        return bool(np.all((q >= qlim[:, 0]) & (q <= qlim[:, 1])))

    # closed form
    try:
        analytic(robot, T[0])
        has_closed_form = True
    except NoClosedForm as exc:
        has_closed_form, why = False, str(exc)
    if has_closed_form:
        pos, rot, ok, times = [], [], [], []
        for Ti in T:
            t0 = time.perf_counter()
            sols = analytic(robot, Ti)
            times.append(time.perf_counter() - t0)
            if len(sols):
                p, r = pose_error(robot.fkine(sols), Ti)
                k = int(np.argmin(p / tol_pos + r / tol_rot))
                pos.append(p[k])
                rot.append(r[k])
                ok.append(p[k] <= tol_pos and r[k] <= tol_rot and inside(sols[k]))
            else:
                pos.append(math.inf)
                rot.append(math.inf)
                ok.append(False)
        rows.append(
            _stats(robot, "analytic", pos, rot, ok, times, tol_pos, tol_rot, "best")
        )
        t0 = time.perf_counter()
        out = analytic_batch(robot, T)
        per = (time.perf_counter() - t0) / len(T)
        p, r = pose_error(robot.fkine(out.q), T[:, None])
        score = np.where(out.valid, p / tol_pos + r / tol_rot, np.inf)
        k = np.argmin(score, axis=1)
        idx = np.arange(len(T))
        p, r = p[idx, k], r[idx, k]
        ok = out.valid[idx, k] & (p <= tol_pos) & (r <= tol_rot)
        p = np.where(out.valid[idx, k], p, np.inf)
        r = np.where(out.valid[idx, k], r, np.inf)
        rows.append(
            _stats(robot, "analytic (batch)", p, r, ok, [per], tol_pos, tol_rot)
        )
    # numeric (with the optional compiled kernel when Numba is installed)
    from sandbox.ik.numerical import load_compiled

    path = "compiled kernel" if load_compiled() else "numpy"
    res, times = [], []
    for Ti in T:
        t0 = time.perf_counter()
        res.append(numeric(robot, Ti, rng=rng, tol_pos=tol_pos, tol_rot=tol_rot))
        times.append(time.perf_counter() - t0)
    rows.append(
        _stats(
            robot,
            "numeric",
            [x.pos_err for x in res],
            [x.rot_err for x in res],
            [x.success for x in res],
            times,
            tol_pos,
            tol_rot,
            path,
        )
    )
    t0 = time.perf_counter()
    res = numeric_batch(robot, T, rng=rng, tol_pos=tol_pos, tol_rot=tol_rot)
    per = (time.perf_counter() - t0) / len(T)
    rows.append(
        _stats(
            robot,
            "numeric (batch)",
            [x.pos_err for x in res],
            [x.rot_err for x in res],
            [x.success for x in res],
            [per],
            tol_pos,
            tol_rot,
            path,
        )
    )
    if not has_closed_form:
        rows[-2] = replace(rows[-2], note=f"{path}; no closed form: {why}")
    if bullet:
        from sandbox.bullet import BulletArm
        from sandbox.ik.pybullet_ik import bullet_ik, null_space_from_limits

        with BulletArm(robot, visuals=False) as arm:
            for name, settings in BULLET_IK_SETTINGS.items():
                kw = dict(settings)
                if kw.get("null_space") == "limits":
                    kw["null_space"] = null_space_from_limits(arm)
                res, times = [], []
                for Ti in T:
                    t0 = time.perf_counter()
                    res.append(
                        bullet_ik(arm, Ti, tol_pos=tol_pos, tol_rot=tol_rot, **kw)
                    )
                    times.append(time.perf_counter() - t0)
                rows.append(
                    _stats(
                        robot,
                        name,
                        [x.pos_err for x in res],
                        [x.rot_err for x in res],
                        [x.success for x in res],
                        times,
                        tol_pos,
                        tol_rot,
                        "start q = 0; judged by our FK",
                    )
                )
    return rows


def format_ik_methods(rows: list[IKMethodStats]) -> str:
    """A text table of :func:`ik_methods`."""
    if not rows:
        return "(no methods)"
    head = rows[0]
    lines = [
        f"{head.robot}: IK on {head.samples} random reachable targets, success = "
        f"within {head.tol_pos:.0e} m and {head.tol_rot:.0e} rad by our FK",
        f"{'method':<45} {'success':>8} {'pos med':>9} {'pos p95':>9} "
        f"{'rot med':>9} {'rot p95':>9} {'time med':>10}",
    ]
    for r in rows:
        lines.append(
            f"{r.method:<45} {r.success_rate:>8.1%} {r.pos_median:>9.2e} "
            f"{r.pos_p95:>9.2e} {r.rot_median:>9.2e} {r.rot_p95:>9.2e} "
            f"{r.time_median * 1e6:>8.0f}us"
        )
    return "\n".join(lines)
