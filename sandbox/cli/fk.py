"""``sandbox fk``: forward kinematics at one configuration."""

from __future__ import annotations

import argparse

import numpy as np

from sandbox.cli._common import (
    add_robot,
    format_q,
    joint_values,
    print_json,
    robot_from,
)
from sandbox.errors import SandboxError
from sandbox.tables import load_configs, xyz_rpy_from_pose
from sandbox.units import deg_from_rad


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "fk",
        help="forward kinematics: the tool pose at joint values Q1..Qn",
        description="Print the tool pose T_base_tool (base and tool transforms "
        "included) at joint values given in radians and metres, or degrees with --deg.",
    )
    add_robot(p)
    p.add_argument(
        "q",
        metavar="Q",
        nargs="+",
        help="joint values, base to tip (rad, or deg with --deg; prismatic in m), "
        "or the name of one of the table's [configs] (such as qr)",
    )
    p.add_argument("--deg", action="store_true", help="revolute values are in degrees")
    p.add_argument(
        "--json",
        action="store_true",
        help='print JSON with key "T" (4x4 nested lists, metres)',
    )
    p.set_defaults(func=run)


def _numbers_or_config(args: argparse.Namespace) -> list[float]:
    """The joint values given, or those of a named configuration (``qr``)."""
    try:
        return [float(v) for v in args.q]
    except ValueError:
        pass
    if len(args.q) == 1:
        configs = load_configs(args.robot)
        if args.q[0] in configs:
            if args.deg:
                raise SandboxError(
                    f"--deg does not apply to the named configuration {args.q[0]!r} "
                    "(stored in radians and metres); drop --deg"
                )
            return [float(v) for v in configs[args.q[0]]]
        known = ", ".join(configs) or "none"
        raise SandboxError(
            f"{args.q[0]!r} is neither joint values nor a named configuration of "
            f"{args.robot!r} (configs: {known}); give numbers or one of the names"
        )
    bad = next(v for v in args.q if not _is_number(v))
    raise SandboxError(
        f"argument Q: invalid float value: {bad!r} (give numbers, or the name of "
        "one of the table's [configs], such as qr)"
    )


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def run(args: argparse.Namespace) -> int:
    robot = robot_from(args)
    q = joint_values(robot, _numbers_or_config(args), args.deg)
    T = robot.fkine(q)
    xyz, rpy = xyz_rpy_from_pose(T)
    shown = np.where(np.abs(T) < 5e-7, 0.0, T)  # no "-0.000000" in print
    if args.json:
        print_json({"robot": robot.name, "q": q, "T": T, "xyz": xyz, "rpy": rpy})
        return 0
    print(f"{robot.name}  q = {format_q(robot, q)}")
    print("T_base_tool =")
    for row in shown:
        print("  " + "  ".join(f"{v:>10.6f}" for v in row))
    print(f"xyz = [{', '.join(f'{v:.6f}' for v in shown[:3, 3])}] m")
    print(
        f"rpy = [{', '.join(f'{v:.4f}' for v in deg_from_rad(rpy))}] deg"
        "  (fixed x-y-z, as URDF)"
    )
    return 0
