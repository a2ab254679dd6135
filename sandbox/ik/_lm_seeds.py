"""Per-arm preparation of the numeric IK solver: seed table and reach bound.

Owns what is built once per arm and cached (:func:`_prepare`): the
kinematics constants, a table of random configurations and a k-d tree over
their poses (position and weighted rotation, :func:`_features`), from which
the first starts of every target are the nearest entries, ordered by pose
distance and margin to the joint limits (:func:`_by_margin`); the reach bound
(:func:`sandbox.limits.reach_bound`, also public as
``sandbox.ik.numerical.reach_bound``); and the
arm's arrays as the compiled kernel takes them.

Also owns the one list of starts every solver path tries, in order
(:func:`_listed_starts`, then :func:`_random_starts`): q0 if given, the
nearest table entries, then random configurations within the limits.  The
random ones are a pure function of a per-target key and the start's index
(a counter-based generator, :func:`_random_starts`), so the one-target,
batch and compiled paths try the same starts, and the key comes from the
target itself when the caller gives no ``rng`` (:func:`_start_keys`): the
same call gives the same answer (``docs/conventions.md``, "Randomness and
reproducibility").

Does not own the iteration that runs from those starts
(``sandbox.ik._lm_numpy``, ``sandbox.ik._lm_numba``).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.spatial import cKDTree

from sandbox._checks import check_rng
from sandbox.dh import DHRobot
from sandbox.ik._lm_kernels import _fk_jac, _Kin, _kin, _project
from sandbox.limits import reach_bound

#: Number of (q, pose) samples in the per-arm seed table.
SEED_TABLE_SIZE = 8192
#: How many nearest table entries are tried before random starts.
NEAREST_SEEDS = 16
#: Approximate nearest neighbours (within a factor 1 + eps of the nearest
#: distance) are good enough for a start and about 3x cheaper to find.
SEED_QUERY_EPS = 0.5
#: Weight of rotation-matrix entries against metres in the seed look-up.
SEED_ROT_WEIGHT = 0.25
#: Weight of a seed's margin to the limits against its pose distance when
#: the nearest seeds are ordered (:func:`_by_margin`).
MARGIN_WEIGHT = 4.0


# -- per-arm preparation (cached) -----------------------------------------------
@dataclass(frozen=True)
class _Prepared:
    kin: _Kin
    reach: float
    base_origin: npt.NDArray[np.float64]
    seed_q: npt.NDArray[np.float64]  # (S, n)
    tree: cKDTree
    nb_args: tuple  # the arm's arrays as the compiled kernel takes them


def _robot_key(robot: DHRobot) -> tuple:
    return (
        robot.links,
        robot.convention,
        robot.base.tobytes(),
        robot.tool.tobytes(),
    )


def _features(T: npt.NDArray[np.float64], scale: float) -> npt.NDArray[np.float64]:
    m = T.shape[0]
    return np.concatenate(
        [T[:, :3, 3], (SEED_ROT_WEIGHT * scale) * T[:, :3, :3].reshape(m, 9)], axis=1
    )


@functools.lru_cache(maxsize=32)
def _prepare_key(key: tuple) -> _Prepared:
    links, convention, base, tool = key
    robot = DHRobot(
        links,
        convention=convention,
        base=np.frombuffer(base).reshape(4, 4),
        tool=np.frombuffer(tool).reshape(4, 4),
    )
    kin = _kin(robot)
    # A fixed generator: the table is part of the solver, not of the caller's
    # random stream, and the same arm always gets the same table.
    table_rng = np.random.default_rng(0x5EED)
    seed_q = table_rng.uniform(kin.lo, kin.hi, size=(SEED_TABLE_SIZE, kin.n))
    T, _ = _fk_jac(kin, seed_q, want_jac=False)
    reach = reach_bound(robot)
    tree = cKDTree(_features(T, max(reach, 1e-3)))
    seed_q.setflags(write=False)
    consts, table = kin.link_constants, robot.table
    nb_args = (
        np.ascontiguousarray(table.theta), np.ascontiguousarray(table.d),
        np.ascontiguousarray(table.prismatic), np.ascontiguousarray(table.sign),
        np.array([c[0] for c in consts], dtype=np.float64),
        np.array([c[1] for c in consts], dtype=np.float64),
        np.array([c[2] for c in consts], dtype=np.float64),
        np.array([c[3] for c in consts], dtype=np.bool_),
        np.array([c[4] for c in consts], dtype=np.bool_),
        np.ascontiguousarray(kin.base), np.ascontiguousarray(kin.tool),
        kin.axis_first, kin.lo, kin.hi, kin.mid, np.ascontiguousarray(kin.bounded),
    )  # fmt: skip
    return _Prepared(kin, reach, np.array(robot.base[:3, 3]), seed_q, tree, nb_args)


def _prepare(robot: DHRobot) -> _Prepared:
    return _prepare_key(_robot_key(robot))


def _by_margin(
    kin: _Kin, near: npt.NDArray[np.float64], dist: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """Order each target's nearest seeds (m, k, n) by pose distance and margin.

    A start near a joint limit tends to run into it and stall there, and a
    start far from the target pose has further to go: the score is the
    seed's pose distance over the nearest one's (``dist`` (m, k), from the
    k-d tree) minus :data:`MARGIN_WEIGHT` times its smallest margin to the
    limits (as a fraction of each joint's range); the lowest goes first.
    Measured by running every one of the 16 nearest seeds of 2400 targets
    on 12 general arms and 1500 on the built-ins (150 per arm), counting the
    iterations until the first that solves: margin alone (the rule before)
    a mean of 32.6 on the general arms (99th percentile 224) and 14.0 on the
    built-ins (74), the first start solving 67% / 91%; this score 29.0 (208)
    and 13.6 (63), 72% / 91%.  Weights 1 and 2 do better on the general
    arms (28.6) but the first start solves fewer built-in targets (90%).
    """
    if not kin.any_bounded:
        return near
    span = kin.hi - kin.lo
    margin = np.minimum(near - kin.lo, kin.hi - near) / np.where(span > 0, span, 1.0)
    margin = np.where(kin.bounded, margin, 0.5).min(axis=2)
    closest = np.maximum(dist[:, :1], 1e-300)
    score = dist / closest - MARGIN_WEIGHT * margin
    order = np.argsort(score, axis=1, kind="stable")
    return np.take_along_axis(near, order[:, :, None], axis=1)


# -- the start list -------------------------------------------------------------
def _listed_starts(
    prep: _Prepared,
    Tt: npt.NDArray[np.float64],
    q0: npt.NDArray[np.float64] | None,
    n_starts: int,
) -> npt.NDArray[np.float64]:
    """The first starts of each target, (m, k, n) with k <= ``n_starts``.

    ``q0`` (m, n) if given (projected into the limits), then the
    :data:`NEAREST_SEEDS` table entries nearest to each target's pose,
    ordered by pose distance and margin to the limits (:func:`_by_margin`).  Every
    solver path starts from these, in this order, then from
    :func:`_random_starts`.
    """
    kin = prep.kin
    m = Tt.shape[0]
    k_near = min(NEAREST_SEEDS, n_starts)
    dist, idx = prep.tree.query(
        _features(Tt, max(prep.reach, 1e-3)), k=k_near, eps=SEED_QUERY_EPS
    )
    near = prep.seed_q[np.asarray(idx).reshape(m, k_near)]
    near = _by_margin(kin, near, np.asarray(dist, dtype=float).reshape(m, k_near))
    if q0 is not None:
        near = np.concatenate([_project(kin, q0)[:, None, :], near], axis=1)
    return near[:, :n_starts]


# splitmix64 (Steele, Lea & Flood, "Fast splittable pseudorandom number
# generators", OOPSLA 2014): a bijective 64-bit mixer, used here as a
# counter-based generator.  numpy evaluates it on whole arrays, Python ints
# for one target (numpy's cost per call would dominate); a test checks that
# both give the same bits.
_GOLDEN_INT = 0x9E3779B97F4A7C15
_MIX_INTS = (0xBF58476D1CE4E5B9, 0x94D049BB133111EB)
_MASK = (1 << 64) - 1
_GOLDEN = np.uint64(_GOLDEN_INT)
_MIX1, _MIX2 = np.uint64(_MIX_INTS[0]), np.uint64(_MIX_INTS[1])
#: Up to this many targets, keys are hashed on Python ints.
_INT_HASH_ROWS = 8
#: Odd 64-bit weights of the words hashed into a key (target, then q0).
_HASH_INTS = tuple(((_GOLDEN_INT * (2 * j + 1)) & _MASK) | 1 for j in range(64))


def _mix(x: npt.NDArray[np.uint64]) -> npt.NDArray[np.uint64]:
    """The splitmix64 finalizer on a uint64 array (wrapping arithmetic)."""
    x = (x ^ (x >> np.uint64(30))) * _MIX1
    x = (x ^ (x >> np.uint64(27))) * _MIX2
    return x ^ (x >> np.uint64(31))


def _mix_int(x: int) -> int:
    """:func:`_mix` on one Python int."""
    x = ((x ^ (x >> 30)) * _MIX_INTS[0]) & _MASK
    x = ((x ^ (x >> 27)) * _MIX_INTS[1]) & _MASK
    return x ^ (x >> 31)


def _start_keys(
    Tt: npt.NDArray[np.float64],
    q0: npt.NDArray[np.float64] | None,
    rng: np.random.Generator | int | None,
) -> npt.NDArray[np.uint64]:
    """One 64-bit key per target (m,): its random starts follow from it.

    With ``rng`` None the key is a hash of the target's bytes (and of q0's):
    ``mix(sum_j c_j w_j mod 2^64)`` over its 64-bit words, so a
    target's answer depends only on the call's arguments, and a batch row
    gets the key the one-target call would.  With a seed, key i is
    ``mix(seed + golden (i + 1))``; with a Generator, keys are drawn from
    it, one per target in order.
    """
    m = Tt.shape[0]
    if isinstance(rng, (int, np.integer)) and not isinstance(rng, bool) and rng >= 0:
        # a seed: key i is mix(seed + golden (i + 1)), no Generator needed
        seed = int(rng) & _MASK
        if m <= _INT_HASH_ROWS:
            keys = [_mix_int((seed + _GOLDEN_INT * (i + 1)) & _MASK) for i in range(m)]
            return np.array(keys, dtype=np.uint64)
        return _mix(np.uint64(seed) + _GOLDEN * np.arange(1, m + 1, dtype=np.uint64))
    if rng is not None:
        gen = check_rng(rng)  # a Generator, or the standard error
        drawn = gen.integers(0, 2**64, size=m, dtype=np.uint64, endpoint=False)
        return np.asarray(drawn, dtype=np.uint64)
    words = (Tt[:, :3, :] + 0.0).reshape(m, 12)  # + 0.0: -0.0 hashes as 0.0
    if q0 is not None:
        words = np.concatenate([words, np.asarray(q0, dtype=np.float64) + 0.0], axis=1)
    bits = np.ascontiguousarray(words).view(np.uint64)
    if m <= _INT_HASH_ROWS:
        return np.array(
            [
                _mix_int(
                    sum(w * c for w, c in zip(row, _HASH_INTS, strict=False)) & _MASK
                )
                for row in bits.tolist()
            ],
            dtype=np.uint64,
        )
    weights = np.array(_HASH_INTS[: bits.shape[1]], dtype=np.uint64)
    return _mix((bits * weights).sum(axis=1, dtype=np.uint64))


def _random_starts(
    kin: _Kin, keys: npt.NDArray[np.uint64], k: npt.NDArray[np.int64]
) -> npt.NDArray[np.float64]:
    """Start number ``k`` (r,) of the targets with ``keys`` (r,): q (r, n).

    Uniform within the limits; joint j's value is
    ``lo + (hi - lo) * u`` with ``u`` the top 53 bits of
    ``mix(key + golden * (k n + j + 1))``, so any start of any target can be
    drawn on its own, in any order, by every path.
    """
    n = kin.n
    count = np.asarray(k, dtype=np.uint64)[:, None] * np.uint64(n) + np.arange(
        1, n + 1, dtype=np.uint64
    )
    counter = np.asarray(_GOLDEN * count, dtype=np.uint64)
    bits = _mix(np.add(np.asarray(keys, dtype=np.uint64)[:, None], counter))
    u = (bits >> np.uint64(11)).astype(np.float64) * (1.0 / 2**53)
    return kin.lo + (kin.hi - kin.lo) * u


def _random_start_one(kin: _Kin, key: int, k: int) -> list[float]:
    """:func:`_random_starts` for one target and start, on Python ints."""
    n = kin.n
    out = []
    for j, (lo, hi) in enumerate(zip(kin.lo_list, kin.hi_list, strict=True)):
        bits = _mix_int((key + _GOLDEN_INT * (k * n + j + 1)) & _MASK)
        out.append(lo + (hi - lo) * ((bits >> 11) * (1.0 / 2**53)))
    return out
