"""``sandbox ik``: inverse kinematics of one target pose.

Methods: ``analytic`` (every closed-form solution), ``numeric``
(Levenberg-Marquardt, :func:`sandbox.ik.numeric`), ``pybullet`` (PyBullet's
``calculateInverseKinematics`` with IK_DLS, 200 iterations and damping 1e-6,
judged by our FK) and ``all`` (a side-by-side table).  Exit code 1 when no
method reached the target within the tolerance.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from sandbox.cli._common import add_robot, format_q, print_json, robot_from
from sandbox.errors import NoClosedForm, SandboxError
from sandbox.spatial import pose_error
from sandbox.tables import pose_from_xyz_rpy
from sandbox.units import check_plausible_angle, check_plausible_length, rad_from_deg

METHODS = ("analytic", "numeric", "pybullet")

#: The PyBullet settings of ``--method pybullet``, a row of
#: ``sandbox.ik.pybullet_ik.SETTINGS``: the best of them (lesson 7).
BULLET_SETTING = "200 it, damping 1e-6"


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "ik",
        help="inverse kinematics: joint values reaching a tool pose",
        description="Solve the inverse kinematics of ROBOT for the tool pose "
        "given by --xyz (metres) and --rpy (roll, pitch, yaw about the fixed x, "
        "y, z axes, as URDF; radians, or degrees with --deg). Methods: analytic "
        "(every closed-form solution, for UR-type and spherical-wrist arms), "
        "numeric (damped least squares), pybullet (calculateInverseKinematics "
        "checked with our FK), all (a side-by-side table). Default: analytic "
        "when the arm has a closed form, else numeric. Exit 1 when unreachable.",
    )
    add_robot(p)
    p.add_argument(
        "--xyz", type=float, nargs=3, required=True, metavar=("X", "Y", "Z"),
        help="tool position [m]",
    )  # fmt: skip
    p.add_argument(
        "--rpy", type=float, nargs=3, required=True, metavar=("R", "P", "Y"),
        help="tool roll, pitch, yaw [rad, or deg with --deg]",
    )  # fmt: skip
    p.add_argument("--deg", action="store_true", help="--rpy is in degrees")
    p.add_argument(
        "--method",
        choices=METHODS + ("all",),
        default=None,
        help="solver (default: analytic if the arm has a closed form, else numeric)",
    )
    p.add_argument(
        "--q0", type=float, nargs="+", metavar="Q",
        help="current configuration for numeric and pybullet (rad, m)",
    )  # fmt: skip
    p.add_argument(
        "--tol", type=float, default=1e-10,
        help="success tolerance in m and rad (default 1e-10)",
    )  # fmt: skip
    p.add_argument("--seed", type=int, default=0, help="numeric restarts seed")
    p.add_argument(
        "--json",
        action="store_true",
        help='print JSON with key "solutions" (joint vectors in rad/m)',
    )
    p.set_defaults(func=run)


def _solve(method, robot, T, q0, tol, seed):
    """(solutions (k, n), reason, seconds) of one method."""
    t0 = time.perf_counter()
    if method == "analytic":
        from sandbox.ik.closed_form import analytic_info

        info = analytic_info(robot, T)
        Q = info.q
        if len(Q):
            reason = ""
        elif info.dropped:
            reason = (
                f"{info.dropped} closed-form solution(s), all outside the joint "
                "limits (dropped)"
            )
        else:
            reason = _unreachable(robot, T)
    elif method == "numeric":
        from sandbox.ik.numerical import numeric

        res = numeric(robot, T, q0, rng=seed, tol_pos=tol, tol_rot=tol)
        Q = res.q[None] if res.success else np.zeros((0, robot.n))
        reason = res.reason
    else:
        from sandbox.bullet import BulletArm
        from sandbox.ik.pybullet_ik import bullet_ik, settings

        with BulletArm(robot, visuals=False) as arm:
            kw = settings(arm, BULLET_SETTING)
            t0 = time.perf_counter()  # the session is not part of the solve
            res = bullet_ik(arm, T, q0, tol_pos=tol, tol_rot=tol, **kw)
        Q = res.q[None] if res.success else np.zeros((0, robot.n))
        reason = res.reason
    return Q, reason, time.perf_counter() - t0


def _unreachable(robot, T) -> str:
    """Why the closed form found nothing, computed: beyond the reach bound by
    how much, or within it but outside the workspace the joints can reach."""
    from sandbox.limits import beyond_reach_reason, reach_bound

    dist = float(np.linalg.norm(T[:3, 3] - robot.base[:3, 3]))
    reach = reach_bound(robot)
    if dist > reach:
        return beyond_reach_reason(dist, reach)
    return (
        f"no closed-form solution: within the reach bound ({dist:.3g} of "
        f"{reach:.3g} m) but outside the workspace (the wrist centre cannot be "
        "placed there)"
    )


def _has_closed_form(robot) -> bool:
    from sandbox.ik.closed_form import analytic

    try:
        analytic(robot, robot.fkine(np.clip(np.zeros(robot.n), *robot.qlim.T)))
    except NoClosedForm:
        return False
    return True


def run(args: argparse.Namespace) -> int:
    robot = robot_from(args)
    distance = float(np.linalg.norm(args.xyz))
    check_plausible_length(distance, "--xyz distance from the base", "give metres")
    if not args.deg:
        for name, value in zip(("roll", "pitch", "yaw"), args.rpy, strict=True):
            check_plausible_angle(value, f"--rpy {name}", "add --deg")
    rpy = rad_from_deg(args.rpy) if args.deg else np.array(args.rpy)
    T = pose_from_xyz_rpy(args.xyz, rpy)
    if not (np.isfinite(args.tol) and args.tol > 0):
        raise SandboxError(f"--tol: expected a positive number, got {args.tol}")
    q0 = None
    if args.q0 is not None:
        if len(args.q0) != robot.n:
            raise SandboxError(
                f"--q0: {robot.name!r} has {robot.n} joints, got {len(args.q0)} values"
            )
        q0 = np.array(args.q0)
    method = args.method
    if method is None:
        method = "analytic" if _has_closed_form(robot) else "numeric"
    methods = METHODS if method == "all" else (method,)
    rows = []
    for m in methods:
        try:
            Q, reason, seconds = _solve(m, robot, T, q0, args.tol, args.seed)
        except NoClosedForm as exc:
            if method != "all":
                raise
            Q, reason, seconds = np.zeros((0, robot.n)), str(exc), 0.0
        pos, rot = pose_error(robot.fkine(Q), T) if len(Q) else ([], [])
        rows.append(
            {
                "method": m,
                "solutions": Q,
                "pos_err": np.asarray(pos),
                "rot_err": np.asarray(rot),
                "reason": reason,
                "seconds": seconds,
            }
        )
    solutions = _union([r["solutions"] for r in rows], robot.n)
    ok = len(solutions) > 0
    if args.json:
        print_json(
            {
                "robot": robot.name,
                "method": method,
                "xyz": list(args.xyz),
                "rpy": rpy,
                "T": T,
                "solutions": solutions,
                "success": ok,
                "methods": rows,
            }
        )
        return 0 if ok else 1
    print(
        f"{robot.name}  target xyz = {list(args.xyz)} m, rpy = "
        f"{[round(float(v), 6) for v in rpy]} rad"
    )
    if method == "all":
        _print_table(robot, rows)
    else:
        r = rows[0]
        if not len(r["solutions"]):
            print(f"{method}: unreachable: {r['reason']}")
        for k, q in enumerate(r["solutions"]):
            print(
                f"  {k + 1}: {format_q(robot, q)}  error {r['pos_err'][k]:.1e} m, "
                f"{r['rot_err'][k]:.1e} rad"
            )
        print(f"{method}: {len(r['solutions'])} solution(s) in {_ms(r['seconds'])}")
    return 0 if ok else 1


def _ms(seconds: float) -> str:
    return f"{seconds * 1e3:.2f} ms"


def _union(sets, n):
    out: list[np.ndarray] = []
    for Q in sets:
        for q in Q:
            if not any(np.allclose(q, p, rtol=0, atol=1e-9) for p in out):
                out.append(q)
    return np.array(out).reshape(-1, n)


def _print_table(robot, rows) -> None:
    print(
        f"{'method':<10} {'found':>5} {'pos err [m]':>12} {'rot err [rad]':>13} "
        f"{'time':>10}  first solution / reason"
    )
    for r in rows:
        k = len(r["solutions"])
        if k:
            pos, rot = f"{r['pos_err'].max():.1e}", f"{r['rot_err'].max():.1e}"
            text = format_q(robot, r["solutions"][0])
        else:
            pos = rot = "-"
            text = r["reason"]
        print(
            f"{r['method']:<10} {k:>5} {pos:>12} {rot:>13} "
            f"{_ms(r['seconds']):>10}  {text}"
        )
