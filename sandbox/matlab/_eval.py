"""Whitelist evaluator for the MATLAB subset: values, operators, builtins.

Package-private helper of :mod:`sandbox.matlab`.  Owns walking the syntax
tree of :mod:`sandbox.matlab._parse`: numeric matrices (always 2-D float64,
as in MATLAB), text, indexing (1-based, ``end``, ``:``), assignment, ``for``
and ``if``, and a table of allowed functions.  Robot objects (links, arms,
rigid bodies) are defined in :mod:`sandbox.matlab` and plugged in through
:class:`MObject` and the ``functions`` table.  Nothing is ever passed to
Python's ``eval`` or ``exec``.

Every failure is a :class:`~sandbox.errors.MatlabError` naming the file and
line.  A step budget and a size limit bound the time any input can take.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from sandbox.errors import MatlabError
from sandbox.matlab._ops import (
    _assigned,
    _flat,
    _matches,
    _qualified,
    _unknown,
    binary,
    unary,
)
from sandbox.matlab._parse import Node
from sandbox.matlab._values import (
    COLON,
    MAX_ELEMENTS,
    MAX_STEPS,
    MAX_WORK,
    CSList,
    MCell,
    MObject,
    MStrArray,
    MString,
    MStruct,
    Opaque,
    _check_size,
    describe,
    num,
    scalar,
)

__all__ = [
    "COLON",
    "CSList",
    "MCell",
    "MStruct",
    "Opaque",
    "MAX_ELEMENTS",
    "MAX_STEPS",
    "Interpreter",
    "MObject",
    "MString",
    "num",
    "scalar",
]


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


class Interpreter:
    """Run statement nodes in a workspace of variables.

    Parameters
    ----------
    where : str
        File name for messages.
    functions : dict
        Name -> ``f(ip, args, line)``, the only functions the file may call;
        names may be dotted (``"robotics.RigidBody"``).
    """

    def __init__(
        self,
        where: str,
        functions: dict[str, Callable[..., Any]],
        strict: frozenset[str] = frozenset(),
        afterwards: frozenset[str] = frozenset(),
    ) -> None:
        self.where = where
        self.functions = functions
        #: Functions that build the arm: an opaque argument is an error.
        self.strict = strict
        #: Functions not in the table that only use results (``jtraj``,
        #: ``plot``): a call gives an opaque value.
        self.afterwards = afterwards
        #: Inputs of a function file not yet assigned -> the function's name.
        self.inputs: dict[str, str] = {}
        #: Local functions of the file, never run.
        self.local: set[str] = set()
        #: Is the file a function (its workspace is private but for exports)?
        self.is_function = False
        #: Variables removed by 'clear' -> its line (for the message).
        self.cleared: dict[str, int] = {}
        self.vars: dict[str, Any] = {}
        self.steps = 0
        self.work = 0.0
        self.line = 0
        self.notes: list[str] = []
        #: Variables a function file hands to its caller (outputs, assignin).
        self.exported: list[str] = []
        self.warnings: list[str] = []
        self._end: list[tuple[Any, int, int]] = []

    # -- messages ------------------------------------------------------------
    def fail(self, line: int, message: str) -> MatlabError:
        return MatlabError(f"{self.where}, line {line}: {message}")

    def note(self, line: int, message: str) -> None:
        text = f"{self.where}, line {line}: {message}"
        if text not in self.notes:
            self.notes.append(text)

    def warn(self, line: int, message: str) -> None:
        self.warnings.append(f"{self.where}, line {line}: {message}")

    def charge(self, line: int, work: float) -> None:
        self.work += work
        if self.work > MAX_WORK:
            raise self.fail(
                line,
                f"the file computes more than {MAX_WORK} matrix elements; "
                "is a loop or a matrix too large?",
            )

    def tick(self, line: int) -> None:
        self.steps += 1
        if self.steps > MAX_STEPS:
            raise self.fail(
                line, f"the file runs more than {MAX_STEPS} steps; is a loop too long?"
            )

    # -- statements ----------------------------------------------------------
    def run(self, body: list[Node] | tuple[Node, ...]) -> None:
        for node in body:
            self.line = node.line
            self.tick(node.line)
            self.statement(node)

    def statement(self, node: Node) -> None:
        kind = node.kind
        if kind == "assign":
            target, expr = node.args
            self.assign(target, self.evaluate(expr), node.line)
        elif kind == "expr":
            self.evaluate(node.args[0], statement=True)
        elif kind == "massign":
            self.multiple_assign(node)
        elif kind == "for":
            var, rng, body = node.args
            values = self.evaluate(rng)
            if isinstance(values, Opaque):
                self.skip(body, values, node.line, "loop over")
                return
            columns: list[Any]
            if isinstance(values, MCell):
                columns = [
                    MCell(values.cells[:, [k]]) for k in range(values.cells.shape[1])
                ]
            elif isinstance(values, np.ndarray):
                columns = [num(values[:, [k]]) for k in range(values.shape[1])]
                if values.shape[0] == 1:
                    columns = [num(values[0, k]) for k in range(values.shape[1])]
            elif isinstance(values, MObject):
                columns = [
                    values.index([num(k + 1)], self, node.line)
                    for k in range(values.length())
                ]
            else:
                raise self.fail(
                    node.line, f"'for' over {describe(values)} is not supported"
                )
            for value in columns:
                self.tick(node.line)
                self.vars[var] = value
                self.run(body)
        elif kind == "while":
            cond, body = node.args
            while True:
                value = self.evaluate(cond)
                if isinstance(value, Opaque):
                    self.skip(body, value, cond.line, "'while' on")
                    break
                if not self.truth(value, cond.line):
                    break
                self.tick(node.line)
                self.run(body)
        elif kind == "switch":
            self.switch(node)
        elif kind == "if":
            clauses, orelse = node.args
            for cond, body in clauses:
                value = self.evaluate(cond)
                if isinstance(value, Opaque):
                    rest = [b for _, b in clauses] + [orelse]
                    self.skip([s for b in rest for s in b], value, cond.line, "'if' on")
                    break
                if self.truth(value, cond.line):
                    self.run(body)
                    break
            else:
                self.run(orelse)
        elif kind == "function":
            name, outputs, inputs, local = node.args
            self.note(
                node.line,
                f"the body of function {name!r} is read as a script, as MATLAB "
                "runs the file by name: no inputs (nargin = nargout = 0)",
            )
            self.exported.extend(outputs)
            self.is_function = True
            self.inputs = {n: name for n in inputs if n != "~"}
            self.local = set(local)
        elif kind == "local":
            self.local = set(node.args)
        elif kind == "command":
            word, words = node.args
            if word == "clearvars":
                word = "clear"
            if (
                word == "clear"
                and words
                and not any(w in ("all", "variables", "-all") for w in words)
            ):
                for name in words:
                    if self.vars.pop(name, None) is not None:
                        self.cleared[name] = node.line
            elif word == "clear":
                self.cleared.update({n: node.line for n in self.vars})
                self.vars.clear()
        else:  # pragma: no cover - the parser makes no other kinds
            raise self.fail(node.line, f"unsupported statement {kind!r}")

    def multiple_assign(self, node: Node) -> None:
        """``[a, b] = f(...)``: ``size`` gives its dimensions; a call the reader
        does not run gives opaque values; anything else is refused."""
        targets, expr = node.args
        line = node.line
        is_size = (
            expr.kind == "call"
            and expr.args[0].kind == "name"
            and expr.args[0].args[0] == "size"
            and "size" not in self.vars
        )
        value = self.evaluate(expr)
        if isinstance(value, Opaque):
            values: list[Any] = [value] * len(targets)
        elif is_size and isinstance(value, np.ndarray) and value.size >= 1:
            dims = [float(v) for v in value.ravel()]
            if len(dims) < len(targets):
                dims += [1.0] * (len(targets) - len(dims))
            elif len(dims) > len(targets) and targets:
                dims[len(targets) - 1] = float(np.prod(dims[len(targets) - 1 :]))
            values = [num(v) for v in dims[: len(targets)]]
        else:
            raise self.fail(
                line,
                "multiple outputs '[a, b] = ...' are only read from size(...) and "
                "from calls the reader does not run; assign one value per statement",
            )
        for target, v in zip(targets, values, strict=True):
            if target is not None:
                self.assign(target, v, line)

    def switch(self, node: Node) -> None:
        subject_node, cases, orelse = node.args
        subject = self.evaluate(subject_node)
        if isinstance(subject, Opaque):
            every = [s for _, b in cases for s in b] + list(orelse)
            self.skip(every, subject, node.line, "'switch' on")
            return
        for value_node, body in cases:
            value = self.evaluate(value_node)
            options = list(value.cells.ravel()) if isinstance(value, MCell) else [value]
            if any(_matches(subject, v) for v in options):
                self.run(body)
                return
        self.run(orelse)

    def skip(self, body: Any, value: Opaque, line: int, what: str) -> None:
        """Skip a block the reader cannot decide; what it assigns is opaque.

        A block that builds the arm (``addBody``, ``setFixedTransform``)
        cannot be skipped: that is an error naming where the value came from.
        """
        reason = f"{what} {describe(value)} skipped, line {line}"
        for name, builds in _assigned(body):
            if builds and name in self.strict:
                raise self.fail(
                    line,
                    f"{what} {describe(value)}: the block calls {name}(...), which "
                    "builds the arm; the reader cannot decide it",
                )
            if not builds:
                self.vars[name] = Opaque(
                    f"set in a block the reader skipped, line {line}"
                )
        self.note(line, f"{reason}: it only uses results")

    def truth(self, value: Any, line: int) -> bool:
        if isinstance(value, Opaque):
            raise self.fail(
                line, f"a condition on {describe(value)}: the reader cannot decide it"
            )
        if isinstance(value, np.ndarray):
            return bool(value.size) and bool(np.all(value != 0))
        raise self.fail(line, f"a condition must be a number, got {describe(value)}")

    # -- assignment ----------------------------------------------------------
    def assign(self, target: Node, value: Any, line: int) -> None:
        if isinstance(value, CSList):
            if not value:
                raise self.fail(line, "nothing to assign: c{...} selects no cell")
            value = value[0]  # as MATLAB: the first of a comma-separated list
        if target.kind == "name":
            self.vars[target.args[0]] = value
            self.inputs.pop(target.args[0], None)
        elif target.kind == "field":
            base_node, fname = target.args
            if base_node.kind == "name" and not isinstance(
                self.vars.get(base_node.args[0], MStruct.new(1, 1, [])), MObject
            ):
                pass  # a number or text: refused below
            elif base_node.kind == "name" and base_node.args[0] not in self.vars:
                self.inputs.pop(base_node.args[0], None)
                self.vars[base_node.args[0]] = MStruct.new(1, 1, [])
            elif (
                base_node.kind == "call"
                and base_node.args[0].kind == "name"
                and isinstance(
                    self.vars.get(base_node.args[0].args[0], MStruct.new(0, 0, [])),
                    MStruct,
                )
            ):
                name = base_node.args[0].args[0]
                current = self.vars.get(name, MStruct.new(0, 0, []))
                s = current.copy()
                s.set_field_at(
                    _flat(self.indices(current, base_node.args[1])),
                    fname,
                    value,
                    self,
                    line,
                )
                self.vars[name] = s
                self.inputs.pop(name, None)
                return
            base = self.field_base(base_node)
            if not isinstance(base, MObject):
                raise self.fail(
                    line,
                    f"cannot set field {fname!r} of {describe(base)} "
                    "(structs are not supported)",
                )
            if getattr(base, "value_type", False):
                base = base.copy()  # type: ignore[attr-defined]
                base.set(fname, value, self, line)
                self.assign(base_node, base, line)
            else:
                base.set(fname, value, self, line)
        elif target.kind == "brace":
            holder, arg_nodes = target.args
            current = self.lookup_target(holder)
            if current is None or (
                isinstance(current, np.ndarray) and current.size == 0
            ):
                current = MCell.empty()
            if isinstance(current, Opaque):
                return
            if not isinstance(current, MCell):
                raise self.fail(
                    line, f"brace indexing '{{...}}' into {describe(current)}"
                )
            idx = self.indices(current, arg_nodes)
            self.assign(holder, current.set_brace(idx, value, self, line), line)
        elif target.kind == "call":
            holder, arg_nodes = target.args
            current = self.lookup_target(holder)
            idx = self.indices(current, arg_nodes)
            if isinstance(current, MObject):
                new = current.set_index(idx, value, self, line)
            elif isinstance(value, MObject) and (
                current is None
                or (isinstance(current, np.ndarray) and current.size == 0)
            ):
                new = value.set_index_new(idx, self, line)
            elif isinstance(value, Opaque):
                new = value
            else:
                new = self.set_numeric(current, idx, value, line)
            self.assign(holder, new, line)
        else:  # pragma: no cover - the parser only allows these kinds
            raise self.fail(line, "cannot assign to this expression")

    def field_base(self, node: Node) -> Any:
        """The value whose field is set; ``s.a.b = v`` makes ``s.a`` a struct."""
        if node.kind == "field":
            parent = (
                self.field_base(node.args[0])
                if node.args[0].kind == "field"
                else (self.evaluate(node.args[0]))
            )
            if (
                isinstance(parent, MStruct)
                and parent.cells.size == 1
                and node.args[1] not in parent.fields
            ):
                return MStruct.new(1, 1, [])
        return self.evaluate(node)

    def lookup_target(self, node: Node) -> Any:
        if node.kind == "name":
            return self.vars.get(node.args[0])
        return self.evaluate(node)

    def set_numeric(
        self, current: Any, idx: list[Any], value: Any, line: int
    ) -> np.ndarray:
        if current is None:
            current = num(np.zeros((0, 0)))
        if not isinstance(current, np.ndarray) or not isinstance(value, np.ndarray):
            raise self.fail(
                line,
                f"cannot assign {describe(value)} into {describe(current)} by index",
            )
        arr = current.copy()
        if len(idx) == 1:
            flat_vector = arr.shape[0] <= 1
            pos = self.positions(idx[0], arr.size, line, grow=True)
            need = max(pos) + 1 if pos else 0
            if need > arr.size:
                if arr.size and min(arr.shape) > 1:
                    raise self.fail(line, "cannot grow a matrix by a linear index")
                _check_size(self, line, need)
                grown = np.zeros(need)
                grown[: arr.size] = arr.ravel(order="F")
                arr = grown.reshape(1, -1) if flat_vector else grown.reshape(-1, 1)
            flat = arr.ravel(order="F")
            if value.size == 1:
                flat[pos] = value.item()
            elif value.size == len(pos):
                flat[pos] = value.ravel(order="F")
            else:
                raise self.fail(
                    line, f"cannot put {describe(value)} into {len(pos)} elements"
                )
            return flat.reshape(arr.shape, order="F")
        if len(idx) == 2:
            rows = self.positions(idx[0], arr.shape[0], line, grow=True)
            cols = self.positions(idx[1], arr.shape[1], line, grow=True)
            if idx[0] is COLON and arr.shape[0] == 0:
                rows = list(range(value.shape[0]))
            if idx[1] is COLON and arr.shape[1] == 0:
                cols = list(range(value.shape[1]))
            shape = (
                max([arr.shape[0] - 1, *rows]) + 1,
                max([arr.shape[1] - 1, *cols]) + 1,
            )
            _check_size(self, line, shape[0] * shape[1])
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
                raise self.fail(
                    line,
                    f"cannot put {describe(value)} into a {len(rows)}x{len(cols)} "
                    "block",
                )
            return arr
        raise self.fail(line, "indexing with more than two subscripts is not supported")

    # -- indexing ------------------------------------------------------------
    def indices(self, holder: Any, arg_nodes: tuple[Node, ...]) -> list[Any]:
        out = []
        for k, arg in enumerate(arg_nodes):
            if arg.kind == "colon":
                out.append(COLON)
                continue
            self._end.append((holder, k, len(arg_nodes)))
            try:
                out.append(self.evaluate(arg))
            finally:
                self._end.pop()
        return out

    def positions(
        self, index: Any, extent: int, line: int, grow: bool = False
    ) -> list[int]:
        """0-based positions from a 1-based MATLAB subscript."""
        if index is COLON:
            return list(range(extent))
        if not isinstance(index, np.ndarray):
            raise self.fail(line, f"an index must be a number, got {describe(index)}")
        self.charge(line, index.size)
        out = []
        for v in index.ravel(order="F"):
            if not (math.isfinite(v) and v == int(v) and v >= 1):
                raise self.fail(line, f"index {float(v)!r} is not a positive integer")
            k = int(v) - 1
            if k >= extent and not grow:
                raise self.fail(line, f"index {k + 1} exceeds the {extent} elements")
            if k >= MAX_ELEMENTS:
                _check_size(self, line, k + 1)
            out.append(k)
        return out

    def index_value(self, value: Any, idx: list[Any], line: int) -> Any:
        idx = _flat(idx)
        if isinstance(value, MObject):
            return value.index(idx, self, line)
        if isinstance(value, str):
            raise self.fail(line, "indexing into text is not supported")
        arr = value
        if len(idx) == 0:
            return arr
        if len(idx) == 1:
            if idx[0] is COLON:
                return arr.reshape(-1, 1, order="F")
            pos = self.positions(idx[0], arr.size, line)
            picked = arr.ravel(order="F")[pos]
            if arr.shape[0] == 1 and isinstance(idx[0], np.ndarray):
                return picked.reshape(1, -1)
            if arr.shape[1] == 1:
                return picked.reshape(-1, 1)
            return picked.reshape(idx[0].shape, order="F")
        if len(idx) == 2:
            rows = self.positions(idx[0], arr.shape[0], line)
            cols = self.positions(idx[1], arr.shape[1], line)
            return arr[np.ix_(rows, cols)]
        raise self.fail(line, "indexing with more than two subscripts is not supported")

    # -- expressions ---------------------------------------------------------
    def evaluate(self, node: Node, statement: bool = False) -> Any:
        kind = node.kind
        line = node.line
        if kind == "num":
            return num(node.args[0])
        if kind == "str":
            text, dq = node.args
            return MString(text) if dq else text
        if kind == "paren":
            return self.evaluate(node.args[0])
        if kind == "name":
            return self.name(node.args[0], [], line, statement)
        if kind == "end":
            if not self._end:
                raise self.fail(line, "'end' used outside an index")
            holder, k, count = self._end[-1]
            if holder is None:
                return num(0)
            if isinstance(holder, (MCell, MStruct)):
                holder = holder.cells
            if isinstance(holder, MObject):
                return num(holder.length())
            if isinstance(holder, np.ndarray):
                return num(
                    holder.size if count == 1 else (holder.shape[k] if k < 2 else 1)
                )
            raise self.fail(line, f"'end' inside an index of {describe(holder)}")
        if kind == "matrix":
            return self.matrix(node)
        if kind == "cell":
            return self.cell(node)
        if kind == "brace":
            holder_node, arg_nodes = node.args
            holder = self.evaluate(holder_node)
            if isinstance(holder, Opaque):
                return holder
            if not isinstance(holder, MCell):
                raise self.fail(
                    line,
                    f"brace indexing '{{...}}' needs a cell array, got "
                    f"{describe(holder)}",
                )
            return holder.brace(self.indices(holder, arg_nodes), self, line)
        if kind == "unop":
            op, operand = node.args
            value = self.evaluate(operand)
            if isinstance(value, Opaque):
                return value
            return unary(self, op, value, line)
        if kind == "binop":
            op, left, right = node.args
            if op in ("&&", "||"):
                lhs = self.truth(self.evaluate(left), line)
                if op == "&&" and not lhs:
                    return num(0)
                if op == "||" and lhs:
                    return num(1)
                return num(float(self.truth(self.evaluate(right), line)))
            lhs, rhs = self.evaluate(left), self.evaluate(right)
            for side in (lhs, rhs):
                if isinstance(side, Opaque):
                    return side
            for side in (lhs, rhs):
                if isinstance(side, MObject):
                    result = side.binop(op, lhs, rhs, self, line)
                    if result is not NotImplemented:
                        return result
            return binary(self, op, lhs, rhs, line)
        if kind == "range":
            return self.range_(node)
        if kind == "transpose":
            value = self.evaluate(node.args[0])
            if isinstance(value, Opaque):
                return value
            if isinstance(value, MCell):
                return MCell(value.cells.T.copy())
            if not isinstance(value, np.ndarray):
                raise self.fail(line, f"cannot transpose {describe(value)}")
            return value.T.copy()
        if kind == "field":
            base_node, fname = node.args
            qualified = _qualified(base_node, fname)
            if (
                qualified
                and qualified in self.functions
                and (base_node.args[0] not in self.vars)
            ):
                return self.functions[qualified](self, [], line)
            base = self.evaluate(base_node)
            if isinstance(base, MObject):
                result = base.method(fname, [], self, line)
                if result is not NotImplemented:
                    return result
                return base.get(fname, self, line)
            raise self.fail(line, f"{describe(base)} has no field {fname!r}")
        if kind == "call":
            return self.call(node, statement)
        if kind == "colon":
            raise self.fail(line, "':' can only be used as an index")
        raise self.fail(line, f"unsupported expression {kind!r}")  # pragma: no cover

    def name(
        self, name: str, args: list[Any], line: int, statement: bool = False
    ) -> Any:
        if name in self.vars:
            return self.vars[name]
        return self.call_function(name, args, line)

    def call_function(self, name: str, args: list[Any], line: int) -> Any:
        """Call a function by name with evaluated arguments."""
        if name in self.inputs:
            raise self.fail(
                line,
                f"input {name!r} of function {self.inputs[name]!r} is used before "
                "it is assigned: the file is run by name, with no inputs "
                "(nargin = 0); give it a value in the file",
            )
        if name in self.local:
            self.note(line, f"local function {name!r} is not run: its result is opaque")
            return Opaque(f"local function {name}(...), line {line}")
        flat: list[Any] = []
        for a in args:
            flat.extend(a) if isinstance(a, CSList) else flat.append(a)
        args = flat
        fn = self.functions.get(name)
        if fn is not None:
            opaque = next((a for a in args if isinstance(a, Opaque)), None)
            if (
                opaque is not None
                and name not in self.strict
                and not getattr(fn, "ignores_args", False)
            ):
                return opaque
            return fn(self, args, line)
        if name in REFUSED:
            raise self.fail(line, REFUSED[name])
        if name in self.afterwards or any(getattr(a, "is_robot", False) for a in args):
            self.note(
                line,
                f"{name}(...) is not run: it only uses the robot or results; "
                "its result is opaque",
            )
            return Opaque(f"{name}(...), line {line}")
        if name in self.cleared:
            raise self.fail(
                line,
                f"unknown variable {name!r}: 'clear' at line {self.cleared[name]} "
                "removed it (MATLAB stops here too); define it again after the clear",
            )
        raise self.fail(line, _unknown(name))

    def call(self, node: Node, statement: bool) -> Any:
        target, arg_nodes = node.args
        line = node.line
        if target.kind == "name":
            name = target.args[0]
            if name in self.vars:
                holder = self.vars[name]
                return self.index_value(holder, self.indices(holder, arg_nodes), line)
            if name in REFUSED:
                raise self.fail(line, REFUSED[name])
            args = [self.evaluate(a) if a.kind != "colon" else COLON for a in arg_nodes]
            return self.call_function(name, args, line)
        if target.kind == "field":
            base_node, fname = target.args
            qualified = _qualified(base_node, fname)
            if (
                qualified
                and qualified in self.functions
                and (base_node.args[0] not in self.vars)
            ):
                args = [self.evaluate(a) for a in arg_nodes if a.kind != "colon"]
                return self.call_function(qualified, args, line)
            base = self.evaluate(base_node)
            if isinstance(base, MObject):
                args = _flat([self.evaluate(a) for a in arg_nodes if a.kind != "colon"])
                result = base.method(fname, args, self, line)
                if result is not NotImplemented:
                    return result
                holder = base.get(fname, self, line)
                return self.index_value(holder, self.indices(holder, arg_nodes), line)
            raise self.fail(line, f"{describe(base)} has no field {fname!r}")
        holder = self.evaluate(target)
        return self.index_value(holder, self.indices(holder, arg_nodes), line)

    def matrix(self, node: Node) -> Any:
        line = node.line
        rows = []
        for row_nodes in node.args[0]:
            items = _flat([self.evaluate(n) for n in row_nodes])
            rows.append(items)
        flat = [v for row in rows for v in row]
        if not flat:
            return num(np.zeros((0, 0)))
        for v in flat:
            if isinstance(v, Opaque):
                return v
        if any(isinstance(v, MCell) for v in flat):
            return self.join_cells(rows, line)
        if any(isinstance(v, MObject) for v in flat):
            if not all(isinstance(v, MObject) for v in flat):
                raise self.fail(line, "cannot mix robot objects and numbers in '[...]'")
            return flat[0].concat(flat, self, line)
        if any(isinstance(v, (MString, MStrArray)) for v in flat) and len(flat) > 1:
            return self.string_array(rows, line)
        if any(isinstance(v, str) for v in flat):
            if len(rows) == 1 and all(isinstance(v, str) for v in flat):
                text = "".join(flat)
                _check_size(self, line, len(text))
                return (
                    MString(text) if any(isinstance(v, MString) for v in flat) else text
                )
            raise self.fail(line, "text in '[...]' can only be joined with other text")
        _check_size(self, line, sum(v.size for v in flat))
        out_rows = []
        for items in rows:
            items = [v for v in items if v.size]
            if not items:
                continue
            heights = {v.shape[0] for v in items}
            if len(heights) != 1:
                raise self.fail(
                    line, "the elements of a row in '[...]' have different heights"
                )
            out_rows.append(np.hstack(items))
        if not out_rows:
            return num(np.zeros((0, 0)))
        widths = {r.shape[1] for r in out_rows}
        if len(widths) != 1:
            raise self.fail(
                line,
                "the rows of '[...]' have different lengths: "
                + ", ".join(str(r.shape[1]) for r in out_rows),
            )
        out = np.vstack(out_rows)
        _check_size(self, line, out.size)
        return out

    def string_array(self, rows: list[list[Any]], line: int) -> MStrArray:
        """``["a", "b"]`` (or ``[s1; s2]``): a string array, as MATLAB makes."""
        items: list[Any] = []
        for row in rows:
            for v in row:
                if isinstance(v, MStrArray):
                    items.extend(v.cells.ravel(order="F"))
                elif isinstance(v, str):
                    items.append(MString(v))
                else:
                    raise self.fail(
                        line, f"a string array '[...]' cannot hold {describe(v)}"
                    )
        _check_size(self, line, len(items))
        cells = np.empty((1, len(items)), dtype=object)
        for k, v in enumerate(items):
            cells[0, k] = v
        if len(rows) > 1 and all(len(r) == 1 for r in rows):
            cells = cells.T.copy()
        return MStrArray(cells)

    def cell(self, node: Node) -> MCell:
        """``{a, b; c, d}``: each element in its own cell (``c{:}`` expands)."""
        rows = [
            _flat([self.evaluate(n) for n in row_nodes]) for row_nodes in node.args[0]
        ]
        rows = [r for r in rows if r]
        if not rows:
            return MCell.empty()
        widths = {len(r) for r in rows}
        if len(widths) != 1:
            raise self.fail(node.line, "the rows of '{...}' have different lengths")
        _check_size(self, node.line, len(rows) * len(rows[0]))
        cells = np.empty((len(rows), len(rows[0])), dtype=object)
        for i, r in enumerate(rows):
            for j, v in enumerate(r):
                cells[i, j] = v
        return MCell(cells)

    def join_cells(self, rows: list[list[Any]], line: int) -> MCell:
        """``[c1, c2]`` of cell arrays: one cell array (as MATLAB joins them)."""
        out_rows = []
        for items in rows:
            if not all(isinstance(v, MCell) for v in items):
                raise self.fail(
                    line, "cannot join cell arrays and other values in '[...]'"
                )
            parts = [v.cells for v in items if v.cells.size]
            if parts:
                if len({p.shape[0] for p in parts}) != 1:
                    raise self.fail(
                        line, "cell arrays in a row of '[...]' differ in height"
                    )
                out_rows.append(np.hstack(parts))
        if not out_rows:
            return MCell.empty()
        if len({r.shape[1] for r in out_rows}) != 1:
            raise self.fail(line, "cell arrays in '[...]' differ in width")
        return MCell(np.vstack(out_rows))

    def range_(self, node: Node) -> Any:
        first, step, last = node.args
        line = node.line
        ends = [self.evaluate(n) for n in (first, step, last) if n is not None]
        for v in ends:
            if isinstance(v, Opaque):
                return v
        a = scalar(self.evaluate(first), self, line, "range start")
        s = (
            1.0
            if step is None
            else scalar(self.evaluate(step), self, line, "range step")
        )
        b = scalar(self.evaluate(last), self, line, "range end")
        if s == 0 or (b - a) / s < 0:
            return num(np.zeros((1, 0)))
        count = math.floor((b - a) / s + 1e-10) + 1
        _check_size(self, line, count)
        return num(a + s * np.arange(count))
