"""``sandbox lesson N|all``: run guided lessons, print a summary, write an index."""

from __future__ import annotations

import argparse
import sys

from sandbox.lesson import (
    DEFAULT_SEED,
    discover,
    format_table,
    run_lessons,
    select,
    write_index,
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "lesson",
        help="run a guided lesson (or all of them)",
        description="Run lesson N, or all lessons in order: each prints its "
        "narrative, checks every claim it makes and writes its images into "
        "OUT/<lesson>/; an index (index.md, index.html) is written into OUT. "
        "Exit 1 if any claim failed.",
    )
    p.add_argument("which", metavar="N|all", nargs="?", help="lesson number, or 'all'")
    p.add_argument("--out", default="out", help="output folder (default: out/)")
    p.add_argument(
        "--seed", type=int, default=DEFAULT_SEED, help="seed of every lesson's RNG"
    )
    p.add_argument(
        "--quiet", action="store_true", help="no narrative: progress and verdicts"
    )
    p.add_argument(
        "--quick", action="store_true", help="smaller samples (for a fast check)"
    )
    p.add_argument("--list", action="store_true", help="list the lessons and exit")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    lessons = discover()
    if args.list or args.which is None:
        for info in lessons:
            print(f"{info.number:>2}  {info.title}  ({info.slug})")
        if args.which is None and not args.list:
            print("run one with 'sandbox lesson N', or all with 'sandbox lesson all'")
        return 0
    chosen = select(args.which, lessons)
    runs = run_lessons(
        chosen, args.out, seed=args.seed, quiet=args.quiet, quick=args.quick
    )
    md, html = write_index(args.out, lessons)
    print()
    print(format_table(runs))
    print(f"index: {md} and {html}")
    sys.stdout.flush()
    return 0 if all(r.exit_code == 0 for r in runs) else 1
