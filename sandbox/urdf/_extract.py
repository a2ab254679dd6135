"""URDF chain -> DH table with base and tool: :func:`from_urdf`, :func:`import_urdf`.

The chain's joint axes at q = 0 are lines in the root frame; ``_geometry``
places the DH frames on them, and the rows are read off consecutive frames.
Fixed joints disappear in this: they only move where the next axis lies (or
the tip, which the tool transform carries).  Because every DH z axis points
along its URDF joint axis and the DH frames coincide with the URDF chain at
q = 0, the DH joint value is the URDF joint value: the limits carry over
unchanged and the FK of table, base and tool equals the URDF chain's FK at
every configuration.  That is checked here on random configurations before
the table is returned.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from sandbox.dh import CONVENTIONS, Convention, DHLink, DHRobot, JointKind
from sandbox.errors import UrdfError
from sandbox.spatial import invert_pose, pose_error
from sandbox.urdf._geometry import (
    NEAR_PARALLEL_FAR,
    NEAR_PARALLEL_SIN,
    PARALLEL_SIN,
    Pair,
    dh_frames,
)
from sandbox.urdf._parse import UrdfJoint, read_urdf, serial_chain

__all__ = ["UrdfImport", "FkCheck", "import_urdf", "from_urdf", "urdf_chain_fk"]

#: [rad] limits given to ``continuous`` joints (URDF gives them none).
CONTINUOUS_LIMIT = 2 * math.pi
#: [m] range sampled for a prismatic joint without limits in the FK check.
_PRISMATIC_SAMPLE = 1.0
#: [m, rad] the FK check's bound: the table reproduces the chain in double
#: precision (a few ulps of metre-sized numbers per joint).
FK_CHECK_ATOL = 1e-12
#: Random configurations of the FK check.
FK_CHECK_SAMPLES = 200
#: [m or rad] DH values this close to 0 (angles: to a multiple of pi/2) are
#: written as that value: far below the FK check, far above rounding.
_SNAP = 1e-14


@dataclass(frozen=True)
class FkCheck:
    """The check made: ``samples`` random configurations inside the limits,
    largest position [m] and rotation [rad] difference to the URDF chain."""

    samples: int
    pos_max: float
    rot_max: float
    atol: float

    @property
    def passed(self) -> bool:
        return self.pos_max <= self.atol and self.rot_max <= self.atol


@dataclass(frozen=True)
class UrdfImport:
    """An imported arm with what was chosen on the way.

    ``robot`` is the DH arm; ``root``/``tip`` the URDF links; ``joints`` the
    URDF names of its joints 1..n, ``fixed`` the fixed joints folded in;
    ``choices`` says which textbook choices were made; ``near_parallel``
    lists near-parallel axis pairs with their angle; ``check`` the FK check.
    """

    robot: DHRobot
    root: str
    tip: str
    joints: tuple[str, ...]
    fixed: tuple[str, ...]
    choices: tuple[str, ...]
    near_parallel: tuple[str, ...]
    check: FkCheck


def _motion(j: UrdfJoint, q: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Joint motion, shape (N, 4, 4): rotation about or translation along axis."""
    T = np.broadcast_to(np.eye(4), (len(q), 4, 4)).copy()
    if j.kind == "prismatic":
        T[:, :3, 3] = q[:, None] * j.axis
        return T
    k = j.axis
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    s, c = np.sin(q)[:, None, None], np.cos(q)[:, None, None]
    T[:, :3, :3] = np.eye(3) + s * K + (1 - c) * (K @ K)
    return T


