"""FK oracles: our FK against PyBullet and pytransform3d on the same URDF.

Private to :mod:`sandbox.compare` (which re-exports the public names): the
agreement statistics over random configurations, one row per oracle and
reading, each with its tolerance and verdict.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import numpy.typing as npt

from sandbox._checks import check_rng, check_robot
from sandbox.dh import DHRobot, random_q
from sandbox.errors import SandboxError
from sandbox.spatial import pose_error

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
