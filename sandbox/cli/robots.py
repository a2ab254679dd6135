"""``sandbox robots`` and ``sandbox show``."""

from __future__ import annotations

import argparse

import numpy as np

from sandbox.cli._common import add_robot, print_json, robot_from
from sandbox.dh import convert
from sandbox.tables import dumps, list_robots, load_robot, xyz_rpy_from_pose
from sandbox.units import deg_from_rad


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "robots",
        help="list the built-in arms",
        description="List the built-in arms with joints and convention.",
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run_robots)

    p = sub.add_parser(
        "show",
        help="the DH table, with units and conventions",
        description="Print a DH table in SI units with degrees alongside, its "
        "convention and link-transform formula, limits, base, tool and source.",
    )
    add_robot(p)
    p.add_argument("--json", action="store_true", help="print JSON (SI units)")
    p.add_argument(
        "--convention",
        choices=("standard", "modified"),
        help="rewrite the same arm in this convention first",
    )
    p.add_argument("--toml", action="store_true", help="print as a TOML table file")
    p.set_defaults(func=run_show)


def run_robots(args: argparse.Namespace) -> int:
    rows = []
    for name in list_robots():
        r = load_robot(name)
        kinds = "".join("P" if p else "R" for p in r.is_prismatic)
        rows.append(
            {
                "name": name,
                "title": r.name,
                "joints": r.n,
                "convention": r.convention,
                "kinds": kinds,
            }
        )
    if args.json:
        print_json(rows)
        return 0
    print(f"{'name':<12} {'joints':>6}  {'convention':<10} {'kinds':<8} title")
    for row in rows:
        print(
            f"{row['name']:<12} {row['joints']:>6}  {row['convention']:<10} "
            f"{row['kinds']:<8} {row['title']}"
        )
    return 0


FORMULA = {
    "standard": "SDH: A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)"
    "   (row i = a_i, alpha_i, d_i, theta_i)",
    "modified": "MDH: A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)"
    "   (row i = a_{i-1}, alpha_{i-1}, d_i, theta_i)",
}


def run_show(args: argparse.Namespace) -> int:
    robot = robot_from(args)
    if args.convention:
        robot = convert(robot, args.convention)
    if args.toml:
        print(dumps(robot), end="")
        return 0
    if args.json:
        print_json(
            {
                "name": robot.name,
                "convention": robot.convention,
                "source": robot.source,
                "units": {"length": "m", "angle": "rad"},
                "links": [
                    {
                        "a": lk.a,
                        "alpha": lk.alpha,
                        "d": lk.d,
                        "theta": lk.theta,
                        "type": lk.kind,
                        "qlim": list(lim),
                        "vmax": lk.vmax,
                        "amax": lk.amax,
                        "flip": lk.flip,
                    }
                    for lk, lim in zip(robot.links, robot.qlim, strict=True)
                ],
                "base": robot.base,
                "tool": robot.tool,
            }
        )
        return 0
    print(f"{robot.name}  ({robot.n} joints, {robot.convention} DH)")
    if robot.source:
        print(f"source: {robot.source}")
    print(FORMULA[robot.convention])
    print(
        "joint value: revolute angle = q + theta, prismatic offset = q + d"
        "   (metres, radians)"
    )
    print()
    print(
        f"{'j':>2} {'type':<9} {'a [m]':>9} {'alpha [deg]':>11} {'d [m]':>9} "
        f"{'theta [deg]':>11}  {'qlim':<24}"
    )
    for i, (lk, lim) in enumerate(zip(robot.links, robot.qlim, strict=True), start=1):
        if lk.is_prismatic:
            lim_text = f"[{lim[0]:.4f}, {lim[1]:.4f}] m"
        else:
            lo, hi = deg_from_rad(lim)
            lim_text = f"[{lo:.1f}, {hi:.1f}] deg"
        print(
            f"{i:>2} {lk.kind:<9} {lk.a:>9.5f} {float(deg_from_rad(lk.alpha)):>11.3f} "
            f"{lk.d:>9.5f} {float(deg_from_rad(lk.theta)):>11.3f}  {lim_text:<24}"
        )
    flipped = [str(i) for i, lk in enumerate(robot.links, start=1) if lk.flip]
    if flipped:
        print(
            f"flipped joints (move the other way: -q + theta, -q + d): "
            f"{', '.join(flipped)}"
        )
    for label, values, unit in (
        ("vmax", robot.vmax, "/s"),
        ("amax", robot.amax, "/s^2"),
    ):
        if np.all(np.isfinite(values)):
            print(
                f"{label} [rad{unit} or m{unit}]: "
                + ", ".join(f"{v:g}" for v in values)
            )
    for key in ("base", "tool"):
        T = getattr(robot, key)
        if not np.array_equal(T, np.eye(4)):
            xyz, rpy = xyz_rpy_from_pose(T)
            print(
                f"{key}: xyz = {np.round(xyz, 6).tolist()} m, "
                f"rpy = {np.round(deg_from_rad(rpy), 3).tolist()} deg"
            )
    return 0
