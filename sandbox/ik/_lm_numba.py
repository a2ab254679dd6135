"""The optional compiled kernel (Numba) of numeric IK, and its loading.

The numpy code (``sandbox.ik._lm_numpy``, ``_lm_numpy_batch``) is the
reference iteration and is what a reader should study.  With Numba
installed (``pip install dh-sandbox[fast]``; ``SANDBOX_NUMBA=0`` switches
it off, see :mod:`sandbox.accel`), the iteration here runs compiled: the
same Levenberg-Marquardt steps, gain ratio, active-set limit handling and
progress check, written as loops over floats.  Seeds are computed by the
numpy code (nearest table entries, q0, the caller's random generator) and
passed in, so both paths try the same starts; this kernel runs them in list
order, one after another, where the numpy one-target schedule
(``sandbox.ik._lm_schedule``) probes some side by side first.

Owns the plain-Python kernels (:func:`_nb_eval_py`, :func:`_nb_leg_py`,
:func:`_nb_lm_py`), their compilation on demand (:func:`_nb_kernel`), and
the driver that feeds them the same starts as the numpy solver
(:func:`_solve_compiled`).  Does not own
the solver's constants (``sandbox.ik._lm_numpy``), the seed table
(``sandbox.ik._lm_seeds``), or the public switch
(:func:`sandbox.ik.numerical.load_compiled`).
"""

from __future__ import annotations

import numpy as np

from sandbox import accel
from sandbox._jit import njit_cached
from sandbox.dh import DHLink, DHRobot
from sandbox.ik import _lm_numpy as lm
from sandbox.ik._lm_kernels import AT_LIMIT_ATOL, _fk_jac, _log_error
from sandbox.ik._lm_numpy import _Settings
from sandbox.ik._lm_seeds import _listed_starts, _prepare, _random_starts
from sandbox.limits import LIMIT_ATOL

# Numba compiles functions of plain arrays and scalars, positionally (no
# dataclass, no keyword-only parameters): so the kernels below take the arm's
# arrays one by one (``_Prepared.nb_args``, in that order) and their outputs
# preallocated.  They stay long on purpose: split into the chain, the log
# error, the Cholesky solve, the active-set step and the candidate (with the
# arm as one tuple), the compiled iteration was 20-50% slower (per iteration
# on 400 targets x 4 starts, process time, minimum of 15: Panda 1.55-1.64 us
# -> 2.06-2.16 us, UR5 1.08-1.13 -> 1.61-1.67 us; with Numba's
# ``inline="always"`` still 1.87-1.99 / 1.37-1.43 us), and the numpy twin,
# which a reader studies, is split.  For the same reason the twist about x is
# written out twice in _nb_eval_py: before the joint's rotation (MDH) and
# after it (SDH).


_nb_eval = None  # the compiled _nb_eval_py, set by _nb_kernel()
_nb_leg = None  # the compiled _nb_leg_py, set by _nb_kernel()
_NB_KERNEL = None


