"""``sandbox plot``: a picture of the arm, its frames, or its IK branches."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from sandbox.cli._common import add_robot, joint_values, robot_from
from sandbox.dh import Convention, convert
from sandbox.errors import SandboxError
from sandbox.tables import pose_from_xyz_rpy
from sandbox.units import rad_from_deg

_FRAMES: dict[str, Convention] = {"sdh": "standard", "mdh": "modified"}


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "plot",
        help="draw the arm and its DH frames at Q1..Qn to a PNG",
        description="Draw the arm at joint values Q1..Qn (radians and metres, or "
        "degrees with --deg) with every DH frame as an x/y/z triad, and write a "
        "PNG.  --frames sdh|mdh draws the frames of that convention (the same "
        "arm, converted), --frames both puts the two side by side.  With "
        "--solutions, draws every closed-form IK solution for the target "
        "--xyz/--rpy instead (no Q needed).  Prints the path written.",
    )
    add_robot(p)
    p.add_argument(
        "q",
        metavar="Q",
        type=float,
        nargs="*",
        help="joint values, base to tip (rad, or deg with --deg; prismatic in m)",
    )
    p.add_argument(
        "-o", "--output", required=True, metavar="FILE.png", help="PNG file to write"
    )
    p.add_argument(
        "--deg",
        action="store_true",
        help="revolute values (and --rpy) are in degrees",
    )
    p.add_argument(
        "--frames",
        choices=("sdh", "mdh", "both"),
        default=None,
        help="convention of the frames drawn (default: the table's own)",
    )
    p.add_argument(
        "--solutions",
        action="store_true",
        help="draw every closed-form IK solution for --xyz/--rpy",
    )
    p.add_argument(
        "--xyz",
        type=float,
        nargs=3,
        metavar=("X", "Y", "Z"),
        help="target position of the tool [m] (with --solutions)",
    )
    p.add_argument(
        "--rpy",
        type=float,
        nargs=3,
        metavar=("R", "P", "Y"),
        help="target roll-pitch-yaw, fixed x-y-z (rad, or deg with --deg)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import sandbox.plot as plot
    from sandbox.ik import analytic

    robot = robot_from(args)
    out = Path(args.output)
    if out.suffix.lower() != ".png":
        raise SandboxError(f"-o {args.output!r}: expected a .png file name")
    if args.solutions:
        if args.q:
            raise SandboxError(
                "--solutions takes the target from --xyz/--rpy, not joint values; "
                f"got {len(args.q)} values"
            )
        if args.xyz is None or args.rpy is None:
            raise SandboxError("--solutions needs both --xyz X Y Z and --rpy R P Y")
        if args.frames == "both":
            raise SandboxError("--solutions draws one convention: use sdh or mdh")
        rpy = np.array(args.rpy, dtype=np.float64)
        if args.deg:
            rpy = rad_from_deg(rpy)
        T = pose_from_xyz_rpy(args.xyz, rpy)
        solutions = np.asarray(analytic(robot, T), dtype=np.float64)
        shown = robot if args.frames is None else convert(robot, _FRAMES[args.frames])
        written = plot.ik_solutions(shown, T, solutions, path=out)
        print(written)
        if len(solutions) == 0:
            print(
                "sandbox plot: the target is unreachable (no solution drawn)",
                file=sys.stderr,
            )
            return 1
        return 0
    if args.xyz is not None or args.rpy is not None:
        raise SandboxError("--xyz/--rpy are for --solutions; add --solutions")
    q = joint_values(robot, args.q, args.deg)
    if args.frames == "both":
        written = plot.conventions(robot, q, path=out)
    else:
        shown = robot if args.frames is None else convert(robot, _FRAMES[args.frames])
        written = plot.robot(shown, q, path=out)
    print(written)
    return 0
