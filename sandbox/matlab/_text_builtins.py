"""The text functions a MATLAB robot file may call (``sprintf``, ``num2str``, ...).

Package-private helper of :mod:`sandbox.matlab` (through
:mod:`sandbox.matlab._builtins`, whose :data:`BUILTINS` include
:data:`TEXT_BUILTINS`): robot files build link names and messages with
them.  ``error(...)`` is here because its message is a ``sprintf`` format.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from sandbox.matlab._ops import _num2str
from sandbox.matlab._values import _args, _check_size, _numeric, describe, num, scalar

if TYPE_CHECKING:
    from sandbox.matlab._eval import Interpreter

__all__ = ["TEXT_BUILTINS"]


def _num2str_fn(ip: Interpreter, args: list[Any], line: int) -> str:
    _args(ip, args, line, "num2str", 1, 2)
    if len(args) == 2 and isinstance(args[1], str):
        return _sprintf(ip, [args[1], args[0]], line)
    if len(args) == 2:
        digits = scalar(args[1], ip, line, "num2str(..., precision)")
        x = scalar(_numeric(ip, args[0], line, "num2str"), ip, line, "num2str")
        if not 1 <= digits <= 17 or digits != int(digits):
            raise ip.fail(line, f"num2str(..., {digits!r}): precision 1 to 17")
        return f"{x:.{int(digits)}g}"
    if isinstance(args[0], str):
        return str(args[0])
    v = _numeric(ip, args[0], line, "num2str")
    if v.size != 1:
        raise ip.fail(line, "num2str(...) of a matrix is not supported")
    return _num2str(float(v.item()))


_FORMAT = re.compile(r"%(-?\d*)(?:\.(\d+))?([disfgeu])|%%")


def _sprintf(ip: Interpreter, args: list[Any], line: int) -> str:
    if not args or not isinstance(args[0], str):
        raise ip.fail(line, "sprintf(...) needs a format text first")
    fmt = str(args[0]).replace("\\n", "\n").replace("\\t", "\t")
    values: list[str | float] = []
    for a in args[1:]:
        if isinstance(a, str):
            values.append(str(a))
        elif isinstance(a, np.ndarray):
            values.extend(float(v) for v in a.ravel(order="F"))
        else:
            raise ip.fail(line, f"sprintf(...) cannot format {describe(a)}")
    it = iter(values)
    out = []
    pos = 0
    for m in _FORMAT.finditer(fmt):
        out.append(fmt[pos : m.start()])
        pos = m.end()
        if m.group(0) == "%%":
            out.append("%")
            continue
        try:
            v = next(it)
        except StopIteration:
            break
        width, prec, conv = m.group(1), m.group(2), m.group(3)
        if len(width) > 3 or (prec and len(prec) > 2):
            raise ip.fail(line, f"sprintf(...): format {m.group(0)!r} is too wide")
        spec = width + (f".{prec}" if prec else "")
        if conv == "s":
            out.append(
                format(v if isinstance(v, str) else _num2str(v), spec.replace(".", ""))
            )
        elif isinstance(v, str):
            out.append(v)
        elif conv in "diu":
            if not math.isfinite(v):
                out.append(str(v))
            elif v == int(v):
                out.append(format(int(v), width))
            else:
                out.append(format(v, "e"))
        else:
            out.append(format(v, spec + conv))
    out.append(fmt[pos:])
    text = "".join(out)
    _check_size(ip, line, len(text))
    return text


def _strcmp(name: str) -> Callable[..., Any]:
    def f(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
        _args(ip, args, line, name, 2, 2)
        a, b = args
        if not (isinstance(a, str) and isinstance(b, str)):
            return num(0)
        if name == "strcmpi":
            return num(float(a.lower() == b.lower()))
        return num(float(a == b))

    return f


def _error(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    """``error(msg, ...)``: MATLAB stops here, so the import does too."""
    text = _sprintf(ip, args, line) if args and isinstance(args[0], str) else ""
    raise ip.fail(line, f"the file calls error(...): {text or 'no message'}")


def _strcat(ip: Interpreter, args: list[Any], line: int) -> str:
    parts = []
    for a in args:
        if not isinstance(a, str):
            raise ip.fail(line, f"strcat(...) joins text, got {describe(a)}")
        parts.append(str(a))
    text = "".join(parts)
    _check_size(ip, line, len(text))
    return text


def _case(name: str) -> Callable[..., Any]:
    def f(ip: Interpreter, args: list[Any], line: int) -> str:
        _args(ip, args, line, name, 1, 1)
        if not isinstance(args[0], str):
            raise ip.fail(line, f"{name}(...) needs text, got {describe(args[0])}")
        return str(args[0]).upper() if name == "upper" else str(args[0]).lower()

    return f


TEXT_BUILTINS: dict[str, Callable[..., Any]] = {
    "num2str": _num2str_fn,
    "int2str": _num2str_fn,
    "sprintf": _sprintf,
    "strcmp": _strcmp("strcmp"),
    "strcmpi": _strcmp("strcmpi"),
    "strcat": _strcat,
    "upper": _case("upper"),
    "lower": _case("lower"),
    "error": _error,
}
