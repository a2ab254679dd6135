"""Import MATLAB robot definitions into a :class:`~sandbox.dh.DHRobot`.

Owns reading the ``.m`` files people write for Peter Corke's Robotics Toolbox
(``Link``, ``Revolute``, ``Prismatic``, ``RevoluteMDH``, ``PrismaticMDH``,
``SerialLink``, ``transl``/``trotx``/``rpy2tr`` for base and tool) and for
MathWorks' Robotics System Toolbox (a ``dhparams`` matrix with
``setFixedTransform(jnt, dhparams(i,:), "dh" | "mdh")`` in the documented
loop over ``rigidBody``/``rigidBodyJoint``/``addBody``).  Does not own the
MATLAB syntax (``sandbox._matlab_parse``) or its evaluation
(``sandbox._matlab_eval``), and never runs MATLAB code: a whitelist of
constructs is interpreted, anything else is refused with the file, the line
and the construct named.

Semantics, as the toolboxes define them:

* **Corke** ``Link([theta d a alpha sigma offset])``: the joint variable is
  added to ``offset``.  For a revolute link the given ``theta`` is ignored and
  our ``theta = offset``; for a prismatic link (``sigma = 1``) the given ``d``
  is ignored, our ``d = offset`` and our ``theta`` is the given ``theta``.
  Ignoring a nonzero value warns (:class:`MatlabImportWarning`).  With more
  than six numbers the vector is the legacy ``dyn`` row (element 6 is a mass,
  not an offset).  ``Link('theta', ...)`` makes a prismatic link and
  ``Link('d', ...)`` a revolute one, as in the toolbox.  Dynamics options
  (``'m'``, ``'I'``, ``'r'``, ``'Jm'``, ``'G'``, ``'B'``, ``'Tc'``) are
  accepted and ignored with a note.
* **Corke** ``rpy2tr(roll, pitch, yaw)`` is ``Rz(yaw) Ry(pitch) Rx(roll)``
  (order ``'zyx'``, the default of toolbox 10 and of spatialmath-python);
  ``'xyz'`` gives ``Rx(yaw) Ry(pitch) Rz(roll)``.  Toolbox 9 and older used
  ``'xyz'`` by default: pass the order explicitly when porting old files.
* **MathWorks** ``setFixedTransform(jnt, [a alpha d theta], "dh")`` sets
  ``ChildToJointTransform`` (the body moves as ``Rz(q)`` then the DH
  transform) and ``"mdh"`` sets ``JointToParentTransform``.  The documented
  rule: theta is ignored for revolute joints and d for prismatic ones, so the
  imported arm has theta = 0 (or d = 0) as MATLAB's does; a nonzero discarded
  value warns.  Fixed bodies before the first joint become ``base``, after
  the last joint ``tool``.
"""

from __future__ import annotations

import copy
import math
import os
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sandbox._matlab_eval import (
    COLON,
    Interpreter,
    MObject,
    describe,
    num,
    scalar,
)
from sandbox._matlab_parse import parse
from sandbox.dh import DHLink, DHRobot
from sandbox.errors import MatlabError, SandboxError

__all__ = ["MatlabImport", "MatlabImportWarning", "load", "read"]


class MatlabImportWarning(UserWarning):
    """A MATLAB definition gives a value that the toolbox itself discards."""


@dataclass(frozen=True)
class MatlabImport:
    """The result of :func:`read`.

    Attributes
    ----------
    robot : DHRobot
        The arm.
    variable : str
        The MATLAB variable that held it.
    notes : tuple of str
        What was accepted and ignored (dynamics, display calls), by line.
    warnings : tuple of str
        Values the toolbox discards (also issued as warnings).
    """

    robot: DHRobot
    variable: str
    notes: tuple[str, ...]
    warnings: tuple[str, ...]


# -- small helpers ---------------------------------------------------------------
_DYNAMICS = ("m", "I", "r", "Jm", "G", "B", "Tc")


def _text(value: Any, ip: Interpreter, line: int, what: str) -> str:
    if not isinstance(value, str):
        raise ip.fail(line, f"{what}: expected text, got {describe(value)}")
    return str(value)


