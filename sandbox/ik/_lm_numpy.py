"""The Levenberg-Marquardt iteration of numeric IK, on numpy (the reference).

Owns the solver's tuning constants, the call's settings (:class:`_Settings`)
and the iteration of one start of one target, with scalar bookkeeping
(:func:`_lm_leg`); the same iteration over the (target, start) rows of a
batch is in ``sandbox.ik._lm_numpy_batch``, and the order in which a
target's starts run in ``sandbox.ik._lm_schedule``.  Each iteration solves the
normal equations ``(J^T J + lambda I) dq = J^T e``, accepts the step only if
it lowers ``E = |e|^2 / 2``, and adapts ``lambda`` with the gain ratio
(Madsen, Nielsen & Tingleff, *Methods for Non-Linear Least Squares
Problems*, 2004, eq. 2.21 and Algorithm 3.16); the method is described in
full in ``sandbox.ik.numerical``.

Does not own FK, the Jacobian, the pose error or the limit handling
(``sandbox.ik._lm_kernels``, ``_lm_one``), the seed table
(``sandbox.ik._lm_seeds``), the compiled copy of this iteration
(``sandbox.ik._lm_numba``, which must take identical steps, and reads the
constants here), or input checks and results (``sandbox.ik.numerical``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from sandbox.ik._lm_one import (
    _error_one,
    _jac_cols,
    _limit_step_one,
    _pose_one,
    _project_one,
    _spd_solve_one,
)

#: Starting damping [m^2, i.e. units of J^T J] of every start.
LAMBDA0 = 1e-3
#: Smallest factor by which a very good step shrinks the damping (Nielsen's
#: rule uses 1/3).
SHRINK_MIN = 1.0 / 3.0
#: Smallest damping [m^2]: keeps J^T J + lambda I invertible for a redundant
#: arm (rank 6 < n) while leaving Gauss-Newton's quadratic convergence intact.
LAMBDA_MIN = 1e-10
#: Damping above which a start counts as stuck in a local minimum [same unit].
LAMBDA_STUCK = 1e8
#: Largest joint step per iteration [rad or m]: keeps a bad linearization from
#: throwing the arm across the workspace before the damping has adapted.
MAX_STEP = 1.0
#: A start must halve E = |e|^2 / 2 every this many iterations, else it is
#: taken to be stuck in a local minimum and the next start begins.  3 was
#: tried: the 99th percentile of iterations fell (general arms 192 -> 126,
#: built-ins 63 -> 50), but 3 of 1200 general-arm targets went unsolved
#: (none with 5), so 5 stays.
PROGRESS_EVERY = 5
#: Below this E [m^2] (errors of about 1e-4) a start is close and may converge
#: slowly (linearly, near a singular target) without being cut off.
E_CLOSE = 1e-8
#: A close start may run this many times ``max_iter`` before it is given up.
#: Near a singular target the last digits come linearly (E x 0.8 per
#: iteration for the iiwa14 elbow at 2e-3 rad from stretched, which needed
#: about 130 iterations): on 3000 targets with joints at or near 0, 4 left
#: 72 unsolved at 1e-10 and 16 leaves 34 (all within 5e-8 m), with uniform
#: targets unchanged (all solved, same time per target).
CLOSE_ITER_FACTOR = 16


@dataclass(frozen=True)
class _Settings:
    """What the caller asked of the solver (checked by ``sandbox.ik.numerical``).

    ``tol_pos`` [m] and ``tol_rot`` [rad] are the success tolerances,
    ``max_iter`` the iterations per start, ``restarts`` the starts after the
    first, ``parallel`` the starts a batch runs side by side per target.
    """

    tol_pos: float
    tol_rot: float
    max_iter: int
    restarts: int
    parallel: int = 1

    @property
    def tol2(self) -> tuple[float, float]:
        """Squared tolerances on half the errors, as ``E = |e|^2 / 2`` splits."""
        return (0.5 * self.tol_pos) ** 2, (0.5 * self.tol_rot) ** 2


# -- one start of one target, on Python floats ----------------------------------
class _LegState(NamedTuple):
    """Where a start stands: damping, its factor, iterations so far, and E
    at the last progress check (a start the probe ran, continued here)."""

    lam: float
    nu: float
    it: int
    E_check: float


def _lm_leg(kin, target, q, tol2, max_iter, state: _LegState | None = None):
    """LM from q until converged or spent; returns q, E, converged, iterations.

    ``state`` continues a start that already ran (the probe of
    ``sandbox.ik._lm_schedule``): its damping, its iteration count (the
    budget ``max_iter`` and the progress checks count from the start, not
    from here) and its last checked E.  The iterations returned are those of
    this call.

    For one target numpy's cost per call, not the arithmetic, dominates, so
    q, e and the step are Python lists, and numpy does only the normal
    equations: one product ``[J e]^T [J e]`` gives both ``J^T J`` and
    ``g = J^T e``, then one Cholesky solve (``_spd_solve_one``).  The Jacobian is built
    only for accepted steps; a rejected candidate needs just its error.
    """
    n = kin.n
    eye = np.eye(n)
    frames, tool = _pose_one(kin, q)
    e = _error_one(tool, target)
    Jcols = _jac_cols(kin, frames, tool)
    p2, r2 = _sq3(e, 0), _sq3(e, 3)
    E = 0.5 * (p2 + r2)
    lam, nu, it0, E_check = (LAMBDA0, 2.0, 0, E) if state is None else state
    it = it0
    while True:
        if p2 <= tol2[0] and r2 <= tol2[1]:
            return q, E, True, it - it0
        if it >= CLOSE_ITER_FACTOR * max_iter or (it >= max_iter and E > E_CLOSE):
            break
        if lam > LAMBDA_STUCK:
            break
        if it and it % PROGRESS_EVERY == 0:
            if E > 0.5 * E_check and E > E_CLOSE:
                break
            E_check = E
        it += 1
        Je = np.array(Jcols + [e])  # [J e]^T, (n + 1, 6)
        M = Je.dot(Je.T)  # [[J^T J, J^T e], [e^T J, e^T e]]
        JtJ, g_arr = M[:n, :n], M[:n, n]
        h = _spd_solve_one(JtJ + lam * eye, g_arr)
        if kin.any_bounded:
            h = _limit_step_one(kin, q, h, JtJ, g_arr, lam)
        big = max(map(abs, h))
        if big > MAX_STEP:
            h = [hi * (MAX_STEP / big) for hi in h]
        cand = _project_one(kin, [qi + hi for qi, hi in zip(q, h, strict=True)])
        frames, tool = _pose_one(kin, cand)
        ec = _error_one(tool, target)
        p2c, r2c = _sq3(ec, 0), _sq3(ec, 3)
        Ec = 0.5 * (p2c + r2c)
        if Ec < E:
            pred = 0.0
            for ci, qi, gi in zip(cand, q, g_arr.tolist(), strict=True):
                pred += (ci - qi) * (lam * (ci - qi) + gi)
            pred *= 0.5
            rho = (E - Ec) / pred if pred > 0 else 0.0
            lam *= max(SHRINK_MIN, 1.0 - (2.0 * rho - 1.0) ** 3)
            nu = 2.0
            q, e, E, p2, r2 = cand, ec, Ec, p2c, r2c
            Jcols = _jac_cols(kin, frames, tool)
        else:
            lam *= nu
            nu *= 2.0
        lam = max(lam, LAMBDA_MIN)
    return q, E, False, it - it0


def _sq3(v: list[float], i: int) -> float:
    """``v[i]^2 + v[i+1]^2 + v[i+2]^2``, on floats."""
    return v[i] * v[i] + v[i + 1] * v[i + 1] + v[i + 2] * v[i + 2]