def urdf_chain_fk(chain: list[UrdfJoint], q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """``T_root_tip`` of a URDF chain, shape (N, 4, 4), for q of shape (N, n)."""
    q = np.atleast_2d(np.asarray(q, dtype=np.float64))
    T = np.broadcast_to(np.eye(4), (len(q), 4, 4)).copy()
    i = 0
    for j in chain:
        T = T @ j.origin
        if j.movable:
            T = T @ _motion(j, q[:, i])
            i += 1
    return T


def _snap(value: float, angle: bool) -> float:
    step = math.pi / 2 if angle else math.inf
    k = round(value / step) if angle else 0
    if abs(value - k * step if angle else value) <= _SNAP:
        value = k * step if angle else 0.0
    if angle and value <= -math.pi + _SNAP:
        value = math.pi
    # 0.10699999999999998 -> 0.107: a few ulps of the product of transforms.
    short = round(value, 12)
    if abs(short - value) <= 4 * math.ulp(max(1.0, abs(value))):
        value = short
    return float(value) + 0.0


def _row(F_prev: np.ndarray, F: np.ndarray, modified: bool) -> dict[str, float]:
    """DH parameters (a, alpha, d, theta) taking frame F_prev to frame F."""
    T = invert_pose(F_prev) @ F
    R, t = T[:3, :3], T[:3, 3]
    if modified:  # Rx(alpha) Tx(a) Rz(theta) Tz(d)
        alpha = math.atan2(-R[1, 2], R[2, 2])
        theta = math.atan2(-R[0, 1], R[0, 0])
        a, d = t[0], -math.sin(alpha) * t[1] + math.cos(alpha) * t[2]
    else:  # Rz(theta) Tz(d) Tx(a) Rx(alpha)
        theta = math.atan2(R[1, 0], R[0, 0])
        alpha = math.atan2(R[2, 1], R[2, 2])
        a, d = math.cos(theta) * t[0] + math.sin(theta) * t[1], t[2]
    return {
        "a": _snap(a, False),
        "alpha": _snap(alpha, True),
        "d": _snap(d, False),
        "theta": _snap(theta, True),
    }


def _clean_pose(T: np.ndarray) -> np.ndarray:
    """Entries within _SNAP of -1, 0, 1 written exactly, when the rotation is
    then a signed permutation (so it stays orthonormal); tiny offsets 0."""
    T = T.copy()
    R = np.round(T[:3, :3])
    if np.all(np.abs(T[:3, :3] - R) <= _SNAP) and np.allclose(R @ R.T, np.eye(3)):
        T[:3, :3] = R + 0.0
    T[:3, 3] = [0.0 if abs(v) <= _SNAP else v for v in T[:3, 3]]
    return T


def _limits(j: UrdfJoint) -> tuple[float, float] | None:
    if j.kind == "continuous":
        return (-CONTINUOUS_LIMIT, CONTINUOUS_LIMIT)
    return j.limits


def _pair_text(pair: Pair, a: str, b: str) -> str:
    if pair.kind == "parallel":
        return f"{a}-{b} parallel: normal through the previous origin (d = 0)"
    if pair.kind == "coincident":
        return f"{a}-{b} coincident: a = 0, x kept (theta = 0)"
    return f"{a}-{b} {pair.kind}: their common normal"


def _near_parallel(
    pairs: list[Pair], names: list[str], size: float, where: str, strict: bool
) -> tuple[str, ...]:
    notes = []
    for k, pair in enumerate(pairs):
        if pair.kind in ("skew", "intersecting") and (
            math.sin(pair.angle) < NEAR_PARALLEL_SIN
            and pair.far > NEAR_PARALLEL_FAR * size
        ):
            notes.append(
                f"joints {names[k]!r} and {names[k + 1]!r} are "
                f"{pair.angle * 1e3:.3g} mrad from parallel: their common normal "
                f"lies {pair.far:.4g} m along the axes"
            )
    if notes and strict:
        raise UrdfError(
            f"URDF {where!r}: {notes[0]}, so the exact DH table has offsets d of "
            "that size (a calibrated URDF?). Make the axes parallel in the URDF, "
            "or pass strict=False (--allow-near-parallel) to accept the exact "
            "table."
        )
    for note in notes:
        warnings.warn(f"URDF {where!r}: {note}; the table is exact", stacklevel=3)
    return tuple(notes)


def _check(robot: DHRobot, chain: list[UrdfJoint], samples: int, rng: int) -> FkCheck:
    gen = np.random.default_rng(rng)
    low = np.array(
        [lk.qlim[0] if lk.qlim else -_PRISMATIC_SAMPLE for lk in robot.links]
    )
    high = np.array(
        [lk.qlim[1] if lk.qlim else _PRISMATIC_SAMPLE for lk in robot.links]
    )
    q = gen.uniform(low, high, size=(samples, robot.n))
    pos, rot = pose_error(robot.fkine(q), urdf_chain_fk(chain, q))
    return FkCheck(samples, float(pos.max()), float(rot.max()), FK_CHECK_ATOL)


def _choices(
    convention: str, at_root: bool, root: str, pairs: list[Pair], names: list[str]
) -> list[str]:
    out = ["z axes along the URDF joint axes (no flip: DH q = URDF q)"]
    if at_root:
        out.append(f"frame 0 = root link {root!r} (joint 1 lies on its z axis)")
    else:
        out.append(
            "frame 0 = frame 1 at q = 0 (joint 1 is not on the root's z axis): "
            "theta1 = d1 = 0"
            + (", a0 = alpha0 = 0" if convention == "modified" else "")
        )
    out += [_pair_text(p, names[k], names[k + 1]) for k, p in enumerate(pairs)]
    out.append("x-axis signs chosen for theta in (-pi/2, pi/2] (a may be < 0)")
    out.append("frame n on the last axis at the foot of the tip; x_n = x_{n-1}")
    return out


Line = tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]


