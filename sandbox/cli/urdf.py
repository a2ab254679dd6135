"""``sandbox urdf``: write the URDF of an arm (or of every built-in arm)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sandbox._checks import check_out_dir
from sandbox._io import atomic_write_text
from sandbox.cli._common import ROBOT_HELP, robot_from
from sandbox.errors import SandboxError
from sandbox.tables import list_robots, load_robot
from sandbox.urdf import to_urdf


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "urdf",
        help="write the URDF of an arm built from its DH table",
        description="Print (or write with -o) the URDF generated from a DH table: "
        "movable joints j1..jn, link<i> = DH frame i, last link tool0. With --all, "
        "write <name>.urdf for every built-in arm into the folder given by -o "
        "(this is how the repository's urdf/ folder is regenerated).",
    )
    p.add_argument("robot", metavar="ROBOT", nargs="?", help=ROBOT_HELP)
    p.add_argument(
        "--all", action="store_true", help="every built-in arm (needs -o DIR)"
    )
    p.add_argument("-o", "--output", metavar="PATH", help="file (or folder with --all)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.all:
        if args.robot is not None:
            raise SandboxError(
                f"urdf --all: expected no ROBOT, got {args.robot!r}. "
                "Drop ROBOT or drop --all."
            )
        if args.output is None:
            raise SandboxError(
                "urdf --all: expected a folder with -o DIR, got none. "
                "Try 'sandbox urdf --all -o urdf/'."
            )
        out = check_out_dir(args.output)
        for name in list_robots():
            path = atomic_write_text(out / f"{name}.urdf", to_urdf(load_robot(name)))
            print(path)
        return 0
    if args.robot is None:
        raise SandboxError(
            "urdf: expected ROBOT (a built-in name or a .toml table), got none. "
            "Or use --all -o DIR."
        )
    text = to_urdf(robot_from(args))
    if args.output is None:
        sys.stdout.write(text)
        return 0
    path = Path(args.output)
    if path.is_dir():
        raise SandboxError(
            f"urdf -o: expected a file name, got the folder {str(path)!r}. "
            "Add a file name such as arm.urdf."
        )
    print(atomic_write_text(path, text))
    return 0
