"""Rigid-body helpers: pose errors, orthonormalization, quaternions, random poses.

A thin layer over :mod:`scipy.spatial.transform`.  Owns the *definitions* the
rest of the sandbox measures with: the position error is a Euclidean distance
in metres and the rotation error is the angle of the relative rotation in
radians (the norm of the log map), so "1e-10 rad" means the same thing in IK,
comparisons and lessons.

Quaternions are always named by their order: ``quat_xyzw`` (PyBullet, scipy)
or ``quat_wxyz`` (pytransform3d), never ``q`` (a joint vector).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

from sandbox._checks import check_rng
from sandbox.errors import ShapeError

__all__ = [
    "rotation_angle",
    "distance",
    "pose_error",
    "pose_error_vector",
    "orthonormalize",
    "rotation_drift",
    "quat_xyzw_from_matrix",
    "matrix_from_quat_xyzw",
    "pose_from_xyz_quat_xyzw",
    "invert_pose",
    "rpy_from_matrix",
    "random_rotation",
    "check_pose",
    "ORTHONORMAL_ATOL",
]

#: How far a rotation may be from orthonormal (max |R^T R - I|) before it is an
#: error: loose enough for values printed with 9 digits, tight enough to catch
#: a matrix assembled from wrong entries.
ORTHONORMAL_ATOL = 1e-6


# -- the input gate of poses ------------------------------------------------------
def check_pose(
    T: npt.ArrayLike, name: str = "T", strict: bool = True
) -> npt.NDArray[np.float64]:
    """Return ``T`` as a float64 homogeneous transform of shape ``(..., 4, 4)``.

    Parameters
    ----------
    strict : bool
        If True (default) a rotation that is not orthonormal (to
        :data:`ORTHONORMAL_ATOL`) or a last row other than ``[0, 0, 0, 1]``
        raises; if False it warns.
    """
    arr = _poses(T, name)
    if not np.all(np.isfinite(arr)):
        raise ShapeError(f"{name} must be finite, got NaN or inf")
    R = arr[..., :3, :3]
    ortho = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max(initial=0.0)
    det_ok = np.all(np.linalg.det(R) > 0) if R.size else True
    row_err = np.abs(arr[..., 3, :] - [0.0, 0.0, 0.0, 1.0]).max(initial=0.0)
    problems = []
    if ortho > ORTHONORMAL_ATOL:
        problems.append(
            f"its rotation is not orthonormal (max |R^T R - I| = {ortho:.3g})"
        )
    elif not det_ok:
        problems.append("its rotation has det -1 (a reflection)")
    if row_err > ORTHONORMAL_ATOL:
        problems.append("its last row is not [0, 0, 0, 1]")
    if problems:
        msg = f"{name} is not a rigid transform: " + " and ".join(problems)
        if strict:
            raise ShapeError(msg + ". Use sandbox.spatial.orthonormalize to repair it.")
        warnings.warn(msg, stacklevel=3)
    return arr


def _finite(x: npt.ArrayLike, name: str) -> npt.NDArray[np.float64]:
    """``x`` as float64, finite (NaN or inf would make scipy/LAPACK fail late)."""
    arr = np.asarray(x, dtype=np.float64)
    if not np.all(np.isfinite(arr)):
        raise ShapeError(f"{name} must be finite, got NaN or inf")
    return arr


def _poses(T: npt.ArrayLike, name: str) -> npt.NDArray[np.float64]:
    """``T`` as float64 of shape (..., 4, 4) (a cheap shape gate, no rigidity test)."""
    try:
        arr = np.asarray(T, dtype=np.float64)
    except (TypeError, ValueError):
        raise ShapeError(f"{name} must be a 4x4 array of numbers, got {T!r}") from None
    if arr.ndim < 2 or arr.shape[-2:] != (4, 4):
        raise ShapeError(f"{name} needs shape (..., 4, 4), got {arr.shape}")
    return arr


def rotation_angle(R: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Angle [rad] of rotation matrices, shape (...,), accurate near 0 and pi.

    Uses ``atan2(|vee(R - R^T)| / 2, (trace R - 1) / 2)`` rather than
    ``arccos((trace - 1) / 2)``, which loses half its digits near 0: for an
    angle of 1e-9 rad the arccos form returns 0 or 2.1e-8.
    """
    R = np.asarray(R, dtype=np.float64)
    skew = np.stack(
        [
            R[..., 2, 1] - R[..., 1, 2],
            R[..., 0, 2] - R[..., 2, 0],
            R[..., 1, 0] - R[..., 0, 1],
        ],
        axis=-1,
    )
    sin = 0.5 * np.linalg.norm(skew, axis=-1)
    cos = 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0)
    return np.arctan2(sin, cos)


