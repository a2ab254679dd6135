"""Expressions of the MATLAB subset: one function per expression kind, and calls.

Package-private helper of :mod:`sandbox.matlab` (through
:class:`sandbox.matlab._eval.Interpreter`, whose ``evaluate`` looks the
kind up in :data:`EXPRESSIONS`).  A name is a variable or a function of the
whitelist; an operation on an opaque value gives that opaque value.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from sandbox.matlab._brackets import cell, matrix
from sandbox.matlab._ops import _flat, _qualified, _unknown, binary, unary
from sandbox.matlab._parse import Node
from sandbox.matlab._values import (
    COLON,
    CSList,
    MCell,
    MObject,
    MString,
    MStruct,
    Opaque,
    _check_size,
    describe,
    num,
    scalar,
)

if TYPE_CHECKING:
    from sandbox.matlab._eval import Interpreter

__all__ = ["EXPRESSIONS", "REFUSED", "call_function"]


#: Functions the reader refuses by name, with the reason.
REFUSED = {
    "eval": "MATLAB's eval runs arbitrary code; the reader does not",
    "evalin": "evalin(...) runs arbitrary code; the reader does not",
    "evalc": "evalc(...) runs arbitrary code; the reader does not",
    "feval": "feval(...) calls functions by name; the reader does not",
    "str2func": "str2func(...) builds function handles; not supported",
    "run": "run(...) executes another script; not supported",
    "system": "system(...) runs shell commands; not supported",
    "load": "load(...) reads data files; write the values in the file",
    "input": "input(...) asks for input; write the values in the file",
    "inputname": "inputname(...) is not supported",
    "cellfun": "cellfun(...) is not supported",
    "arrayfun": "arrayfun(...) is not supported",
    "syms": "symbolic models are not supported ('syms'): the reader needs "
    "numbers; give each symbolic length or angle a value",
    "sym": "symbolic models are not supported ('sym'): the reader needs numbers",
}


# -- leaves ----------------------------------------------------------------------
def _number(ip: Interpreter, node: Node) -> np.ndarray:
    return num(node.args[0])


def _text(ip: Interpreter, node: Node) -> str:
    text, dq = node.args
    return MString(text) if dq else text


def _paren(ip: Interpreter, node: Node) -> Any:
    return ip.evaluate(node.args[0])


def _name(ip: Interpreter, node: Node) -> Any:
    name = node.args[0]
    if name in ip.vars:
        return ip.vars[name]
    return call_function(ip, name, [], node.line)


def _end(ip: Interpreter, node: Node) -> np.ndarray:
    """``end`` inside an index: the last position of the indexed dimension."""
    if not ip.end_holders:
        raise ip.fail(node.line, "'end' used outside an index")
    holder, k, count = ip.end_holders[-1]
    if holder is None:
        return num(0)
    if isinstance(holder, (MCell, MStruct)):
        holder = holder.cells
    if isinstance(holder, MObject):
        return num(holder.length())
    if isinstance(holder, np.ndarray):
        return num(holder.size if count == 1 else (holder.shape[k] if k < 2 else 1))
    raise ip.fail(node.line, f"'end' inside an index of {describe(holder)}")


def _colon(ip: Interpreter, node: Node) -> Any:
    raise ip.fail(node.line, "':' can only be used as an index")


# -- operators -------------------------------------------------------------------
def _unop(ip: Interpreter, node: Node) -> Any:
    op, operand = node.args
    value = ip.evaluate(operand)
    if isinstance(value, Opaque):
        return value
    return unary(ip, op, value, node.line)


def _binop(ip: Interpreter, node: Node) -> Any:
    op, left, right = node.args
    line = node.line
    if op in ("&&", "||"):
        return _short_circuit(ip, op, left, right, line)
    lhs, rhs = ip.evaluate(left), ip.evaluate(right)
    for side in (lhs, rhs):
        if isinstance(side, Opaque):
            return side
    for side in (lhs, rhs):
        if isinstance(side, MObject):
            result = side.binop(op, lhs, rhs, ip, line)
            if result is not NotImplemented:
                return result
    return binary(ip, op, lhs, rhs, line)


def _short_circuit(
    ip: Interpreter, op: str, left: Node, right: Node, line: int
) -> np.ndarray:
    """``a && b``, ``a || b``: the right side only when it decides."""
    lhs = ip.truth(ip.evaluate(left), line)
    if op == "&&" and not lhs:
        return num(0)
    if op == "||" and lhs:
        return num(1)
    return num(float(ip.truth(ip.evaluate(right), line)))


def _transpose(ip: Interpreter, node: Node) -> Any:
    value = ip.evaluate(node.args[0])
    if isinstance(value, Opaque):
        return value
    if isinstance(value, MCell):
        return MCell(value.cells.T.copy())
    if not isinstance(value, np.ndarray):
        raise ip.fail(node.line, f"cannot transpose {describe(value)}")
    return value.T.copy()


def _range(ip: Interpreter, node: Node) -> Any:
    """``a:b`` or ``a:s:b``: a row, empty when the step points away from ``b``."""
    first, step, last = node.args
    line = node.line
    ends = [ip.evaluate(n) for n in (first, step, last) if n is not None]
    for v in ends:
        if isinstance(v, Opaque):
            return v
    a = scalar(ip.evaluate(first), ip, line, "range start")
    s = 1.0 if step is None else scalar(ip.evaluate(step), ip, line, "range step")
    b = scalar(ip.evaluate(last), ip, line, "range end")
    if s == 0 or (b - a) / s < 0:
        return num(np.zeros((1, 0)))
    count = math.floor((b - a) / s + 1e-10) + 1
    _check_size(ip, line, count)
    return num(a + s * np.arange(count))


# -- fields, braces and calls ----------------------------------------------------
def _dotted_function(ip: Interpreter, base_node: Node, fname: str) -> str | None:
    """``robotics.RigidBody``: the dotted name of a whitelisted function, unless
    ``robotics`` is a variable."""
    qualified = _qualified(base_node, fname)
    if qualified and qualified in ip.functions and base_node.args[0] not in ip.vars:
        return qualified
    return None


def _object_of_field(ip: Interpreter, base_node: Node, fname: str, line: int) -> Any:
    base = ip.evaluate(base_node)
    if not isinstance(base, MObject):
        raise ip.fail(line, f"{describe(base)} has no field {fname!r}")
    return base


def _field(ip: Interpreter, node: Node) -> Any:
    """``obj.name``: a method without arguments, else a property."""
    base_node, fname = node.args
    line = node.line
    qualified = _dotted_function(ip, base_node, fname)
    if qualified:
        return ip.functions[qualified](ip, [], line)
    base = _object_of_field(ip, base_node, fname, line)
    result = base.method(fname, [], ip, line)
    if result is not NotImplemented:
        return result
    return base.get(fname, ip, line)


def _brace(ip: Interpreter, node: Node) -> Any:
    holder_node, arg_nodes = node.args
    holder = ip.evaluate(holder_node)
    if isinstance(holder, Opaque):
        return holder
    if not isinstance(holder, MCell):
        raise ip.fail(
            node.line,
            f"brace indexing '{{...}}' needs a cell array, got {describe(holder)}",
        )
    return holder.brace(ip.indices(holder, arg_nodes), ip, node.line)


def _call(ip: Interpreter, node: Node) -> Any:
    """``f(...)``: indexing a variable, a method call or a function call."""
    target, arg_nodes = node.args
    line = node.line
    if target.kind == "name":
        name = target.args[0]
        if name in ip.vars:
            holder = ip.vars[name]
            return ip.index_value(holder, ip.indices(holder, arg_nodes), line)
        if name in REFUSED:
            raise ip.fail(line, REFUSED[name])
        args = [ip.evaluate(a) if a.kind != "colon" else COLON for a in arg_nodes]
        return call_function(ip, name, args, line)
    if target.kind == "field":
        return _method_call(ip, target, arg_nodes, line)
    holder = ip.evaluate(target)
    return ip.index_value(holder, ip.indices(holder, arg_nodes), line)


def _method_call(
    ip: Interpreter, target: Node, arg_nodes: tuple[Node, ...], line: int
) -> Any:
    """``obj.name(...)``: a method, else an index into the property."""
    base_node, fname = target.args
    qualified = _dotted_function(ip, base_node, fname)
    if qualified:
        args = [ip.evaluate(a) for a in arg_nodes if a.kind != "colon"]
        return call_function(ip, qualified, args, line)
    base = _object_of_field(ip, base_node, fname, line)
    args = _flat([ip.evaluate(a) for a in arg_nodes if a.kind != "colon"])
    result = base.method(fname, args, ip, line)
    if result is not NotImplemented:
        return result
    holder = base.get(fname, ip, line)
    return ip.index_value(holder, ip.indices(holder, arg_nodes), line)


def call_function(ip: Interpreter, name: str, args: list[Any], line: int) -> Any:
    """Call a function by name with evaluated arguments."""
    if name in ip.inputs:
        raise ip.fail(
            line,
            f"input {name!r} of function {ip.inputs[name]!r} is used before "
            "it is assigned: the file is run by name, with no inputs "
            "(nargin = 0); give it a value in the file",
        )
    if name in ip.local:
        ip.note(line, f"local function {name!r} is not run: its result is opaque")
        return Opaque(f"local function {name}(...), line {line}")
    flat: list[Any] = []
    for a in args:
        flat.extend(a) if isinstance(a, CSList) else flat.append(a)
    args = flat
    fn = ip.functions.get(name)
    if fn is not None:
        opaque = next((a for a in args if isinstance(a, Opaque)), None)
        if (
            opaque is not None
            and name not in ip.strict
            and not getattr(fn, "ignores_args", False)
        ):
            return opaque
        return fn(ip, args, line)
    if name in REFUSED:
        raise ip.fail(line, REFUSED[name])
    if name in ip.afterwards or any(getattr(a, "is_robot", False) for a in args):
        ip.note(
            line,
            f"{name}(...) is not run: it only uses the robot or results; "
            "its result is opaque",
        )
        return Opaque(f"{name}(...), line {line}")
    if name in ip.cleared:
        raise ip.fail(
            line,
            f"unknown variable {name!r}: 'clear' at line {ip.cleared[name]} "
            "removed it (MATLAB stops here too); define it again after the clear",
        )
    raise ip.fail(line, _unknown(name))


#: Expression kind (of :mod:`sandbox.matlab._parse`) -> ``f(ip, node)``.
EXPRESSIONS: dict[str, Callable[[Interpreter, Node], Any]] = {
    "num": _number,
    "str": _text,
    "paren": _paren,
    "name": _name,
    "end": _end,
    "colon": _colon,
    "matrix": matrix,
    "cell": cell,
    "unop": _unop,
    "binop": _binop,
    "range": _range,
    "transpose": _transpose,
    "field": _field,
    "brace": _brace,
    "call": _call,
}
