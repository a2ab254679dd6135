"""The arm model: DH links, the SDH and MDH link transforms, FK and Jacobian.

Owns the mathematics of a serial chain described by a Denavit-Hartenberg
table.  Does not own reading files (``sandbox.tables``), IK (``sandbox.ik``),
PyBullet (``sandbox.bullet``) or plotting (``sandbox.plot``).

Conventions (see ``sandbox.conventions`` for the whole page):

* **Standard DH** (SDH; Denavit & Hartenberg 1955, Spong/Corke, MATLAB
  ``'standard'``): row i is ``(a_i, alpha_i, d_i, theta_i)`` and the link
  transform is ``A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``.  Joint i turns
  about the z axis of frame i-1.
* **Modified DH** (MDH; Craig, *Introduction to Robotics*, 3rd ed., eq. 3.6,
  MATLAB ``'modified'``): row i is ``(a_{i-1}, alpha_{i-1}, d_i, theta_i)`` and
  the link transform is ``A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i)
  Tz(d_i)``.  Joint i turns about the z axis of frame i.

For a revolute joint the joint angle is ``q_i + theta_i``; for a prismatic
joint the offset along z is ``q_i + d_i``.  ``theta`` and ``d`` are the values
at q = 0 (MATLAB's ``offset``).  Everything is in metres and radians.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from sandbox._checks import check_pose, check_q, check_rng
from sandbox.dh import _chain as _fast
from sandbox.dh import _numba
from sandbox.errors import TableError

__all__ = [
    "DHLink",
    "DHRobot",
    "sdh_transform",
    "mdh_transform",
    "link_transforms",
    "chain_by_matrices",
    "fkine_all",
    "fkine",
    "jacobian",
    "manipulability",
    "condition_number",
    "random_q",
    "convert",
]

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
    jmax: float | None = None

    def __post_init__(self) -> None:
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
    # Columns of the table as read-only arrays, derived once.
    _a: npt.NDArray[np.float64] = field(init=False, repr=False)
    _alpha: npt.NDArray[np.float64] = field(init=False, repr=False)
    _d: npt.NDArray[np.float64] = field(init=False, repr=False)
    _theta: npt.NDArray[np.float64] = field(init=False, repr=False)
    _prismatic: npt.NDArray[np.bool_] = field(init=False, repr=False)
    _tool_is_identity: bool = field(init=False, repr=False)
    _link_constants: tuple = field(init=False, repr=False)
    # The same columns as Python lists, for the one-configuration path.
    _theta_list: list = field(init=False, repr=False)
    _d_list: list = field(init=False, repr=False)
    _prismatic_list: list = field(init=False, repr=False)
    _base_list: list = field(init=False, repr=False)
    _tool_list: list = field(init=False, repr=False)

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
        set_(self, "_a", _frozen([lk.a for lk in links]))
        set_(self, "_alpha", _frozen([lk.alpha for lk in links]))
        set_(self, "_d", _frozen([lk.d for lk in links]))
        set_(self, "_theta", _frozen([lk.theta for lk in links]))
        prismatic = np.array([lk.is_prismatic for lk in links])
        prismatic.setflags(write=False)
        set_(self, "_prismatic", prismatic)
        set_(self, "_tool_is_identity", bool(np.array_equal(self.tool, np.eye(4))))
        set_(self, "_link_constants", _fast.link_constants(links))
        set_(self, "_theta_list", [lk.theta for lk in links])
        set_(self, "_d_list", [lk.d for lk in links])
        set_(self, "_prismatic_list", [lk.is_prismatic for lk in links])
        set_(self, "_base_list", self.base.tolist())
        set_(self, "_tool_list", self.tool.tolist())

    # -- description ---------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.links)

    @property
    def is_prismatic(self) -> npt.NDArray[np.bool_]:
        """Boolean mask of prismatic joints, shape (n,)."""
        return self._prismatic

    @property
    def qlim(self) -> npt.NDArray[np.float64]:
        """Joint limits, shape (n, 2), rad or m (defaults filled in)."""
        return np.array([lk.qlim or DEFAULT_QLIM[lk.kind] for lk in self.links])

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

    # -- kinematics (delegating to the free functions below) -----------------
    def fkine(self, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Tool pose ``T_world_tool = base @ A_1 ... A_n @ tool``; see :func:`fkine`."""
        return fkine(self, q)

    def fkine_all(self, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Base frame, then DH frames 1..n: (..., n+1, 4, 4); see :func:`fkine_all`."""
        return fkine_all(self, q)

    def jacobian(self, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Geometric Jacobian at the tool point, (..., 6, n); see :func:`jacobian`."""
        return jacobian(self, q)


# -- the two link transforms, side by side ------------------------------------
def sdh_transform(
    a: npt.ArrayLike, alpha: npt.ArrayLike, d: npt.ArrayLike, theta: npt.ArrayLike
) -> npt.NDArray[np.float64]:
    """Standard DH link transform ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``.

    Parameters
    ----------
    a, alpha, d, theta : array_like, broadcastable
        Link length [m], link twist [rad], link offset [m], joint angle [rad].

    Returns
    -------
    A : ndarray, shape (..., 4, 4)
        ``T_{i-1}_{i}``: frame i in frame i-1.

    Notes
    -----
    Spong, Hutchinson & Vidyasagar, *Robot Modeling and Control*, eq. 3.10::

        [ ct  -st*ca   st*sa  a*ct ]
        [ st   ct*ca  -ct*sa  a*st ]
        [  0      sa      ca     d ]
        [  0       0       0     1 ]

    Examples
    --------
    >>> sdh_transform(0.5, 0.0, 0.1, 0.0)[:3, 3]
    array([0.5, 0. , 0.1])
    """
    a, alpha, d, theta = np.broadcast_arrays(
        *(np.asarray(v, dtype=np.float64) for v in (a, alpha, d, theta))
    )
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    A = np.zeros(theta.shape + (4, 4))
    A[..., 0, 0], A[..., 0, 1], A[..., 0, 2], A[..., 0, 3] = (
        ct,
        -st * ca,
        st * sa,
        a * ct,
    )
    A[..., 1, 0], A[..., 1, 1], A[..., 1, 2], A[..., 1, 3] = (
        st,
        ct * ca,
        -ct * sa,
        a * st,
    )
    A[..., 2, 1], A[..., 2, 2], A[..., 2, 3] = sa, ca, d
    A[..., 3, 3] = 1.0
    return A


def mdh_transform(
    a: npt.ArrayLike, alpha: npt.ArrayLike, d: npt.ArrayLike, theta: npt.ArrayLike
) -> npt.NDArray[np.float64]:
    """Modified DH link transform ``Rx(alpha) Tx(a) Rz(theta) Tz(d)``.

    Parameters
    ----------
    a, alpha, d, theta : array_like, broadcastable
        Craig's ``a_{i-1}`` [m], ``alpha_{i-1}`` [rad], ``d_i`` [m] and
        ``theta_i`` [rad].

    Returns
    -------
    A : ndarray, shape (..., 4, 4)
        ``T_{i-1}_{i}``: frame i in frame i-1.

    Notes
    -----
    Craig, *Introduction to Robotics*, 3rd ed., eq. 3.6::

        [ ct     -st      0      a    ]
        [ st*ca   ct*ca  -sa    -sa*d ]
        [ st*sa   ct*sa   ca     ca*d ]
        [ 0       0       0      1    ]

    Examples
    --------
    >>> import numpy as np
    >>> mdh_transform(0.5, np.pi / 2, 0.1, 0.0)[:3, 3].round(6)
    array([ 0.5, -0.1,  0. ])
    """
    a, alpha, d, theta = np.broadcast_arrays(
        *(np.asarray(v, dtype=np.float64) for v in (a, alpha, d, theta))
    )
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    A = np.zeros(theta.shape + (4, 4))
    A[..., 0, 0], A[..., 0, 1], A[..., 0, 3] = ct, -st, a
    A[..., 1, 0], A[..., 1, 1], A[..., 1, 2], A[..., 1, 3] = (
        st * ca,
        ct * ca,
        -sa,
        -sa * d,
    )
    A[..., 2, 0], A[..., 2, 1], A[..., 2, 2], A[..., 2, 3] = (
        st * sa,
        ct * sa,
        ca,
        ca * d,
    )
    A[..., 3, 3] = 1.0
    return A


_LINK_TRANSFORM = {"standard": sdh_transform, "modified": mdh_transform}


# -- the chain ------------------------------------------------------------------
def link_transforms(robot: DHRobot, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Every link transform ``A_i(q_i)``, shape (..., n, 4, 4).

    Parameters
    ----------
    robot : DHRobot
    q : array_like, shape (..., n)
        Joint coordinates; rad for revolute joints, m for prismatic joints.
    """
    q = check_q(robot, q)
    theta, d = _fast.joint_values(robot, q)
    return _LINK_TRANSFORM[robot.convention](robot._a, robot._alpha, d, theta)


def chain_by_matrices(robot: DHRobot, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """``base @ A_1 @ ... @ A_i`` for i = 0..n, shape (..., n+1, 4, 4).

    The chain as the textbook writes it: every 4x4 link matrix, then the
    products.  :func:`fkine_all` computes the same frames faster in
    ``sandbox.dh._chain`` (a test keeps the two equal to 1e-14); this version is
    the readable definition, and lesson 11 measures what it costs.
    """
    A = link_transforms(robot, q)
    frames = np.empty(A.shape[:-3] + (robot.n + 1, 4, 4))
    frames[..., 0, :, :] = robot.base
    for i in range(robot.n):
        frames[..., i + 1, :, :] = frames[..., i, :, :] @ A[..., i, :, :]
    return frames


def _frames(robot: DHRobot, q: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Frames 0..n, (..., n+1, 4, 4), through the fast evaluation."""
    if q.ndim == 1:
        return np.array([_fast.as_matrix(row) for row in _fast.frames_single(robot, q)])
    return _fast.frames_batch(robot, q, all_frames=True)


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
    if q.ndim == 1:
        last = _fast.frames_single(robot, q, last_only=True)[-1]
        return _fast.as_matrix(_fast.tool_single(robot, last))
    return _fast.tool_batch(robot, _fast.frames_batch(robot, q, all_frames=False))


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
    prismatic one, with ``z`` and ``o`` the axis and origin of joint i (Spong,
    *Robot Modeling and Control*, eq. 4.61).  Joint i moves along z of frame
    i-1 in SDH and of frame i in MDH.  With Numba installed, batches of at
    least ``sandbox.dh._numba.MIN_BATCH`` configurations run the same formula
    compiled (:func:`sandbox.dh._numba.jacobian_batch`, equal to this code to
    the last bit).
    """
    q = check_q(robot, q)
    if _numba.wanted(q):
        return _numba.jacobian_batch(robot, q)
    frames = _frames(robot, q)
    p_tool = _fast.tool_batch(robot, frames[..., -1, :, :])[..., :3, 3]
    axis_frames = (
        frames[..., :-1, :, :]
        if robot.convention == "standard"
        else frames[..., 1:, :, :]
    )
    z = axis_frames[..., :3, 2]  # (..., n, 3)
    o = axis_frames[..., :3, 3]
    revolute = ~robot.is_prismatic[:, None]
    v = np.where(revolute, np.cross(z, p_tool[..., None, :] - o), z)
    w = np.where(revolute, z, 0.0)
    return np.concatenate([np.swapaxes(v, -1, -2), np.swapaxes(w, -1, -2)], axis=-2)


def manipulability(robot: DHRobot, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Yoshikawa's manipulability ``sqrt(det(J J^T))``, shape (...,).

    Computed as the product of the singular values of J, which is the same
    number but stays accurate near a singularity: the determinant form loses
    half the digits (1e-9 instead of 1e-17 at an exact UR5 wrist singularity).
    Zero at a singularity.  Linear and angular rows are mixed, so the value
    depends on the length unit; compare it along a path, not between arms.
    For arms with fewer than 6 joints ``J J^T`` is singular and this is 0.
    """
    J = jacobian(robot, q)
    if robot.n < 6:
        return np.zeros(J.shape[:-2])
    return np.prod(np.linalg.svd(J, compute_uv=False), axis=-1)


def condition_number(robot: DHRobot, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """2-norm condition number of the Jacobian (max/min singular value), (...,).

    ``inf`` at a singularity, 1 for an isotropic configuration.
    """
    s = np.linalg.svd(jacobian(robot, q), compute_uv=False)
    smin = s[..., -1]
    with np.errstate(divide="ignore"):
        return np.where(smin > 0, s[..., 0] / np.where(smin > 0, smin, 1.0), np.inf)


def random_q(
    robot: DHRobot,
    rng: np.random.Generator | int | None = None,
    size: int | tuple[int, ...] | None = None,
) -> npt.NDArray[np.float64]:
    """Joint vectors drawn uniformly within the joint limits.

    Returns
    -------
    q : ndarray, shape (n,) when ``size`` is None, else ``size + (n,)``.
    """
    rng = check_rng(rng)
    qlim = robot.qlim
    shape = () if size is None else (size,) if isinstance(size, int) else tuple(size)
    return rng.uniform(qlim[:, 0], qlim[:, 1], size=shape + (robot.n,))


# -- one arm, two conventions -----------------------------------------------------
def _tx_rx(a: float, alpha: float) -> npt.NDArray[np.float64]:
    """``Tx(a) Rx(alpha)`` (they commute: both act along/about x)."""
    return sdh_transform(a, alpha, 0.0, 0.0)


def convert(robot: DHRobot, convention: Convention) -> DHRobot:
    """The same physical arm written in the other DH convention.

    The tool pose ``fkine(q)`` is unchanged for every q; the intermediate
    frames are not (that is the point of lesson 2).

    Notes
    -----
    Regroup the SDH product ``Rz Tz (Tx Rx)_1 Rz Tz (Tx Rx)_2 ... (Tx Rx)_n``
    as ``[Rz Tz]_1 [(Tx Rx)_1 Rz Tz]_2 ...``: MDH row i takes ``a, alpha`` of
    SDH row i-1 (row 1 takes zero), and the last ``Tx(a_n) Rx(alpha_n)`` moves
    into the tool.  Backwards, MDH row 1's ``Rx(alpha_0) Tx(a_0)`` moves into
    the base and SDH row i takes ``a, alpha`` of MDH row i+1.
    """
    if convention not in CONVENTIONS:
        raise TableError(
            f"convention: expected 'standard' or 'modified', got {convention!r}"
        )
    if convention == robot.convention:
        return robot
    links = robot.links
    if convention == "modified":
        shifted = [(0.0, 0.0)] + [(lk.a, lk.alpha) for lk in links[:-1]]
        base, tool = robot.base, _tx_rx(links[-1].a, links[-1].alpha) @ robot.tool
    else:
        shifted = [(lk.a, lk.alpha) for lk in links[1:]] + [(0.0, 0.0)]
        base, tool = robot.base @ _tx_rx(links[0].a, links[0].alpha), robot.tool
    new_links = [
        DHLink(
            a=a,
            alpha=alpha,
            d=lk.d,
            theta=lk.theta,
            kind=lk.kind,
            qlim=lk.qlim,
            vmax=lk.vmax,
            amax=lk.amax,
            jmax=lk.jmax,
        )
        for lk, (a, alpha) in zip(links, shifted, strict=True)
    ]
    return DHRobot(
        new_links,
        convention=convention,
        name=robot.name,
        base=base,
        tool=tool,
        source=robot.source,
    )