def _nb_eval_py(q, theta, d, prismatic, sign, a, ca, sa, twist, zoff, base, tool,
                standard, Tt, J, e):  # fmt: skip
    """FK, Jacobian and log-map error at q; returns (E, |dp|^2, |w|^2).

    ``sign`` is -1 for a flipped joint (joint value ``-q + offset``), else 1.
    """
    n = q.shape[0]
    x0, x1, x2 = base[0, 0], base[1, 0], base[2, 0]
    y0, y1, y2 = base[0, 1], base[1, 1], base[2, 1]
    z0, z1, z2 = base[0, 2], base[1, 2], base[2, 2]
    p0, p1, p2 = base[0, 3], base[1, 3], base[2, 3]
    zs = np.empty((n, 3))
    os_ = np.empty((n, 3))
    for i in range(n):
        if prismatic[i]:
            th, di = theta[i], sign[i] * q[i] + d[i]
        else:
            th, di = sign[i] * q[i] + theta[i], d[i]
        if standard:
            zs[i, 0], zs[i, 1], zs[i, 2] = z0, z1, z2
            os_[i, 0], os_[i, 1], os_[i, 2] = p0, p1, p2
        else:
            if twist[i]:
                y0, y1, y2, z0, z1, z2 = (
                    ca[i] * y0 + sa[i] * z0, ca[i] * y1 + sa[i] * z1,
                    ca[i] * y2 + sa[i] * z2, ca[i] * z0 - sa[i] * y0,
                    ca[i] * z1 - sa[i] * y1, ca[i] * z2 - sa[i] * y2,
                )  # fmt: skip
            p0, p1, p2 = p0 + a[i] * x0, p1 + a[i] * x1, p2 + a[i] * x2
        c, s = np.cos(th), np.sin(th)
        x0, x1, x2, y0, y1, y2 = (
            c * x0 + s * y0, c * x1 + s * y1, c * x2 + s * y2,
            c * y0 - s * x0, c * y1 - s * x1, c * y2 - s * x2,
        )  # fmt: skip
        if zoff[i]:
            p0, p1, p2 = p0 + di * z0, p1 + di * z1, p2 + di * z2
        if standard:
            p0, p1, p2 = p0 + a[i] * x0, p1 + a[i] * x1, p2 + a[i] * x2
            if twist[i]:
                y0, y1, y2, z0, z1, z2 = (
                    ca[i] * y0 + sa[i] * z0, ca[i] * y1 + sa[i] * z1,
                    ca[i] * y2 + sa[i] * z2, ca[i] * z0 - sa[i] * y0,
                    ca[i] * z1 - sa[i] * y1, ca[i] * z2 - sa[i] * y2,
                )  # fmt: skip
        else:
            zs[i, 0], zs[i, 1], zs[i, 2] = z0, z1, z2
            os_[i, 0], os_[i, 1], os_[i, 2] = p0, p1, p2
    # tool: R = [x y z] R_tool, p = [x y z] t_tool + p
    R = np.empty((3, 3))
    for k in range(3):
        R[0, k] = x0 * tool[0, k] + y0 * tool[1, k] + z0 * tool[2, k]
        R[1, k] = x1 * tool[0, k] + y1 * tool[1, k] + z1 * tool[2, k]
        R[2, k] = x2 * tool[0, k] + y2 * tool[1, k] + z2 * tool[2, k]
    px = x0 * tool[0, 3] + y0 * tool[1, 3] + z0 * tool[2, 3] + p0
    py = x1 * tool[0, 3] + y1 * tool[1, 3] + z1 * tool[2, 3] + p1
    pz = x2 * tool[0, 3] + y2 * tool[1, 3] + z2 * tool[2, 3] + p2
    for j in range(n):
        zx, zy, zz = zs[j, 0], zs[j, 1], zs[j, 2]
        if prismatic[j]:
            J[0, j], J[1, j], J[2, j] = zx, zy, zz
            J[3, j], J[4, j], J[5, j] = 0.0, 0.0, 0.0
        else:
            rx, ry, rz = px - os_[j, 0], py - os_[j, 1], pz - os_[j, 2]
            J[0, j] = zy * rz - zz * ry
            J[1, j] = zz * rx - zx * rz
            J[2, j] = zx * ry - zy * rx
            J[3, j], J[4, j], J[5, j] = zx, zy, zz
        if sign[j] < 0.0:  # flipped: d(joint value)/dq = -1
            for k in range(6):
                J[k, j] = -J[k, j]
    # error [p_t - p; log(R_t R^T)]
    e[0], e[1], e[2] = Tt[0, 3] - px, Tt[1, 3] - py, Tt[2, 3] - pz
    M = np.empty((3, 3))
    for r in range(3):
        for k in range(3):
            M[r, k] = Tt[r, 0] * R[k, 0] + Tt[r, 1] * R[k, 1] + Tt[r, 2] * R[k, 2]
    vx, vy, vz = (
        0.5 * (M[2, 1] - M[1, 2]),
        0.5 * (M[0, 2] - M[2, 0]),
        0.5 * (M[1, 0] - M[0, 1]),
    )
    sn = np.sqrt(vx * vx + vy * vy + vz * vz)
    cs = 0.5 * (M[0, 0] + M[1, 1] + M[2, 2] - 1.0)
    ang = np.arctan2(sn, cs)
    if cs >= 0.0:
        f = ang / sn if sn > 0.0 else 1.0
        e[3], e[4], e[5] = f * vx, f * vy, f * vz
    else:  # (R + R^T)/2 - c I = (1 - c) a a^T
        best, kk = -1.0, 0
        for k in range(3):
            if M[k, k] - cs > best:
                best, kk = M[k, k] - cs, k
        col = np.empty(3)
        for r in range(3):
            col[r] = 0.5 * (M[r, kk] + M[kk, r]) - (cs if r == kk else 0.0)
        nrm = np.sqrt(col[0] ** 2 + col[1] ** 2 + col[2] ** 2)
        sign = 1.0 if col[0] * vx + col[1] * vy + col[2] * vz >= 0.0 else -1.0
        for r in range(3):
            e[3 + r] = sign * ang * col[r] / nrm
    pos2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2]
    rot2 = e[3] * e[3] + e[4] * e[4] + e[5] * e[5]
    return 0.5 * (pos2 + rot2), pos2, rot2