def _qlim(
    value: Any, ip: Interpreter, line: int, what: str
) -> tuple[float, float] | None:
    if isinstance(value, np.ndarray) and value.size == 0:
        return None
    if not isinstance(value, np.ndarray) or value.size != 2:
        raise ip.fail(line, f"{what}: expected [low high], got {describe(value)}")
    low, high = (float(v) for v in value.ravel())
    if not (math.isfinite(low) and math.isfinite(high)):
        raise ip.fail(line, f"{what}: expected finite limits, got [{low!r} {high!r}]")
    if low > high:
        raise ip.fail(
            line,
            f"{what}: low must not exceed high, got [{low!r} {high!r}]. "
            "Are the limits reversed?",
        )
    return (low, high)


def _pose(value: Any, ip: Interpreter, line: int, what: str) -> np.ndarray:
    if not isinstance(value, np.ndarray) or value.shape != (4, 4):
        raise ip.fail(
            line, f"{what}: expected a 4x4 homogeneous transform, got {describe(value)}"
        )
    R = value[:3, :3]
    if not (
        np.all(np.isfinite(value))
        and np.allclose(value[3], [0, 0, 0, 1], atol=1e-12)
        and np.allclose(R @ R.T, np.eye(3), atol=1e-9)
        and np.linalg.det(R) > 0
    ):
        raise ip.fail(
            line, f"{what}: expected a homogeneous transform (rotation and translation)"
        )
    return value.copy()


def _options(
    ip: Interpreter,
    args: list[Any],
    line: int,
    fn: str,
    keys: tuple[str, ...],
    flags: tuple[str, ...],
) -> tuple[dict[str, Any], list[str]]:
    """Key/value pairs and flags of a toolbox call; unknown ones refused."""
    values: dict[str, Any] = {}
    seen: list[str] = []
    k = 0
    while k < len(args):
        key = args[k]
        if not isinstance(key, str):
            raise ip.fail(
                line, f"{fn}(...): expected an option name, got {describe(key)}"
            )
        key = str(key)
        if key in flags:
            seen.append(key)
            k += 1
            continue
        if key not in keys:
            raise ip.fail(
                line,
                f"{fn}(...): unknown option {key!r}; known: "
                + ", ".join(repr(x) for x in keys + flags),
            )
        if k + 1 >= len(args):
            raise ip.fail(line, f"{fn}(...): option {key!r} needs a value")
        values[key] = args[k + 1]
        k += 2
    return values, seen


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
            if scalar(value, ip, line, "Link.flip"):
                raise ip.fail(line, _FLIP)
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


_FLIP = (
    "the 'flip' option (joint moving in the opposite direction) has no DH-table "
    "equivalent here; remove it and negate the joint values instead"
)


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
        for bad in ("fixed", "sym", "flip"):
            if bad in flags:
                raise ip.fail(
                    line,
                    _FLIP if bad == "flip" else f"Link option {bad!r} is not supported",
                )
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
    for bad in ("fixed", "sym", "flip"):
        if bad in flags:
            raise ip.fail(
                line,
                _FLIP if bad == "flip" else f"{fn} option {bad!r} is not supported",
            )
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

    def __init__(self, links: LinkArray, line: int) -> None:
        self.links = links
        self.line = line
        self.name = ""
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
            return getattr(self, name).copy()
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
        return super().get(name, ip, line)

    def set(self, name: str, value: Any, ip: Interpreter, line: int) -> None:
        if name in ("base", "tool"):
            if isinstance(value, np.ndarray) and value.size == 0:
                setattr(self, name, np.eye(4))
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
        elif name in _ROBOT_IGNORED_PROPS:
            ip.note(
                line, f"SerialLink.{name} ignored: it does not change the kinematics"
            )
        else:
            super().set(name, value, ip, line)

    def method(self, name: str, args: list[Any], ip: Interpreter, line: int) -> Any:
        if name in _ROBOT_IGNORED_METHODS:
            ip.note(
                line,
                f"{name}(...) on the arm ignored: the reader only reads the definition",
            )
            return num(np.zeros((0, 0)))
        return NotImplemented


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
        "ikine",
        "gravity",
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


def _dhlink(
    ip: Interpreter, line: int, k: int, fields: dict[str, Any], qlim: Any
) -> DHLink:
    try:
        return DHLink(qlim=qlim, **fields)
    except SandboxError as exc:
        raise ip.fail(line, f"link {k}: {exc}") from None


