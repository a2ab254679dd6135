"""``sandbox teach``: the arm in PyBullet's GUI, one slider per joint."""

from __future__ import annotations

import argparse
import sys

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
from sandbox.errors import SandboxError
from sandbox.tables import pose_from_xyz_rpy


def add_gui_options(p: argparse.ArgumentParser) -> None:
    """``--screenshot FILE.png --frames N``, shared by every GUI command."""
    p.add_argument(
        "--screenshot",
        metavar="FILE.png",
        help="save the window as a PNG after --frames steps, then exit",
    )
    p.add_argument(
        "--frames",
        type=int,
        metavar="N",
        help="run N steps (about 30 a second) and exit (default: until the "
        "window is closed)",
    )


def check_gui_options(args: argparse.Namespace) -> None:
    if args.frames is not None and args.frames < 1:
        raise SandboxError(
            f"--frames must be a positive number of steps, got {args.frames}"
        )
    if args.screenshot is not None:
        check_suffix("--screenshot", args.screenshot, ".png")
        if args.frames is None:
            args.frames = 30


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "teach",
        help="move the arm with one slider per joint in PyBullet's GUI",
        description="Open PyBullet's GUI with the arm (from its generated URDF), "
        "one slider per joint within its limits, every DH frame drawn as an "
        "x/y/z triad (red/green/blue) from our own FK, and the tool pose and "
        "joint values shown live.  Enter (or the button) prints a line to paste "
        "into 'sandbox fk'.  --target X Y Z [--rpy R P Y] draws a target and 'n' "
        "(or the button) cycles through its IK solutions (closed form, or "
        "numeric where the arm has none).  Needs a display: under none, run "
        "'xvfb-run -a sandbox teach ...'.",
        epilog="Exit codes: 0 success, 2 bad input or no display.",
    )
    add_robot(p)
    add_joint_values(
        p,
        "start joint values (rad, or deg with --deg; prismatic in m); default zeros",
    )
    p.add_argument(
        "--deg",
        action="store_true",
        help="joint values, sliders and --rpy in degrees for revolute joints",
    )
    add_target_pose(
        p,
        "--target",
        "IK target position of the tool [m]",
        "target roll-pitch-yaw, fixed x-y-z (rad, or deg with --deg); "
        "default the tool's orientation at the start",
    )
    add_gui_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    robot = robot_from(args)
    q0 = joint_values(robot, args.q, args.deg) if args.q else None
    if q0 is not None and np.any((q0 < robot.qlim[:, 0]) | (q0 > robot.qlim[:, 1])):
        raise SandboxError(
            f"{args.robot!r}: expected start values within the joint limits "
            f"{np.round(robot.qlim, 4).tolist()} (rad, m), got {q0.round(4).tolist()}"
        )
    check_gui_options(args)
    target = None
    if args.rpy is not None and args.target is None:
        raise SandboxError(
            "--rpy gives the orientation of a --target; add --target X Y Z"
        )
    if args.target is not None:
        start = robot.fkine(np.zeros(robot.n) if q0 is None else q0)
        if args.rpy is None:
            target = pose_from_xyz_rpy(args.target, np.zeros(3))
            target[:3, :3] = start[:3, :3]
        else:
            target = target_pose(args.target, args.rpy, args.deg)
    from sandbox.interactive import TeachSession, require_display

    require_display("teach")
    with TeachSession(robot, q0, deg=args.deg, target=target, name=args.robot) as s:
        if target is not None:
            print(
                f"{len(s.solutions)} IK solution(s) within the limits; press n to cycle"
            )
        print("Enter prints a line for 'sandbox fk'; close the window to quit")
        sys.stdout.flush()
        shot = s.run(frames=args.frames, screenshot=args.screenshot)
        if args.frames is not None:
            q = s.read_q()
            print(f"{s.fk_line(q)}   # {s.pose_text(q)}")
    if shot is not None:
        print(f"wrote {shot}")
    return 0
