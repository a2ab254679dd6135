"""``sandbox compare``: handwritten FK against PyBullet and pytransform3d.

Without ``--urdf`` the arm's own URDF (``sandbox urdf``) is loaded; with
``--urdf FILE --link NAME`` a vendor URDF is compared up to constant base and
tool offsets.  ``FILE`` may be ``pybullet_data:<path>`` for files shipped
with PyBullet.  Exit code 1 when the agreement verdict fails.
"""

from __future__ import annotations

import argparse

from sandbox.cli._common import add_robot, print_json, robot_from
from sandbox.errors import SandboxError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "compare",
        help="handwritten FK vs PyBullet (and pytransform3d, or a vendor URDF)",
        description="Compare the handwritten FK of ROBOT (frames 1..n and the tool) "
        "with PyBullet on the generated URDF, through both readings of "
        "getLinkState (exact COM fields 0/1, single-precision link-frame fields "
        "4/5), and with pytransform3d's UrdfTransformManager. With --urdf FILE "
        "--link NAME, compare with a vendor URDF instead: estimate the constant "
        "base and tool offsets and report the spread left after removing them. "
        "FILE may be written pybullet_data:<path>, e.g. "
        "pybullet_data:franka_panda/panda.urdf. Exit 1 when the verdict fails.",
    )
    add_robot(p)
    p.add_argument(
        "--samples",
        type=int,
        default=100,
        metavar="N",
        help="random configurations inside the joint limits (default 100)",
    )
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--urdf", metavar="FILE", help="a vendor URDF to compare with")
    p.add_argument("--link", metavar="NAME", help="end-effector link of --urdf")
    p.add_argument(
        "--exact",
        action="store_true",
        help="with --urdf: read the exact COM fields (inertial frame removed) "
        "instead of the single-precision link-frame fields",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from sandbox import compare

    if args.samples < 1:
        raise SandboxError(
            f"--samples: expected a positive integer, got {args.samples}"
        )
    if (args.urdf is None) != (args.link is None):
        raise SandboxError(
            "compare: --urdf and --link go together, got only one. "
            "Example: --urdf pybullet_data:franka_panda/panda.urdf --link panda_link8"
        )
    if args.exact and args.urdf is None:
        raise SandboxError(
            "compare --exact: expected --urdf FILE --link NAME with it, got none. "
            "Without --urdf both PyBullet readings are always reported."
        )
    robot = robot_from(args)
    if args.urdf is not None:
        result = compare.compare_vendor(
            robot, args.urdf, args.link, args.samples, args.seed, exact=args.exact
        )
        if args.json:
            print_json(result.to_dict())
        else:
            print(compare.format_vendor(result))
        return 0 if result.passed else 1
    rows = compare.fk_agreement(robot, args.samples, args.seed)
    if args.json:
        print_json(
            {
                "robot": robot.name,
                "passed": all(r.passed for r in rows),
                "rows": [r.to_dict() for r in rows],
            }
        )
    else:
        print(compare.format_agreement(rows))
    return 0 if all(r.passed for r in rows) else 1