def _axis_lines(chain: list[UrdfJoint]) -> tuple[list[Line], np.ndarray]:
    """The movable joints' axes at q = 0 as (point, unit direction) in the
    root frame, and ``T_root_tip`` at q = 0."""
    lines: list[Line] = []
    T = np.eye(4)
    for j in chain:
        T = T @ j.origin
        if j.movable:
            point, direction = T[:3, 3].copy(), T[:3, :3] @ j.axis
            direction /= np.linalg.norm(direction)
            if j.kind == "prismatic" and not lines:
                # A sliding axis has no fixed line: put joint 1 on the root's z
                # axis when it is parallel to it.
                if np.linalg.norm(np.cross(direction, [0, 0, 1.0])) <= PARALLEL_SIN:
                    point = np.zeros(3)
            lines.append((point, direction))
    return lines, T


def import_urdf(
    path: str | Path,
    tip: str | None = None,
    root: str | None = None,
    convention: Convention = "standard",
    *,
    strict: bool = True,
    samples: int = FK_CHECK_SAMPLES,
    rng: int = 0,
) -> UrdfImport:
    """Like :func:`from_urdf`, with the choices made and the FK check."""
    if convention not in CONVENTIONS:
        raise UrdfError(
            f"convention: expected one of {', '.join(CONVENTIONS)}, got {convention!r}."
        )
    model = read_urdf(path)
    root, tip, chain = serial_chain(model, root=root, tip=tip)
    movable = [j for j in chain if j.movable]
    lines, T = _axis_lines(chain)
    size = max(1.0, sum(float(np.linalg.norm(j.origin[:3, 3])) for j in chain))
    frames, pairs, at_root = dh_frames(lines, T, convention)
    names = [j.name for j in movable]
    near = _near_parallel(pairs, names, size, model.where, strict)
    modified = convention == "modified"
    links = []
    for k, j in enumerate(movable):
        row = _row(frames[k], frames[k + 1], modified)
        kind: JointKind = "prismatic" if j.kind == "prismatic" else "revolute"
        links.append(
            DHLink(
                a=row["a"],
                alpha=row["alpha"],
                d=row["d"],
                theta=row["theta"],
                kind=kind,
                qlim=_limits(j),
                vmax=j.velocity,
            )
        )
    base = _clean_pose(frames[0])
    arm = DHRobot(links, convention=convention, name=model.name, base=base)
    tool = _clean_pose(invert_pose(arm.fkine(np.zeros(arm.n))) @ T)
    robot = DHRobot(
        links,
        convention=convention,
        name=model.name,
        base=base,
        tool=tool,
        source=f"imported from {model.where} ({root} -> {tip}) by "
        "sandbox.urdf.from_urdf",
    )
    check = _check(robot, chain, samples, rng)
    if not check.passed:
        why = (
            f" ({near[0]}, beyond double precision). Make those axes parallel in "
            "the URDF, or clearly not."
            if near
            else ". Please report this file."
        )
        raise UrdfError(
            f"URDF {model.where!r}: the extracted table misses the URDF chain by "
            f"{check.pos_max:.3g} m / {check.rot_max:.3g} rad over {samples} "
            f"configurations, expected <= {FK_CHECK_ATOL:g}{why}"
        )
    choices = _choices(convention, at_root, root, pairs, names)
    if any(j.kind == "prismatic" for j in movable):
        slides = ", ".join(repr(j.name) for j in movable if j.kind == "prismatic")
        choices.append(
            f"prismatic joints {slides}: axis line through the URDF joint origin "
            "(joint 1 on the root's z axis when parallel to it)"
        )
    if any(j.kind == "continuous" for j in movable):
        cont = ", ".join(repr(j.name) for j in movable if j.kind == "continuous")
        choices.append(f"continuous joints {cont}: limits +-2*pi")
    fixed = tuple(j.name for j in chain if not j.movable)
    return UrdfImport(
        robot, root, tip, tuple(names), fixed, tuple(choices), near, check
    )


