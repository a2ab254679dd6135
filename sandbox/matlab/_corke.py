"""Corke's Robotics Toolbox arm: ``SerialLink`` and its build into a ``DHRobot``.

Package-private helper of :mod:`sandbox.matlab` (see its docstring for the
semantics).  The links it holds are in :mod:`sandbox.matlab._corke_links`.
"""

from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np

from sandbox.dh import DHRobot
from sandbox.matlab._corke_links import CorkeLink, LinkArray, LinkClass
from sandbox.matlab._eval import Interpreter
from sandbox.matlab._tools import (
    SE3,
    _dhlink,
    _dhrobot,
    _options,
    _pose,
    _qlim,
    _text,
)
from sandbox.matlab._values import MCell, MObject, Opaque, describe, num, scalar

_LINK = LinkClass("Link", None, modified=False)

# -- Corke's toolbox: SerialLink ---------------------------------------------------
_ROBOT_IGNORED_PROPS = (
    "manufacturer",
    "configs",
    "ikineType",
    "ikine_type",
    "comment",
    "model3d",
    "plotopt",
    "plotopt3d",
    "ikine",
    "gravity",
    "fast",
    "faces",
    "points",
    "trail",
    "interface",
)
_ROBOT_IGNORED_METHODS = (
    "plot",
    "plot3d",
    "teach",
    "display",
    "animate",
    "fkine",
    "ikine",
    "ikine6s",
    "ikcon",
    "ikunc",
    "ikinem",
    "jacob0",
    "jacobe",
    "jtraj",
    "rne",
    "gravload",
    "inertia",
    "accel",
    "fdyn",
    "maniplty",
    "islimit",
    "getpos",
    "nofriction",
    "dyn",
    "char",
    "A",
)


class CorkeRobot(MObject):
    """A toolbox ``SerialLink`` arm."""

    kind = "SerialLink"
    is_robot = True

    def __init__(self, links: LinkArray, line: int) -> None:
        self.links = links
        self.line = line
        self.name = ""
        #: Named configurations of the 'configs' option, name -> row.
        self.configs: dict[str, np.ndarray] = {}
        self.base = np.eye(4)
        self.tool = np.eye(4)

    def get(self, name: str, ip: Interpreter, line: int) -> Any:
        if name == "n":
            return num(self.links.length())
        if name == "links":
            return self.links
        if name == "name":
            return self.name
        if name in ("base", "tool"):
            return SE3(getattr(self, name).copy())
        if name == "qlim":
            rows = [
                lk.qlim
                if lk.qlim is not None
                else ((-math.pi, math.pi) if lk.sigma == 0 else (-math.inf, math.inf))
                for lk in self.links.links
            ]
            return num(rows) if rows else num(np.zeros((0, 2)))
        if name in ("offset", "a", "d", "alpha", "theta"):
            return num([getattr(lk, name) for lk in self.links.links])
        if name in ("mdh",):
            return num(self.links.links[0].mdh if self.links.links else 0)
        if name in _ROBOT_IGNORED_PROPS:
            return Opaque(f"{name} of the arm, line {line}")
        return super().get(name, ip, line)

    def set(self, name: str, value: Any, ip: Interpreter, line: int) -> None:
        if name in ("base", "tool"):
            if isinstance(value, np.ndarray) and value.size == 0:
                setattr(self, name, np.eye(4))
            elif isinstance(value, np.ndarray) and value.size == 3:
                # the toolbox makes SE3(v) of a 3-vector: a translation
                T = np.eye(4)
                T[:3, 3] = value.ravel()
                setattr(self, name, _pose(T, ip, line, f"SerialLink.{name}"))
            else:
                setattr(self, name, _pose(value, ip, line, f"SerialLink.{name}"))
        elif name == "name":
            self.name = _text(value, ip, line, "SerialLink.name")
        elif name == "qlim":
            n = self.links.length()
            if not isinstance(value, np.ndarray) or value.shape != (n, 2):
                raise ip.fail(
                    line,
                    f"SerialLink.qlim: expected a {n}x2 matrix, got {describe(value)}",
                )
            for k, lk in enumerate(self.links.links):
                lk.qlim = _qlim(value[k], ip, line, f"SerialLink.qlim row {k + 1}")
        elif name == "offset":
            n = self.links.length()
            if not isinstance(value, np.ndarray) or value.size != n:
                raise ip.fail(
                    line,
                    f"SerialLink.offset: expected {n} numbers, got {describe(value)}",
                )
            for k, lk in enumerate(self.links.links):
                lk.offset = scalar(num(value.ravel()[k]), ip, line, "SerialLink.offset")
        elif name == "links":
            if isinstance(value, CorkeLink):
                value = LinkArray([value], line)
            if not isinstance(value, LinkArray):
                raise ip.fail(
                    line, f"SerialLink.links: expected Links, got {describe(value)}"
                )
            self.links = value
        elif name == "configs":
            self.configs.update(_configs(value, ip, line))
        elif name in ("n", "mdh", "links"):
            super().set(name, value, ip, line)
        else:
            # Every other SerialLink property (plot options, ikine choice,
            # comments, dynamics) leaves the kinematics as they are.
            ip.note(
                line, f"SerialLink.{name} ignored: it does not change the kinematics"
            )

    def method(self, name: str, args: list[Any], ip: Interpreter, line: int) -> Any:
        if name not in _ROBOT_PROPERTIES:
            # Any other method only uses the arm (plots, kinematics, dynamics,
            # perturb, ...): its result is opaque.
            ip.note(
                line,
                f"{name}(...) on the arm ignored: the reader only reads the definition",
            )
            return Opaque(f"{name}(...) of the arm, line {line}")
        return NotImplemented


