"""FK cases of ``sandbox bench``: one configuration, and batches.

Private to :mod:`sandbox.bench` (which re-exports the public names).  PyBullet
cases hold their session in the ``contextlib.ExitStack`` the caller passes,
so that it closes when the caller's ``with`` block ends.
"""

from __future__ import annotations

import importlib.util
import math
from collections.abc import Callable
from contextlib import ExitStack
from typing import Any

import numpy as np
import numpy.typing as npt

from sandbox import dh
from sandbox.bench._timing import BenchCase, _numba_switched
from sandbox.dh import _numba
from sandbox.tables import load_robot


def naive_fkine(robot: dh.DHRobot, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """The seed material's per-link loop: a fresh 4x4 ``np.array`` and ``np.dot``.

    What a first MATLAB-to-Python port looks like (SDH, revolute joints); kept
    as the baseline the vectorized chain is measured against.
    """
    T = np.eye(4)
    for link, qi in zip(robot.links, np.asarray(q, dtype=float), strict=True):
        th = qi + link.theta
        ct, st = math.cos(th), math.sin(th)
        ca, sa = math.cos(link.alpha), math.sin(link.alpha)
        A = np.array(
            [
                [ct, -st * ca, st * sa, link.a * ct],
                [st, ct * ca, -ct * sa, link.a * st],
                [0.0, sa, ca, link.d],
                [0.0, 0.0, 0.0, 1.0],
            ]
        )
        T = np.dot(T, A)
    return T


def fk_single_cases(
    robot_name: str = "ur5", *, sessions: ExitStack | None = None
) -> list[BenchCase]:
    """FK of one configuration: ours, the naive loop, PyBullet, RTB.

    Parameters
    ----------
    robot_name : str
        A built-in arm.
    sessions : contextlib.ExitStack, optional
        Holds the PyBullet session of the PyBullet cases (it closes when the
        caller's ``with`` block ends); without one those cases are left out.
    """
    robot = load_robot(robot_name)
    q = dh.random_q(robot, 1)
    cases = [
        BenchCase(
            "fk single",
            "sandbox fkine (public API)",
            lambda: robot.fkine(q),
            reference=True,
        ),
        BenchCase(
            "fk single",
            "naive per-link np.array + np.dot",
            lambda: naive_fkine(robot, q),
        ),
    ]
    if sessions is not None:
        cases += _bullet_fk_cases(robot, q, sessions)
    if importlib.util.find_spec("roboticstoolbox") is not None:
        import roboticstoolbox as rtb

        model = rtb.DHRobot(
            [
                rtb.RevoluteDH(a=lk.a, alpha=lk.alpha, d=lk.d, offset=lk.theta)
                for lk in robot.links
            ]
        )
        ets = model.ets()
        cases.append(
            BenchCase(
                "fk single",
                "roboticstoolbox DHRobot.fkine (SE3)",
                lambda: model.fkine(q),
            )
        )
        cases.append(
            BenchCase(
                "fk single",
                "roboticstoolbox ets().eval (compiled)",
                lambda: ets.eval(q),
            )
        )
    return cases


def _bullet_fk_cases(
    robot: dh.DHRobot, q: npt.NDArray[np.float64], sessions: ExitStack
) -> list[BenchCase]:
    from sandbox.bullet import BulletArm, pb

    arm = sessions.enter_context(BulletArm(robot, visuals=False))
    cid, body, joints, ee = arm.client, arm.body, list(arm.joint_indices), arm.ee_index
    values = [float(v) for v in q]

    def reset_each() -> Any:
        for j, v in zip(joints, values, strict=True):
            pb.resetJointState(body, j, v, physicsClientId=cid)
        return pb.getLinkState(
            body, ee, computeForwardKinematics=1, physicsClientId=cid
        )

    multi = [[v] for v in values]

    def reset_multi() -> Any:
        pb.resetJointStatesMultiDof(body, joints, multi, physicsClientId=cid)
        return pb.getLinkState(
            body, ee, computeForwardKinematics=1, physicsClientId=cid
        )

    return [
        BenchCase(
            "fk single",
            "PyBullet resetJointState x n + getLinkState",
            reset_each,
        ),
        BenchCase(
            "fk single",
            "PyBullet resetJointStatesMultiDof + getLinkState",
            reset_multi,
        ),
    ]


def fk_batch_cases(
    robot_name: str = "ur5",
    sizes: tuple[int, ...] = (100, 10_000, 1_000_000),
    jacobian_sizes: tuple[int, ...] = (10_000,),
) -> list[BenchCase]:
    """FK (tool pose) and Jacobian of N configurations at once, numpy path and
    (if installed) Numba; the compiled kernels run on one thread."""
    robot = load_robot(robot_name)
    cases: list[BenchCase] = []
    paths = [("numpy", False)] + ([("numba", True)] if _numba.available() else [])
    work = [("fkine", robot.fkine, N) for N in sizes]
    work += [("jacobian", robot.jacobian, N) for N in jacobian_sizes]
    for what, fn, N in work:
        Q = dh.random_q(robot, 2, N)
        for label, on in paths:

            def run(
                Q: npt.NDArray[np.float64] = Q,
                on: bool = on,
                fn: Callable[[Any], Any] = fn,
            ) -> Any:
                with _numba_switched(on):
                    return fn(Q)

            cases.append(
                BenchCase(
                    "fk batch",
                    f"{what} batch N={N} ({label})",
                    run,
                    units=N,
                    unit="configuration",
                    reference=(what == "fkine" and N == sizes[0] and not on),
                    extra={"N": N, "path": label} | ({"threads": 1} if on else {}),
                )
            )
    return cases
