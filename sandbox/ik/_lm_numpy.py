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

import numpy as np
import numpy.typing as npt

from sandbox._checks import check_rng
from sandbox.ik._lm_kernels import (
    _error_one,
    _fk_jac_cols,
    _jac_cols,
    _limit_step_cols,
    _limit_step_one,
    _log_error_cols,
    _pose_one,
    _project,
    _project_cols,
    _project_one,
    _spd_solve_cols,
)
from sandbox.ik._lm_seeds import (
    NEAREST_SEEDS,
    SEED_QUERY_EPS,
    _by_margin,
    _features,
    _Prepared,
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
#: taken to be stuck in a local minimum and the next start begins.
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


def _solve(
    prep: _Prepared,
    Tt: npt.NDArray[np.float64],
    q0: npt.NDArray[np.float64] | None,
    rng: np.random.Generator,
    tol_pos: float,
    tol_rot: float,
    max_iter: int,
    restarts: int,
    parallel: int,
    first_start: int = 0,
    stop_below: int = 0,
) -> tuple[
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.bool_],
    npt.NDArray[np.int64],
    npt.NDArray[np.int64],
]:
    """LM over (target, start) rows.

    ``Tt`` (m, 4, 4) are trusted targets.  Each target runs starts
    ``first_start .. restarts`` (0 is q0 if given, then the nearest
    seed-table entries, then random ones), ``parallel`` at a time, and is
    finished by the first start that meets both tolerances.  With
    ``stop_below``, the loop returns as soon as fewer rows are running (a
    nearly empty batch costs as much per iteration as a full one); the
    running rows' current q then counts as their target's best.

    Returns the best q (m, n), its E, converged (m,), iterations (m,) and the
    number of starts used (m,).
    """
    kin = prep.kin
    n = kin.n
    m = Tt.shape[0]
    n_starts = 1 + restarts
    k_near = min(NEAREST_SEEDS, n_starts)
    _, idx = prep.tree.query(
        _features(Tt, max(prep.reach, 1e-3)), k=k_near, eps=SEED_QUERY_EPS
    )
    near = _by_margin(kin, prep.seed_q[np.asarray(idx).reshape(m, k_near)])
    if q0 is not None:
        near = np.concatenate([_project(kin, q0)[:, None, :], near], axis=1)
    n_listed = near.shape[1]

    def seed_of(target, k):
        out = np.empty((len(target), n))
        listed = k < n_listed
        out[listed] = near[target[listed], k[listed]]
        rand = ~listed
        if rand.any():
            out[rand] = rng.uniform(kin.lo, kin.hi, size=(int(rand.sum()), n))
        return out

    best_q = near[:, 0].copy()
    best_E = np.full(m, np.inf)
    done = np.zeros(m, dtype=bool)
    iters = np.zeros(m, dtype=np.int64)
    used = np.zeros(m, dtype=np.int64)

    # Row slot j of a target takes starts first + j, first + j + p, ...
    p = max(1, min(parallel, n_starts - first_start))
    tgt = np.repeat(np.arange(m), p)
    k = first_start + np.tile(np.arange(p), m)
    keep = k < n_starts
    tgt, k = tgt[keep], k[keep]
    np.maximum.at(used, tgt, k + 1)
    # Every row quantity keeps the row axis last (q (n, rows), e (6, rows),
    # J (n, 6, rows)): see the column kernels in sandbox.ik._lm_kernels.
    q = seed_of(tgt, k).T
    rows = len(tgt)
    lam = np.full(rows, LAMBDA0)
    nu = np.full(rows, 2.0)
    E = np.full(rows, np.inf)  # inf marks a fresh start, not yet evaluated
    E_check = np.full(rows, np.inf)  # E at the last progress check
    e = np.zeros((6, rows))
    J = np.zeros((n, 6, rows))
    g = np.zeros((n, rows))
    it = np.zeros(rows, dtype=np.int64)
    fresh = np.ones(rows, dtype=bool)
    cand = q.copy()
    # each row's target as columns x, y, z, p, kept in step with the rows
    Ft_all = np.ascontiguousarray(Tt[:, :3, :].transpose(2, 1, 0))
    Ft = Ft_all[..., tgt]
    tol_p2, tol_r2 = (0.5 * tol_pos) ** 2, (0.5 * tol_rot) ** 2

    while len(tgt):
        # evaluate the candidates (fresh starts have E = inf: always accepted)
        Fc, Jc = _fk_jac_cols(kin, cand)
        ec = _log_error_cols(Fc, Ft)
        p2 = np.einsum("ij,ij->j", ec[:3], ec[:3])
        r2 = np.einsum("ij,ij->j", ec[3:], ec[3:])
        Ec = 0.5 * (p2 + r2)
        accept = Ec < E
        # gain ratio: actual / predicted decrease (Madsen et al. eq. 2.21)
        h = cand - q
        pred = 0.5 * np.einsum("ij,ij->j", h, lam * h + g)
        ok = (pred > 0) & ~fresh
        rho = np.divide(E - Ec, pred, out=np.zeros(len(E)), where=ok)
        shrink = np.maximum(SHRINK_MIN, 1.0 - (2.0 * rho - 1.0) ** 3)
        lam = np.where(accept, lam * shrink, lam * nu)
        lam = np.where(fresh, LAMBDA0, np.maximum(lam, LAMBDA_MIN))
        nu = np.where(accept, 2.0, 2.0 * nu)
        q = np.where(accept, cand, q)
        e = np.where(accept, ec, e)
        J = np.where(accept, Jc, J)
        E = np.where(accept, Ec, E)
        it += ~fresh
        # a rejected row kept its old, unconverged error
        conv = accept & (p2 <= tol_p2) & (r2 <= tol_r2)
        if conv.any():
            done[tgt[conv]] = True
            best_q[tgt[conv]] = q[:, conv].T
            best_E[tgt[conv]] = E[conv]
        # a start is spent when out of iterations, stuck (damping huge), or
        # not halving E every PROGRESS_EVERY iterations (a local minimum)
        check = (it % PROGRESS_EVERY == 0) & ~fresh
        slow = check & (E > 0.5 * E_check) & (E > E_CLOSE)
        E_check = np.where(check | fresh, E, E_check)
        close = E <= E_CLOSE
        out_of_iter = (it >= max_iter) & ~close | (it >= CLOSE_ITER_FACTOR * max_iter)
        spent = (out_of_iter | (lam > LAMBDA_STUCK) | slow) & ~conv
        finished = done[tgt]
        leaving = spent | finished
        if leaving.any():
            np.add.at(iters, tgt[leaving], it[leaving])
            s = np.flatnonzero(spent & ~finished)
            s = s[np.argsort(-E[s])]  # the lowest E is written last
            better = E[s] < best_E[tgt[s]]
            best_E[tgt[s[better]]] = E[s[better]]
            best_q[tgt[s[better]]] = q[:, s[better]].T
            k = np.where(spent, k + p, k)
            stay = ~finished & (k < n_starts)
            sel = np.flatnonzero(stay)
            tgt, k, lam, nu, E, E_check, it, spent = (
                tgt[sel], k[sel], lam[sel], nu[sel], E[sel], E_check[sel],
                it[sel], spent[sel],
            )  # fmt: skip
            q, e, J, Ft = q[:, sel], e[:, sel], J[..., sel], Ft[..., sel]
            if not len(tgt):
                break
            if len(tgt) < stop_below:
                np.add.at(iters, tgt, it)
                order = np.argsort(-E)
                better = E[order] < best_E[tgt[order]]
                sel = order[better]
                best_E[tgt[sel]] = E[sel]
                best_q[tgt[sel]] = q[:, sel].T
                break
            if spent.any():
                np.maximum.at(used, tgt[spent], k[spent] + 1)
                q[:, spent] = seed_of(tgt[spent], k[spent]).T
                E[spent], it[spent] = np.inf, 0
        fresh = np.isinf(E)
        # the LM step of every running row; fresh starts are evaluated as is
        g = np.einsum("ikj,kj->ij", J, e)
        H = np.einsum("ikj,lkj->ilj", J, J)
        H.reshape(n * n, -1)[:: n + 1] += lam  # the diagonal, as a view
        h = _spd_solve_cols(H, g)
        if kin.any_bounded:
            h = _limit_step_cols(kin, q, h, J, e, lam)
        big = np.abs(h).max(axis=0)
        h = h * (MAX_STEP / np.maximum(big, MAX_STEP))  # at most MAX_STEP
        cand = _project_cols(kin, q + h)
        if fresh.any():
            np.copyto(cand, q, where=fresh)

    return best_q, best_E, done, iters, used


