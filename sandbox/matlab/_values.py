"""MATLAB values of the reader: numbers, text, cells, opaque values, objects.

Package-private helper of :mod:`sandbox.matlab` (through
:mod:`sandbox.matlab._eval`): numeric values are 2-D float64 arrays, as in
MATLAB; text is ``str`` (``MString`` for double-quoted strings); robot
objects derive from :class:`MObject`.  A cell array is :class:`MCell`;
``c{:}`` gives a :class:`CSList`.  A value the reader cannot compute (the
result of ``robot.fkine(q)``, of a plot, of a local function) is an
:class:`Opaque` that remembers where it came from: it may be displayed,
indexed, combined or ignored, but the import fails, naming that place, if it
reaches the arm's definition.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from sandbox.matlab._eval import Interpreter

#: Statements and loop iterations one file may run.
MAX_STEPS = 20_000
#: Largest matrix (elements) a file may build.
MAX_ELEMENTS = 10_000
#: Total elements (and multiply-adds of matrix products) a file may compute:
#: with the step budget, this bounds the time any input can take.
MAX_WORK = 2_000_000


class MString(str):
    """A double-quoted MATLAB ``string`` (``+`` concatenates)."""


class _Colon:
    def __repr__(self) -> str:
        return "':'"


#: A bare ``:`` in an index.
COLON = _Colon()


class MObject:
    """Base of the robot objects: fields, methods and (for arrays) indexing."""

    #: Name shown in messages.
    kind = "object"

    def get(self, name: str, ip: Interpreter, line: int) -> Any:
        raise ip.fail(line, f"{self.kind} has no property {name!r}")

    def set(self, name: str, value: Any, ip: Interpreter, line: int) -> None:
        raise ip.fail(line, f"cannot set property {name!r} of a {self.kind}")

    def method(self, name: str, args: list[Any], ip: Interpreter, line: int) -> Any:
        """Call ``obj.name(args)``; return NotImplemented if no such method."""
        return NotImplemented

    def length(self) -> int:
        return 1

    def index(self, idx: list[Any], ip: Interpreter, line: int) -> Any:
        if all(_is_one(i) for i in idx):
            return self
        raise ip.fail(line, f"a {self.kind} cannot be indexed")

    def set_index(self, idx: list[Any], value: Any, ip: Interpreter, line: int) -> Any:
        raise ip.fail(line, f"a {self.kind} cannot be assigned by index")

    def set_index_new(self, idx: list[Any], ip: Interpreter, line: int) -> Any:
        """``X(idx) = self`` where X is new: the array to store in X."""
        if all(_is_one(i) for i in idx):
            return self
        raise ip.fail(line, f"a {self.kind} cannot be stored in an array")

    def binop(self, op: str, left: Any, right: Any, ip: Interpreter, line: int) -> Any:
        """``left op right`` with this object on one side, or NotImplemented."""
        return NotImplemented

    def concat(self, items: list[Any], ip: Interpreter, line: int) -> Any:
        """``[self, ...]``: the concatenation of ``items`` (self is first)."""
        if len(items) == 1:
            return self
        raise ip.fail(line, f"a {self.kind} cannot be put in '[...]' with other values")


def _is_one(i: Any) -> bool:
    return isinstance(i, np.ndarray) and i.size == 1 and i.item() == 1.0


class Opaque(MObject):
    """A value the reader cannot compute; ``origin`` says where it came from."""

    kind = "opaque value"

    def __init__(self, origin: str) -> None:
        self.origin = origin

    def get(self, name: str, ip: Interpreter, line: int) -> Any:
        return self

    def set(self, name: str, value: Any, ip: Interpreter, line: int) -> None:
        return None

    def method(self, name: str, args: list[Any], ip: Interpreter, line: int) -> Any:
        return self

    def index(self, idx: list[Any], ip: Interpreter, line: int) -> Any:
        return self

    def set_index(self, idx: list[Any], value: Any, ip: Interpreter, line: int) -> Any:
        return self

    def set_index_new(self, idx: list[Any], ip: Interpreter, line: int) -> Any:
        return self

    def concat(self, items: list[Any], ip: Interpreter, line: int) -> Any:
        return self


class CSList(list):  # type: ignore[type-arg]
    """A comma-separated list, as ``c{:}`` gives (expanded in ``[]``, ``{}``, calls)."""


class MCell(MObject):
    """A cell array: a 2-D object array of MATLAB values (a value type)."""

    kind = "cell array"

    def __init__(self, cells: np.ndarray) -> None:
        self.cells = cells

    @staticmethod
    def empty(rows: int = 0, cols: int = 0) -> MCell:
        cells = np.empty((rows, cols), dtype=object)
        for k in range(cells.size):
            cells.flat[k] = num(np.zeros((0, 0)))
        return MCell(cells)

    def length(self) -> int:
        return 0 if self.cells.size == 0 else max(self.cells.shape)

    def index(self, idx: list[Any], ip: Interpreter, line: int) -> Any:
        return MCell(np.atleast_2d(ip.index_value(self.cells, idx, line)))

    def brace(self, idx: list[Any], ip: Interpreter, line: int) -> Any:
        picked = np.atleast_2d(ip.index_value(self.cells, idx, line))
        values = list(picked.ravel(order="F"))
        return values[0] if len(values) == 1 else CSList(values)

    def set_brace(
        self, idx: list[Any], value: Any, ip: Interpreter, line: int
    ) -> MCell:
        """``c{idx} = value`` on a copy (cells are values in MATLAB)."""
        cells = self.cells.copy()
        if len(idx) == 1:
            pos = ip.positions(idx[0], cells.size, line, grow=True)
            if len(pos) != 1:
                raise ip.fail(line, "c{...} = value needs one cell index")
            k = pos[0]
            if k >= cells.size:
                if cells.size and min(cells.shape) > 1:
                    raise ip.fail(
                        line, "cannot grow a 2-D cell array by a linear index"
                    )
                _check_size(ip, line, k + 1)
                grown = MCell.empty(1, k + 1).cells
                if cells.shape[1] == 1 and cells.shape[0] > 1:
                    grown = grown.T.copy()
                grown.ravel(order="F")[: cells.size] = cells.ravel(order="F")
                flat = grown.ravel(order="F")
                flat[k] = value
                return MCell(flat.reshape(grown.shape, order="F"))
            flat = cells.ravel(order="F")
            flat[k] = value
            return MCell(flat.reshape(cells.shape, order="F"))
        if len(idx) == 2:
            rows = ip.positions(idx[0], cells.shape[0], line, grow=True)
            cols = ip.positions(idx[1], cells.shape[1], line, grow=True)
            if len(rows) != 1 or len(cols) != 1:
                raise ip.fail(line, "c{i, j} = value needs one cell index")
            shape = (max(cells.shape[0], rows[0] + 1), max(cells.shape[1], cols[0] + 1))
            _check_size(ip, line, shape[0] * shape[1])
            if shape != cells.shape:
                grown = MCell.empty(*shape).cells
                grown[: cells.shape[0], : cells.shape[1]] = cells
                cells = grown
            cells[rows[0], cols[0]] = value
            return MCell(cells)
        raise ip.fail(line, "indexing with more than two subscripts is not supported")

    def set_index(self, idx: list[Any], value: Any, ip: Interpreter, line: int) -> Any:
        if not (isinstance(value, MCell) and value.cells.size == 1):
            raise ip.fail(
                line, f"c(i) = ... needs a 1x1 cell, got {describe(value)}; use c{{i}}"
            )
        return self.set_brace(idx, value.cells.flat[0], ip, line)


class MStrArray(MCell):
    """A MATLAB string array ``["a", "b"]``: ``s(i)`` is one string."""

    kind = "string array"

    def index(self, idx: list[Any], ip: Interpreter, line: int) -> Any:
        picked = np.atleast_2d(ip.index_value(self.cells, idx, line))
        if picked.size == 1:
            return picked.flat[0]
        return MStrArray(picked)


class MStruct(MObject):
    """A struct or struct array: a 2-D object array of field dicts (a value)."""

    kind = "struct"
    value_type = True

    def __init__(self, cells: np.ndarray, fields: list[str]) -> None:
        self.cells = cells
        self.fields = fields

    @staticmethod
    def new(rows: int, cols: int, fields: list[str]) -> MStruct:
        cells = np.empty((rows, cols), dtype=object)
        for k in range(cells.size):
            cells.flat[k] = {f: num(np.zeros((0, 0))) for f in fields}
        return MStruct(cells, list(fields))

    def copy(self) -> MStruct:
        cells = np.empty(self.cells.shape, dtype=object)
        for k in range(cells.size):
            cells.flat[k] = dict(self.cells.flat[k])
        return MStruct(cells, list(self.fields))

    def length(self) -> int:
        return 0 if self.cells.size == 0 else max(self.cells.shape)

    def get(self, name: str, ip: Interpreter, line: int) -> Any:
        if name not in self.fields:
            raise ip.fail(line, f"the struct has no field {name!r}")
        values = [d[name] for d in self.cells.ravel(order="F")]
        return values[0] if len(values) == 1 else CSList(values)

    def set(self, name: str, value: Any, ip: Interpreter, line: int) -> None:
        if self.cells.size != 1:
            raise ip.fail(line, f"set a field of one element, as in s(1).{name} = ...")
        self.add_field(name)
        self.cells.flat[0][name] = value

    def add_field(self, name: str) -> None:
        if name not in self.fields:
            self.fields.append(name)
            for d in self.cells.ravel():
                d.setdefault(name, num(np.zeros((0, 0))))

    def index(self, idx: list[Any], ip: Interpreter, line: int) -> Any:
        picked = np.atleast_2d(ip.index_value(self.cells, idx, line))
        out = MStruct(picked, list(self.fields))
        return out.copy()

    def set_field_at(
        self, idx: list[Any], name: str, value: Any, ip: Interpreter, line: int
    ) -> None:
        """``s(idx).name = value`` (on a copy), growing the array as MATLAB does."""
        # The cell machinery places a marker where the element goes (and grows).
        marked = MCell(self.cells.copy()).set_brace(idx, _MARK, ip, line).cells
        old = self.cells
        for i in range(marked.shape[0]):
            for j in range(marked.shape[1]):
                inside = i < old.shape[0] and j < old.shape[1]
                element = dict(old[i, j]) if inside else {}
                for f in self.fields:
                    element.setdefault(f, num(np.zeros((0, 0))))
                if marked[i, j] is _MARK:
                    element[name] = value
                marked[i, j] = element
        self.cells = marked
        self.add_field(name)


_MARK = object()


def num(value: float | list[Any] | np.ndarray) -> np.ndarray:
    """A MATLAB numeric value: a 2-D float64 array."""
    arr = np.array(value, dtype=np.float64)
    if arr.ndim == 0:
        arr = arr.reshape(1, 1)
    elif arr.ndim == 1:
        arr = arr.reshape(1, -1)
    return arr


def scalar(value: Any, ip: Interpreter, line: int, what: str) -> float:
    """A real finite scalar, or a MatlabError naming ``what``."""
    if not isinstance(value, np.ndarray) or value.size != 1:
        raise ip.fail(line, f"{what}: expected a number, got {describe(value)}")
    out = float(value.item())
    if not math.isfinite(out):
        raise ip.fail(line, f"{what}: expected a finite number, got {out!r}")
    return out


def describe(value: Any) -> str:
    """A short description of a value for messages."""
    if isinstance(value, np.ndarray):
        if value.size == 1:
            return f"the number {float(value.item())!r}"
        return f"a {_dims(value)} matrix"
    if isinstance(value, str):
        return f"the text {str(value)!r}"
    if isinstance(value, Opaque):
        return f"a value the reader cannot compute ({value.origin})"
    if isinstance(value, MStrArray):
        return f"a 1x{value.cells.size} string array"
    if isinstance(value, (MCell, MStruct)):
        what = "cell array" if isinstance(value, MCell) else "struct"
        return f"a {_dims(value.cells)} {what}"
    if isinstance(value, CSList):
        return f"a list of {len(value)} values from c{{...}}"
    if isinstance(value, MObject):
        return f"a {value.kind}"
    return type(value).__name__


def _dims(arr: np.ndarray) -> str:
    """``"2x3"``: the size of a 2-D array, as MATLAB writes it."""
    return f"{arr.shape[0]}x{arr.shape[1]}"


def _check_size(ip: Interpreter, line: int, count: float) -> None:
    if count <= MAX_ELEMENTS:
        ip.charge(line, count)
    else:
        raise ip.fail(
            line,
            f"a matrix of {int(count)} elements is larger than this reader "
            f"allows ({MAX_ELEMENTS})",
        )


def _args(
    ip: Interpreter, args: list[Any], line: int, name: str, low: int, high: int
) -> None:
    """``name(...)`` takes ``low`` to ``high`` arguments, or a MatlabError."""
    if not low <= len(args) <= high:
        want = str(low) if low == high else f"{low} to {high}"
        raise ip.fail(line, f"{name}(...) takes {want} arguments, got {len(args)}")


def _numeric(ip: Interpreter, value: Any, line: int, name: str) -> np.ndarray:
    """A numeric argument of ``name(...)``, or a MatlabError."""
    if not isinstance(value, np.ndarray):
        raise ip.fail(line, f"{name}(...) needs numbers, got {describe(value)}")
    return value
