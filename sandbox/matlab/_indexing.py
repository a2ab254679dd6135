"""Indexing and assignment: ``x(i, j)``, ``c{k}``, ``s.a``, and their targets.

Package-private helper of :mod:`sandbox.matlab` (through
:class:`sandbox.matlab._eval.Interpreter`): subscripts are 1-based, ``:``
is :data:`~sandbox.matlab._values.COLON`, ``end`` is read from
``Interpreter.end_holders``.  Numeric assignment grows a matrix as MATLAB
does; objects index and assign through their own methods.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from sandbox.matlab._ops import _flat
from sandbox.matlab._parse import Node
from sandbox.matlab._values import (
    COLON,
    MAX_ELEMENTS,
    CSList,
    MCell,
    MObject,
    MStruct,
    Opaque,
    _check_size,
    describe,
    num,
)

if TYPE_CHECKING:
    from sandbox.matlab._eval import Interpreter

__all__ = ["assign", "index_value", "indices", "positions"]

_TOO_MANY_SUBSCRIPTS = "indexing with more than two subscripts is not supported"


# -- reading ---------------------------------------------------------------------
def indices(ip: Interpreter, holder: Any, arg_nodes: tuple[Node, ...]) -> list[Any]:
    """The subscripts of ``holder(...)``; ``end`` in the k-th is its extent."""
    out = []
    for k, arg in enumerate(arg_nodes):
        if arg.kind == "colon":
            out.append(COLON)
            continue
        ip.end_holders.append((holder, k, len(arg_nodes)))
        try:
            out.append(ip.evaluate(arg))
        finally:
            ip.end_holders.pop()
    return out


def positions(
    ip: Interpreter, index: Any, extent: int, line: int, grow: bool = False
) -> list[int]:
    """0-based positions from a 1-based MATLAB subscript."""
    if index is COLON:
        return list(range(extent))
    if not isinstance(index, np.ndarray):
        raise ip.fail(line, f"an index must be a number, got {describe(index)}")
    ip.charge(line, index.size)
    out = []
    for v in index.ravel(order="F"):
        if not (math.isfinite(v) and v == int(v) and v >= 1):
            raise ip.fail(line, f"index {float(v)!r} is not a positive integer")
        k = int(v) - 1
        if k >= extent and not grow:
            raise ip.fail(line, f"index {k + 1} exceeds the {extent} elements")
        if k >= MAX_ELEMENTS:
            _check_size(ip, line, k + 1)
        out.append(k)
    return out


def index_value(ip: Interpreter, value: Any, idx: list[Any], line: int) -> Any:
    """``value(idx...)``: one subscript is linear (column-major), two are a block."""
    idx = _flat(idx)
    if isinstance(value, MObject):
        return value.index(idx, ip, line)
    if isinstance(value, str):
        raise ip.fail(line, "indexing into text is not supported")
    arr = value
    if len(idx) == 0:
        return arr
    if len(idx) == 1:
        if idx[0] is COLON:
            return arr.reshape(-1, 1, order="F")
        pos = positions(ip, idx[0], arr.size, line)
        picked = arr.ravel(order="F")[pos]
        if arr.shape[0] == 1 and isinstance(idx[0], np.ndarray):
            return picked.reshape(1, -1)
        if arr.shape[1] == 1:
            return picked.reshape(-1, 1)
        return picked.reshape(idx[0].shape, order="F")
    if len(idx) == 2:
        rows = positions(ip, idx[0], arr.shape[0], line)
        cols = positions(ip, idx[1], arr.shape[1], line)
        return arr[np.ix_(rows, cols)]
    raise ip.fail(line, _TOO_MANY_SUBSCRIPTS)


# -- assignment: one function per kind of target -----------------------------------
def assign(ip: Interpreter, target: Node, value: Any, line: int) -> None:
    """``target = value`` for a name, ``s.f``, ``c{k}`` or ``x(i, j)``."""
    if isinstance(value, CSList):
        if not value:
            raise ip.fail(line, "nothing to assign: c{...} selects no cell")
        value = value[0]  # as MATLAB: the first of a comma-separated list
    to = _TARGETS.get(target.kind)
    if to is None:  # pragma: no cover - the parser only allows these kinds
        raise ip.fail(line, "cannot assign to this expression")
    to(ip, target, value, line)


def _to_name(ip: Interpreter, target: Node, value: Any, line: int) -> None:
    ip.vars[target.args[0]] = value
    ip.inputs.pop(target.args[0], None)


def _to_field(ip: Interpreter, target: Node, value: Any, line: int) -> None:
    """``s.f = v`` (a new ``s`` is a struct), ``s(k).f = v``, ``obj.f = v``."""
    base_node, fname = target.args
    if base_node.kind == "name":
        if base_node.args[0] not in ip.vars:
            ip.inputs.pop(base_node.args[0], None)
            ip.vars[base_node.args[0]] = MStruct.new(1, 1, [])
    elif _is_struct_element(ip, base_node):
        _to_struct_element(ip, base_node, fname, value, line)
        return
    base = _field_base(ip, base_node)
    if not isinstance(base, MObject):
        raise ip.fail(
            line,
            f"cannot set field {fname!r} of {describe(base)} "
            "(structs are not supported)",
        )
    if getattr(base, "value_type", False):
        base = base.copy()  # type: ignore[attr-defined]
        base.set(fname, value, ip, line)
        assign(ip, base_node, base, line)
    else:
        base.set(fname, value, ip, line)


def _is_struct_element(ip: Interpreter, node: Node) -> bool:
    """Is ``node`` ``s(k)`` with ``s`` a struct (array) or not yet defined?"""
    return (
        node.kind == "call"
        and node.args[0].kind == "name"
        and isinstance(
            ip.vars.get(node.args[0].args[0], MStruct.new(0, 0, [])), MStruct
        )
    )


def _to_struct_element(
    ip: Interpreter, base_node: Node, fname: str, value: Any, line: int
) -> None:
    """``s(k).f = v``: the struct array is a value, so ``s`` gets a new copy."""
    name = base_node.args[0].args[0]
    current = ip.vars.get(name, MStruct.new(0, 0, []))
    s = current.copy()
    s.set_field_at(
        _flat(indices(ip, current, base_node.args[1])), fname, value, ip, line
    )
    ip.vars[name] = s
    ip.inputs.pop(name, None)


def _field_base(ip: Interpreter, node: Node) -> Any:
    """The value whose field is set; ``s.a.b = v`` makes ``s.a`` a struct."""
    if node.kind == "field":
        parent = (
            _field_base(ip, node.args[0])
            if node.args[0].kind == "field"
            else ip.evaluate(node.args[0])
        )
        if (
            isinstance(parent, MStruct)
            and parent.cells.size == 1
            and node.args[1] not in parent.fields
        ):
            return MStruct.new(1, 1, [])
    return ip.evaluate(node)


def _current(ip: Interpreter, node: Node) -> Any:
    """The value a target indexes into (None for a name not yet defined)."""
    if node.kind == "name":
        return ip.vars.get(node.args[0])
    return ip.evaluate(node)


def _is_empty(value: Any) -> bool:
    return value is None or (isinstance(value, np.ndarray) and value.size == 0)


def _to_brace(ip: Interpreter, target: Node, value: Any, line: int) -> None:
    """``c{k} = v`` (a new or empty ``c`` becomes a cell array)."""
    holder, arg_nodes = target.args
    current = _current(ip, holder)
    if _is_empty(current):
        current = MCell.empty()
    if isinstance(current, Opaque):
        return
    if not isinstance(current, MCell):
        raise ip.fail(line, f"brace indexing '{{...}}' into {describe(current)}")
    idx = indices(ip, current, arg_nodes)
    assign(ip, holder, current.set_brace(idx, value, ip, line), line)


def _to_index(ip: Interpreter, target: Node, value: Any, line: int) -> None:
    """``x(i, j) = v``: into an object, a new object array, or numbers."""
    holder, arg_nodes = target.args
    current = _current(ip, holder)
    idx = indices(ip, current, arg_nodes)
    if isinstance(current, MObject):
        new = current.set_index(idx, value, ip, line)
    elif isinstance(value, MObject) and _is_empty(current):
        new = value.set_index_new(idx, ip, line)
    elif isinstance(value, Opaque):
        new = value
    else:
        new = _set_numeric(ip, current, idx, value, line)
    assign(ip, holder, new, line)


_TARGETS: dict[str, Callable[[Interpreter, Node, Any, int], None]] = {
    "name": _to_name,
    "field": _to_field,
    "brace": _to_brace,
    "call": _to_index,
}


# -- numeric assignment ------------------------------------------------------------
def _set_numeric(
    ip: Interpreter, current: Any, idx: list[Any], value: Any, line: int
) -> np.ndarray:
    if current is None:
        current = num(np.zeros((0, 0)))
    if not isinstance(current, np.ndarray) or not isinstance(value, np.ndarray):
        raise ip.fail(
            line,
            f"cannot assign {describe(value)} into {describe(current)} by index",
        )
    if len(idx) == 1:
        return _set_linear(ip, current.copy(), idx[0], value, line)
    if len(idx) == 2:
        return _set_block(ip, current.copy(), idx, value, line)
    raise ip.fail(line, _TOO_MANY_SUBSCRIPTS)


def _set_linear(
    ip: Interpreter, arr: np.ndarray, index: Any, value: np.ndarray, line: int
) -> np.ndarray:
    """``x(k) = v``: a vector (or an empty matrix) grows to fit ``k``."""
    flat_vector = arr.shape[0] <= 1
    pos = positions(ip, index, arr.size, line, grow=True)
    need = max(pos) + 1 if pos else 0
    if need > arr.size:
        if arr.size and min(arr.shape) > 1:
            raise ip.fail(line, "cannot grow a matrix by a linear index")
        _check_size(ip, line, need)
        grown = np.zeros(need)
        grown[: arr.size] = arr.ravel(order="F")
        arr = grown.reshape(1, -1) if flat_vector else grown.reshape(-1, 1)
    flat = arr.ravel(order="F")
    if value.size == 1:
        flat[pos] = value.item()
    elif value.size == len(pos):
        flat[pos] = value.ravel(order="F")
    else:
        raise ip.fail(line, f"cannot put {describe(value)} into {len(pos)} elements")
    return flat.reshape(arr.shape, order="F")


def _set_block(
    ip: Interpreter, arr: np.ndarray, idx: list[Any], value: np.ndarray, line: int
) -> np.ndarray:
    """``x(i, j) = v``: the matrix grows (with zeros) to hold the block."""
    rows = positions(ip, idx[0], arr.shape[0], line, grow=True)
    cols = positions(ip, idx[1], arr.shape[1], line, grow=True)
    if idx[0] is COLON and arr.shape[0] == 0:
        rows = list(range(value.shape[0]))
    if idx[1] is COLON and arr.shape[1] == 0:
        cols = list(range(value.shape[1]))
    shape = (
        max([arr.shape[0] - 1, *rows]) + 1,
        max([arr.shape[1] - 1, *cols]) + 1,
    )
    _check_size(ip, line, shape[0] * shape[1])
    if shape != arr.shape:
        grown = np.zeros(shape)
        grown[: arr.shape[0], : arr.shape[1]] = arr
        arr = grown
    if value.size == 1:
        arr[np.ix_(rows, cols)] = value.item()
    elif value.size == len(rows) * len(cols):
        arr[np.ix_(rows, cols)] = (
            value.reshape(len(rows), len(cols), order="F")
            if (value.shape != (len(rows), len(cols)))
            else value
        )
    else:
        raise ip.fail(
            line,
            f"cannot put {describe(value)} into a {len(rows)}x{len(cols)} block",
        )
    return arr