def _dhrobot(
    ip: Interpreter,
    line: int,
    links: list[DHLink],
    convention: str,
    name: str,
    base: np.ndarray,
    tool: np.ndarray,
    source: str,
) -> DHRobot:
    try:
        return DHRobot(
            links, convention=convention, name=name, base=base, tool=tool, source=source
        )  # type: ignore[arg-type]
    except SandboxError as exc:
        raise ip.fail(line, str(exc)) from None


# -- transforms (both toolboxes) -------------------------------------------------
def _rot(axis: str, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=np.float64)
    if axis == "y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], dtype=np.float64)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], dtype=np.float64)


def _homog(R: np.ndarray | None = None, t: Any = None) -> np.ndarray:
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if t is not None:
        T[:3, 3] = t
    return T


def _angles(
    ip: Interpreter, args: list[Any], line: int, fn: str, count: int
) -> tuple[list[float], list[str]]:
    nums = [a for a in args if not isinstance(a, str)]
    opts = [str(a) for a in args if isinstance(a, str)]
    if len(nums) == 1 and isinstance(nums[0], np.ndarray) and nums[0].size == count:
        values = [float(v) for v in nums[0].ravel()]
    elif len(nums) == count:
        values = [scalar(v, ip, line, f"{fn}(...) angle") for v in nums]
    else:
        got = describe(nums[0]) if len(nums) == 1 else len(nums)
        raise ip.fail(line, f"{fn}(...) takes {count} angle(s), got {got}")
    if not all(math.isfinite(v) for v in values):
        raise ip.fail(line, f"{fn}(...): angles must be finite")
    if "deg" in opts:
        values = [v * math.pi / 180.0 for v in values]
    for o in opts:
        if o not in ("deg", "rad", "xyz", "zyx", "yxz", "arm", "vehicle", "camera"):
            raise ip.fail(line, f"{fn}(...): unknown option {o!r}")
    return values, opts


