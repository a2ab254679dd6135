"""``sandbox lesson N|all``: run guided lessons, print a summary, write an index."""

from __future__ import annotations

import argparse
import sys

from sandbox.lesson import (
    DEFAULT_SEED,
    LessonInfo,
    LessonRun,
    discover,
    format_table,
    iter_lessons,
    select,
    write_index,
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "lesson",
        help="run a guided lesson (or several, or all of them)",
        description="Run lesson N (or N M ..., or all lessons) in order: each "
        "prints its narrative, checks every claim it makes and writes its images "
        "into OUT/<lesson>/; the handout of the lessons asked for (index.md, "
        "index.html: contents, narrative, figures, claims) is written into OUT, "
        "also after Ctrl-C (of the lessons that finished). "
        "Exit 1 if any claim failed, 130 if interrupted.",
    )
    p.add_argument(
        "which",
        metavar="N|all",
        nargs="*",
        help="lesson numbers (such as '2 4 9'), or 'all'",
    )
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
    p.add_argument(
        "--self-contained",
        action="store_true",
        help="embed the images in index.html (one file to mail or upload)",
    )
    p.add_argument("--list", action="store_true", help="list the lessons and exit")
    p.set_defaults(func=run)


def _chosen(which: list[str], lessons: list[LessonInfo]) -> list[LessonInfo]:
    """The lessons named on the command line, once each, in number order."""
    picked: dict[str, LessonInfo] = {}
    for name in which:
        picked.update((info.slug, info) for info in select(name, lessons))
    return sorted(picked.values(), key=lambda info: (info.number, info.slug))


def run(args: argparse.Namespace) -> int:
    lessons = discover()
    if args.list or not args.which:
        for info in lessons:
            print(f"{info.number:>2}  {info.title}  ({info.slug})")
        if not args.which and not args.list:
            print("run one with 'sandbox lesson N', or all with 'sandbox lesson all'")
        return 0
    chosen = _chosen(args.which, lessons)
    runs: list[LessonRun] = []
    try:
        for one in iter_lessons(
            chosen, args.out, seed=args.seed, quiet=args.quiet, quick=args.quick
        ):
            runs.append(one)
    except KeyboardInterrupt:
        # The handout of what finished, written atomically, then the usual exit.
        finished = [r.info for r in runs]
        md, html = write_index(args.out, finished, self_contained=args.self_contained)
        print(f"\ninterrupted after {len(runs)} of {len(chosen)} lesson(s)")
        print(format_table(runs))
        print(f"index of the finished lessons: {md} and {html}")
        sys.stdout.flush()
        raise
    md, html = write_index(args.out, chosen, self_contained=args.self_contained)
    print()
    print(format_table(runs))
    print(f"index: {md} and {html}")
    sys.stdout.flush()
    return 0 if all(r.exit_code == 0 for r in runs) else 1
