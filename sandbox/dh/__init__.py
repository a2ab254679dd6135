"""The arm model: DH links, the SDH and MDH link transforms, FK and Jacobian.

Owns the mathematics of a serial chain described by a Denavit-Hartenberg
table.  Does not own reading files (``sandbox.tables``), IK (``sandbox.ik``),
PyBullet (``sandbox.bullet``) or plotting (``sandbox.plot``).

Conventions (``docs/conventions.md`` has the whole page):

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
at q = 0 (MATLAB's ``offset``).  A joint with ``flip=True`` moves the other
way: ``-q_i + theta_i`` and ``-q_i + d_i`` (Corke's toolboxes and
roboticstoolbox-python define ``flip`` so).  Everything is in metres and
radians.

Inside the package (no module imports one that imports it back):
``_links`` (the :class:`LinkTable`, a leaf) <- ``_chain`` (the numpy batch
chain) <- ``_numba`` (its compiled twin) <- ``_model`` (:class:`DHLink`,
:class:`DHRobot`, their gates :func:`check_robot` and :func:`check_q`, and
:func:`fkine`, :func:`fkine_all`, :func:`jacobian`) <- this face (the link
transforms, the textbook chain, :func:`convert`).  Other packages' fast paths
take ``robot.table`` and the chain helpers re-exported here
(:func:`frames_single`, :func:`tool_single`, :func:`as_matrix`,
:func:`cos_sin`), never the private modules.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from sandbox._checks import check_rng
from sandbox.dh import _chain

# Re-exported for the rest of the sandbox (``as`` marks them; not in __all__):
# the chain helpers the IK kernels share with FK, the model's constants.
from sandbox.dh._chain import as_matrix as as_matrix
from sandbox.dh._chain import cos_sin as cos_sin
from sandbox.dh._chain import frames_single as frames_single
from sandbox.dh._chain import tool_single as tool_single
from sandbox.dh._links import LinkTable
from sandbox.dh._links import link_table as link_table
from sandbox.dh._model import CONVENTIONS as CONVENTIONS
from sandbox.dh._model import DEFAULT_QLIM as DEFAULT_QLIM
from sandbox.dh._model import JOINT_KINDS as JOINT_KINDS
from sandbox.dh._model import (
    Convention,
    DHLink,
    DHRobot,
    check_q,
    check_robot,
    fkine,
    fkine_all,
    jacobian,
)
from sandbox.dh._model import JointKind as JointKind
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
    "check_robot",
    "check_q",
    "LinkTable",
]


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
    table = robot.table
    theta, d = _chain.joint_values(table, q)
    return _LINK_TRANSFORM[robot.convention](table.a, table.alpha, d, theta)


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

    Parameters
    ----------
    robot : DHRobot
    rng : Generator, int or None
        Random source or seed; None means a fixed default seed, so
        ``random_q(robot)`` gives the same vector every time, in any process
        (docs/conventions.md, "Randomness and reproducibility").  Pass a
        Generator to draw a fresh vector on each call.
    size : int or tuple of int, optional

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
            flip=lk.flip,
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
