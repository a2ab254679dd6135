"""The Levenberg-Marquardt iteration of numeric IK over the rows of a batch.

Owns the iteration over (target, start) rows (:func:`_solve`: every array
with the row axis last, one numpy call per step serving every row) and the
few-step probe of one target's starts (:func:`_probe`).  The schedules that
call them are in ``sandbox.ik._lm_schedule``; the method and its constants
in ``sandbox.ik._lm_numpy``; the column kernels in ``sandbox.ik._lm_columns``.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from sandbox.ik._lm_columns import (
    _diagonal,
    _fk_jac_cols,
    _limit_step_cols,
    _log_error_cols,
    _project_cols,
    _spd_solve_cols,
)
from sandbox.ik._lm_kernels import _jump
from sandbox.ik._lm_numpy import (
    CLOSE_ITER_FACTOR,
    E_CLOSE,
    LAMBDA0,
    LAMBDA_MIN,
    LAMBDA_STUCK,
    MAX_STEP,
    PROGRESS_EVERY,
    SHRINK_MIN,
    _LegState,
    _Settings,
)
from sandbox.ik._lm_seeds import _listed_starts, _Prepared, _random_starts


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
    Fc, Jc = _fk_jac_cols(kin, cand)
    ec = _log_error_cols(Fc, rows.Ft)
    halves = ec.reshape(2, 3, -1)
    p2, r2 = np.einsum("kij,kij->kj", halves, halves)  # |e_p|^2 and |e_r|^2
    Ec = 0.5 * (p2 + r2)
    accept = Ec < rows.E
    # gain ratio: actual / predicted decrease (Madsen et al. eq. 2.21)
    h = cand - rows.q
    pred = 0.5 * np.einsum("ij,ij->j", h, rows.lam * h + rows.g)
    fresh = np.isinf(rows.E)
    any_fresh = fresh.any()  # only on a restart: skip its updates otherwise
    ok = (pred > 0) & ~fresh if any_fresh else pred > 0
    rho = np.divide(rows.E - Ec, pred, out=np.zeros(len(Ec)), where=ok)
    shrink = np.maximum(SHRINK_MIN, 1.0 - (2.0 * rho - 1.0) ** 3)
    lam = np.where(accept, rows.lam * shrink, rows.lam * rows.nu)
    rows.lam = np.maximum(lam, LAMBDA_MIN)
    rows.nu = np.where(accept, 2.0, 2.0 * rows.nu)
    rows.q = np.where(accept, cand, rows.q)
    rows.e = np.where(accept, ec, rows.e)
    rows.J = np.where(accept, Jc, rows.J)
    rows.E = np.where(accept, Ec, rows.E)
    if any_fresh:
        rows.lam[fresh] = LAMBDA0
        rows.it += ~fresh
        rows.E_check = np.where(fresh, rows.E, rows.E_check)
    else:
        rows.it += 1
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
    J, e, q = rows.J, rows.e, rows.q
    rows.g = np.einsum("ikj,kj->ij", J, e)
    H = np.einsum("ikj,lkj->ilj", J, J)
    _diagonal(H)[...] += rows.lam
    h = _spd_solve_cols(H, rows.g)
    if kin.any_bounded:
        h = _limit_step_cols(kin, q, h, H, rows.g)
    big = np.abs(h).max(axis=0)
    if big.max() > MAX_STEP:  # else the scaling below is by 1.0, exactly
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
    listed = _listed_starts(prep, Tt, q0, n_starts)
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


def _probe(
    prep: _Prepared,
    Tt: npt.NDArray[np.float64],
    starts: npt.NDArray[np.float64],
    settings: _Settings,
    iters: int,
) -> tuple[
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    list[_LegState],
    npt.NDArray[np.bool_],
    int,
]:
    """``iters`` iterations from each of ``starts`` (r, n), side by side.

    The rows of one target ``Tt`` (4, 4), run by the batch iteration for a
    few steps only: one numpy call per step serves every row.  Returns each
    row's q (r, n), E (r,) and state (damping, iterations, last checked E:
    what ``_lm_numpy._lm_leg`` needs to continue it), which rows converged
    (r,), and the iterations spent over all rows.  ``iters`` must be below
    ``PROGRESS_EVERY`` (no progress check falls inside the probe) and at
    most ``settings.max_iter``.  The one-target schedule
    (``sandbox.ik._lm_schedule``) continues the rows best first.
    """
    kin = prep.kin
    r = len(starts)
    Ft = np.repeat(np.ascontiguousarray(Tt[:3, :].T)[:, :, None], r, axis=2)
    rows = _Rows(kin, np.zeros(r, dtype=np.int64), np.arange(r), starts.T.copy(), Ft)
    tol_p2, tol_r2 = settings.tol2
    conv = _accept(kin, rows, rows.q.copy(), tol_p2, tol_r2)
    for _ in range(iters):
        if conv.any():
            break
        conv = _accept(kin, rows, _step(kin, rows), tol_p2, tol_r2)
    states = [
        _LegState(lam, nu, it, E_check)
        for lam, nu, it, E_check in zip(
            rows.lam.tolist(), rows.nu.tolist(), rows.it.tolist(),
            rows.E_check.tolist(), strict=True,
        )
    ]  # fmt: skip
    return rows.q.T, rows.E, states, conv, int(rows.it.sum())