def _nb_leg_py(q, Tt, theta, d, prismatic, sign, a, ca, sa, twist, zoff, base,
               tool, standard, lo, hi, mid, bounded, tol_p2, tol_r2, max_iter, params,
               ws):  # fmt: skip
    """LM from q (updated in place) until converged or spent, compiled:
    ``_lm_numpy._lm_leg``.  Returns (E, converged, iterations).

    One loop nest on purpose (longer than the project's 80 lines): the step
    (two active-set sweeps, Cholesky, projection) reuses the work rows of
    ``ws`` in place, and split out it would take some 20 arguments; the
    numpy twin, which a reader studies, is split.
    """
    lam0, lam_min, lam_stuck, max_step, e_close, shrink_min = (
        params[0], params[1], params[2], params[3], params[4], params[5],
    )  # fmt: skip
    progress_every, close_factor = int(params[6]), int(params[7])
    limit_atol = params[9]
    n = q.shape[0]
    two_pi = 2.0 * np.pi
    J, Jc, H, L = ws[0, :6, :n], ws[1, :6, :n], ws[2, :n, :n], ws[3, :n, :n]
    e, ec, eres = ws[4, 0, :6], ws[4, 1, :6], ws[4, 2, :6]  # 6-vectors
    g, rhs, h, dfix, cand = (
        ws[4, 3, :n],
        ws[4, 4, :n],
        ws[4, 5, :n],
        ws[4, 6, :n],
        ws[4, 7, :n],
    )
    free = np.empty(n, np.bool_)
    E, p2, r2 = _nb_eval(q, theta, d, prismatic, sign, a, ca, sa, twist, zoff,
                         base, tool, standard, Tt, J, e)  # fmt: skip
    lam, nu, E_check, it = lam0, 2.0, E, 0
    while True:
        if p2 <= tol_p2 and r2 <= tol_r2:
            return E, True, it
        if it >= close_factor * max_iter or (it >= max_iter and E > e_close):
            return E, False, it
        if lam > lam_stuck:
            return E, False, it
        if it > 0 and it % progress_every == 0:
            if E > 0.5 * E_check and E > e_close:
                return E, False, it
            E_check = E
        it += 1
        for i in range(n):
            free[i] = True
            dfix[i] = 0.0
        for sweep in range(2):  # 2nd sweep: blocked joints held
            for k in range(6):
                eres[k] = e[k]
                for j in range(n):
                    eres[k] -= J[k, j] * dfix[j]
            for i in range(n):
                acc = 0.0
                for k in range(6):
                    acc += J[k, i] * eres[k]
                g[i] = acc if free[i] else 0.0
                for j in range(n):
                    if free[i] and free[j]:
                        acc = 0.0
                        for k in range(6):
                            acc += J[k, i] * J[k, j]
                        H[i, j] = acc
                    else:
                        H[i, j] = 0.0
                H[i, i] += lam
            # Cholesky H = L L^T, then two triangular solves
            for j in range(n):
                s_ = H[j, j]
                for k in range(j):
                    s_ -= L[j, k] * L[j, k]
                L[j, j] = np.sqrt(max(s_, 1e-300))
                for i in range(j + 1, n):
                    s_ = H[i, j]
                    for k in range(j):
                        s_ -= L[i, k] * L[j, k]
                    L[i, j] = s_ / L[j, j]
            for i in range(n):
                s_ = g[i]
                for k in range(i):
                    s_ -= L[i, k] * rhs[k]
                rhs[i] = s_ / L[i, i]
            for i in range(n - 1, -1, -1):
                s_ = rhs[i]
                for k in range(i + 1, n):
                    s_ -= L[k, i] * h[k]
                h[i] = s_ / L[i, i]
            for i in range(n):
                h[i] += dfix[i]
            if sweep == 1:
                break
            blocked = False
            for i in range(n):
                tgt_i = q[i] + h[i]
                if bounded[i] and (tgt_i < lo[i] or tgt_i > hi[i]):
                    blocked = True
                    free[i] = False
                    dfix[i] = min(max(tgt_i, lo[i]), hi[i]) - q[i]
            if not blocked:
                break
        big = 0.0
        for i in range(n):
            big = max(big, abs(h[i]))
        if big > max_step:
            for i in range(n):
                h[i] *= max_step / big
        for i in range(n):  # limits.shift_row_into_range, then clipped
            v = q[i] + h[i]
            if v < lo[i] or v > hi[i]:
                if not prismatic[i]:
                    x = v
                    if x < lo[i] - limit_atol:
                        x += two_pi * np.ceil((lo[i] - x) / two_pi)
                    elif x > hi[i] + limit_atol:
                        x -= two_pi * np.ceil((x - hi[i]) / two_pi)
                    if lo[i] - limit_atol <= x <= hi[i] + limit_atol:
                        v = x
                v = min(max(v, lo[i]), hi[i])
            cand[i] = v
        Ec, p2c, r2c = _nb_eval(cand, theta, d, prismatic, sign, a, ca, sa,
                                twist, zoff, base, tool, standard, Tt,
                                Jc, ec)  # fmt: skip
        if Ec < E:
            pred = 0.0
            for i in range(n):
                hh = cand[i] - q[i]
                pred += hh * (lam * hh + g[i])
            pred *= 0.5
            rho = (E - Ec) / pred if pred > 0.0 else 0.0
            lam *= max(shrink_min, 1.0 - (2.0 * rho - 1.0) ** 3)
            nu = 2.0
            for i in range(n):
                q[i] = cand[i]
            for k in range(6):
                e[k] = ec[k]
                for j in range(n):
                    J[k, j] = Jc[k, j]
            E, p2, r2 = Ec, p2c, r2c
        else:
            lam *= nu
            nu *= 2.0
        lam = max(lam, lam_min)


