"""A vendor URDF against a DH table, up to constant base and tool offsets.

Private to :mod:`sandbox.compare` (which re-exports the public names): the
hand-eye solution of the offsets, the spread left after removing them, and
the text report.  This is how a published DH table is checked against a
manufacturer's model.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import numpy.typing as npt

from sandbox._checks import check_pose, check_rng
from sandbox.compare._fk import READINGS, _samples
from sandbox.dh import DHRobot
from sandbox.errors import SandboxError, ShapeError
from sandbox.spatial import invert_pose, orthonormalize, pose_error, rpy_from_matrix

#: [m, rad] a vendor URDF matches a DH table when, after removing the constant
#: base/tool offsets, every frame agrees to this: vendor files write numbers
#: such as pi/2 with 12 digits (1.57079632679, off by 5e-12) and may be read
#: through float32 fields.
VENDOR_TOL = (1e-6, 1e-6)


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
    rng = check_rng(rng)
    Q = _samples(robot, samples, rng)
    Qa = _samples(robot, samples, rng)
    Qb = Qa + rng.uniform(-0.4, 0.4, size=Qa.shape)
    vendor = _read_vendor(robot, urdf, ee_link, exact, (Q, Qa, Qb))
    Td, Tdf = robot.fkine(Q), robot.fkine_all(Q)[:, 1:]
    raw_pos, raw_rot = pose_error(vendor.V, Td)
    T_tool = hand_eye(
        invert_pose(vendor.Va) @ vendor.Vb,
        invert_pose(robot.fkine(Qa)) @ robot.fkine(Qb),
    )
    T_base = _mean_pose(vendor.V @ invert_pose(T_tool) @ invert_pose(Td))
    ee_pos, ee_rot = pose_error(T_base @ Td @ T_tool, vendor.V)
    offsets = np.stack(
        [
            _mean_pose(invert_pose(T_base @ Tdf[:, k]) @ vendor.Vf[:, k])
            for k in range(robot.n)
        ]
    )
    f_pos, f_rot = pose_error(T_base @ Tdf @ offsets, vendor.Vf)  # (m, n)
    return VendorComparison(
        robot=robot.name,
        urdf=str(urdf),
        ee_link=ee_link,
        reading="bullet-exact" if exact else "bullet-f32",
        samples=len(Q),
        frame_names=vendor.names,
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


@dataclass(frozen=True)
class _VendorPoses:
    """What PyBullet reads from the vendor URDF at the three sample sets."""

    names: tuple[str, ...]  # the URDF link of each DH frame 1..n
    V: npt.NDArray[np.float64]  # (m, 4, 4) ee at Q
    Va: npt.NDArray[np.float64]  # (m, 4, 4) ee at Qa
    Vb: npt.NDArray[np.float64]  # (m, 4, 4) ee at Qb
    Vf: npt.NDArray[np.float64]  # (m, n, 4, 4) frames at Q


def _read_vendor(
    robot: DHRobot,
    urdf: str | Path,
    ee_link: str,
    exact: bool,
    samples: tuple[npt.NDArray[np.float64], ...],
) -> _VendorPoses:
    """Vendor poses at ``samples = (Q, Qa, Qb)``, in one PyBullet session."""
    from sandbox.bullet import BulletArm

    Q, Qa, Qb = samples
    with BulletArm.from_urdf(urdf, ee_link=ee_link) as arm:
        if arm.n != robot.n:
            raise SandboxError(
                f"URDF {str(urdf)!r} has {arm.n} movable joints up to {ee_link!r}, "
                f"expected {robot.n} as in {robot.name!r}. Is ee_link right?"
            )

        def ee(QQ: npt.NDArray) -> npt.NDArray:
            return np.stack([arm.fk(q, exact=exact) for q in QQ])

        return _VendorPoses(
            names=tuple(arm.link_names[i + 1] for i in arm.frame_indices),
            V=ee(Q),
            Va=ee(Qa),
            Vb=ee(Qb),
            Vf=np.stack([arm.link_frames(q, exact=exact) for q in Q]),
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