def distance(a: npt.ArrayLike, b: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Euclidean distance of 3-vectors, shape (...,), without overflow.

    ``hypot`` scales before squaring, so a target typed in the wrong unit
    (1e300 m) gives a huge distance rather than an overflow to inf.
    """
    v = np.asarray(a, dtype=np.float64) - np.asarray(b, dtype=np.float64)
    return np.hypot(np.hypot(v[..., 0], v[..., 1]), v[..., 2])


def pose_error(
    T: npt.ArrayLike, T_target: npt.ArrayLike
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Position [m] and rotation [rad] error between poses, each shape (...,).

    Examples
    --------
    >>> import numpy as np
    >>> T = np.eye(4); T[0, 3] = 0.003
    >>> [float(e) for e in pose_error(T, np.eye(4))]
    [0.003, 0.0]
    """
    T = _poses(T, "T")
    T_target = _poses(T_target, "T_target")
    pos = distance(T[..., :3, 3], T_target[..., :3, 3])
    R_rel = np.swapaxes(T[..., :3, :3], -1, -2) @ T_target[..., :3, :3]
    return pos, rotation_angle(R_rel)


def pose_error_vector(
    T: npt.ArrayLike, T_target: npt.ArrayLike
) -> npt.NDArray[np.float64]:
    """Twist-like error ``[dp; w]`` that takes ``T`` to ``T_target``, shape (..., 6).

    ``dp`` is the position difference [m] and ``w`` the rotation vector [rad]
    of ``R_target R^T``, both in the world frame, so that for a small step
    ``J @ dq ~ pose_error_vector(fkine(q), T_target)`` (the log map used by
    Newton / Levenberg-Marquardt IK).
    """
    T = _poses(T, "T")
    T_target = _poses(T_target, "T_target")
    dp = T_target[..., :3, 3] - T[..., :3, 3]
    R_err = T_target[..., :3, :3] @ np.swapaxes(T[..., :3, :3], -1, -2)
    flat = R_err.reshape(-1, 3, 3)
    w = Rotation.from_matrix(flat).as_rotvec().reshape(R_err.shape[:-2] + (3,))
    return np.concatenate([dp, w], axis=-1)


def orthonormalize(R: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """The nearest rotation matrix (Frobenius norm), shape of ``R``.

    Through the SVD ``R = U S V^T`` the nearest orthogonal matrix is ``U V^T``
    (the orthogonal polar factor).  If that has det = -1 (a reflection: the
    input was closer to a mirror image than to any rotation) the singular
    vector of the smallest singular value is flipped, which gives the nearest
    matrix with det = +1.  Gram-Schmidt, by contrast, favours the first column
    and is not the nearest rotation.

    Examples
    --------
    >>> import numpy as np
    >>> R = orthonormalize(np.eye(3) + 1e-3)
    >>> bool(np.allclose(R.T @ R, np.eye(3)))
    True
    """
    R = _finite(R, "R")
    U, _, Vt = np.linalg.svd(R)
    det = np.linalg.det(U @ Vt)
    D = np.ones(R.shape[:-2] + (3,))
    D[..., 2] = np.sign(det) + (det == 0)
    return (U * D[..., None, :]) @ Vt


def rotation_drift(R: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """How far ``R`` is from orthonormal: ``max |R^T R - I|``, shape (...,)."""
    R = np.asarray(R, dtype=np.float64)
    return np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max(axis=(-2, -1))


def quat_xyzw_from_matrix(R: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Rotation matrices (..., 3, 3) -> unit quaternions (..., 4), order x, y, z, w."""
    R = _finite(R, "R")
    try:
        quat = Rotation.from_matrix(R.reshape(-1, 3, 3)).as_quat()
    except ValueError as exc:  # scipy: a null or left-handed frame
        raise ShapeError(f"R is not a rotation matrix: {exc}".split("\n")[0]) from None
    return quat.reshape(R.shape[:-2] + (4,))


def matrix_from_quat_xyzw(quat_xyzw: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Quaternions (..., 4) in x, y, z, w order -> rotation matrices (..., 3, 3)."""
    quat = _finite(quat_xyzw, "quat_xyzw")
    if quat.shape[-1:] != (4,) or np.any(np.linalg.norm(quat, axis=-1) == 0):
        raise ShapeError(
            f"quat_xyzw needs shape (..., 4) and a nonzero norm, got shape {quat.shape}"
        )
    R = Rotation.from_quat(quat.reshape(-1, 4)).as_matrix()
    return R.reshape(quat.shape[:-1] + (3, 3))


def pose_from_xyz_quat_xyzw(
    xyz: npt.ArrayLike, quat_xyzw: npt.ArrayLike
) -> npt.NDArray[np.float64]:
    """Homogeneous transforms (..., 4, 4) from positions [m] and xyzw quaternions."""
    xyz = np.asarray(xyz, dtype=np.float64)
    R = matrix_from_quat_xyzw(quat_xyzw)
    T = np.zeros(R.shape[:-2] + (4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = xyz
    T[..., 3, 3] = 1.0
    return T


def invert_pose(T: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Inverse of rigid transforms, (..., 4, 4): ``T_b_a`` from ``T_a_b``.

    Uses the rigid structure, ``[R t; 0 1]^-1 = [R^T -R^T t; 0 1]``, which is
    exact where ``np.linalg.inv`` only approximates it.

    Examples
    --------
    >>> T = pose_from_xyz_quat_xyzw([0.1, 0.2, 0.3], [0.0, 0.0, 1.0, 0.0])
    >>> bool(np.allclose(invert_pose(T) @ T, np.eye(4)))
    True
    """
    T = np.asarray(T, dtype=np.float64)
    R_t = np.swapaxes(T[..., :3, :3], -1, -2)
    out = np.zeros(T.shape)
    out[..., :3, :3] = R_t
    out[..., :3, 3] = -(R_t @ T[..., :3, 3, None])[..., 0]
    out[..., 3, 3] = 1.0
    return out


def random_rotation(
    rng: np.random.Generator | int | None = None, size: int | None = None
) -> npt.NDArray[np.float64]:
    """Uniformly distributed rotation matrices, shape (3, 3) or (size, 3, 3).

    ``rng`` is a Generator, a seed, or None for a fixed default seed: the
    same call gives the same rotations in any process (docs/conventions.md,
    "Randomness and reproducibility").
    """
    return Rotation.random(size, random_state=check_rng(rng)).as_matrix()


#: cos(pitch) below which :func:`rpy_from_matrix` treats a rotation as gimbal
#: locked: far above rounding noise (1e-16), far below any pitch a user means
#: as different from +-pi/2 (1e-12 rad away).
_GIMBAL_LOCK_COS = 1e-12


def rpy_from_matrix(R: npt.ArrayLike) -> tuple[float, float, float]:
    """Roll, pitch, yaw of a rotation, URDF convention ``R = Rz(y) Ry(p) Rx(r)``.

    Parameters
    ----------
    R : array_like, shape (3, 3)
        A rotation matrix.

    Returns
    -------
    rpy : tuple of three floats
        Fixed-axis x-y-z angles [rad].

    Notes
    -----
    Yaw comes from the first column, then roll and pitch from
    ``M = Rz(-yaw) R = Ry(p) Rx(r)``.  Because roll and pitch are read *after*
    removing the chosen yaw, the three angles reproduce ``R`` to a few ulps
    even at gimbal lock (pitch = +-pi/2), where scipy's ``as_euler`` warns and
    reading the angles independently loses accuracy.  There, only roll - yaw
    (or roll + yaw) is defined; yaw is set to 0, as scipy does.

    Examples
    --------
    >>> import numpy as np
    >>> R = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
    >>> [round(v, 6) for v in rpy_from_matrix(R)]  # Ry(pi/2): gimbal lock
    [0.0, 1.570796, 0.0]
    """
    R = np.asarray(R, dtype=np.float64)
    # At gimbal lock the first column is +-z and yaw turns about the same axis
    # as roll: take yaw = 0 (as scipy does), not the angle of rounding noise.
    locked = math.hypot(R[0, 0], R[1, 0]) < _GIMBAL_LOCK_COS
    yaw = 0.0 if locked else math.atan2(R[1, 0], R[0, 0])
    cy, sy = math.cos(yaw), math.sin(yaw)
    Rz_t = np.array([[cy, sy, 0.0], [-sy, cy, 0.0], [0.0, 0.0, 1.0]])
    M = Rz_t @ R
    roll = math.atan2(-M[1, 2], M[1, 1])
    pitch = math.atan2(-M[2, 0], M[0, 0])
    return roll + 0.0, pitch + 0.0, yaw + 0.0  # + 0.0: no negative zeros
