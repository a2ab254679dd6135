"""``sandbox plot``: a picture of the arm, its frames, or its IK branches."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from sandbox.cli._common import (
    add_joint_values,
    add_robot,
    add_target_pose,
    check_suffix,
    joint_values,
    robot_from,
    target_pose,
)
from sandbox.dh import Convention, convert
from sandbox.errors import SandboxError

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
    add_joint_values(
        p, "joint values, base to tip (rad, or deg with --deg; prismatic in m)"
    )
    p.add_argument("-o", "--output", metavar="FILE.png", help="PNG file to write")
    p.add_argument(
        "--html",
        metavar="FILE.html",
        help="also (or instead) write an interactive 3D page (plotly, works "
        "offline: rotate, zoom, hover values, a slider over IK solutions); "
        'needs pip install "dh-sandbox[interactive]"',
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
    add_target_pose(
        p,
        "--xyz",
        "target position of the tool [m] (with --solutions)",
        "target roll-pitch-yaw, fixed x-y-z (rad, or deg with --deg)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import sandbox.plot as plot
    from sandbox.ik import analytic

    robot = robot_from(args)
    if args.output is None and args.html is None:
        raise SandboxError("give -o FILE.png (a picture) and/or --html FILE.html")
    out = Path(args.output) if args.output is not None else None
    if out is not None and out.suffix.lower() != ".png":
        raise SandboxError(f"-o {args.output!r}: expected a .png file name")
    if args.html is not None:
        _check_html(args)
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
        T = target_pose(args.xyz, args.rpy, args.deg)
        solutions = np.asarray(analytic(robot, T), dtype=np.float64)
        shown = robot if args.frames is None else convert(robot, _FRAMES[args.frames])
        if out is not None:
            print(plot.ik_solutions(shown, T, solutions, path=out))
        if args.html is not None and len(solutions):
            labels = plot.branch_labels(robot, solutions)
            _page(shown, solutions, args.html, labels, "IK solutions of one target")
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
    shown = (
        robot if args.frames in (None, "both") else convert(robot, _FRAMES[args.frames])
    )
    if out is not None:
        if args.frames == "both":
            print(plot.conventions(robot, q, path=out))
        else:
            print(plot.robot(shown, q, path=out))
    if args.html is not None:
        _page(shown, q[None], args.html, ["q"], None)
    return 0


def _check_html(args: argparse.Namespace) -> None:
    """Refuse a bad --html before any work (and without plotly, say so)."""
    from sandbox.interactive import require_plotly

    check_suffix("--html", args.html, ".html")
    if args.frames == "both":
        raise SandboxError("--html draws one convention: use --frames sdh or mdh")
    require_plotly("sandbox plot --html")


def _page(robot, qs, path: str, labels: list[str], title: str | None) -> None:
    from sandbox.interactive import arm_page

    name = f"{robot.name or 'robot'} ({robot.convention} DH)"
    written = arm_page(
        robot, qs, path, labels=labels, title=f"{name}: {title}" if title else None
    )
    print(written)
