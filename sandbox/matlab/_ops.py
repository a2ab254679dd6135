"""Operators and syntax-tree helpers of the MATLAB evaluator.

Package-private helper of :mod:`sandbox.matlab` (through
:mod:`sandbox.matlab._eval`): ``unary``/``binary`` on MATLAB values
(2-D float64 arrays and text), ``num2str`` formatting, switch-case matching,
and the small walks over the syntax tree the interpreter needs (the
variables a block assigns, the root name of an assignment target).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from sandbox.matlab._parse import Node
from sandbox.matlab._values import CSList, MString, _check_size, describe, num

if TYPE_CHECKING:
    from sandbox.matlab._eval import Interpreter


def _matches(subject: Any, value: Any) -> bool:
    """Does a switch subject equal a case value (text or a number)?"""
    if isinstance(subject, str) or isinstance(value, str):
        return isinstance(subject, str) and isinstance(value, str) and subject == value
    if isinstance(subject, np.ndarray) and isinstance(value, np.ndarray):
        return subject.size == 1 and value.size == 1 and subject.item() == value.item()
    return False


def _root(node: Node) -> str | None:
    while node.kind in ("call", "brace", "field"):
        node = node.args[0]
    return node.args[0] if node.kind == "name" else None


def _assigned(body: Any) -> list[tuple[str, bool]]:
    """(name, False) for each variable a block assigns, (fn, True) per call."""
    out: list[tuple[str, bool]] = []
    stack = list(body)
    while stack:
        node = stack.pop()
        if not isinstance(node, Node):
            continue
        if node.kind == "assign":
            root = _root(node.args[0])
            if root is not None:
                out.append((root, False))
            stack.append(node.args[1])
        elif node.kind == "massign":
            for target in node.args[0]:
                root = None if target is None else _root(target)
                if root is not None:
                    out.append((root, False))
            stack.append(node.args[1])
        elif node.kind == "for":
            out.append((node.args[0], False))
            stack.extend(node.args[2])
        elif node.kind == "if":
            for _, b in node.args[0]:
                stack.extend(b)
            stack.extend(node.args[1])
        elif node.kind == "while":
            stack.extend(node.args[1])
        elif node.kind == "switch":
            for _, b in node.args[1]:
                stack.extend(b)
            stack.extend(node.args[2])
        elif node.kind == "call" and node.args[0].kind == "name":
            out.append((node.args[0].args[0], True))
            stack.extend(node.args[1])
        else:
            stack.extend(a for a in node.args if isinstance(a, Node))
            for a in node.args:
                if isinstance(a, tuple):
                    stack.extend(x for x in a if isinstance(x, Node))
    return out


def _flat(values: list[Any]) -> list[Any]:
    """Expand the comma-separated lists (``c{:}``) among ``values``."""
    out: list[Any] = []
    for v in values:
        if isinstance(v, CSList):
            out.extend(v)
        else:
            out.append(v)
    return out


def _qualified(base: Node, fname: str) -> str | None:
    if base.kind == "name":
        return f"{base.args[0]}.{fname}"
    return None


def _unknown(name: str) -> str:
    if name.startswith("mdl_"):
        return (
            f"this file calls another model file, {name}, which the reader does "
            "not run; import that file on its own (or use sandbox.load_robot with "
            "a built-in name), or write the DH table in this file"
        )
    return f"unknown function or variable {name!r}"


# -- operators -------------------------------------------------------------------
def unary(ip: Interpreter, op: str, value: Any, line: int) -> Any:
    if not isinstance(value, np.ndarray):
        raise ip.fail(line, f"cannot apply unary {op!r} to {describe(value)}")
    if op == "-":
        return -value
    if op == "+":
        return value.copy()
    return (value == 0).astype(np.float64)


def binary(ip: Interpreter, op: str, left: Any, right: Any, line: int) -> Any:
    if (
        op in ("==", "~=")
        and isinstance(left, str)
        and isinstance(right, str)
        and (isinstance(left, MString) or isinstance(right, MString))
    ):  # strings (double quotes) compare as a whole, as MATLAB's do
        same = str(left) == str(right)
        return num(float(same if op == "==" else not same))
    if op == "+" and (isinstance(left, MString) or isinstance(right, MString)):
        joined = _text(ip, left, line) + _text(ip, right, line)
        _check_size(ip, line, len(joined))
        return MString(joined)
    for value in (left, right):
        if not isinstance(value, np.ndarray):
            hint = " (use strcmp to compare text)" if isinstance(value, str) else ""
            raise ip.fail(line, f"cannot apply {op!r} to {describe(value)}{hint}")
    scalar_side = left.size == 1 or right.size == 1
    with np.errstate(all="ignore"):
        if op == "*" and not scalar_side:
            if left.shape[1] != right.shape[0]:
                raise ip.fail(
                    line,
                    f"matrix product of {left.shape[0]}x{left.shape[1]} and "
                    f"{right.shape[0]}x{right.shape[1]}: inner dimensions differ",
                )
            _check_size(ip, line, left.shape[0] * right.shape[1])
            ip.charge(line, left.shape[0] * left.shape[1] * right.shape[1])
            return left @ right
        if op in ("/",) and right.size != 1:
            raise ip.fail(line, "matrix right division '/' is not supported")
        if op in ("\\",) and left.size != 1:
            raise ip.fail(line, "matrix left division '\\' is not supported")
        if op == "^" and not (left.size == 1 and right.size == 1):
            raise ip.fail(line, "matrix power '^' is not supported; use '.^'")
        try:
            shape = np.broadcast_shapes(left.shape, right.shape)
        except ValueError:
            raise ip.fail(
                line,
                f"{op!r} of {left.shape[0]}x{left.shape[1]} and "
                f"{right.shape[0]}x{right.shape[1]}: sizes do not agree",
            ) from None
        _check_size(ip, line, shape[0] * shape[1])
        if op in ("+",):
            return left + right
        if op == "-":
            return left - right
        if op in ("*", ".*"):
            return left * right
        if op in ("/", "./"):
            return left / right
        if op in ("\\", ".\\"):
            return right / left
        if op in ("^", ".^"):
            return np.power(left, right)
        compare = {
            "==": np.equal,
            "~=": np.not_equal,
            "<": np.less,
            "<=": np.less_equal,
            ">": np.greater,
            ">=": np.greater_equal,
        }
        if op in compare:
            return compare[op](left, right).astype(np.float64)
        if op == "&":
            return ((left != 0) & (right != 0)).astype(np.float64)
        if op == "|":
            return ((left != 0) | (right != 0)).astype(np.float64)
    raise ip.fail(line, f"operator {op!r} is not supported")  # pragma: no cover


def _text(ip: Interpreter, value: Any, line: int) -> str:
    if isinstance(value, str):
        return str(value)
    if isinstance(value, np.ndarray) and value.size == 1:
        return _num2str(float(value.item()))
    raise ip.fail(line, f"cannot join {describe(value)} to a string")


def _num2str(v: float) -> str:
    if not math.isfinite(v):  # as MATLAB's num2str: NaN, Inf, -Inf
        return "NaN" if math.isnan(v) else ("Inf" if v > 0 else "-Inf")
    if v == int(v) and abs(v) < 1e15:
        return str(int(v))
    return f"{v:.5g}"
