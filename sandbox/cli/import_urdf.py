"""``sandbox import-urdf``: a URDF chain to a DH table file, with base and tool."""

from __future__ import annotations

import argparse
import sys
import warnings

import numpy as np

from sandbox.cli.robots import print_table
from sandbox.errors import SandboxError, UrdfError
from sandbox.tables import load_robot, save


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "import-urdf",
        help="extract the DH table (with base and tool) of a URDF chain",
        description="Read a URDF (a file, or pybullet_data:<path> for files "
        "shipped with PyBullet), take the chain from --root to --tip, and "
        "extract a DH table whose FK, with the printed base and tool "
        "transforms, equals the URDF chain's FK at every configuration. "
        "Prints the table, the choices made where the table is not unique, "
        "and the FK check; with -o, writes a TOML table file (with [base] and "
        "[tool]) that every other command accepts.",
    )
    p.add_argument("file", metavar="FILE.urdf", help="the URDF file")
    p.add_argument("--tip", metavar="LINK", help="last link of the chain")
    p.add_argument("--root", metavar="LINK", help="first link (default the root)")
    p.add_argument(
        "--convention",
        choices=("standard", "modified"),
        default="standard",
        help="standard (SDH, default) or modified (MDH, Craig) rows",
    )
    p.add_argument("-o", "--output", metavar="TABLE.toml", help="write the table")
    p.add_argument(
        "--allow-near-parallel",
        action="store_true",
        help="accept the exact table when consecutive axes are nearly parallel "
        "(large d offsets) instead of refusing",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from sandbox.urdf import import_urdf

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # the notes are printed
        result = import_urdf(
            args.file,
            tip=args.tip,
            root=args.root,
            convention=args.convention,
            strict=not args.allow_near_parallel,
        )
    robot = result.robot
    print(f"{args.file}: chain {result.root} -> {result.tip}")
    print(f"joints 1..{robot.n}: {', '.join(result.joints)}")
    if result.fixed:
        print(f"fixed joints folded in: {', '.join(result.fixed)}")
    print()
    print_table(robot)
    print()
    print("choices made:")
    for choice in result.choices:
        print(f"  - {choice}")
    for note in result.near_parallel:
        print(f"  ! {note}")
    c = result.check
    print(
        f"FK check: base @ table @ tool vs the URDF chain at {c.samples} random "
        f"configurations: max {c.pos_max:.2g} m, {c.rot_max:.2g} rad "
        f"(bound {c.atol:g})"
    )
    if args.output is None:
        return 0
    try:
        out = save(robot, args.output)
    except OSError as exc:
        raise SandboxError(
            f"cannot write {args.output} ({exc.strerror or exc})"
        ) from None
    back = load_robot(out)
    low, high = robot.qlim[:, 0], robot.qlim[:, 1]
    q = np.random.default_rng(0).uniform(low, high, size=(c.samples, robot.n))
    gap = float(np.abs(back.fkine(q) - robot.fkine(q)).max())
    if back.links != robot.links or gap > c.atol:  # pragma: no cover - exact I/O
        raise UrdfError(f"{out}: the written table does not load back ({gap:.2g} m)")
    print(f"wrote {out} (loads back: FK differs by at most {gap:.2g})", file=sys.stdout)
    return 0
