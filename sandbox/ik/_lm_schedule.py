"""The order in which numeric IK runs a target's starts, on numpy.

Owns the two schedules of the numpy path: one target (:func:`_solve_one`)
and a batch (:func:`_solve_phased`).  Both go down the one start list of
``sandbox.ik._lm_seeds``; they differ in which starts run one after another
and which side by side.  The iterations themselves are in
``sandbox.ik._lm_numpy`` (one start, Python floats) and
``sandbox.ik._lm_numpy_batch`` (rows of starts, one numpy call per step for
every row).  The compiled kernel (``sandbox.ik._lm_numba``) runs every
start one after another: an iteration costs it about 2 us, so side-by-side
starts would only cost it.

Why the one-target schedule probes.  Most targets are solved by their first
start (the nearest seed): 71% of 2400 on the general arms of ``sandbox
bench``, 91% on the built-ins.  The hard ones, where a joint of every
solution sits near its limit, needed 7 to 40 starts one after another, and
each start that fails costs some 17 iterations of about 0.1 ms on floats:
that was the 99th percentile (18 ms against a median of 1.8 ms).  But
whether a start will succeed shows early: running each of the 160 hardest
of those targets from the first 81 starts of its list (``restarts=80``),
the start with the lowest error after 4 iterations succeeded in 86% of
targets, a random start in 21%.  So when the first
start fails, the next :data:`PROBE_STARTS` starts run :data:`PROBE_ITER`
iterations side by side (one numpy call per step for all of them: the
probe costs about 2.3 ms, a start on floats 1-2 ms), and then continue one
at a time on floats, lowest error first.  Measured on six sets of 6
general arms x 200 targets, the code before and after run at the same time
on the two cores: p99/median 11.3-14.5 before, 5.8-7.1 after; the median
target is still solved by its first start in the same iterations (7.5-11
on the six sets), and the success rate is unchanged.
Probing the first start too would lower that ratio further by raising the
median, which is not the point; starting the probe after 2 starts, probing
8, 12, 24 or 32, or ranking after 3, 5 or 6 iterations did worse in a
replay of every start of 2400 targets.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import numpy.typing as npt

from sandbox.ik._lm_numpy import _LegState, _lm_leg, _Settings
from sandbox.ik._lm_numpy_batch import _probe, _solve
from sandbox.ik._lm_one import _jump_one
from sandbox.ik._lm_seeds import _listed_starts, _Prepared, _random_start_one

#: Starts that run alone, on floats, before the probe.
PROBE_AFTER = 1
#: Starts the probe runs side by side.
PROBE_STARTS = 16
#: Iterations of each probed start before they are ranked by their error
#: (below PROGRESS_EVERY: no progress check falls inside the probe).
PROBE_ITER = 4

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


class _OneTarget:
    """One target's starts, run on floats: the best point so far and the count.

    :meth:`run` runs one start: a leg of LM, and, if it stalls with a joint
    held at a limit, a second leg from that joint's other limit
    (``_jump_one``).  True when it converged (``q`` is then the answer).
    """

    def __init__(
        self,
        prep: _Prepared,
        Tt: npt.NDArray[np.float64],
        settings: _Settings,
        first_q: npt.NDArray[np.float64],
    ):
        self.kin = prep.kin
        self.target = Tt[:3].ravel().tolist()
        self.tol2, self.max_iter = settings.tol2, settings.max_iter
        self.q, self.E = list(first_q), math.inf
        self.iterations = 0

    def run(self, q: list[float], state: _LegState | None = None) -> bool:
        """Run a start from q (continued from ``state``, if it already ran)."""
        q, converged = self._leg(q, state)
        if converged or not self.kin.any_bounded:
            return converged
        jumped = _jump_one(self.kin, q)
        return jumped is not None and self._leg(jumped, None)[1]

    def _leg(self, q: list[float], state: _LegState | None) -> tuple[list[float], bool]:
        """One leg of LM from q; keeps the best point; returns its end and
        whether it converged."""
        q, E, converged, it = _lm_leg(
            self.kin, self.target, q, self.tol2, self.max_iter, state
        )
        self.iterations += it
        if converged or E < self.E:
            self.q, self.E = q, E
        return q, converged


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
    """One target; returns q, converged, iterations, starts used.

    Runs starts ``first_start ..`` of the start list (``resume`` first, if
    given: an earlier phase's best point, continued): the first
    :data:`PROBE_AFTER` alone, then :data:`PROBE_STARTS` probed side by
    side (:func:`_probe`) and continued best first, then the rest alone.
    The starts used are those begun (all of a probe's, when one of them
    solves the target), ``resume`` included.
    """
    kin = prep.kin
    n_starts = 1 + settings.restarts
    listed = _listed_starts(prep, Tt[None], None if q0 is None else q0[None], n_starts)

    def start_q(k: int) -> list[float]:
        if k < listed.shape[1]:
            return listed[0, k].tolist()
        return _random_start_one(kin, int(key), k)

    one = _OneTarget(prep, Tt, settings, listed[0, 0] if resume is None else resume)
    solved, used, k = False, 0, first_start
    if resume is not None:
        solved, used = one.run(resume.tolist()), 1
    while not solved and k < n_starts:
        if used == PROBE_AFTER and n_starts - k >= 2:
            block = range(k, min(k + PROBE_STARTS, n_starts))
            solved = _probe_block(prep, Tt, one, settings, [start_q(j) for j in block])
            used, k = used + len(block), k + len(block)
        else:
            solved = one.run(start_q(k))
            used, k = used + 1, k + 1
    return np.array(one.q), solved, one.iterations, used


def _probe_block(
    prep: _Prepared,
    Tt: npt.NDArray[np.float64],
    one: _OneTarget,
    settings: _Settings,
    starts: list[list[float]],
) -> bool:
    """Probe ``starts`` side by side, then run them on from there, best first.

    True when one of them converged (``one.q`` is then the answer).  A
    probed start goes on where the probe left it (its damping, iteration
    count and progress check): the same start as run alone, in another
    order.
    """
    iters = min(PROBE_ITER, settings.max_iter)
    Q, E, states, conv, spent = _probe(prep, Tt, np.array(starts), settings, iters)
    one.iterations += spent
    if conv.any():
        j = int(np.flatnonzero(conv)[0])
        one.q, one.E = Q[j].tolist(), float(E[j])
        return True
    for j in np.argsort(E, kind="stable"):
        if one.run(Q[j].tolist(), states[j]):
            return True
    return False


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
        side_by_side = int(np.clip(TAIL_BATCH_ROWS // len(left), 1, TAIL_PARALLEL))
        wide = replace(settings, parallel=max(side_by_side, settings.parallel))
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
        used[i] += starts - 1  # the resumed start is counted in used[i] already
    return q, done, iters, used