# -- one target: the same method on Python floats ------------------------------
def _solve_one(
    prep: _Prepared,
    Tt: npt.NDArray[np.float64],
    q0: npt.NDArray[np.float64] | None,
    rng: np.random.Generator | int | None,
    tol_pos: float,
    tol_rot: float,
    max_iter: int,
    restarts: int,
) -> tuple[npt.NDArray[np.float64], bool, int, int]:
    """One target, starts one after another; returns q, converged, iterations, starts.

    The same Levenberg-Marquardt iteration as :func:`_solve` (read that one
    first).  For one target numpy's cost per call, not the arithmetic,
    dominates, so q, e and the step are Python lists, and numpy does only
    the normal equations: one product ``[J e]^T [J e]`` gives both ``J^T J``
    and ``g = J^T e``, then one ``numpy.linalg.solve``.  The Jacobian is
    built only for accepted steps; a rejected candidate needs just its error.
    """
    kin = prep.kin
    n = kin.n
    n_starts = 1 + restarts
    k_near = min(NEAREST_SEEDS, n_starts)
    _, idx = prep.tree.query(
        _features(Tt[None], max(prep.reach, 1e-3))[0], k=k_near, eps=SEED_QUERY_EPS
    )
    seeds = list(_by_margin(kin, prep.seed_q[np.atleast_1d(idx)][None])[0])
    if q0 is not None:
        seeds.insert(0, _project(kin, q0))
    target = Tt[:3].ravel().tolist()
    tol_p2, tol_r2 = (0.5 * tol_pos) ** 2, (0.5 * tol_rot) ** 2
    eye = np.eye(n)
    best_q, best_E = seeds[0].tolist(), math.inf
    total = 0
    for start in range(n_starts):
        if start < len(seeds):
            q = seeds[start].tolist()
        else:
            if not isinstance(rng, np.random.Generator):
                rng = check_rng(rng)  # made only when a random start is needed
            q = rng.uniform(kin.lo, kin.hi).tolist()
        frames, tool = _pose_one(kin, q)
        e = _error_one(tool, target)
        Jcols = _jac_cols(kin, frames, tool)
        p2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2]
        r2 = e[3] * e[3] + e[4] * e[4] + e[5] * e[5]
        E = 0.5 * (p2 + r2)
        lam, nu, E_check = LAMBDA0, 2.0, E
        it = 0
        while True:
            if p2 <= tol_p2 and r2 <= tol_r2:
                return np.array(q), True, total + it, start + 1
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
            h = np.linalg.solve(JtJ + lam * eye, g_arr).tolist()
            if kin.any_bounded:
                h = _limit_step_one(kin, q, h, JtJ, g_arr, lam)
            big = max(map(abs, h))
            if big > MAX_STEP:
                h = [hi * (MAX_STEP / big) for hi in h]
            cand = _project_one(kin, [qi + hi for qi, hi in zip(q, h, strict=True)])
            frames, tool = _pose_one(kin, cand)
            ec = _error_one(tool, target)
            p2c = ec[0] * ec[0] + ec[1] * ec[1] + ec[2] * ec[2]
            r2c = ec[3] * ec[3] + ec[4] * ec[4] + ec[5] * ec[5]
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
        total += it
        if E < best_E:
            best_q, best_E = q, E
    return np.array(best_q), False, total, n_starts


