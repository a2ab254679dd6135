"""``sandbox import-matlab``: a MATLAB robot definition to a DH table file."""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

from sandbox.cli.robots import run_show
from sandbox.errors import MatlabError, SandboxError
from sandbox.matlab import MatlabImportWarning, read
from sandbox.tables import dumps, load_robot, save


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "import-matlab",
        help="read a MATLAB Robotics Toolbox definition into a DH table",
        description="Read a .m file written for Corke's Robotics Toolbox "
        "(Link/Revolute/Prismatic/SerialLink) or MathWorks' Robotics System "
        "Toolbox (dhparams with setFixedTransform) without running MATLAB, "
        "and print the DH table; with -o, write it as a TOML table file that "
        "'sandbox show' and every other command accept.",
    )
    p.add_argument("file", metavar="FILE.m", help="the MATLAB file")
    p.add_argument(
        "-o",
        "--output",
        metavar="TABLE.toml",
        help="write the table here (atomically) and print it as 'sandbox show' does",
    )
    p.add_argument(
        "--robot",
        metavar="NAME",
        help="the MATLAB variable holding the arm, when the file defines several",
    )
    p.add_argument("--quiet", action="store_true", help="do not list what was ignored")
    p.set_defaults(func=run_import_matlab)


def run_import_matlab(args: argparse.Namespace) -> int:
    path = Path(args.file)
    if not path.is_file():
        raise MatlabError(f"{args.file}, line 0: no such file")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", MatlabImportWarning)
        result = read(path, robot=args.robot)
    for w in caught:
        if not issubclass(w.category, MatlabImportWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    if not args.quiet:
        for note in result.notes:
            print(f"sandbox import-matlab: note: {note}", file=sys.stderr)
    for message in result.warnings:
        print(f"sandbox import-matlab: warning: {message}", file=sys.stderr)
    robot = result.robot
    if not args.quiet and result.configs:
        print(
            "sandbox import-matlab: note: named configurations kept in [configs]: "
            + ", ".join(result.configs),
            file=sys.stderr,
        )
    if args.output is None:
        print(dumps(robot, result.configs), end="")
        return 0
    try:
        out = save(robot, args.output, result.configs)
    except OSError as exc:
        raise SandboxError(
            f"cannot write {args.output} ({exc.strerror or exc})"
        ) from None
    back = load_robot(out)  # the file must load back to the same arm
    if back.links != robot.links or back.convention != robot.convention:
        raise MatlabError(  # pragma: no cover - dumps/loads round-trip exactly
            f"{args.file}, line 0: the written table {out} does not load back to "
            "the same arm"
        )
    show = argparse.Namespace(robot=str(out), convention=None, toml=False, json=False)
    run_show(show)
    print(f"\nwrote {out}")
    return 0
