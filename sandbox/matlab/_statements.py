"""Statements of the MATLAB subset: one function per statement kind.

Package-private helper of :mod:`sandbox.matlab` (through
:class:`sandbox.matlab._eval.Interpreter`, whose ``statement`` looks the
kind up in :data:`STATEMENTS`).  A loop, ``if`` or ``switch`` on a value the
reader cannot compute is skipped, and what it assigns becomes opaque, unless
it builds the arm (:func:`skip`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from sandbox.matlab._ops import _assigned, _matches
from sandbox.matlab._parse import Node
from sandbox.matlab._values import MCell, MObject, Opaque, describe, num

if TYPE_CHECKING:
    from sandbox.matlab._eval import Interpreter

__all__ = ["STATEMENTS", "skip"]


def _assign(ip: Interpreter, node: Node) -> None:
    target, expr = node.args
    ip.assign(target, ip.evaluate(expr), node.line)


def _expression(ip: Interpreter, node: Node) -> None:
    ip.evaluate(node.args[0])


def _multiple_assign(ip: Interpreter, node: Node) -> None:
    """``[a, b] = f(...)``: ``size`` gives its dimensions; a call the reader
    does not run gives opaque values; anything else is refused."""
    targets, expr = node.args
    line = node.line
    is_size = (
        expr.kind == "call"
        and expr.args[0].kind == "name"
        and expr.args[0].args[0] == "size"
        and "size" not in ip.vars
    )
    value = ip.evaluate(expr)
    if isinstance(value, Opaque):
        values: list[Any] = [value] * len(targets)
    elif is_size and isinstance(value, np.ndarray) and value.size >= 1:
        values = _size_outputs(value, len(targets))
    else:
        raise ip.fail(
            line,
            "multiple outputs '[a, b] = ...' are only read from size(...) and "
            "from calls the reader does not run; assign one value per statement",
        )
    for target, v in zip(targets, values, strict=True):
        if target is not None:
            ip.assign(target, v, line)


def _size_outputs(dims_row: np.ndarray, count: int) -> list[np.ndarray]:
    """``[r, c] = size(x)``: missing dimensions are 1, the last takes the rest."""
    dims = [float(v) for v in dims_row.ravel()]
    if len(dims) < count:
        dims += [1.0] * (count - len(dims))
    elif len(dims) > count and count:
        dims[count - 1] = float(np.prod(dims[count - 1 :]))
    return [num(v) for v in dims[:count]]


def _for(ip: Interpreter, node: Node) -> None:
    var, rng, body = node.args
    values = ip.evaluate(rng)
    if isinstance(values, Opaque):
        skip(ip, body, values, node.line, "loop over")
        return
    for value in _loop_values(ip, values, node.line):
        ip.tick(node.line)
        ip.vars[var] = value
        ip.run(body)


def _loop_values(ip: Interpreter, values: Any, line: int) -> list[Any]:
    """What ``for`` takes in turn: the columns of a matrix or cell array (the
    numbers of a row), the elements of an object array."""
    if isinstance(values, MCell):
        return [MCell(values.cells[:, [k]]) for k in range(values.cells.shape[1])]
    if isinstance(values, np.ndarray):
        if values.shape[0] == 1:
            return [num(values[0, k]) for k in range(values.shape[1])]
        return [num(values[:, [k]]) for k in range(values.shape[1])]
    if isinstance(values, MObject):
        return [values.index([num(k + 1)], ip, line) for k in range(values.length())]
    raise ip.fail(line, f"'for' over {describe(values)} is not supported")


def _while(ip: Interpreter, node: Node) -> None:
    cond, body = node.args
    while True:
        value = ip.evaluate(cond)
        if isinstance(value, Opaque):
            skip(ip, body, value, cond.line, "'while' on")
            break
        if not ip.truth(value, cond.line):
            break
        ip.tick(node.line)
        ip.run(body)


def _if(ip: Interpreter, node: Node) -> None:
    clauses, orelse = node.args
    for cond, body in clauses:
        value = ip.evaluate(cond)
        if isinstance(value, Opaque):
            rest = [b for _, b in clauses] + [orelse]
            skip(ip, [s for b in rest for s in b], value, cond.line, "'if' on")
            break
        if ip.truth(value, cond.line):
            ip.run(body)
            break
    else:
        ip.run(orelse)


def _switch(ip: Interpreter, node: Node) -> None:
    subject_node, cases, orelse = node.args
    subject = ip.evaluate(subject_node)
    if isinstance(subject, Opaque):
        every = [s for _, b in cases for s in b] + list(orelse)
        skip(ip, every, subject, node.line, "'switch' on")
        return
    for value_node, body in cases:
        value = ip.evaluate(value_node)
        options = list(value.cells.ravel()) if isinstance(value, MCell) else [value]
        if any(_matches(subject, v) for v in options):
            ip.run(body)
            return
    ip.run(orelse)


def _function(ip: Interpreter, node: Node) -> None:
    """The header of a function file: its body is run as a script."""
    name, outputs, inputs, local = node.args
    ip.note(
        node.line,
        f"the body of function {name!r} is read as a script, as MATLAB "
        "runs the file by name: no inputs (nargin = nargout = 0)",
    )
    ip.exported.extend(outputs)
    ip.is_function = True
    ip.inputs = {n: name for n in inputs if n != "~"}
    ip.local = set(local)


def _local(ip: Interpreter, node: Node) -> None:
    """Local functions of a script: never run."""
    ip.local = set(node.args)


def _command(ip: Interpreter, node: Node) -> None:
    """Command syntax: only ``clear`` (``clearvars``) changes the workspace."""
    word, words = node.args
    if word == "clearvars":
        word = "clear"
    if word != "clear":
        return
    if words and not any(w in ("all", "variables", "-all") for w in words):
        for name in words:
            if ip.vars.pop(name, None) is not None:
                ip.cleared[name] = node.line
    else:
        ip.cleared.update({n: node.line for n in ip.vars})
        ip.vars.clear()


def skip(ip: Interpreter, body: Any, value: Opaque, line: int, what: str) -> None:
    """Skip a block the reader cannot decide; what it assigns is opaque.

    A block that builds the arm (``addBody``, ``setFixedTransform``)
    cannot be skipped: that is an error naming where the value came from.
    """
    reason = f"{what} {describe(value)} skipped, line {line}"
    for name, builds in _assigned(body):
        if builds and name in ip.strict:
            raise ip.fail(
                line,
                f"{what} {describe(value)}: the block calls {name}(...), which "
                "builds the arm; the reader cannot decide it",
            )
        if not builds:
            ip.vars[name] = Opaque(f"set in a block the reader skipped, line {line}")
    ip.note(line, f"{reason}: it only uses results")


#: Statement kind (of :mod:`sandbox.matlab._parse`) -> ``f(ip, node)``.
STATEMENTS: dict[str, Callable[[Interpreter, Node], None]] = {
    "assign": _assign,
    "expr": _expression,
    "massign": _multiple_assign,
    "for": _for,
    "while": _while,
    "if": _if,
    "switch": _switch,
    "function": _function,
    "local": _local,
    "command": _command,
}