def _nb_lm_py(Tts, seeds, n_seeds, theta, d, prismatic, sign, a, ca, sa, twist, zoff,
              base, tool, standard, lo, hi, mid, bounded, tol_p2, tol_r2,
              max_iter, params, out_q, out_conv, out_iters, out_starts):  # fmt: skip
    """Every target's starts one after another, compiled: the one-target
    schedule of ``_lm_schedule._solve_one`` without its probe.  Each start
    runs one leg, and a second from the other limit of every joint held at
    one (``_lm_one._jump_one``) if the first stalled there."""
    at_limit = params[8]
    m, _, n = seeds.shape
    ws = np.empty((5, max(n, 8), max(n, 8)))  # the legs' work arrays
    q = np.empty(n)
    for t in range(m):
        Tt = Tts[t]
        best_E = np.inf
        total = 0
        out_conv[t] = False
        for r in range(n):
            out_q[t, r] = seeds[t, 0, r]
        for st in range(n_seeds[t]):
            for r in range(n):
                q[r] = seeds[t, st, r]
            done = False
            for leg in range(2):
                E, done, it = _nb_leg(q, Tt, theta, d, prismatic, sign, a, ca, sa,
                                      twist, zoff, base, tool, standard, lo, hi,
                                      mid, bounded, tol_p2, tol_r2, max_iter,
                                      params, ws)  # fmt: skip
                total += it
                if done or E < best_E:
                    best_E = E
                    for r in range(n):
                        out_q[t, r] = q[r]
                if done or leg == 1:
                    break
                moved = False  # the other limit of every joint held at one
                for r in range(n):
                    if bounded[r] and not prismatic[r]:
                        if q[r] >= hi[r] - at_limit:
                            q[r], moved = lo[r], True
                        elif q[r] <= lo[r] + at_limit:
                            q[r], moved = hi[r], True
                if not moved:
                    break
            out_starts[t] = st + 1
            if done:
                out_conv[t] = True
                break
        out_iters[t] = total


def _build():
    """Compile (or load from Numba's cache) the kernel, and warm it up."""
    global _NB_KERNEL, _nb_eval, _nb_leg

    _nb_eval = njit_cached(_nb_eval_py, nogil=True)
    _nb_leg = njit_cached(_nb_leg_py, nogil=True)
    kernel = njit_cached(_nb_lm_py, nogil=True)
    # one target of a one-link arm: compiles both now, so that the first
    # timing is honest (the argument types are those of every real call)
    robot = DHRobot([DHLink(a=1.0)], name="warm-up")
    Tt = robot.fkine(np.zeros((1, 1)))
    warm = _Settings(tol_pos=1e-10, tol_rot=1e-10, max_iter=5, restarts=0)
    _nb_run(kernel, _prepare(robot), Tt, np.zeros((1, 1, 1)), np.ones(1), warm)
    _NB_KERNEL = kernel
    return kernel, [kernel, _nb_eval, _nb_leg]


