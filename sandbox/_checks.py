"""Input gates: the only place where public arguments are cleaned and checked.

Each ``check_*`` returns a clean float64 value or raises a precise
:class:`~sandbox.errors.ShapeError` (also a ``ValueError``).  Inner functions
trust what these return.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from sandbox.errors import SandboxError, ShapeError, TableError

if TYPE_CHECKING:
    from sandbox.dh import DHRobot

#: How far a rotation may be from orthonormal (max |R^T R - I|) before it is an
#: error: loose enough for values printed with 9 digits, tight enough to catch
#: a matrix assembled from wrong entries.
ORTHONORMAL_ATOL = 1e-6


def check_robot(robot: Any, name: str = "robot") -> DHRobot:
    """Return ``robot`` if it is a :class:`~sandbox.dh.DHRobot`, else raise.

    Raises
    ------
    TableError
        A name, a path or a list of links was given instead of a robot.
    """
    from sandbox.dh import DHRobot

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
    robot: DHRobot, q: npt.ArrayLike, name: str = "q"
) -> npt.NDArray[np.float64]:
    """Return ``q`` as a float64 array of shape ``(..., robot.n)``.

    Raises
    ------
    ShapeError
        When the last axis is not ``robot.n`` long or a value is not finite.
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
    # One configuration: a Python-level check is 1 us cheaper than numpy's.
    finite = (
        all(map(math.isfinite, arr.tolist()))
        if arr.ndim == 1
        else bool(np.isfinite(arr).all())
    )
    if not finite:
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise ShapeError(
            f"{name} for {robot.name or 'the robot'!r} must be finite, got "
            f"{float(arr[tuple(bad)])!r} at index {tuple(int(i) for i in bad)}"
        )
    return arr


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
    try:
        arr = np.asarray(T, dtype=np.float64)
    except (TypeError, ValueError):
        raise ShapeError(f"{name} must be a 4x4 array of numbers, got {T!r}") from None
    if arr.ndim < 2 or arr.shape[-2:] != (4, 4):
        raise ShapeError(f"{name} needs shape (..., 4, 4), got {arr.shape}")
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


#: The seed a function that draws random numbers uses when no ``rng`` is
#: given: the same call gives the same numbers, in any process
#: (docs/conventions.md, "Randomness and reproducibility").
DEFAULT_SEED = 0


def check_rng(rng: np.random.Generator | int | None) -> np.random.Generator:
    """Return a ``numpy.random.Generator`` from a generator, a seed or None.

    None means :data:`DEFAULT_SEED`, never fresh entropy: a function's
    result depends only on its arguments.  A Generator is used as it is
    (its state advances); a seed starts a new one.
    """
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is None:
        return np.random.default_rng(DEFAULT_SEED)
    if isinstance(rng, (int, np.integer)) and not isinstance(rng, bool):
        return np.random.default_rng(rng)
    raise SandboxError(
        f"rng must be a numpy Generator, an int seed or None, got {rng!r}"
    )


def check_out_dir(path: str | Path) -> Path:
    """Return ``path`` as a directory that exists (created if needed)."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise SandboxError(f"output folder {str(out)!r} exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    return out
