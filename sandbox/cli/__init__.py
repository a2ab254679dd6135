"""The ``sandbox`` command.

Each sub-command lives in its own module here with a ``register(subparsers)``
function; this module only assembles them and maps errors to exit codes:

* 0: success;
* 1: the work ran but its verdict failed (unreachable IK target, failed grade,
  a lesson claim that did not hold);
* 2: bad input, with one line on stderr and no traceback (``--debug`` shows it).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from sandbox.errors import SandboxError

__all__ = ["main"]

#: Sub-command modules, in the order ``--help`` lists them.
COMMANDS = (
    "robots",
    "fk",
    "ik",
    "urdf",
    "compare",
    "plot",
    "teach",
    "traj",
    "lesson",
    "grade",
    "import_matlab",
    "bench",
)


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error (exit 2) instead of usage + error."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="sandbox",
        description=(
            "A teaching and trajectory sandbox for serial robot arms: DH tables, "
            "forward/inverse kinematics checked against PyBullet, toppra "
            "trajectories and headless plots. ROBOT is a built-in name "
            "(see 'sandbox robots') or a path to a .toml DH table."
        ),
        epilog="Exit codes: 0 success, 1 verdict failed, 2 bad input.",
    )
    parser.add_argument(
        "--debug", action="store_true", help="show tracebacks on errors"
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        importlib.import_module(f"sandbox.cli.{name}").register(sub)
    return parser


def _parse(parser: argparse.ArgumentParser, argv: list[str]) -> argparse.Namespace:
    """Parse, letting options and joint values come in any order.

    argparse fills a ``nargs="*"`` positional (``sandbox plot ROBOT Q..``) at
    its first chance, so ``plot ur5 --deg 0 -90 ...`` would leave the values
    unrecognised.  Such leftovers are parsed again by the sub-command's own
    parser in intermixed mode (which argparse refuses for a parser that has
    sub-commands, hence the two steps).
    """
    args, extras = parser.parse_known_args(argv)
    if extras and args.command is not None:
        actions = [
            a for a in parser._actions if isinstance(a, argparse._SubParsersAction)
        ]
        command_parser = actions[0].choices[args.command]
        rest = argv[argv.index(args.command) + 1 :]
        for key, value in vars(command_parser.parse_intermixed_args(rest)).items():
            setattr(args, key, value)
    elif extras:
        parser.error(f"unrecognized arguments: {' '.join(extras)}")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code."""
    parser = build_parser()
    args = _parse(parser, list(sys.argv[1:] if argv is None else argv))
    if args.command is None:
        parser.print_help()
        return 2
    try:
        return int(args.func(args))
    except SandboxError as exc:
        if args.debug:
            raise
        print(f"sandbox {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"sandbox {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
