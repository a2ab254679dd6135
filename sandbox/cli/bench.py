"""``sandbox bench``: the speed benchmark, side by side in one process."""

from __future__ import annotations

import argparse
import sys

from sandbox.cli._common import print_json

GROUPS = ("fk single", "fk batch", "ik", "ik general arms", "trajectory")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "bench",
        help="benchmark FK, IK and trajectories side by side (medians, ratios)",
        description="Time FK (single, batches of 100 / 10 000 / 1 000 000), IK "
        "(closed form, numeric, PyBullet, roboticstoolbox-python when installed) "
        "and toppra planning in one process. Prints the machine, the median time "
        "per unit with the spread of the repeats, and the ratio to each group's "
        "reference. The machine is shared and noisy: compare ratios, not runs.",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="fewer repeats, no N = 1e6, fewer IK targets (< 30 s)",
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument(
        "--only", choices=("fk", "ik", "trajectory"), help="run one group of cases only"
    )
    p.set_defaults(func=run)


def _fmt_time(seconds: float) -> str:
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("us", 1e-6)):
        if seconds >= scale:
            return f"{seconds / scale:.3g} {unit}"
    return f"{seconds / 1e-9:.3g} ns"


def _fmt_note(key: str, value: object) -> str:
    if key == "success" and isinstance(value, float):
        return f"{key} {value:.1%}"
    if key.endswith("_s") and isinstance(value, float):  # a time in seconds
        return f"{key[:-2]} {_fmt_time(value)}"
    return f"{key} {value}"


def run(args: argparse.Namespace) -> int:
    from sandbox import bench

    groups: tuple[str, ...] = GROUPS
    if args.only == "fk":
        groups = ("fk single", "fk batch")
    elif args.only == "ik":
        groups = ("ik", "ik general arms")
    elif args.only:
        groups = (args.only,)
    progress = (
        None if args.json else (lambda msg: print(f"  ... {msg}", file=sys.stderr))
    )
    info, results = bench.run(quick=args.quick, progress=progress, groups=groups)
    if args.json:
        print_json({"machine": info, "results": [r.as_dict() for r in results]})
        return 0
    print("machine: " + ", ".join(f"{k} {v}" for k, v in info.items()))
    group = None
    for r in results:
        if r.group != group:
            group = r.group
            print(f"\n{group}")
            print(f"  {'case':<48} {'median':>10} {'spread':>21} {'ratio':>7}  notes")
        spread = f"{_fmt_time(r.spread[0])}..{_fmt_time(r.spread[1])}"
        notes = ", ".join(_fmt_note(k, v) for k, v in r.extra.items())
        print(
            f"  {r.name:<48} {_fmt_time(r.seconds) + '/' + r.unit[:6]:>10} "
            f"{spread:>21} {r.ratio:>7.2f}  {notes}"
        )
    return 0