#: What ``robot.NAME`` reads as a property (anything else is a method).
_ROBOT_PROPERTIES = frozenset(
    {"n", "links", "name", "base", "tool", "qlim", "offset", "a", "d", "alpha"}
    | {"theta", "mdh", *_ROBOT_IGNORED_PROPS}
)


def _configs(value: Any, ip: Interpreter, line: int) -> dict[str, np.ndarray]:
    """The 'configs' option, a cell {'qz', qz, 'qr', qr, ...}: name -> row."""
    if not isinstance(value, MCell) or value.cells.size % 2:
        ip.note(
            line,
            f"'configs' ignored: expected {{'name', q, ...}}, got {describe(value)}",
        )
        return {}
    flat = list(value.cells.ravel(order="F"))
    out = {}
    for name, q in zip(flat[::2], flat[1::2], strict=True):
        if isinstance(name, str) and isinstance(q, np.ndarray) and q.size:
            out[str(name)] = num(q.ravel())
        else:
            ip.note(
                line, f"configuration {describe(name)} ignored: not a name and numbers"
            )
    return out


def _serial_link(ip: Interpreter, args: list[Any], line: int) -> CorkeRobot:
    if not args:
        raise ip.fail(
            line, "SerialLink() needs the links, as in SerialLink(L, 'name', 'arm')"
        )
    first, rest = args[0], args[1:]
    keys = (
        "name",
        "comment",
        "manufacturer",
        "base",
        "tool",
        "offset",
        "qlim",
        "plotopt",
        "plotopt3d",
        "model3d",
        "ikine",
        "gravity",
        "configs",
    )
    values, flags = _options(
        ip, rest, line, "SerialLink", keys, ("modified", "fast", "nofast")
    )
    if isinstance(first, CorkeRobot):
        links = LinkArray([copy.copy(lk) for lk in first.links.links], line)
        robot = CorkeRobot(links, line)
        robot.name, robot.base, robot.tool = (
            first.name + " copy",
            first.base,
            first.tool,
        )
    elif isinstance(first, CorkeLink):
        robot = CorkeRobot(LinkArray([first], line), line)
    elif isinstance(first, LinkArray):
        robot = CorkeRobot(first, line)
    elif (
        isinstance(first, np.ndarray)
        and first.ndim == 2
        and first.shape[1] >= 4
        and first.shape[0] >= 1
    ):
        rows = [
            _LINK(
                ip,
                [num(first[k])] + (["modified"] if "modified" in flags else []),
                line,
            )
            for k in range(first.shape[0])
        ]
        robot = CorkeRobot(LinkArray(rows, line), line)
    else:
        raise ip.fail(
            line, f"SerialLink(...): expected a Link array, got {describe(first)}"
        )
    if robot.links.length() == 0:
        raise ip.fail(line, "SerialLink(...): the Link array is empty")
    mdh = {lk.mdh for lk in robot.links.links}
    if len(mdh) > 1:
        raise ip.fail(
            line, "SerialLink(...): the robot has mixed standard and modified DH links"
        )
    for key, value in values.items():
        if key in ("base", "tool", "name", "offset", "qlim"):
            robot.set(key, value, ip, line)
        elif key == "configs":
            robot.configs.update(_configs(value, ip, line))
        else:
            ip.note(
                line,
                f"SerialLink option {key!r} ignored: it does not change the kinematics",
            )
    return robot


def _build_corke(
    ip: Interpreter, robot: CorkeRobot, variable: str, source: str
) -> DHRobot:
    links = []
    mdh = {lk.mdh for lk in robot.links.links}
    if len(mdh) > 1:
        raise ip.fail(
            robot.line,
            f"{variable}: the robot has mixed standard and modified DH links",
        )
    for k, lk in enumerate(robot.links.links, start=1):
        if lk.sigma == 0:
            if lk.theta != 0.0:
                ip.warn(
                    lk.line,
                    f"link {k} is revolute, so the toolbox ignores its theta = "
                    f"{lk.theta!r} (the joint variable replaces it); the imported "
                    "arm uses "
                    f"theta = offset = {lk.offset!r}. Put a zero angle in 'offset'",
                )
            fields = dict(
                a=lk.a, alpha=lk.alpha, d=lk.d, theta=lk.offset, kind="revolute"
            )
            fields["flip"] = lk.flip
        else:
            if lk.d != 0.0:
                ip.warn(
                    lk.line,
                    f"link {k} is prismatic, so the toolbox ignores its d = "
                    f"{lk.d!r} (the joint variable replaces it); the imported arm uses "
                    f"d = offset = {lk.offset!r}. Put a zero extension in 'offset'",
                )
            fields = dict(
                a=lk.a, alpha=lk.alpha, d=lk.offset, theta=lk.theta, kind="prismatic"
            )
            fields["flip"] = lk.flip
        links.append(_dhlink(ip, lk.line, k, fields, lk.qlim))
    return _dhrobot(
        ip,
        robot.line,
        links,
        "modified" if mdh == {1} else "standard",
        robot.name or variable,
        robot.base,
        robot.tool,
        source,
    )
