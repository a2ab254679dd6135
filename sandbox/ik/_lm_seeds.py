"""Per-arm preparation of the numeric IK solver: seed table and reach bound.

Owns what is built once per arm and cached (:func:`_prepare`): the
kinematics constants, a table of random configurations and a k-d tree over
their poses (position and weighted rotation, :func:`_features`), from which
the first starts of every target are the nearest entries, ordered by their
margin to the joint limits (:func:`_by_margin`); the reach bound
(:func:`reach_bound`, public through ``sandbox.ik.numerical``); and the
arm's arrays as the compiled kernel takes them.

Does not own the iteration that runs from those starts
(``sandbox.ik._lm_numpy``, ``sandbox.ik._lm_numba``) nor the random starts,
which come from the caller's generator.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.spatial import cKDTree

from sandbox.dh import DHRobot
from sandbox.ik._lm_kernels import _fk_jac, _Kin, _kin

#: Number of (q, pose) samples in the per-arm seed table.
SEED_TABLE_SIZE = 8192
#: How many nearest table entries are tried before random starts.
NEAREST_SEEDS = 16
#: Approximate nearest neighbours (within a factor 1 + eps of the nearest
#: distance) are good enough for a start and about 3x cheaper to find.
SEED_QUERY_EPS = 0.5
#: Weight of rotation-matrix entries against metres in the seed look-up.
SEED_ROT_WEIGHT = 0.25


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


def reach_bound(robot: DHRobot) -> float:
    """An upper bound [m] on the distance of the tool point from the base.

    The sum of the translations of every link transform (``sqrt(a^2 + d^2)``,
    with ``d`` at its farthest joint limit for a prismatic joint) plus the
    tool offset: the triangle inequality along the chain.

    Examples
    --------
    >>> import sandbox
    >>> round(reach_bound(sandbox.load_robot("ur5")), 4)
    1.1925
    """
    total = float(np.linalg.norm(robot.tool[:3, 3]))
    for link, (lo, hi) in zip(robot.links, robot.qlim, strict=True):
        if link.is_prismatic:  # d at the farther limit (-q + d if flipped)
            d = max(abs(link.sign * lo + link.d), abs(link.sign * hi + link.d))
        else:
            d = link.d
        total += math.hypot(link.a, d)
    return total


def _by_margin(kin: _Kin, near: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Order each target's nearest seeds (m, k, n) by their distance to the limits.

    A start near a joint limit tends to run into it and stall there; among
    seeds about equally near the target pose, the one with the largest
    smallest margin (as a fraction of each joint's range) goes first.
    Measured on 2000 Panda targets: the first start succeeds for 89% instead
    of 81%.
    """
    if not kin.any_bounded:
        return near
    span = kin.hi - kin.lo
    margin = np.minimum(near - kin.lo, kin.hi - near) / np.where(span > 0, span, 1.0)
    margin = np.where(kin.bounded, margin, 0.5).min(axis=2)
    order = np.argsort(-margin, axis=1, kind="stable")
    return np.take_along_axis(near, order[:, :, None], axis=1)
