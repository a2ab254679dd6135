"""The result of a numeric IK solve: failure is data, never an exception or NaN."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

__all__ = ["IKResult"]


@dataclass(frozen=True)
class IKResult:
    """Outcome of one IK solve.

    Attributes
    ----------
    q : ndarray, shape (n,)
        Best joint vector found (rad, m); finite even on failure.
    success : bool
        True when both errors are within the requested tolerances.
    pos_err : float
        Position error of ``fkine(q)`` from the target [m].
    rot_err : float
        Rotation error (angle of the relative rotation) [rad].
    iterations : int
        Iterations used, summed over restarts.
    reason : str
        Empty on success; otherwise why it failed, for people
        (``"target 0.31 m beyond reach"``).
    """

    q: npt.NDArray[np.float64]
    success: bool
    pos_err: float
    rot_err: float
    iterations: int = 0
    reason: str = ""