def _solve_phased(prep, Tt, q0, rng, tol_pos, tol_rot, max_iter, restarts, parallel):
    """Cheap first starts for all targets, then many starts side by side.

    Most targets are solved by one of their first starts.  The rest would run
    their restarts one after another in a nearly empty batch, where each
    iteration costs as much as in a full one; so the second phase runs
    :data:`TAIL_PARALLEL` starts at a time per target, and the last
    :data:`TAIL_ROWS` or so targets finish in the one-target solver, each
    continuing from where the batch left it.
    """
    first = min(restarts, FIRST_PHASE_STARTS - 1)
    q, E, done, iters, used = _solve(
        prep, Tt, q0, rng, tol_pos, tol_rot, min(max_iter, FIRST_PHASE_ITER), first,
        parallel, stop_below=TAIL_ROWS,
    )  # fmt: skip
    left = np.flatnonzero(~done)
    if len(left) > TAIL_ROWS and restarts > first:
        # side by side only as far as the batch stays about TAIL_BATCH_ROWS wide
        p2 = int(np.clip(TAIL_BATCH_ROWS // len(left), 1, TAIL_PARALLEL))
        p2 = max(p2, parallel)
        q2, E2, d2, i2, u2 = _solve(
            prep, Tt[left], q[left], rng, tol_pos, tol_rot, max_iter,
            restarts - first, p2, stop_below=TAIL_ROWS,
        )  # fmt: skip
        better = d2 | (E2 < E[left])
        q[left[better]] = q2[better]
        done[left] = d2
        iters[left] += i2
        used[left] += u2
        left = left[~d2]
    for i in left:
        budget = max(0, restarts - int(used[i]))
        qi, ok, it, starts = _solve_one(
            prep, Tt[i], q[i], rng, tol_pos, tol_rot, max_iter, budget
        )
        q[i], done[i] = qi, ok
        iters[i] += it
        used[i] += starts
    return q, done, iters, used
