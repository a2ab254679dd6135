"""``sandbox notebooks --out DIR [--execute]``: lessons and exercises as notebooks."""

from __future__ import annotations

import argparse
import sys


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "notebooks",
        help="write the lessons and exercises as Jupyter notebooks",
        description="Write the 11 lesson notebooks (from the lesson files) and the "
        "7 exercise notebooks (task, template cell, grading cell) into OUT, "
        "without outputs; with --execute, run each in a fresh kernel first and "
        "keep its outputs. Needs the notebooks extra: "
        'pip install "dh-sandbox[notebooks]". Exit 1 if an executed notebook '
        "failed (a lesson claim that did not hold).",
    )
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument(
        "--execute", action="store_true", help="run every notebook (nbclient)"
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="lessons use smaller samples (quick=True in the narrator cell)",
    )
    p.set_defaults(func=run)


def _progress(line: str) -> None:
    print(line)
    sys.stdout.flush()


def run(args: argparse.Namespace) -> int:
    from sandbox import notebooks

    notebooks.require(execute=args.execute)
    runs = notebooks.write_notebooks(
        args.out,
        execute_them=args.execute,
        quick=args.quick,
        progress=_progress,
    )
    failed = [r for r in runs if r.error]
    verdict = f", {len(failed)} failed" if failed else ""
    executed = " executed" if args.execute else ""
    print(f"{len(runs)} notebooks{executed} in {args.out}{verdict}")
    return 1 if failed else 0