def _trot(axis: str, homogeneous: bool) -> Callable[..., Any]:
    name = ("trot" if homogeneous else "rot") + axis

    def f(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
        (angle,), _ = _angles(ip, args, line, name, 1)
        R = _rot(axis, angle)
        return _homog(R) if homogeneous else R

    return f


def _rpy(homogeneous: bool) -> Callable[..., Any]:
    name = "rpy2tr" if homogeneous else "rpy2r"

    def f(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
        (roll, pitch, yaw), opts = _angles(ip, args, line, name, 3)
        order = "zyx"
        for o in opts:
            order = (
                {"arm": "xyz", "vehicle": "zyx", "camera": "yxz"}.get(o, o)
                if o not in ("deg", "rad")
                else order
            )
        # spatialmath-python / toolbox 10: the first named axis takes yaw.
        R = _rot(order[0], yaw) @ _rot(order[1], pitch) @ _rot(order[2], roll)
        return _homog(R) if homogeneous else R

    return f


def _eul(homogeneous: bool) -> Callable[..., Any]:
    def f(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
        (phi, theta, psi), _ = _angles(ip, args, line, "eul2tr", 3)
        R = _rot("z", phi) @ _rot("y", theta) @ _rot("z", psi)
        return _homog(R) if homogeneous else R

    return f


def _transl(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    if len(args) == 1 and isinstance(args[0], np.ndarray) and args[0].shape == (4, 4):
        return args[0][:3, [3]].copy()
    if len(args) == 1 and isinstance(args[0], np.ndarray) and args[0].size == 3:
        t = [float(v) for v in args[0].ravel()]
    elif len(args) == 3:
        t = [scalar(v, ip, line, "transl(...)") for v in args]
    else:
        raise ip.fail(line, "transl(...) takes x, y, z or [x y z]")
    if not all(math.isfinite(v) for v in t):
        raise ip.fail(line, "transl(...): the translation must be finite")
    return _homog(t=t)


def _r2t(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    if len(args) != 1 or not isinstance(args[0], np.ndarray) or args[0].shape != (3, 3):
        raise ip.fail(line, "r2t(...)/rotm2tform(...) takes one 3x3 rotation matrix")
    return _homog(args[0])


def _t2r(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    if len(args) != 1 or not isinstance(args[0], np.ndarray) or args[0].shape != (4, 4):
        raise ip.fail(line, "t2r(...) takes one 4x4 transform")
    return args[0][:3, :3].copy()


def _trvec2tform(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    if len(args) != 1 or not isinstance(args[0], np.ndarray) or args[0].size != 3:
        raise ip.fail(line, "trvec2tform(...) takes one [x y z] vector")
    return _homog(t=args[0].ravel())


def _eul2tform(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    if not args or not isinstance(args[0], np.ndarray) or args[0].size != 3:
        raise ip.fail(
            line, "eul2tform(...) takes one [a b c] vector and an optional sequence"
        )
    seq = "ZYX"
    if len(args) == 2:
        seq = _text(args[1], ip, line, "eul2tform sequence").upper()
    if len(args) > 2 or seq not in ("ZYX", "ZYZ", "XYZ"):
        raise ip.fail(
            line, f"eul2tform(...): sequence must be 'ZYX', 'ZYZ' or 'XYZ', got {seq!r}"
        )
    a, b, c = (float(v) for v in args[0].ravel())
    R = _rot(seq[0].lower(), a) @ _rot(seq[1].lower(), b) @ _rot(seq[2].lower(), c)
    return _homog(R)


# -- MathWorks' Robotics System Toolbox ------------------------------------------
_JOINT_TYPES = ("revolute", "prismatic", "fixed")


class RBJoint(MObject):
    """A ``rigidBodyJoint`` (value snapshot taken when attached)."""

    kind = "rigidBodyJoint"

    def __init__(self, name: str, jtype: str, line: int) -> None:
        self.name = name
        self.type = jtype
        self.line = line
        self.jtp = np.eye(4)
        self.ctj = np.eye(4)
        self.row: tuple[str, float, float, float, float] | None = None
        self.qlim: tuple[float, float] | None = None
        self.fixed_line = line

    def get(self, name: str, ip: Interpreter, line: int) -> Any:
        if name == "Name":
            return self.name
        if name == "Type":
            return self.type
        if name == "JointToParentTransform":
            return self.jtp.copy()
        if name == "ChildToJointTransform":
            return self.ctj.copy()
        if name == "JointAxis":
            return num([0.0, 0.0, 1.0])
        if name == "PositionLimits":
            default = (-math.pi, math.pi) if self.type == "revolute" else (-0.5, 0.5)
            return num(list(self.qlim or default))
        return super().get(name, ip, line)

    def set(self, name: str, value: Any, ip: Interpreter, line: int) -> None:
        if name == "PositionLimits":
            self.qlim = _qlim(value, ip, line, f"joint {self.name!r} PositionLimits")
        elif name == "HomePosition":
            scalar(value, ip, line, "HomePosition")
            ip.note(
                line,
                f"joint {self.name!r} HomePosition ignored: it is a configuration, "
                "not an offset",
            )
        elif name == "JointAxis":
            if not (isinstance(value, np.ndarray) and value.size == 3):
                raise ip.fail(
                    line, f"JointAxis: expected [x y z], got {describe(value)}"
                )
            axis = value.ravel()
            norm = float(np.linalg.norm(axis))
            if not (norm > 0 and np.allclose(axis / norm, [0, 0, 1], atol=1e-12)):
                raise ip.fail(
                    line,
                    f"joint {self.name!r}: JointAxis {axis.tolist()} is not [0 0 "
                    "1]; a DH "
                    "joint turns or slides about z",
                )
        elif name == "Name":
            self.name = _text(value, ip, line, "joint Name")
        elif name == "Type":
            raise ip.fail(
                line,
                "a joint's Type is read-only; give it to rigidBodyJoint(name, type)",
            )
        else:
            super().set(name, value, ip, line)

    def method(self, name: str, args: list[Any], ip: Interpreter, line: int) -> Any:
        if name == "setFixedTransform":
            _set_fixed_transform(ip, [self, *args], line)
            return num(np.zeros((0, 0)))
        return NotImplemented


class RBody(MObject):
    """A ``rigidBody``."""

    kind = "rigidBody"

    def __init__(self, name: str, line: int) -> None:
        self.name = name
        self.line = line
        self.joint = RBJoint(f"{name}_jnt", "fixed", line)

    def get(self, name: str, ip: Interpreter, line: int) -> Any:
        if name == "Name":
            return self.name
        if name == "Joint":
            return self.joint
        return super().get(name, ip, line)

    def set(self, name: str, value: Any, ip: Interpreter, line: int) -> None:
        if name == "Joint":
            if not isinstance(value, RBJoint):
                raise ip.fail(
                    line,
                    "rigidBody.Joint: expected a rigidBodyJoint, got "
                    f"{describe(value)}",
                )
            self.joint = copy.deepcopy(value)
        elif name in ("Mass", "CenterOfMass", "Inertia"):
            ip.note(
                line,
                f"rigidBody.{name} (dynamics) ignored: the sandbox models kinematics",
            )
        elif name == "Name":
            self.name = _text(value, ip, line, "rigidBody Name")
        else:
            super().set(name, value, ip, line)

    def method(self, name: str, args: list[Any], ip: Interpreter, line: int) -> Any:
        if name in ("addVisual", "addCollision", "clearVisual", "clearCollision"):
            ip.note(line, f"{name}(...) ignored: it does not change the kinematics")
            return num(np.zeros((0, 0)))
        return NotImplemented


class RBTree(MObject):
    """A ``rigidBodyTree`` built as a serial chain."""

    kind = "rigidBodyTree"

    def __init__(self, line: int) -> None:
        self.line = line
        self.base_name = "base"
        self.bodies: list[tuple[RBody, str, int]] = []

    def get(self, name: str, ip: Interpreter, line: int) -> Any:
        if name == "NumBodies":
            return num(len(self.bodies))
        if name == "BaseName":
            return self.base_name
        return super().get(name, ip, line)

    def set(self, name: str, value: Any, ip: Interpreter, line: int) -> None:
        if name == "BaseName":
            self.base_name = _text(value, ip, line, "BaseName")
        elif name in ("DataFormat", "Gravity"):
            ip.note(
                line, f"rigidBodyTree.{name} ignored: it does not change the kinematics"
            )
        else:
            super().set(name, value, ip, line)

    def method(self, name: str, args: list[Any], ip: Interpreter, line: int) -> Any:
        if name == "addBody":
            _add_body(ip, [self, *args], line)
            return num(np.zeros((0, 0)))
        if name in (
            "show",
            "showdetails",
            "homeConfiguration",
            "randomConfiguration",
            "getTransform",
        ):
            ip.note(line, f"{name}(...) ignored: the reader only reads the definition")
            return num(np.zeros((0, 0)))
        return NotImplemented


def _rigid_body_tree(ip: Interpreter, args: list[Any], line: int) -> RBTree:
    _options(ip, args, line, "rigidBodyTree", ("DataFormat", "MaxNumBodies"), ())
    return RBTree(line)


def _rigid_body(ip: Interpreter, args: list[Any], line: int) -> RBody:
    if len(args) != 1:
        raise ip.fail(line, "rigidBody(...) takes one name")
    return RBody(_text(args[0], ip, line, "rigidBody name"), line)


def _rigid_body_joint(ip: Interpreter, args: list[Any], line: int) -> RBJoint:
    if not 1 <= len(args) <= 2:
        raise ip.fail(line, "rigidBodyJoint(...) takes a name and a type")
    name = _text(args[0], ip, line, "rigidBodyJoint name")
    jtype = (
        _text(args[1], ip, line, "rigidBodyJoint type") if len(args) == 2 else "fixed"
    )
    if jtype not in _JOINT_TYPES:
        raise ip.fail(
            line,
            f"rigidBodyJoint type {jtype!r} is not supported: expected 'revolute', "
            "'prismatic' or 'fixed'",
        )
    return RBJoint(name, jtype, line)


def _sdh(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    return (
        _homog(_rot("z", theta))
        @ _homog(t=[0, 0, d])
        @ _homog(t=[a, 0, 0])
        @ _homog(_rot("x", alpha))
    )


def _mdh(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    return (
        _homog(_rot("x", alpha))
        @ _homog(t=[a, 0, 0])
        @ _homog(_rot("z", theta))
        @ _homog(t=[0, 0, d])
    )


def _set_fixed_transform(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    if len(args) not in (2, 3) or not isinstance(args[0], RBJoint):
        raise ip.fail(
            line,
            "setFixedTransform(...) takes a rigidBodyJoint, then a 4x4 transform "
            'or [a alpha d theta] with "dh" or "mdh"',
        )
    joint, params = args[0], args[1]
    if len(args) == 2:
        joint.jtp = _pose(params, ip, line, "setFixedTransform(jnt, tform)")
        joint.ctj = np.eye(4)
        joint.row = None
        joint.fixed_line = line
        return num(np.zeros((0, 0)))
    kind = _text(args[2], ip, line, "setFixedTransform type").lower()
    if kind not in ("dh", "mdh"):
        raise ip.fail(
            line, f'setFixedTransform(...): type must be "dh" or "mdh", got {kind!r}'
        )
    if not isinstance(params, np.ndarray) or params.size != 4:
        raise ip.fail(
            line,
            f"setFixedTransform(..., {kind!r}): expected [a alpha d theta], got "
            f"{describe(params)}",
        )
    a, alpha, d, theta = (float(v) for v in params.ravel())
    if not all(math.isfinite(v) for v in (a, alpha, d, theta)):
        raise ip.fail(line, "setFixedTransform(...): the DH parameters must be finite")
    if joint.type == "revolute" and theta != 0.0:
        ip.warn(
            line,
            f"setFixedTransform(..., {kind!r}) on revolute joint {joint.name!r} "
            "ignores "
            f"theta = {theta!r}, as MATLAB documents (the joint angle replaces "
            "it); the "
            "imported arm has theta = 0 like MATLAB's",
        )
        theta = 0.0
    if joint.type == "prismatic" and d != 0.0:
        ip.warn(
            line,
            f"setFixedTransform(..., {kind!r}) on prismatic joint {joint.name!r} "
            "ignores "
            f"d = {d!r}, as MATLAB documents (the joint position replaces it); the "
            "imported arm has d = 0 like MATLAB's",
        )
        d = 0.0
    if kind == "dh":
        joint.jtp, joint.ctj = np.eye(4), _sdh(a, alpha, d, theta)
    else:
        joint.jtp, joint.ctj = _mdh(a, alpha, d, theta), np.eye(4)
    joint.row = (kind, a, alpha, d, theta)
    joint.fixed_line = line
    return num(np.zeros((0, 0)))


def _add_body(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    if (
        len(args) != 3
        or not isinstance(args[0], RBTree)
        or not isinstance(args[1], RBody)
    ):
        raise ip.fail(
            line,
            "addBody(...) takes a rigidBodyTree, a rigidBody and the parent's name",
        )
    tree, body = args[0], args[1]
    parent = _text(args[2], ip, line, "addBody parent name")
    names = [b.name for b, _, _ in tree.bodies]
    if body.name in names or body.name == tree.base_name:
        raise ip.fail(
            line, f"addBody(...): a body named {body.name!r} is already in the tree"
        )
    expected = names[-1] if names else tree.base_name
    if parent != expected:
        known = parent in names or parent == tree.base_name
        raise ip.fail(
            line,
            f"addBody(...): parent {parent!r} "
            + (
                f"makes a branch; only serial chains are read (expected {expected!r})"
                if known
                else f"is not in the tree (expected {expected!r})"
            ),
        )
    tree.bodies.append((copy.deepcopy(body), parent, line))
    return num(np.zeros((0, 0)))


def _build_tree(ip: Interpreter, tree: RBTree, variable: str, source: str) -> DHRobot:
    if not tree.bodies:
        raise ip.fail(tree.line, f"{variable}: the rigidBodyTree has no bodies")
    movable = [k for k, (b, _, _) in enumerate(tree.bodies) if b.joint.type != "fixed"]
    if not movable:
        raise ip.fail(
            tree.line,
            f"{variable}: the rigidBodyTree has no revolute or prismatic joints",
        )
    base, tool = np.eye(4), np.eye(4)
    rows: list[tuple[str | None, DHLink]] = []
    for k, (body, _, line) in enumerate(tree.bodies):
        jnt = body.joint
        if jnt.type == "fixed":
            T = jnt.jtp @ jnt.ctj
            if k < movable[0]:
                base = base @ T
            elif k > movable[-1]:
                tool = tool @ T
            else:
                raise ip.fail(
                    line,
                    f"fixed body {body.name!r} sits between two joints; a DH table "
                    "cannot hold a fixed transform there",
                )
            continue
        if jnt.row is None:
            if not (
                np.array_equal(jnt.jtp, np.eye(4))
                and np.array_equal(jnt.ctj, np.eye(4))
            ):
                raise ip.fail(
                    jnt.fixed_line,
                    f"joint {jnt.name!r}: setFixedTransform(jnt, tform) on a "
                    'moving joint has no DH row; use [a alpha d theta] with "dh" '
                    'or "mdh"',
                )
            conv, a, alpha, d, theta = None, 0.0, 0.0, 0.0, 0.0
        else:
            conv, a, alpha, d, theta = jnt.row
        link = _dhlink(
            ip,
            jnt.fixed_line,
            len(rows) + 1,
            dict(a=a, alpha=alpha, d=d, theta=theta, kind=jnt.type),
            jnt.qlim,
        )
        rows.append((conv, link))
    conventions = {c for c, _ in rows if c is not None}
    if len(conventions) > 1:
        raise ip.fail(tree.line, f'{variable}: joints mix "dh" and "mdh" parameters')
    convention = "modified" if conventions == {"mdh"} else "standard"
    return _dhrobot(
        ip, tree.line, [lk for _, lk in rows], convention, variable, base, tool, source
    )


# -- refused with a reason -------------------------------------------------------
def _refuse(message: str) -> Callable[..., Any]:
    def f(ip: Interpreter, args: list[Any], line: int) -> Any:
        raise ip.fail(line, message)

    return f


def _ignored(name: str) -> Callable[..., Any]:
    def f(ip: Interpreter, args: list[Any], line: int) -> Any:
        ip.note(line, f"{name}(...) ignored: the reader only reads the definition")
        return num(np.zeros((0, 0)))

    return f


FUNCTIONS: dict[str, Callable[..., Any]] = {
    "Link": _link_fn("Link", None, False),
    "Revolute": _link_fn("Revolute", "revolute", False),
    "Prismatic": _link_fn("Prismatic", "prismatic", False),
    "RevoluteMDH": _link_fn("RevoluteMDH", "revolute", True),
    "PrismaticMDH": _link_fn("PrismaticMDH", "prismatic", True),
    "SerialLink": _serial_link,
    "transl": _transl,
    "trotx": _trot("x", True),
    "troty": _trot("y", True),
    "trotz": _trot("z", True),
    "rotx": _trot("x", False),
    "roty": _trot("y", False),
    "rotz": _trot("z", False),
    "rpy2tr": _rpy(True),
    "rpy2r": _rpy(False),
    "eul2tr": _eul(True),
    "eul2r": _eul(False),
    "r2t": _r2t,
    "t2r": _t2r,
    "rotm2tform": _r2t,
    "trvec2tform": _trvec2tform,
    "eul2tform": _eul2tform,
    "rigidBodyTree": _rigid_body_tree,
    "rigidBody": _rigid_body,
    "rigidBodyJoint": _rigid_body_joint,
    "robotics.RigidBodyTree": _rigid_body_tree,
    "robotics.RigidBody": _rigid_body,
    "robotics.Joint": _rigid_body_joint,
    "setFixedTransform": _set_fixed_transform,
    "addBody": _add_body,
    "show": _ignored("show"),
    "showdetails": _ignored("showdetails"),
    "link": _refuse(
        "link(...) is the toolbox 7 constructor, whose vector order is "
        "[alpha A theta D sigma]; rewrite it as Link([theta d a alpha sigma])"
    ),
    "robot": _refuse("robot(...) is the toolbox 7 constructor; use SerialLink(...)"),
    "loadrobot": _refuse(
        "loadrobot(...) loads a MathWorks model, not a DH definition in this file"
    ),
    "importrobot": _refuse(
        "importrobot(...) reads a URDF, not a DH definition in this file"
    ),
    "SE3": _refuse(
        "SE3(...) objects are not supported; use transl(...), trotx(...) or rpy2tr(...)"
    ),
}


# -- entry points ----------------------------------------------------------------
def _source_text(path_or_text: str | os.PathLike[str]) -> tuple[str, str, str]:
    """``(text, where, source)`` for a path or for MATLAB text."""
    if isinstance(path_or_text, os.PathLike) or (
        isinstance(path_or_text, str)
        and "\n" not in path_or_text
        and "\0" not in path_or_text
        and len(path_or_text) < 4096
        and (path_or_text.endswith(".m") or Path(path_or_text).is_file())
    ):
        path = Path(path_or_text)
        where = str(path)
        try:
            raw = path.read_bytes()
        except FileNotFoundError:
            raise MatlabError(f"{where}, line 0: no such file") from None
        except OSError as exc:
            raise MatlabError(
                f"{where}, line 0: cannot read the file ({exc.strerror})"
            ) from None
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError:
            text = raw.decode("latin-1")  # MATLAB editors often save Windows-1252
        return text, where, f"MATLAB file {path.name}"
    if not isinstance(path_or_text, str):
        raise MatlabError(
            "<text>, line 0: expected a path or MATLAB text, got "
            f"{type(path_or_text).__name__}"
        )
    return path_or_text, "<text>", "MATLAB text"


def _read(
    path_or_text: str | os.PathLike[str], robot: str | None, stacklevel: int
) -> MatlabImport:
    text, where, source = _source_text(path_or_text)
    ip = Interpreter(where, FUNCTIONS)
    last_line = text.count("\n") + 1
    try:
        ip.run(parse(text, where))
    except MatlabError:
        raise
    except (ArithmeticError, ValueError, TypeError, IndexError, RecursionError) as exc:
        # Defensive: a gap in the whitelist must still name the line.
        raise MatlabError(
            f"{where}, line {ip.line}: internal error of the reader "
            f"({type(exc).__name__}: {exc}); please report it with the file"
        ) from exc
    found: list[tuple[str, MObject]] = []
    for name, value in ip.vars.items():
        if isinstance(value, (CorkeRobot, RBTree)) and all(
            value is not v for _, v in found
        ):
            found.append((name, value))
    if robot is not None:
        value = ip.vars.get(robot)
        if not isinstance(value, (CorkeRobot, RBTree)):
            names = ", ".join(repr(n) for n, _ in found) or "none"
            raise MatlabError(
                f"{where}, line {last_line}: no robot in variable {robot!r} "
                f"(robots defined: {names})"
            )
        found = [(robot, value)]
    if not found:
        raise MatlabError(
            f"{where}, line {last_line}: no robot defined; expected SerialLink(...) or "
            "rigidBodyTree assigned to a variable"
        )
    if len(found) > 1:
        names = ", ".join(repr(n) for n, _ in found)
        raise MatlabError(
            f"{where}, line {last_line}: several robots are defined ({names}); "
            "choose one "
            "with robot=NAME"
        )
    variable, obj = found[0]
    if isinstance(obj, CorkeRobot):
        arm = _build_corke(ip, obj, variable, source)
    else:
        arm = _build_tree(ip, obj, variable, source)  # type: ignore[arg-type]
    for message in ip.warnings:
        warnings.warn(message, MatlabImportWarning, stacklevel=stacklevel + 1)
    return MatlabImport(arm, variable, tuple(ip.notes), tuple(ip.warnings))


def read(
    path_or_text: str | os.PathLike[str], *, robot: str | None = None
) -> MatlabImport:
    """Read a MATLAB robot definition, with the notes on what was ignored.

    Parameters
    ----------
    path_or_text : str or path
        A ``.m`` file, or MATLAB text (anything with a newline, or a string
        that is not an existing file).
    robot : str, optional
        The variable holding the arm when the file defines several.

    Returns
    -------
    MatlabImport
        The arm, its variable, notes and warnings.

    Raises
    ------
    MatlabError
        A construct outside the supported subset, a malformed definition or
        no robot; the message names the file and line.

    Warns
    -----
    MatlabImportWarning
        A value the toolbox itself discards (theta of a revolute joint, d of
        a prismatic one).

    Examples
    --------
    >>> r = read("L = [Link([0 0 1 0]) Link([0 0 1 0])];\\narm = SerialLink(L);")
    >>> r.variable, r.robot.n
    ('arm', 2)
    """
    return _read(path_or_text, robot, stacklevel=2)


def load(path_or_text: str | os.PathLike[str], *, robot: str | None = None) -> DHRobot:
    """Build a :class:`~sandbox.dh.DHRobot` from MATLAB toolbox code.

    See :func:`read` (this returns its ``robot``) and the module docstring for
    the semantics of each toolbox.

    Examples
    --------
    >>> arm = load("arm = SerialLink([Revolute('a', 1) Revolute('a', 1)]);")
    >>> arm.fkine([0.0, 0.0])[:3, 3].round(6)
    array([2., 0., 0.])
    """
    return _read(path_or_text, robot, stacklevel=2).robot
