"""The numeric functions a MATLAB robot file may call (``sqrt``, ``zeros``, ...).

Package-private helper of :mod:`sandbox.matlab`: each entry of
:data:`BUILTINS` is ``f(ip, args, line)`` on evaluated MATLAB values (2-D
float64 arrays, text) and raises :class:`~sandbox.errors.MatlabError` through
``ip.fail`` with the line.  Display calls (``disp``, ``figure``) are accepted
and noted.  The text functions (``sprintf``, ``num2str``, ``strcmp``) are in
:mod:`sandbox.matlab._text_builtins`.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from typing import Any

import numpy as np

from sandbox.matlab._eval import Interpreter
from sandbox.matlab._text_builtins import TEXT_BUILTINS
from sandbox.matlab._values import (
    MCell,
    MObject,
    MStruct,
    _args,
    _check_size,
    _numeric,
    describe,
    num,
    scalar,
)

__all__ = ["BUILTINS"]


# -- builtins --------------------------------------------------------------------
def _const(value: float) -> Callable[..., Any]:
    def f(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
        if args:
            return _filled(ip, args, line, "constant", value)
        return num(value)

    return f


def _elementwise(
    name: str, fn: Callable[[np.ndarray], np.ndarray]
) -> Callable[..., Any]:
    def f(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
        _args(ip, args, line, name, 1, 1)
        with np.errstate(all="ignore"):
            return num(fn(_numeric(ip, args[0], line, name)))

    return f


def _binary_fn(
    name: str, fn: Callable[[np.ndarray, np.ndarray], np.ndarray]
) -> Callable[..., Any]:
    def f(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
        _args(ip, args, line, name, 2, 2)
        a = _numeric(ip, args[0], line, name)
        b = _numeric(ip, args[1], line, name)
        try:
            np.broadcast_shapes(a.shape, b.shape)
        except ValueError:
            raise ip.fail(line, f"{name}(...): sizes do not agree") from None
        with np.errstate(all="ignore"):
            return num(fn(a, b))

    return f


def _filled(
    ip: Interpreter, args: list[Any], line: int, name: str, value: float
) -> np.ndarray:
    dims = [scalar(a, ip, line, f"{name}(...) size") for a in args[:2]]
    if len(args) > 2 or any(d < 0 or d != int(d) for d in dims):
        raise ip.fail(line, f"{name}(...) takes one or two non-negative integer sizes")
    shape = (int(dims[0]), int(dims[0] if len(dims) == 1 else dims[1]))
    _check_size(ip, line, shape[0] * shape[1])
    return np.full(shape, value)


def _eye(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    if not args:
        return num(1)
    shape = _filled(ip, args, line, "eye", 0.0).shape
    return np.eye(*shape)


def _size(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    _args(ip, args, line, "size", 1, 2)
    v = args[0]
    shape = (
        v.cells.shape
        if isinstance(v, (MCell, MStruct))
        else (1, v.length())
        if isinstance(v, MObject)
        else ((1, len(v)) if isinstance(v, str) else v.shape)
    )
    if len(args) == 2:
        k = scalar(args[1], ip, line, "size(..., dim)")
        if k not in (1, 2):
            return num(1)
        return num(shape[int(k) - 1])
    return num(list(shape))


def _length(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    _args(ip, args, line, "length", 1, 1)
    v = args[0]
    if isinstance(v, MObject):
        return num(v.length())
    if isinstance(v, str):
        return num(len(v))
    return num(0 if v.size == 0 else max(v.shape))


def _numel(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    _args(ip, args, line, "numel", 1, 1)
    v = args[0]
    if isinstance(v, (MCell, MStruct)):
        return num(v.cells.size)
    if isinstance(v, MObject):
        return num(v.length())
    return num(len(v) if isinstance(v, str) else v.size)


def _isempty(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    _args(ip, args, line, "isempty", 1, 1)
    v = args[0]
    if isinstance(v, (MCell, MStruct)):
        return num(float(v.cells.size == 0))
    if isinstance(v, MObject):
        return num(float(v.length() == 0))
    return num(float(len(v) == 0 if isinstance(v, str) else v.size == 0))


def _reduce(name: str, fn: Callable[..., Any]) -> Callable[..., Any]:
    def f(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
        if name in ("min", "max") and len(args) == 2:
            a = _numeric(ip, args[0], line, name)
            b = _numeric(ip, args[1], line, name)
            return binary_minmax(ip, name, a, b, line)
        _args(ip, args, line, name, 1, 1)
        a = _numeric(ip, args[0], line, name)
        if a.size == 0:
            raise ip.fail(line, f"{name}(...) of an empty matrix is not supported")
        axis = 1 if a.shape[0] == 1 else 0
        return num(np.atleast_2d(fn(a, axis=axis)))

    return f


def binary_minmax(
    ip: Interpreter, name: str, a: np.ndarray, b: np.ndarray, line: int
) -> np.ndarray:
    try:
        np.broadcast_shapes(a.shape, b.shape)
    except ValueError:
        raise ip.fail(line, f"{name}(...): sizes do not agree") from None
    return num(np.minimum(a, b) if name == "min" else np.maximum(a, b))


def _ignored(name: str) -> Callable[..., Any]:
    def f(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
        ip.note(line, f"{name}(...) ignored: it does not change the arm")
        return num(np.zeros((0, 0)))

    f.ignores_args = True  # type: ignore[attr-defined]
    return f


def _mod(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.where(b == 0, a, a - np.floor(a / np.where(b == 0, 1, b)) * b)


def _rem(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.where(b == 0, a, a - np.fix(a / np.where(b == 0, 1, b)) * b)


def _assignin(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    """``assignin('caller'|'base', 'name', value)``: a plain assignment here."""
    _args(ip, args, line, "assignin", 3, 3)
    where, name, value = args
    if not isinstance(where, str) or str(where) not in ("caller", "base"):
        raise ip.fail(line, "assignin(...) needs 'caller' or 'base' first")
    if not isinstance(name, str) or not re.fullmatch(
        r"[A-Za-z]\w*", str(name), re.ASCII
    ):
        raise ip.fail(line, f"assignin(...): {describe(name)} is not a variable name")
    ip.vars[str(name)] = value
    ip.exported.append(str(name))
    return num(np.zeros((0, 0)))


def _cell(ip: Interpreter, args: list[Any], line: int) -> MCell:
    """``cell(n)``, ``cell(m, n)``: empty matrices in an m x n cell array."""
    shape = _filled(ip, args or [num(0)], line, "cell", 0.0).shape
    return MCell.empty(*shape)


def _iscell(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    _args(ip, args, line, "iscell", 1, 1)
    return num(float(isinstance(args[0], MCell)))


def _exist(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    """``exist(name)``, ``exist(name, 'var')``: 1 for a variable, as MATLAB."""
    _args(ip, args, line, "exist", 1, 2)
    name = args[0]
    if not isinstance(name, str):
        raise ip.fail(line, f"exist(...) needs a name, got {describe(name)}")
    kind = str(args[1]) if len(args) == 2 and isinstance(args[1], str) else None
    if len(args) == 2 and kind not in ("var", "builtin", "file"):
        raise ip.fail(line, f"exist(..., {describe(args[1])}): expected 'var'")
    if str(name) in ip.vars:
        return num(1)
    if kind != "var" and str(name) in ip.functions:
        return num(5)
    return num(0)


def _linspace(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    _args(ip, args, line, "linspace", 2, 3)
    a = scalar(args[0], ip, line, "linspace start")
    b = scalar(args[1], ip, line, "linspace end")
    n = scalar(args[2], ip, line, "linspace count") if len(args) == 3 else 100.0
    if n < 0 or n != int(n):
        raise ip.fail(line, f"linspace(...): count must be a whole number, got {n!r}")
    _check_size(ip, line, n)
    return num(np.linspace(a, b, int(n)).reshape(1, -1))


_assignin.ignores_args = True  # type: ignore[attr-defined]


def _anyall(name: str) -> Callable[..., Any]:
    def f(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
        _args(ip, args, line, name, 1, 1)
        a = _numeric(ip, args[0], line, name) != 0
        return num(float(a.any() if name == "any" else a.all()))

    return f


def _struct(ip: Interpreter, args: list[Any], line: int) -> MStruct:
    """``struct('f', v, ...)``; a cell value makes a struct array of its shape."""
    if len(args) % 2:
        raise ip.fail(line, "struct(...) takes field/value pairs")
    names, values = args[::2], args[1::2]
    for n in names:
        if not isinstance(n, str) or not re.fullmatch(r"[A-Za-z]\w*", str(n)):
            raise ip.fail(line, f"struct(...): {describe(n)} is not a field name")
    shapes = {v.cells.shape for v in values if isinstance(v, MCell)}
    if len(shapes) > 1:
        raise ip.fail(line, "struct(...): the cell values differ in size")
    shape = shapes.pop() if shapes else (1, 1)
    _check_size(ip, line, shape[0] * shape[1])
    out = MStruct.new(shape[0], shape[1], [str(n) for n in names])
    for k, element in enumerate(out.cells.ravel(order="F")):
        for n, v in zip(names, values, strict=True):
            element[str(n)] = v.cells.ravel(order="F")[k] if isinstance(v, MCell) else v
    return out


def _isfield(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    _args(ip, args, line, "isfield", 2, 2)
    s, name = args
    return num(
        float(isinstance(s, MStruct) and isinstance(name, str) and name in s.fields)
    )


def _diag(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    _args(ip, args, line, "diag", 1, 1)
    v = _numeric(ip, args[0], line, "diag")
    if min(v.shape) == 1 or v.size == 0:
        _check_size(ip, line, v.size * v.size)
        return num(np.diag(v.ravel()))
    return num(np.diag(v).reshape(-1, 1))


def _norm(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    _args(ip, args, line, "norm", 1, 1)
    v = _numeric(ip, args[0], line, "norm")
    ip.charge(line, v.size * max(v.shape, default=1))
    return num(float(np.linalg.norm(v.ravel() if min(v.shape) == 1 else v, 2)))


def _vector_op(name: str) -> Callable[..., Any]:
    def f(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
        _args(ip, args, line, name, 2, 2)
        a, b = (_numeric(ip, x, line, name) for x in args)
        if a.size != b.size or (name == "cross" and a.size != 3):
            raise ip.fail(line, f"{name}(...): the vectors differ in size")
        if name == "dot":
            return num(float(a.ravel() @ b.ravel()))
        out = np.cross(a.ravel(), b.ravel())
        return num(out).reshape(a.shape)

    return f


def _inv(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    _args(ip, args, line, "inv", 1, 1)
    m = _numeric(ip, args[0], line, "inv")
    if m.shape[0] != m.shape[1] or m.shape[0] > 12:
        raise ip.fail(
            line, f"inv(...) needs a square matrix (up to 12x12), got {describe(m)}"
        )
    if not np.all(np.isfinite(m)) or abs(np.linalg.det(m)) < 1e-300:
        raise ip.fail(line, "inv(...): the matrix is singular")
    return num(np.linalg.inv(m))


BUILTINS: dict[str, Callable[..., Any]] = {
    **TEXT_BUILTINS,
    "norm": _norm,
    "dot": _vector_op("dot"),
    "cross": _vector_op("cross"),
    "inv": _inv,
    "struct": _struct,
    "isfield": _isfield,
    "diag": _diag,
    "any": _anyall("any"),
    "all": _anyall("all"),
    "cell": _cell,
    "iscell": _iscell,
    "exist": _exist,
    "linspace": _linspace,
    "nargin": _const(0.0),
    "nargout": _const(0.0),
    "assignin": _assignin,
    "pi": _const(math.pi),
    "eps": _const(float(np.finfo(np.float64).eps)),
    "Inf": _const(math.inf),
    "inf": _const(math.inf),
    "NaN": _const(math.nan),
    "nan": _const(math.nan),
    "true": _const(1.0),
    "false": _const(0.0),
    "zeros": lambda ip, args, line: _filled(ip, args or [num(1)], line, "zeros", 0.0),
    "ones": lambda ip, args, line: _filled(ip, args or [num(1)], line, "ones", 1.0),
    "eye": _eye,
    "sin": _elementwise("sin", np.sin),
    "cos": _elementwise("cos", np.cos),
    "tan": _elementwise("tan", np.tan),
    "asin": _elementwise("asin", np.arcsin),
    "acos": _elementwise("acos", np.arccos),
    "atan": _elementwise("atan", np.arctan),
    "sind": _elementwise("sind", lambda v: np.sin(np.deg2rad(v))),
    "cosd": _elementwise("cosd", lambda v: np.cos(np.deg2rad(v))),
    "tand": _elementwise("tand", lambda v: np.tan(np.deg2rad(v))),
    "sqrt": _elementwise("sqrt", np.sqrt),
    "abs": _elementwise("abs", np.abs),
    "exp": _elementwise("exp", np.exp),
    "log": _elementwise("log", np.log),
    "log10": _elementwise("log10", np.log10),
    "floor": _elementwise("floor", np.floor),
    "ceil": _elementwise("ceil", np.ceil),
    "round": _elementwise("round", lambda v: np.sign(v) * np.floor(np.abs(v) + 0.5)),
    "fix": _elementwise("fix", np.fix),
    "sign": _elementwise("sign", np.sign),
    "deg2rad": _elementwise("deg2rad", lambda v: v * (math.pi / 180.0)),
    "rad2deg": _elementwise("rad2deg", lambda v: v * (180.0 / math.pi)),
    "atan2": _binary_fn("atan2", np.arctan2),
    "mod": _binary_fn("mod", _mod),
    "rem": _binary_fn("rem", _rem),
    "hypot": _binary_fn("hypot", np.hypot),
    "sum": _reduce("sum", np.sum),
    "prod": _reduce("prod", np.prod),
    "min": _reduce("min", np.min),
    "max": _reduce("max", np.max),
    "size": _size,
    "length": _length,
    "numel": _numel,
    "isempty": _isempty,
    "disp": _ignored("disp"),
    "fprintf": _ignored("fprintf"),
    "display": _ignored("display"),
    "figure": _ignored("figure"),
    "warning": _ignored("warning"),
    "clc": _ignored("clc"),
    "axis": _ignored("axis"),
    "grid": _ignored("grid"),
    "view": _ignored("view"),
}
