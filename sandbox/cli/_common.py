"""Shared pieces of the sub-commands: robot argument, joint values, target poses,
output file names, JSON."""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

import numpy as np
import numpy.typing as npt

from sandbox.dh import DHRobot
from sandbox.errors import SandboxError
from sandbox.tables import load_robot, pose_from_xyz_rpy
from sandbox.units import (
    ANGLE_PLAUSIBLE_RAD,
    check_plausible_angle,
    check_plausible_length,
    deg_from_rad,
    looks_like_degrees,
    rad_from_deg,
)

ROBOT_HELP = "built-in name (see 'sandbox robots') or path to a .toml DH table"


def add_robot(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("robot", metavar="ROBOT", help=ROBOT_HELP)


def robot_from(args: argparse.Namespace) -> DHRobot:
    return load_robot(args.robot)


def add_joint_values(parser: argparse.ArgumentParser, help: str) -> None:
    """Optional joint values ``Q ...`` (read with :func:`joint_values`)."""
    parser.add_argument("q", metavar="Q", type=float, nargs="*", help=help)


def add_target_pose(
    parser: argparse.ArgumentParser, position: str, position_help: str, rpy_help: str
) -> None:
    """A tool pose as ``POSITION X Y Z`` (metres) and ``--rpy R P Y``."""
    for flag, names, text in (
        (position, ("X", "Y", "Z"), position_help),
        ("--rpy", ("R", "P", "Y"), rpy_help),
    ):
        parser.add_argument(flag, type=float, nargs=3, metavar=names, help=text)


def target_pose(
    xyz: list[float], rpy: list[float], deg: bool
) -> npt.NDArray[np.float64]:
    """The pose of a position [m] and a fixed x-y-z roll-pitch-yaw (deg if ``deg``)."""
    angles = np.array(rpy, dtype=np.float64)
    return pose_from_xyz_rpy(xyz, rad_from_deg(angles) if deg else angles)


def check_suffix(option: str, value: str, suffix: str) -> None:
    """Refuse an output file name without ``suffix`` (case aside), before any work."""
    if not value.lower().endswith(suffix):
        raise SandboxError(f"{option} {value!r}: expected a {suffix} file name")


def joint_values(
    robot: DHRobot, values: list[float], deg: bool
) -> npt.NDArray[np.float64]:
    """CLI joint values -> SI; revolute ones converted from degrees with --deg."""
    if len(values) != robot.n:
        raise SandboxError(
            f"{robot.name or 'robot'!r} has {robot.n} joints, got {len(values)} values"
        )
    q = np.array(values, dtype=np.float64)
    if not np.all(np.isfinite(q)):
        raise SandboxError(f"joint values must be finite, got {values}")
    revolute = ~robot.is_prismatic
    if deg:
        q = np.where(revolute, rad_from_deg(q), q)
    elif looks_like_degrees(q, revolute):
        first = int(np.flatnonzero(revolute & (np.abs(q) > ANGLE_PLAUSIBLE_RAD))[0])
        check_plausible_angle(q[first], f"q{first + 1}", "add --deg")
    for i in np.flatnonzero(~revolute):
        check_plausible_length(q[i], f"q{i + 1} (prismatic)", "give metres")
    return q


def format_q(robot: DHRobot, q: npt.ArrayLike) -> str:
    """Joint vector for people: degrees for revolute joints, metres for prismatic."""
    q = np.asarray(q, dtype=np.float64)
    parts = [
        f"{v:.4f} m" if p else f"{float(deg_from_rad(v)):.3f} deg"
        for v, p in zip(q, robot.is_prismatic, strict=True)
    ]
    return "[" + ", ".join(parts) + "]"


def _clean(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return _clean(obj.tolist())
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, np.generic):
        return _clean(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def print_json(obj: Any) -> None:
    """Print strict JSON (numpy converted, NaN/inf as null)."""
    print(json.dumps(_clean(obj), indent=2, allow_nan=False))
