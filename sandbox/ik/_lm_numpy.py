"""The Levenberg-Marquardt iteration of numeric IK, on numpy (the reference).

Owns the solver's tuning constants and the iteration itself: over
(target, start) rows of a batch (:func:`_solve`), one target at a time with
scalar bookkeeping (:func:`_solve_one`), and the phased batch schedule that
combines them (:func:`_solve_phased`).  Each iteration solves the
normal equations ``(J^T J + lambda I) dq = J^T e``, accepts the step only if
it lowers ``E = |e|^2 / 2``, and adapts ``lambda`` with the gain ratio
(Madsen, Nielsen & Tingleff, *Methods for Non-Linear Least Squares
Problems*, 2004, eq. 2.21 and Algorithm 3.16); the method is described in
full in ``sandbox.ik.numerical``.

Does not own FK, the Jacobian, the pose error or the limit handling
(``sandbox.ik._lm_kernels``), the seed table (``sandbox.ik._lm_seeds``), the
compiled copy of this iteration (``sandbox.ik._lm_numba``, which must take
identical steps, and reads the constants here), or input checks and
results (``sandbox.ik.numerical``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from sandbox.ik._lm_kernels import (
    _error_one,
    _fk_jac,
    _fk_jac_cols,
    _jac_cols,
    _jump,
    _jump_one,
    _limit_step_cols,
    _limit_step_one,
    _log_error,
    _log_error_cols,
    _pose_one,
    _project,
    _project_cols,
    _project_one,
    _spd_solve_cols,
    _spd_solve_one,
)
from sandbox.ik._lm_seeds import (
    _listed_starts,
    _Prepared,
    _random_start_one,
    _random_starts,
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
#: Starts every target gets in the first, cheap phase of the batch solver.
FIRST_PHASE_STARTS = 2
#: Iterations per start in that first phase: a start from a good seed
#: converges in about 8; the rest go to the second phase.
FIRST_PHASE_ITER = 15
#: Rows the second phase aims at: enough to amortize numpy's per-call cost,
#: few enough that parallel starts are not wasted work.
TAIL_BATCH_ROWS = 1024
#: Below this many running rows, a batch phase hands its targets on.
TAIL_ROWS = 8
#: Starts run side by side for the few targets left after the first phase.
TAIL_PARALLEL = 8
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


class _Rows:
    """The running (target, start) rows of the batch iteration.

    Every array keeps the row axis last (q (n, r), e (6, r), J (n, 6, r),
    the target's frame columns Ft (4, 3, r)): see the column kernels in
    ``sandbox.ik._lm_kernels``.  ``E = inf`` marks a fresh start, evaluated
    as it is on the next iteration.
    """

    FIELDS = ("tgt", "k", "lam", "nu", "E", "E_check", "it", "jumped")
    COLUMNS = ("q", "e", "J", "g", "Ft")

    def __init__(self, kin, tgt, k, q, Ft):
        rows = len(tgt)
        self.tgt, self.k, self.q, self.Ft = tgt, k, q, Ft
        self.lam = np.full(rows, LAMBDA0)
        self.nu = np.full(rows, 2.0)
        self.E = np.full(rows, np.inf)
        self.E_check = np.full(rows, np.inf)  # E at the last progress check
        self.it = np.zeros(rows, dtype=np.int64)
        self.jumped = np.zeros(rows, dtype=bool)  # continued past a limit yet
        self.e = np.zeros((6, rows))
        self.J = np.zeros((kin.n, 6, rows))
        self.g = np.zeros((kin.n, rows))

    def keep(self, sel: npt.NDArray[np.intp]) -> None:
        for name in self.FIELDS:
            setattr(self, name, getattr(self, name)[sel])
        for name in self.COLUMNS:
            setattr(self, name, getattr(self, name)[..., sel])


def _accept(kin, rows, cand, tol_p2, tol_r2):
    """Evaluate the candidates; keep those that lower E and adapt the damping.

    Returns the rows that converged.  Fresh starts (E = inf) are always
    accepted and get the starting damping.
    """
    fresh = np.isinf(rows.E)
    Fc, Jc = _fk_jac_cols(kin, cand)
    ec = _log_error_cols(Fc, rows.Ft)
    p2 = np.einsum("ij,ij->j", ec[:3], ec[:3])
    r2 = np.einsum("ij,ij->j", ec[3:], ec[3:])
    Ec = 0.5 * (p2 + r2)
    accept = Ec < rows.E
    # gain ratio: actual / predicted decrease (Madsen et al. eq. 2.21)
    h = cand - rows.q
    pred = 0.5 * np.einsum("ij,ij->j", h, rows.lam * h + rows.g)
    ok = (pred > 0) & ~fresh
    rho = np.divide(rows.E - Ec, pred, out=np.zeros(len(Ec)), where=ok)
    shrink = np.maximum(SHRINK_MIN, 1.0 - (2.0 * rho - 1.0) ** 3)
    lam = np.where(accept, rows.lam * shrink, rows.lam * rows.nu)
    rows.lam = np.where(fresh, LAMBDA0, np.maximum(lam, LAMBDA_MIN))
    rows.nu = np.where(accept, 2.0, 2.0 * rows.nu)
    rows.q = np.where(accept, cand, rows.q)
    rows.e = np.where(accept, ec, rows.e)
    rows.J = np.where(accept, Jc, rows.J)
    rows.E = np.where(accept, Ec, rows.E)
    rows.it += ~fresh
    if fresh.any():
        rows.E_check = np.where(fresh, rows.E, rows.E_check)
    # a rejected row kept its old, unconverged error
    return accept & (p2 <= tol_p2) & (r2 <= tol_r2)


def _spent(rows, max_iter):
    """Rows whose start is over: out of iterations, stuck (damping huge), or
    not halving E every PROGRESS_EVERY iterations (a local minimum)."""
    check = (rows.it % PROGRESS_EVERY == 0) & (rows.it > 0)
    slow = check & (rows.E > 0.5 * rows.E_check) & (rows.E > E_CLOSE)
    rows.E_check = np.where(check, rows.E, rows.E_check)
    close = rows.E <= E_CLOSE
    out_of_iter = (rows.it >= max_iter) & ~close
    out_of_iter |= rows.it >= CLOSE_ITER_FACTOR * max_iter
    return out_of_iter | (rows.lam > LAMBDA_STUCK) | slow


def _step(kin, rows):
    """The damped, limit-respecting LM candidate of every row (fresh rows:
    their start as it is)."""
    J, e, q, n = rows.J, rows.e, rows.q, kin.n
    rows.g = np.einsum("ikj,kj->ij", J, e)
    H = np.einsum("ikj,lkj->ilj", J, J)
    H.reshape(n * n, -1)[:: n + 1] += rows.lam  # the diagonal, as a view
    h = _spd_solve_cols(H, rows.g)
    if kin.any_bounded:
        h = _limit_step_cols(kin, q, h, J, e, rows.lam)
    big = np.abs(h).max(axis=0)
    h = h * (MAX_STEP / np.maximum(big, MAX_STEP))  # at most MAX_STEP
    cand = _project_cols(kin, q + h)
    fresh = np.isinf(rows.E)
    if fresh.any():
        np.copyto(cand, q, where=fresh)
    return cand


class _Best:
    """Per target: the best q and E so far, done, iterations, starts used."""

    def __init__(self, first_q):
        m = len(first_q)
        self.q = first_q.copy()
        self.E = np.full(m, np.inf)
        self.done = np.zeros(m, dtype=bool)
        self.iters = np.zeros(m, dtype=np.int64)
        self.used = np.zeros(m, dtype=np.int64)

    def offer(self, tgt, E, q):
        """Keep the lower E per target (rows ``tgt`` with E, q (n, r))."""
        order = np.argsort(-E)  # the lowest E is written last
        better = E[order] < self.E[tgt[order]]
        sel = order[better]
        self.E[tgt[sel]] = E[sel]
        self.q[tgt[sel]] = q[:, sel].T


#: A start's first step counts as taken whole when it is cut by less [rad, m].
SCREEN_UNCUT = 1e-9


def _screen(prep: _Prepared, Tt, listed):
    """The listed starts (m, k, n) with entries 1.. of each target reordered.

    When a target's first start fails, the rest of its nearest seeds are
    tried in order of how much their first damped Gauss-Newton step
    (damping :data:`LAMBDA0`) is cut, by :data:`MAX_STEP` or by the limits
    (:func:`_project`); within :data:`SCREEN_UNCUT`, in their listed order.
    A seed whose first step is taken whole is in the linear range of its
    solution and clear of the limits.  Measured by running every one of the
    16 nearest seeds of 2400 targets on 12 general arms: iterations until
    the first start that solves, mean 28.9 / 28.2 on the two halves before
    and 24.9 / 25.0 after, 99th percentile 185 / 213 before, 156 / 156 after.
    One FK and Jacobian per seed, for targets that need a second start only;
    :func:`numpy.linalg.solve` per seed, so a row's order does not depend on
    the other rows.
    """
    m, k, n = listed.shape
    if k <= 2:
        return listed
    kin = prep.kin
    S = listed[:, 1:].reshape(-1, n)
    T, J = _fk_jac(kin, S)
    e = _log_error(T, np.repeat(Tt, k - 1, axis=0))
    H = np.einsum("rki,rkj->rij", J, J)
    H[:, np.arange(n), np.arange(n)] += LAMBDA0
    h = np.linalg.solve(H, np.einsum("rki,rk->ri", J, e)[..., None])[..., 0]
    h = h * (MAX_STEP / np.maximum(np.abs(h).max(axis=1), MAX_STEP))[:, None]
    cut = np.abs(_project(kin, S + h) - S - h).max(axis=1).reshape(m, k - 1)
    order = np.argsort(np.where(cut <= SCREEN_UNCUT, 0.0, cut), axis=1, kind="stable")
    rest = np.take_along_axis(listed[:, 1:], order[:, :, None], axis=1)
    return np.concatenate([listed[:, :1], rest], axis=1)


def _solve(
    prep: _Prepared,
    Tt: npt.NDArray[np.float64],
    q0: npt.NDArray[np.float64] | None,
    keys: npt.NDArray[np.uint64],
    settings: _Settings,
    *,
    first_start: int = 0,
    stop_below: int = 0,
    resume: npt.NDArray[np.float64] | None = None,
) -> tuple[
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.bool_],
    npt.NDArray[np.int64],
    npt.NDArray[np.int64],
]:
    """LM over (target, start) rows.

    ``Tt`` (m, 4, 4) are trusted targets, ``keys`` (m,) their random-start
    keys.  Each target runs starts ``first_start .. restarts`` of its start
    list (``sandbox.ik._lm_seeds``), ``settings.parallel`` at a time, and is finished
    by the first start that meets both tolerances.  A start that stalls with
    a joint held at a limit is continued once from that joint's other limit
    (``_jump``).  With ``stop_below``, the loop returns as soon as fewer rows
    are running (a nearly empty batch costs as much per iteration as a full
    one); the running rows' current q then counts as their target's best.
    With ``resume`` (m, n), start ``first_start`` is replaced by it (a
    target's best point from an earlier phase, continued).

    Returns the best q (m, n), its E, converged (m,), iterations (m,) and the
    number of starts used (m,), counted from the start of the list.
    """
    kin = prep.kin
    m = Tt.shape[0]
    n_starts = 1 + settings.restarts
    listed = _screen(prep, Tt, _listed_starts(prep, Tt, q0, n_starts))
    best = _Best(listed[:, 0] if resume is None else resume)

    def start_q(tgt, k):
        out = np.empty((len(tgt), kin.n))
        inside = k < listed.shape[1]
        out[inside] = listed[tgt[inside], k[inside]]
        if (~inside).any():
            out[~inside] = _random_starts(kin, keys[tgt[~inside]], k[~inside])
        return out

    # Row slot j of a target takes starts first + j, first + j + p, ...
    p = max(1, min(settings.parallel, n_starts - first_start))
    tgt = np.repeat(np.arange(m), p)
    k = first_start + np.tile(np.arange(p), m)
    tgt, k = tgt[k < n_starts], k[k < n_starts]
    np.maximum.at(best.used, tgt, k + 1)
    Ft = np.ascontiguousarray(Tt[:, :3, :].transpose(2, 1, 0))[..., tgt]
    q = start_q(tgt, k)
    if resume is not None:
        slot0 = k == first_start
        q[slot0] = resume[tgt[slot0]]
    rows = _Rows(kin, tgt, k, q.T, Ft)
    cand = rows.q.copy()
    tol_p2, tol_r2 = settings.tol2
    while len(rows.tgt):
        conv = _accept(kin, rows, cand, tol_p2, tol_r2)
        if conv.any():
            best.done[rows.tgt[conv]] = True
            best.q[rows.tgt[conv]] = rows.q[:, conv].T
            best.E[rows.tgt[conv]] = rows.E[conv]
        spent = _spent(rows, settings.max_iter) & ~conv
        finished = best.done[rows.tgt]
        if (spent | finished).any() and not _retire(
            kin, rows, best, spent, finished,
            n_starts=n_starts, p=p, start_q=start_q, stop_below=stop_below,
        ):  # fmt: skip
            break
        cand = _step(kin, rows)
    return best.q, best.E, best.done, best.iters, best.used


def _retire(kin, rows, best, spent, finished, *, n_starts, p, start_q, stop_below):
    """Retire finished rows; continue or replace spent ones.  False when the
    loop should end (no row left, or fewer than ``stop_below``).

    A spent start with a joint held at a limit is continued once from the
    other limit (``_jump``); otherwise its row takes the target's next start
    (p further on), if any is left.
    """
    spent = spent & ~finished
    leaving = spent | finished
    np.add.at(best.iters, rows.tgt[leaving], rows.it[leaving])
    best.offer(rows.tgt[spent], rows.E[spent], rows.q[:, spent])
    jump = np.zeros_like(spent)
    jq = rows.q
    if kin.any_bounded and spent.any():
        jq = _jump(kin, rows.q.T).T
        jump = spent & ~rows.jumped & np.any(jq != rows.q, axis=0)
    new = spent & ~jump
    rows.k = np.where(new, rows.k + p, rows.k)
    sel = np.flatnonzero(~finished & (rows.k < n_starts))
    rows.keep(sel)
    jump, new, jq = jump[sel], new[sel], jq[:, sel]
    if not len(rows.tgt):
        return False
    if len(rows.tgt) < stop_below:
        run = ~(jump | new)  # rows still running: their q counts as best
        np.add.at(best.iters, rows.tgt[run], rows.it[run])
        best.offer(rows.tgt[run], rows.E[run], rows.q[:, run])
        return False
    if jump.any():
        rows.q[:, jump] = jq[:, jump]
        rows.jumped |= jump
    if new.any():
        np.maximum.at(best.used, rows.tgt[new], rows.k[new] + 1)
        rows.q[:, new] = start_q(rows.tgt[new], rows.k[new]).T
        rows.jumped[new] = False
    restart = new | jump
    rows.E[restart], rows.it[restart] = np.inf, 0
    return True


# -- one target: the same method on Python floats ------------------------------
def _solve_one(
    prep: _Prepared,
    Tt: npt.NDArray[np.float64],
    q0: npt.NDArray[np.float64] | None,
    key: np.uint64,
    settings: _Settings,
    *,
    first_start: int = 0,
    resume: npt.NDArray[np.float64] | None = None,
) -> tuple[npt.NDArray[np.float64], bool, int, int]:
    """One target, starts one after another; returns q, converged, iterations, starts.

    The same Levenberg-Marquardt iteration as :func:`_solve` (read that one
    first), over the same start list from ``first_start`` on (``resume``
    first, if given: an earlier phase's best point, continued).  A start that
    stalls with a joint held at a limit is continued once from the other
    limit (``_jump_one``).  The starts count includes ``resume``.
    """
    kin = prep.kin
    n_starts = 1 + settings.restarts
    listed = _listed_starts(prep, Tt[None], None if q0 is None else q0[None], n_starts)
    if first_start > 0:
        listed = _screen(prep, Tt[None], listed)
    target = Tt[:3].ravel().tolist()
    tol2, max_iter = settings.tol2, settings.max_iter
    best_q = (listed[0, 0] if resume is None else resume).tolist()
    best_E = math.inf
    total = 0
    extra = 0 if resume is None else 1
    for start in range(first_start - extra, n_starts):
        if start == 1 and first_start == 0:  # the first start failed
            listed = _screen(prep, Tt[None], listed)
        if resume is not None and start < first_start:
            q = resume.tolist()
        elif start < listed.shape[1]:
            q = listed[0, start].tolist()
        else:
            q = _random_start_one(kin, int(key), start)
        for leg in range(2):
            q, E, conv, it = _lm_leg(kin, target, q, tol2, max_iter)
            total += it
            if conv:
                return np.array(q), True, total, start + 1 - first_start + extra
            if E < best_E:
                best_q, best_E = q, E
            jumped = _jump_one(kin, q) if leg == 0 and kin.any_bounded else None
            if jumped is None:
                break
            q = jumped
    return np.array(best_q), False, total, max(0, n_starts - first_start) + extra


def _lm_leg(kin, target, q, tol2, max_iter):
    """LM from q until converged or spent; returns q, E, converged, iterations.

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
    lam, nu, E_check = LAMBDA0, 2.0, E
    it = 0
    while True:
        if p2 <= tol2[0] and r2 <= tol2[1]:
            return q, E, True, it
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
    return q, E, False, it


def _sq3(v: list[float], i: int) -> float:
    """``v[i]^2 + v[i+1]^2 + v[i+2]^2``, on floats."""
    return v[i] * v[i] + v[i + 1] * v[i + 1] + v[i + 2] * v[i + 2]


def _solve_phased(prep, Tt, q0, keys, settings):
    """Cheap first starts for all targets, then many starts side by side.

    Most targets are solved by one of their first starts.  The rest would run
    their restarts one after another in a nearly empty batch, where each
    iteration costs as much as in a full one; so the second phase runs
    :data:`TAIL_PARALLEL` starts at a time per target, and the last
    :data:`TAIL_ROWS` or so targets finish in the one-target solver.  Each
    phase goes on down the same start list, first continuing from where the
    previous phase left the target.
    """
    first = min(settings.restarts, FIRST_PHASE_STARTS - 1)
    cheap = replace(
        settings, max_iter=min(settings.max_iter, FIRST_PHASE_ITER), restarts=first
    )
    q, E, done, iters, used = _solve(prep, Tt, q0, keys, cheap, stop_below=TAIL_ROWS)
    left = np.flatnonzero(~done)
    if len(left) > TAIL_ROWS and settings.restarts > first:
        # side by side only as far as the batch stays about TAIL_BATCH_ROWS wide
        p2 = int(np.clip(TAIL_BATCH_ROWS // len(left), 1, TAIL_PARALLEL))
        wide = replace(settings, parallel=max(p2, settings.parallel))
        q2, E2, d2, i2, u2 = _solve(
            prep, Tt[left], None if q0 is None else q0[left], keys[left], wide,
            first_start=first, stop_below=TAIL_ROWS, resume=q[left],
        )  # fmt: skip
        better = d2 | (E2 < E[left])
        q[left[better]] = q2[better]
        done[left] = d2
        iters[left] += i2
        used[left] = np.maximum(used[left], u2)
        left = left[~d2]
    for i in left:
        qi, ok, it, starts = _solve_one(
            prep, Tt[i], None if q0 is None else q0[i], keys[i], settings,
            first_start=int(used[i]), resume=q[i],
        )  # fmt: skip
        q[i], done[i] = qi, ok
        iters[i] += it
        used[i] += starts
    return q, done, iters, used
