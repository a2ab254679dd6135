"""The arm model: DH links and the robot, with the gates that check them.

:class:`DHLink` is one row of a DH table, :class:`DHRobot` the arm (links,
convention, base, tool), frozen; a robot computes its
:class:`~sandbox.dh.LinkTable` once, the constants the fast paths read.
:func:`check_robot` and :func:`check_q` clean and check public arguments
(a robot, joint vectors) and raise precise errors.  The conventions are in
the docstring of :mod:`sandbox.dh`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from sandbox import accel
from sandbox.dh import _chain, _numba
from sandbox.dh._links import LinkTable, link_table
from sandbox.errors import ShapeError, TableError
from sandbox.spatial import check_pose

Convention = Literal["standard", "modified"]
JointKind = Literal["revolute", "prismatic"]

CONVENTIONS = ("standard", "modified")
JOINT_KINDS = ("revolute", "prismatic")

#: Joint limits used when a table gives none: a full turn for revolute joints
#: (as roboticstoolbox-python), one metre of travel for prismatic joints.
DEFAULT_QLIM = {"revolute": (-math.pi, math.pi), "prismatic": (0.0, 1.0)}


@dataclass(frozen=True)
class DHLink:
    """One row of a DH table (metres, radians).

    Parameters
    ----------
    a : float
        Link length [m]: distance along x between successive z axes.
    alpha : float
        Link twist [rad]: angle about x between successive z axes.
    d : float
        Link offset [m]: distance along z; for a prismatic joint, its value at
        q = 0.
    theta : float
        Joint angle [rad] at q = 0 (the zero offset); for a prismatic joint the
        fixed joint angle.
    kind : {"revolute", "prismatic"}
        Joint type.
    qlim : tuple of two floats, optional
        ``(low, high)`` joint limits [rad or m]; default :data:`DEFAULT_QLIM`.
    vmax, amax : float, optional
        Velocity [rad/s or m/s] and acceleration [rad/s^2 or m/s^2] limits.
    flip : bool
        The joint moves the other way: q is negated before the offset is
        added (angle ``-q + theta``, or offset ``-q + d``), as ``flip`` in
        Corke's toolboxes.  ``qlim`` stays in terms of q.
    jmax : float, optional
        Jerk limit [rad/s^3 or m/s^3].

    In a ``"modified"`` table ``a`` and ``alpha`` are Craig's ``a_{i-1}`` and
    ``alpha_{i-1}``: they describe the link *before* joint i.
    """

    a: float = 0.0
    alpha: float = 0.0
    d: float = 0.0
    theta: float = 0.0
    kind: JointKind = "revolute"
    qlim: tuple[float, float] | None = None
    vmax: float | None = None
    amax: float | None = None
    flip: bool = False
    jmax: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.flip, (bool, np.bool_)):
            raise TableError(f"DHLink.flip: expected True or False, got {self.flip!r}")
        object.__setattr__(self, "flip", bool(self.flip))
        for name in ("a", "alpha", "d", "theta"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(
                value, (int, float, np.number)
            ):
                raise TableError(f"DHLink.{name}: expected a number, got {value!r}")
            if not math.isfinite(value):
                raise TableError(
                    f"DHLink.{name}: expected a finite number, got {value!r}"
                )
            object.__setattr__(self, name, float(value))
        if self.kind not in JOINT_KINDS:
            raise TableError(
                f"DHLink.kind: expected 'revolute' or 'prismatic', got {self.kind!r}"
            )
        if self.qlim is not None:
            try:
                low, high = (float(v) for v in self.qlim)
            except (TypeError, ValueError):
                raise TableError(
                    f"DHLink.qlim: expected two numbers (low, high), got {self.qlim!r}"
                ) from None
            if not (math.isfinite(low) and math.isfinite(high)):
                raise TableError(
                    f"DHLink.qlim: expected finite limits, got {self.qlim!r}"
                )
            if low > high:
                raise TableError(
                    f"DHLink.qlim: low must not exceed high, got ({low!r}, {high!r})."
                    " Are the limits reversed?"
                )
            object.__setattr__(self, "qlim", (low, high))
        for name in ("vmax", "amax", "jmax"):
            value = getattr(self, name)
            if value is None:
                continue
            try:
                value = float(value)
            except (TypeError, ValueError):
                raise TableError(
                    f"DHLink.{name}: expected a number, got {value!r}"
                ) from None
            if not (math.isfinite(value) and value > 0):
                raise TableError(
                    f"DHLink.{name}: expected a positive finite number, got {value!r}"
                )
            object.__setattr__(self, name, value)

    @property
    def is_prismatic(self) -> bool:
        """True for a prismatic joint."""
        return self.kind == "prismatic"

    @property
    def sign(self) -> float:
        """-1.0 for a flipped joint, else 1.0: the joint value is ``sign * q``."""
        return -1.0 if self.flip else 1.0


def _frozen(arr: npt.ArrayLike) -> npt.NDArray[np.float64]:
    out = np.array(arr, dtype=np.float64)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class DHRobot:
    """A serial arm described by a DH table, with optional base and tool.

    Parameters
    ----------
    links : sequence of DHLink
        One per joint, base to tip.
    convention : {"standard", "modified"}
        How the rows are read (module docstring).
    name : str
        Display name.
    base : array_like, shape (4, 4), optional
        ``T_world_base``: pose of DH frame 0 in the world.  Default identity.
    tool : array_like, shape (4, 4), optional
        ``T_n_tool``: pose of the tool in the last DH frame.  Default identity.
    source : str
        Where the numbers come from (a paper, a data sheet, a file).  Not part
        of equality: the same arm from two sources is the same arm.

    Examples
    --------
    >>> import numpy as np
    >>> robot = DHRobot([DHLink(a=1.0), DHLink(a=1.0)], name="planar2")
    >>> robot.fkine([0.0, np.pi / 2])[:3, 3].round(6)
    array([1., 1., 0.])
    """

    links: Sequence[DHLink]  # stored as a tuple
    convention: Convention = "standard"
    name: str = ""
    # Accept any (4, 4) array-like or None; stored as read-only float64 arrays.
    base: Any = None
    tool: Any = None
    source: str = ""
    #: The per-link constants of the fast paths, derived once (see LinkTable).
    table: LinkTable = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        links = tuple(self.links)
        if not links:
            raise TableError("DHRobot needs at least one link, got none")
        for i, link in enumerate(links):
            if not isinstance(link, DHLink):
                raise TableError(f"DHRobot links[{i}]: expected a DHLink, got {link!r}")
        if self.convention not in CONVENTIONS:
            raise TableError(
                "DHRobot convention: expected 'standard' or 'modified', "
                f"got {self.convention!r}"
            )
        if not isinstance(self.name, str):
            raise TableError(f"DHRobot name: expected a string, got {self.name!r}")
        set_ = object.__setattr__
        set_(self, "links", links)
        for which in ("base", "tool"):
            value = getattr(self, which)
            pose = np.eye(4) if value is None else check_pose(value, name=which)
            if pose.shape != (4, 4):
                raise TableError(
                    f"DHRobot {which}: expected shape (4, 4), got {pose.shape}"
                )
            set_(self, which, _frozen(pose))
        set_(self, "table", link_table(links, self.convention, self.base, self.tool))

    # -- description ---------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.links)

    @property
    def is_prismatic(self) -> npt.NDArray[np.bool_]:
        """Boolean mask of prismatic joints, shape (n,)."""
        return self.table.prismatic

    @property
    def qlim(self) -> npt.NDArray[np.float64]:
        """Joint limits, shape (n, 2), rad or m (defaults filled in)."""
        return np.array([lk.qlim or DEFAULT_QLIM[lk.kind] for lk in self.links])

    def __repr__(self) -> str:
        """A compact table, as ``sandbox show`` prints it (SI units)."""
        head = (
            f"DHRobot {self.name!r}: {self.n} joints, {self.convention} DH "
            "(a, d [m]; alpha, theta [rad]; qlim [rad or m])"
        )
        rows = []
        for i, (lk, lim) in enumerate(zip(self.links, self.qlim, strict=True), 1):
            kind = "P" if lk.kind == "prismatic" else "R"
            rows.append(
                f"  {i:>2} {kind}{' flip' if lk.flip else '':<5} a={lk.a:<10.6g} "
                f"alpha={lk.alpha:<9.6g} d={lk.d:<10.6g} theta={lk.theta:<9.6g} "
                f"qlim=[{lim[0]:.6g}, {lim[1]:.6g}]"
            )
        for name, T in (("base", self.base), ("tool", self.tool)):
            if not np.array_equal(T, np.eye(4)):
                xyz = ", ".join(f"{v:.6g}" for v in T[:3, 3])
                rows.append(f"  {name}: xyz = [{xyz}] m, R = {T[:3, :3].tolist()}")
        return "\n".join([head, *rows])

    @property
    def vmax(self) -> npt.NDArray[np.float64]:
        """Velocity limits, shape (n,), rad/s or m/s; ``inf`` where none given."""
        return np.array([math.inf if lk.vmax is None else lk.vmax for lk in self.links])

    @property
    def amax(self) -> npt.NDArray[np.float64]:
        """Acceleration limits, shape (n,), rad/s^2 or m/s^2; ``inf`` if none."""
        return np.array([math.inf if lk.amax is None else lk.amax for lk in self.links])

    @property
    def jmax(self) -> npt.NDArray[np.float64]:
        """Jerk limits, shape (n,), rad/s^3 or m/s^3; ``inf`` where none given."""
        return np.array([math.inf if lk.jmax is None else lk.jmax for lk in self.links])

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, DHRobot):
            return NotImplemented
        return (
            self.links == other.links
            and self.convention == other.convention
            and self.name == other.name
            and np.array_equal(self.base, other.base)
            and np.array_equal(self.tool, other.tool)
        )

    __hash__ = None  # type: ignore[assignment]

    # -- kinematics (delegating to the free functions below) -------------------
    def fkine(self, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Tool pose ``T_world_tool = base @ A_1 ... A_n @ tool``; see :func:`fkine`."""
        return fkine(self, q)

    def fkine_all(self, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Base frame, then DH frames 1..n: (..., n+1, 4, 4); see :func:`fkine_all`."""
        return fkine_all(self, q)

    def jacobian(self, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Geometric Jacobian at the tool point, (..., 6, n); see :func:`jacobian`."""
        return jacobian(self, q)


# -- FK and the Jacobian (the methods above delegate here) ---------------------------
def _batch_frames(
    table: LinkTable, q: npt.NDArray[np.float64], all_frames: bool
) -> npt.NDArray[np.float64]:
    """Frames of a batch q (..., n): compiled for large batches, else numpy."""
    if accel.wanted(q.size // table.n):
        return _numba.frames_batch(table, q, all_frames)
    return _chain.frames_batch(table, q, all_frames)


def _frames(robot: DHRobot, q: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Frames 0..n, (..., n+1, 4, 4), through the fast evaluation."""
    table = robot.table
    if q.ndim == 1:
        rows = _chain.frames_single(table, q)
        return np.array([_chain.as_matrix(row) for row in rows])
    return _batch_frames(table, q, all_frames=True)


def fkine_all(robot: DHRobot, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Poses of the base frame and of DH frames 1..n (no tool).

    Parameters
    ----------
    robot : DHRobot
    q : array_like, shape (..., n)
        Joint coordinates; rad for revolute joints, m for prismatic joints.

    Returns
    -------
    frames : ndarray, shape (..., n+1, 4, 4)
        ``frames[..., 0]`` is ``robot.base``; ``frames[..., i]`` is
        ``T_world_i = base @ A_1 ... A_i``.
    """
    return _frames(robot, check_q(robot, q))


def fkine(robot: DHRobot, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Tool pose ``T_world_tool = base @ A_1 ... A_n @ tool``.

    Parameters
    ----------
    robot : DHRobot
    q : array_like, shape (..., n)
        Joint coordinates; rad for revolute joints, m for prismatic joints.

    Returns
    -------
    T : ndarray, shape (..., 4, 4)
        Pose of the tool in the world (base) frame.
    """
    q = check_q(robot, q)
    table = robot.table
    if q.ndim == 1:
        last = _chain.frames_single(table, q, last_only=True)[-1]
        return _chain.as_matrix(_chain.tool_single(table, last))
    return _chain.tool_batch(table, _batch_frames(table, q, all_frames=False))


def jacobian(robot: DHRobot, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Geometric Jacobian in the world frame at the tool point, rows ``[v; w]``.

    Parameters
    ----------
    robot : DHRobot
    q : array_like, shape (..., n)

    Returns
    -------
    J : ndarray, shape (..., 6, n)
        ``[v; w] = J @ qd``: linear velocity of the tool point [m/s] and angular
        velocity [rad/s], both in the world frame.

    Notes
    -----
    Column i is ``[z x (p - o); z]`` for a revolute joint and ``[z; 0]`` for a
    prismatic one (negated for a flipped joint), with ``z`` and ``o`` the axis
    and origin of joint i (Spong, *Robot Modeling and Control*, eq. 4.61).
    Joint i moves along z of frame i-1 in SDH and of frame i in MDH.  With
    Numba installed, batches of at least :data:`sandbox.accel.MIN_BATCH`
    configurations run the same formula compiled (``sandbox.dh._numba``, equal
    to this code to the last bit).
    """
    q = check_q(robot, q)
    table = robot.table
    if q.ndim > 1 and accel.wanted(q.size // table.n):
        return _numba.jacobian_batch(table, q)
    frames = _frames(robot, q)
    p_tool = _chain.tool_batch(table, frames[..., -1, :, :])[..., :3, 3]
    axis_frames = frames[..., :-1, :, :] if table.standard else frames[..., 1:, :, :]
    z = axis_frames[..., :3, 2]  # (..., n, 3)
    o = axis_frames[..., :3, 3]
    revolute = ~table.prismatic[:, None]
    v = np.where(revolute, np.cross(z, p_tool[..., None, :] - o), z)
    w = np.where(revolute, z, 0.0)
    J = np.concatenate([np.swapaxes(v, -1, -2), np.swapaxes(w, -1, -2)], axis=-2)
    if table.any_flip:  # d(joint value)/dq = -1 for a flipped joint
        J *= table.sign
    return J


# -- the gates of the model's inputs -----------------------------------------------
def check_robot(robot: Any, name: str = "robot") -> DHRobot:
    """Return ``robot`` if it is a :class:`~sandbox.dh.DHRobot`, else raise.

    Raises
    ------
    TableError
        A name, a path or a list of links was given instead of a robot.
    """
    if isinstance(robot, DHRobot):
        return robot
    hint = (
        f" Load it first: sandbox.load_robot({robot!r})."
        if isinstance(robot, (str, Path))
        else ""
    )
    raise TableError(
        f"{name}: expected a DHRobot, got {type(robot).__name__} {robot!r:.60}.{hint}"
    )


def check_q(
    robot: DHRobot, q: npt.ArrayLike, name: str = "q", *, finite: bool = True
) -> npt.NDArray[np.float64]:
    """Return ``q`` as a float64 array of shape ``(..., robot.n)``.

    The one gate for joint values (``sandbox.limits`` uses it too, with
    ``finite=False``: a NaN is a value outside every limit, not an error).

    Raises
    ------
    ShapeError
        When a value is not a number, the last axis is not ``robot.n`` long
        or (with ``finite``, the default) a value is not finite.
    """
    if not hasattr(robot, "n"):  # a name or a path given for the robot
        check_robot(robot)
    try:
        arr = np.asarray(q, dtype=np.float64)
    except (TypeError, ValueError):
        raise ShapeError(
            f"{name} for {robot.name or 'the robot'!r} must be numbers, got {q!r}"
        ) from None
    if arr.ndim == 0 or arr.shape[-1] != robot.n:
        got = arr.shape
        hint = " Did you drop a joint?" if arr.ndim and arr.shape[-1] < robot.n else ""
        raise ShapeError(
            f"{name} for {robot.name or 'the robot'!r} needs shape (..., {robot.n}), "
            f"got {got}.{hint}"
        )
    if not finite:
        return arr
    # One configuration: a Python-level check is 1 us cheaper than numpy's.
    all_finite = (
        all(map(math.isfinite, arr.tolist()))
        if arr.ndim == 1
        else bool(np.isfinite(arr).all())
    )
    if not all_finite:
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise ShapeError(
            f"{name} for {robot.name or 'the robot'!r} must be finite, got "
            f"{float(arr[tuple(bad)])!r} at index {tuple(int(i) for i in bad)}"
        )
    return arr
