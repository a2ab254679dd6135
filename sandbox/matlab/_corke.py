"""Corke's Robotics Toolbox objects: ``Link`` and its subclasses, ``SerialLink``.

Package-private helper of :mod:`sandbox.matlab` (see its docstring for the
semantics).  Links are handle objects, as in MATLAB: ``robot.links(2).a = 1``
changes ``L(2)`` too.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from typing import Any

import numpy as np

from sandbox.dh import DHRobot
from sandbox.matlab._eval import (
    COLON,
    Interpreter,
    MCell,
    MObject,
    Opaque,
    describe,
    num,
    scalar,
)
from sandbox.matlab._tools import (
    _DYNAMICS,
    SE3,
    _dhlink,
    _dhrobot,
    _options,
    _pose,
    _qlim,
    _text,
)


# -- Corke's toolbox -------------------------------------------------------------
class CorkeLink(MObject):
    """A toolbox ``Link``: a handle object, as in MATLAB."""

    kind = "Link"
    _NUMERIC = ("theta", "d", "a", "alpha", "offset")

    def __init__(self, line: int) -> None:
        self.line = line
        self.theta = 0.0
        self.d = 0.0
        self.a = 0.0
        self.alpha = 0.0
        self.offset = 0.0
        self.sigma = 0
        self.mdh = 0
        self.qlim: tuple[float, float] | None = None
        self.flip = False

    def get(self, name: str, ip: Interpreter, line: int) -> Any:
        if name in self._NUMERIC:
            return num(getattr(self, name))
        if name in ("sigma", "mdh"):
            return num(getattr(self, name))
        if name == "flip":
            return num(float(self.flip))
        if name == "qlim":
            return num(np.zeros((0, 0))) if self.qlim is None else num(list(self.qlim))
        if name == "isrevolute":
            return num(float(self.sigma == 0))
        if name == "isprismatic":
            return num(float(self.sigma == 1))
        if name in _DYNAMICS:
            return num(0)
        return super().get(name, ip, line)

    def set(self, name: str, value: Any, ip: Interpreter, line: int) -> None:
        if name in self._NUMERIC:
            setattr(self, name, scalar(value, ip, line, f"Link.{name}"))
        elif name in ("sigma", "mdh"):
            v = scalar(value, ip, line, f"Link.{name}")
            if v not in (0.0, 1.0):
                raise ip.fail(line, f"Link.{name}: expected 0 or 1, got {v!r}")
            setattr(self, name, int(v))
        elif name == "qlim":
            self.qlim = _qlim(value, ip, line, "Link.qlim")
        elif name in _DYNAMICS:
            ip.note(
                line, f"Link.{name} (dynamics) ignored: the sandbox models kinematics"
            )
        elif name == "flip":
            v = scalar(value, ip, line, "Link.flip")
            if v not in (0.0, 1.0):
                raise ip.fail(line, f"Link.flip: expected true or false, got {v!r}")
            self.flip = bool(v)
        elif name == "name":
            _text(value, ip, line, "Link.name")
        else:
            super().set(name, value, ip, line)

    def method(self, name: str, args: list[Any], ip: Interpreter, line: int) -> Any:
        if name in ("isrevolute", "isprismatic") and not args:
            return self.get(name, ip, line)
        return NotImplemented

    def set_index_new(self, idx: list[Any], ip: Interpreter, line: int) -> Any:
        return LinkArray([], line).set_index(idx, self, ip, line)

    def set_index(self, idx: list[Any], value: Any, ip: Interpreter, line: int) -> Any:
        return LinkArray([self], self.line).set_index(idx, value, ip, line)

    def concat(self, items: list[Any], ip: Interpreter, line: int) -> LinkArray:
        return _concat_links(items, ip, line)


def _concat_links(items: list[Any], ip: Interpreter, line: int) -> LinkArray:
    links: list[CorkeLink] = []
    for item in items:
        if isinstance(item, CorkeLink):
            links.append(item)
        elif isinstance(item, LinkArray):
            links.extend(item.links)
        else:
            raise ip.fail(line, f"cannot put {describe(item)} in a Link array")
    return LinkArray(links, line)


class LinkArray(MObject):
    """A row of links ``[L1 L2 L3]`` or ``L(1) = ...``."""

    kind = "Link array"

    def __init__(self, links: list[CorkeLink], line: int) -> None:
        self.links = links
        self.line = line

    def length(self) -> int:
        return len(self.links)

    def _one(
        self, idx: list[Any], ip: Interpreter, line: int, grow: bool = False
    ) -> list[int]:
        if (
            len(idx) == 2
            and idx[0] is not COLON
            and ip.positions(idx[0], 1, line) == [0]
        ):
            idx = idx[1:]
        if len(idx) != 1:
            raise ip.fail(line, "a Link array takes one index, as in L(3)")
        return ip.positions(idx[0], len(self.links), line, grow=grow)

    def index(self, idx: list[Any], ip: Interpreter, line: int) -> Any:
        pos = self._one(idx, ip, line)
        if len(pos) == 1 and idx[-1] is not COLON:
            return self.links[pos[0]]
        return LinkArray([self.links[p] for p in pos], line)

    def set_index(self, idx: list[Any], value: Any, ip: Interpreter, line: int) -> Any:
        pos = self._one(idx, ip, line, grow=True)
        if isinstance(value, LinkArray) and value.length() == 1:
            value = value.links[0]
        if not isinstance(value, CorkeLink) or len(pos) != 1:
            raise ip.fail(line, f"L(i) = ... needs one Link, got {describe(value)}")
        while len(self.links) <= pos[0]:
            if len(self.links) < pos[0]:
                ip.note(
                    line, "a gap in a Link array is filled with default Link() objects"
                )
            self.links.append(CorkeLink(line))
        self.links[pos[0]] = value
        return self

    def concat(self, items: list[Any], ip: Interpreter, line: int) -> LinkArray:
        return _concat_links(items, ip, line)

    def get(self, name: str, ip: Interpreter, line: int) -> Any:
        raise ip.fail(
            line,
            f"reading {name!r} of a whole Link array is not supported; index one link, "
            f"as in L(1).{name}",
        )


def _corke_link(
    ip: Interpreter,
    args: list[Any],
    line: int,
    fn: str,
    kind: str | None,
    modified: bool,
) -> CorkeLink:
    link = CorkeLink(line)
    link.mdh = int(modified)
    if fn == "Link" and not args:
        return link
    if fn == "Link" and len(args) == 1 and isinstance(args[0], CorkeLink):
        clone = copy.copy(args[0])
        clone.line = line
        return clone
    conventions = ("standard", "modified")
    types = ("revolute", "prismatic", "r", "p", "fixed", "sym", "flip")
    if args and isinstance(args[0], np.ndarray):
        if fn != "Link":
            raise ip.fail(
                line,
                f"{fn}(...) takes options such as 'd', 'a', 'alpha', not a DH vector",
            )
        dh = args[0].ravel()
        rest = args[1:]
        for opt in rest:
            if not isinstance(opt, str) or opt not in conventions + types:
                raise ip.fail(
                    line,
                    "Link([...], ...): with the DH-vector syntax the toolbox ignores "
                    f"key/value options (got {describe(opt)}); put sigma and "
                    "offset in the "
                    "vector [theta d a alpha sigma offset], or set L.offset and L.qlim",
                )
        if dh.size < 4:
            raise ip.fail(
                line,
                f"Link([...]): needs at least [theta d a alpha], got {dh.size} numbers",
            )
        link.theta, link.d, link.a, link.alpha = (float(v) for v in dh[:4])
        if not all(math.isfinite(v) for v in dh):
            raise ip.fail(line, "Link([...]): the DH vector must be finite numbers")
        sigma = None
        if dh.size >= 5:
            sigma = float(dh[4])
            if sigma not in (0.0, 1.0):
                raise ip.fail(
                    line,
                    f"Link([...]): sigma (element 5) must be 0 or 1, got {sigma!r}",
                )
        if dh.size == 6:
            link.offset = float(dh[5])
        elif dh.size > 6:
            ip.note(
                line,
                "Link([...]) with more than 6 numbers is the legacy dyn row: "
                "element 6 is the mass (not an offset); dynamics ignored",
            )
        flags = [str(o) for o in rest]
        link.mdh = int("modified" in flags or modified)
        explicit = {"revolute": 0.0, "r": 0.0, "prismatic": 1.0, "p": 1.0}
        wanted = [explicit[f] for f in flags if f in explicit]
        for bad in ("fixed", "sym"):
            if bad in flags:
                raise ip.fail(line, f"Link option {bad!r} is not supported")
        link.flip = "flip" in flags
        if wanted and sigma is not None and wanted[0] != sigma:
            raise ip.fail(
                line,
                f"Link([...]): sigma = {sigma:g} in the vector contradicts the "
                f"{'prismatic' if wanted[0] else 'revolute'!r} option",
            )
        link.sigma = int(sigma if sigma is not None else (wanted[0] if wanted else 0.0))
        return link
    keys = ("theta", "d", "a", "alpha", "offset", "qlim", *_DYNAMICS)
    kw_flags = ("revolute", "prismatic", "fixed", "sym", "flip", "nofriction")
    values, flags = _options(ip, args, line, fn, keys, conventions + kw_flags)
    for bad in ("fixed", "sym"):
        if bad in flags:
            raise ip.fail(line, f"{fn} option {bad!r} is not supported")
    link.flip = "flip" in flags
    if "theta" in values and "d" in values:
        raise ip.fail(
            line,
            f"{fn}(...): specify only one of 'd' or 'theta' (the other is the "
            "joint variable)",
        )
    for key in ("theta", "d", "a", "alpha", "offset"):
        if key in values:
            setattr(link, key, scalar(values[key], ip, line, f"{fn} option {key!r}"))
    if "qlim" in values:
        link.qlim = _qlim(values["qlim"], ip, line, f"{fn} option 'qlim'")
    dyn = [k for k in values if k in _DYNAMICS]
    if dyn:
        ip.note(
            line,
            f"{fn} dynamics options {', '.join(dyn)} ignored: the sandbox models "
            "kinematics",
        )
    flag_kind = None
    for f in flags:
        if f == "revolute":
            flag_kind = "revolute"
        elif f == "prismatic":
            flag_kind = "prismatic"
    if kind is not None:
        if kind == "revolute" and "theta" in values:
            raise ip.fail(
                line,
                f"{fn}(...): 'theta' is the joint variable of a revolute link; "
                "give its zero angle as 'offset'",
            )
        if kind == "prismatic" and "d" in values:
            raise ip.fail(
                line,
                f"{fn}(...): 'd' is the joint variable of a prismatic link; "
                "give its zero extension as 'offset'",
            )
        flag_kind = kind
    if flag_kind == "revolute" and "theta" in values:
        raise ip.fail(
            line,
            f"{fn}(...): 'theta' fixes the joint angle, which makes the link "
            "prismatic, but 'revolute' was given; use 'offset' for a revolute zero "
            "angle",
        )
    if flag_kind == "prismatic" and "d" in values:
        raise ip.fail(
            line,
            f"{fn}(...): 'd' fixes the extension, which makes the link revolute, "
            "but 'prismatic' was given; use 'offset' for a prismatic zero extension",
        )
    if flag_kind is None:
        flag_kind = "prismatic" if "theta" in values else "revolute"
    link.sigma = int(flag_kind == "prismatic")
    link.mdh = int(modified or "modified" in flags)
    return link


def _link_fn(fn: str, kind: str | None, modified: bool) -> Callable[..., Any]:
    def f(ip: Interpreter, args: list[Any], line: int) -> CorkeLink:
        return _corke_link(ip, args, line, fn, kind, modified)

    return f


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
            _corke_link(
                ip,
                [num(first[k])] + (["modified"] if "modified" in flags else []),
                line,
                "Link",
                None,
                False,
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