def from_urdf(
    path: str | Path,
    tip: str | None = None,
    root: str | None = None,
    convention: Convention = "standard",
    *,
    strict: bool = True,
) -> DHRobot:
    """The DH arm of a URDF chain, with base and tool: FK equals the URDF's.

    Parameters
    ----------
    path : str or Path
        A URDF file, ``pybullet_data:<path>`` (files shipped with PyBullet),
        or URDF text (a string starting with ``<``).
    tip, root : str, optional
        End and start links of the chain; default the tree's only leaf and
        its root.  A branching tree needs ``tip`` (the error lists them).
    convention : {"standard", "modified"}
        Standard DH (SDH) or Craig's modified DH (MDH) rows.
    strict : bool
        Near-parallel consecutive axes (below ~1.1 deg, with their common
        normal more than 10 chain sizes away) raise; with False the exact
        table (large ``d``) is returned with a warning.

    Returns
    -------
    robot : DHRobot
        ``robot.fkine(q)`` equals ``T_root_tip(q)`` of the URDF at every q
        (checked on 200 random configurations to 1e-12 m and rad).
        ``qlim`` are the URDF limits (``continuous`` joints: +-2*pi),
        ``vmax`` the ``velocity`` limits; joint names are not kept (see
        :func:`import_urdf`).

    Raises
    ------
    UrdfError
        A missing or unreadable file, not XML, no joints, a cycle, an unknown
        link, a branching tree without ``tip``, a floating, planar or mimic
        joint (named), near-parallel axes with ``strict``.

    Notes
    -----
    Choices, when the table is not unique (module ``_geometry``): z along
    each URDF joint axis (never reversed); frame 0 = the root when joint 1
    lies on the root's z axis, else frame 1 at q = 0; x on the common
    normal (through the intersection for intersecting axes, through the
    previous origin for parallel ones, so d = 0; kept for coincident ones);
    x signs that bring theta into (-pi/2, pi/2]; frame n on the last axis
    at the foot of the tip's origin with x_n = x_{n-1}; fixed joints fold
    into the next axis's position or into the tool.  A prismatic joint's
    line is where its URDF joint frame puts it.

    Examples
    --------
    >>> arm = from_urdf("pybullet_data:kuka_iiwa/model.urdf",
    ...                 convention="modified")
    >>> arm.n, [round(lk.d, 4) + 0.0 for lk in arm.links]
    (7, [0.36, 0.0, 0.42, 0.0, 0.4, 0.0, 0.081])
    """
    return import_urdf(path, tip, root, convention, strict=strict).robot
