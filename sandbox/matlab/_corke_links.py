"""Corke's Robotics Toolbox links: ``Link``, ``Revolute``, ``Prismatic`` (and
their ``MDH`` twins) and Link arrays ``[L1 L2]``, ``L(3) = ...``.

Package-private helper of :mod:`sandbox.matlab` (see its docstring for the
semantics).  Links are handle objects, as in MATLAB: ``robot.links(2).a = 1``
changes ``L(2)`` too.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from sandbox.matlab._eval import Interpreter
from sandbox.matlab._tools import _DYNAMICS, _options, _qlim, _text
from sandbox.matlab._values import COLON, MObject, describe, num, scalar

__all__ = ["CorkeLink", "LinkArray", "LinkClass"]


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


_CONVENTIONS = ("standard", "modified")
#: Flags ``Link([theta d a alpha ...], flag, ...)`` takes after the vector.
_VECTOR_FLAGS = ("revolute", "prismatic", "r", "p", "fixed", "sym", "flip")
#: Flags of the option syntax ``Link('d', 0.1, ..., flag)``.
_OPTION_FLAGS = ("revolute", "prismatic", "fixed", "sym", "flip", "nofriction")
_SIGMA_OF_FLAG = {"revolute": 0.0, "r": 0.0, "prismatic": 1.0, "p": 1.0}


@dataclass(frozen=True)
class LinkClass:
    """``Link``, ``Revolute``, ``Prismatic`` or an ``MDH`` twin, as the file calls it.

    ``kind`` is the joint type the class fixes (None for ``Link``);
    ``modified`` is True for the ``MDH`` twins.
    """

    fn: str
    kind: str | None
    modified: bool

    def __call__(self, ip: Interpreter, args: list[Any], line: int) -> CorkeLink:
        fn = self.fn
        link = CorkeLink(line)
        link.mdh = int(self.modified)
        if fn == "Link" and not args:
            return link
        if fn == "Link" and len(args) == 1 and isinstance(args[0], CorkeLink):
            clone = copy.copy(args[0])
            clone.line = line
            return clone
        if args and isinstance(args[0], np.ndarray):
            if fn != "Link":
                raise ip.fail(
                    line,
                    f"{fn}(...) takes options such as 'd', 'a', 'alpha', not a DH "
                    "vector",
                )
            dh, rest = args[0].ravel(), args[1:]
            return _link_from_vector(ip, link, dh, rest, line, self.modified)
        return self.from_options(ip, link, args, line)

    def from_options(
        self, ip: Interpreter, link: CorkeLink, args: list[Any], line: int
    ) -> CorkeLink:
        """``Revolute('d', 0.1, 'a', 0.2, 'alpha', pi/2, 'qlim', [...], ...)``."""
        fn = self.fn
        keys = ("theta", "d", "a", "alpha", "offset", "qlim", *_DYNAMICS)
        values, flags = _options(ip, args, line, fn, keys, _CONVENTIONS + _OPTION_FLAGS)
        _refuse_unsupported(ip, flags, line, fn)
        link.flip = "flip" in flags
        if "theta" in values and "d" in values:
            raise ip.fail(
                line,
                f"{fn}(...): specify only one of 'd' or 'theta' (the other is the "
                "joint variable)",
            )
        for key in ("theta", "d", "a", "alpha", "offset"):
            if key in values:
                setattr(
                    link, key, scalar(values[key], ip, line, f"{fn} option {key!r}")
                )
        if "qlim" in values:
            link.qlim = _qlim(values["qlim"], ip, line, f"{fn} option 'qlim'")
        dyn = [k for k in values if k in _DYNAMICS]
        if dyn:
            ip.note(
                line,
                f"{fn} dynamics options {', '.join(dyn)} ignored: the sandbox models "
                "kinematics",
            )
        joint = self.joint_kind(ip, values, flags, line)
        link.sigma = int(joint == "prismatic")
        link.mdh = int(self.modified or "modified" in flags)
        return link

    def joint_kind(
        self, ip: Interpreter, values: dict[str, Any], flags: list[str], line: int
    ) -> str:
        """'revolute' or 'prismatic': from the class, the last flag, or which of
        'theta' and 'd' is given (the other is the joint variable)."""
        fn, kind = self.fn, self.kind
        flag_kind = None
        for f in flags:
            if f in ("revolute", "prismatic"):
                flag_kind = f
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
                "but 'prismatic' was given; use 'offset' for a prismatic zero "
                "extension",
            )
        if flag_kind is None:
            flag_kind = "prismatic" if "theta" in values else "revolute"
        return flag_kind


def _link_from_vector(
    ip: Interpreter,
    link: CorkeLink,
    dh: np.ndarray,
    rest: list[Any],
    line: int,
    modified: bool,
) -> CorkeLink:
    """``Link([theta d a alpha sigma offset], flag, ...)``, the legacy syntax."""
    for opt in rest:
        if not isinstance(opt, str) or opt not in _CONVENTIONS + _VECTOR_FLAGS:
            raise ip.fail(
                line,
                "Link([...], ...): with the DH-vector syntax the toolbox ignores "
                f"key/value options (got {describe(opt)}); put sigma and "
                "offset in the "
                "vector [theta d a alpha sigma offset], or set L.offset and L.qlim",
            )
    sigma = _read_dh_vector(ip, link, dh, line)
    flags = [str(o) for o in rest]
    link.mdh = int("modified" in flags or modified)
    wanted = [_SIGMA_OF_FLAG[f] for f in flags if f in _SIGMA_OF_FLAG]
    _refuse_unsupported(ip, flags, line, "Link")
    link.flip = "flip" in flags
    if wanted and sigma is not None and wanted[0] != sigma:
        raise ip.fail(
            line,
            f"Link([...]): sigma = {sigma:g} in the vector contradicts the "
            f"{'prismatic' if wanted[0] else 'revolute'!r} option",
        )
    link.sigma = int(sigma if sigma is not None else (wanted[0] if wanted else 0.0))
    return link


def _read_dh_vector(
    ip: Interpreter, link: CorkeLink, dh: np.ndarray, line: int
) -> float | None:
    """Set theta, d, a, alpha (and offset) from the vector; its sigma, if given."""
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
    return sigma


def _refuse_unsupported(ip: Interpreter, flags: list[str], line: int, fn: str) -> None:
    for bad in ("fixed", "sym"):
        if bad in flags:
            raise ip.fail(line, f"{fn} option {bad!r} is not supported")