def _nb_kernel(load: bool = True):
    """The compiled kernel, or None (no Numba, ``SANDBOX_NUMBA=0``, or not
    loaded yet and ``load`` is False); see :mod:`sandbox.accel`."""
    if not accel.available():
        return None
    if not load:
        return _NB_KERNEL
    return accel.load("ik.lm", "numeric IK", _build)


def _nb_run(kernel, prep, Tt, seeds, n_seeds, settings):
    """Run ``kernel`` from ``seeds`` (m, k, n), the first ``n_seeds`` (m,) of
    each target: q (m, n), converged, iterations and starts used (m,)."""
    m, n = Tt.shape[0], prep.kin.n
    tol_p2, tol_r2 = settings.tol2
    out_q = np.empty((m, n))
    out_conv = np.zeros(m, dtype=np.bool_)
    out_iters = np.zeros(m, dtype=np.int64)
    out_starts = np.zeros(m, dtype=np.int64)
    kernel(
        np.ascontiguousarray(Tt), np.ascontiguousarray(seeds),
        np.ascontiguousarray(n_seeds, dtype=np.int64), *prep.nb_args,
        tol_p2, tol_r2, int(settings.max_iter), _NB_PARAMS,
        out_q, out_conv, out_iters, out_starts,
    )  # fmt: skip
    return out_q, out_conv, out_iters, out_starts


#: Solver constants in the order the compiled kernel reads them.
_NB_PARAMS = np.array(
    [lm.LAMBDA0, lm.LAMBDA_MIN, lm.LAMBDA_STUCK, lm.MAX_STEP, lm.E_CLOSE,
     lm.SHRINK_MIN, lm.PROGRESS_EVERY, lm.CLOSE_ITER_FACTOR, AT_LIMIT_ATOL,
     LIMIT_ATOL],
    dtype=np.float64,
)  # fmt: skip
_NB_PARAMS.setflags(write=False)


def _solve_compiled(kernel, prep, Tt, q0, keys, settings):
    """The compiled iteration over the same start list as the numpy solver.

    ``settings`` is the ``_lm_numpy._Settings`` of the call (its ``parallel``
    does not apply: the kernel runs each target's starts one after another).

    First the listed starts (q0, the nearest table entries in their order),
    then, for the targets still unsolved, the random ones (``_lm_seeds``).
    """
    kin = prep.kin
    m = Tt.shape[0]
    n_starts = 1 + settings.restarts
    near = _listed_starts(prep, Tt, q0, n_starts)
    listed = near.shape[1]
    out = _nb_run(kernel, prep, Tt, near, np.full(m, listed), settings)
    left = np.flatnonzero(~out[1])
    n_random = n_starts - listed
    if len(left) and n_random > 0:
        k = np.tile(np.arange(listed, n_starts), len(left))
        seeds = _random_starts(kin, np.repeat(keys[left], n_random), k)
        seeds = seeds.reshape(len(left), n_random, kin.n)
        _next_pass(kernel, prep, Tt, left, seeds, settings, out)
    return out


def _next_pass(kernel, prep, Tt, left, seeds, settings, out):
    """Run the targets ``left`` from ``seeds`` (r, k, n) and merge into ``out``
    = (q, conv, iters, starts) in place, keeping each target's better q (for
    a target that failed both passes, the one nearer to it)."""
    q, conv, iters, starts = out
    q2, c2, i2, s2 = _nb_run(
        kernel, prep, Tt[left], seeds, np.full(len(left), seeds.shape[1]), settings
    )
    T1, _ = _fk_jac(prep.kin, q[left], want_jac=False)
    T2, _ = _fk_jac(prep.kin, q2, want_jac=False)
    e1 = _log_error(T1, Tt[left])
    e2 = _log_error(T2, Tt[left])
    better = c2 | (np.einsum("ij,ij->i", e2, e2) < np.einsum("ij,ij->i", e1, e1))
    q[left[better]] = q2[better]
    conv[left] = c2
    iters[left] += i2
    starts[left] += s2
