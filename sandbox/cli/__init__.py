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
import difflib
import importlib
import os
import sys
import warnings
from collections.abc import Sequence

from sandbox.errors import SandboxError, UnitWarning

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
    "notebooks",
    "grade",
    "import_matlab",
    "import_urdf",
    "bench",
)


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error (exit 2) instead of usage + error."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(
            2,
            f"{self.prog}: error: {_did_you_mean(message)} "
            f"(see '{self.prog} --help')\n",
        )


def _did_you_mean(message: str) -> str:
    """argparse's "invalid choice: 'iks' (choose from ...)" with a suggestion."""
    if "invalid choice: '" not in message or "(choose from " not in message:
        return message
    given = message.split("invalid choice: '", 1)[1].split("'", 1)[0]
    choices = [
        c.strip().strip("'")
        for c in message.split("(choose from ", 1)[1].rstrip(")").split(",")
    ]
    close = difflib.get_close_matches(given, choices, n=1, cutoff=0.6)
    return message + (f"; did you mean {close[0]!r}?" if close else "")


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
        "--debug", action="store_true", help="show tracebacks on errors (anywhere)"
    )
    parser.add_argument(
        "--strict",
        action="store_true",
        help="values that look like the wrong unit (degrees for radians, mm "
        "for metres) are errors, not warnings (anywhere on the line)",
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


#: Options of the whole command line, accepted anywhere on it.
GLOBAL_FLAGS = ("--debug", "--strict")


def _global_flags(argv: list[str]) -> tuple[list[str], dict[str, bool]]:
    """Take ``--debug`` and ``--strict`` from anywhere before a ``--``."""
    end = argv.index("--") if "--" in argv else len(argv)
    flags = {f[2:]: f in argv[:end] for f in GLOBAL_FLAGS}
    rest = [a for a in argv[:end] if a not in GLOBAL_FLAGS] + argv[end:]
    return rest, flags


def _show_warning(command: str):
    def show(message, category, filename, lineno, file=None, line=None) -> None:
        print(f"sandbox {command}: warning: {message}", file=sys.stderr)

    return show


def _silence_stdout() -> None:
    """Point stdout at /dev/null after a broken pipe, so that the interpreter's
    final flush does not fail again (Python's documented recipe)."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):  # stdout without a file descriptor
        pass


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code."""
    args_list, flags = _global_flags(list(sys.argv[1:] if argv is None else argv))
    parser = build_parser()
    args = _parse(parser, args_list)
    args.debug, args.strict = flags["debug"], flags["strict"]
    if args.command is None:
        parser.print_help()
        return 2
    with warnings.catch_warnings():
        warnings.simplefilter("error" if args.strict else "default", UnitWarning)
        warnings.showwarning = _show_warning(args.command)
        try:
            code = int(args.func(args))
            sys.stdout.flush()  # a closed pipe shows here, not at exit
            return code
        except SandboxError as exc:
            if args.debug:
                raise
            print(f"sandbox {args.command}: error: {exc}", file=sys.stderr)
            return 2
        except KeyboardInterrupt:
            print(f"sandbox {args.command}: interrupted", file=sys.stderr)
            return 130
        except BrokenPipeError:
            # The reader went away (``sandbox ... | head``): not a success, as
            # a shell reports a process killed by SIGPIPE (128 + 13).
            _silence_stdout()
            return 141
