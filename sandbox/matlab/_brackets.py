"""``[...]`` and ``{...}``: matrices, text, string arrays and cell arrays.

Package-private helper of :mod:`sandbox.matlab` (through
:mod:`sandbox.matlab._expressions`): MATLAB's concatenation rules for the
values the reader knows, each with the message MATLAB's refusal deserves.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from sandbox.matlab._ops import _flat
from sandbox.matlab._parse import Node
from sandbox.matlab._values import (
    MCell,
    MObject,
    MStrArray,
    MString,
    Opaque,
    _check_size,
    describe,
    num,
)

if TYPE_CHECKING:
    from sandbox.matlab._eval import Interpreter

__all__ = ["cell", "matrix"]


def matrix(ip: Interpreter, node: Node) -> Any:
    """``[a, b; c, d]``: joined by the kind of its elements."""
    line = node.line
    rows = [_flat([ip.evaluate(n) for n in row_nodes]) for row_nodes in node.args[0]]
    flat = [v for row in rows for v in row]
    if not flat:
        return num(np.zeros((0, 0)))
    for v in flat:
        if isinstance(v, Opaque):
            return v
    if any(isinstance(v, MCell) for v in flat):
        return _join_cells(ip, rows, line)
    if any(isinstance(v, MObject) for v in flat):
        if not all(isinstance(v, MObject) for v in flat):
            raise ip.fail(line, "cannot mix robot objects and numbers in '[...]'")
        return flat[0].concat(flat, ip, line)
    if any(isinstance(v, (MString, MStrArray)) for v in flat) and len(flat) > 1:
        return _string_array(ip, rows, line)
    if any(isinstance(v, str) for v in flat):
        if len(rows) == 1 and all(isinstance(v, str) for v in flat):
            text = "".join(flat)
            _check_size(ip, line, len(text))
            return MString(text) if any(isinstance(v, MString) for v in flat) else text
        raise ip.fail(line, "text in '[...]' can only be joined with other text")
    _check_size(ip, line, sum(v.size for v in flat))
    return _join_numbers(ip, rows, line)


def _join_numbers(ip: Interpreter, rows: list[list[Any]], line: int) -> np.ndarray:
    """Rows of matrices side by side, the rows stacked; empty ones dropped."""
    out_rows = []
    for items in rows:
        items = [v for v in items if v.size]
        if not items:
            continue
        heights = {v.shape[0] for v in items}
        if len(heights) != 1:
            raise ip.fail(
                line, "the elements of a row in '[...]' have different heights"
            )
        out_rows.append(np.hstack(items))
    if not out_rows:
        return num(np.zeros((0, 0)))
    widths = {r.shape[1] for r in out_rows}
    if len(widths) != 1:
        raise ip.fail(
            line,
            "the rows of '[...]' have different lengths: "
            + ", ".join(str(r.shape[1]) for r in out_rows),
        )
    out = np.vstack(out_rows)
    _check_size(ip, line, out.size)
    return out


def _string_array(ip: Interpreter, rows: list[list[Any]], line: int) -> MStrArray:
    """``["a", "b"]`` (or ``[s1; s2]``): a string array, as MATLAB makes."""
    items: list[Any] = []
    for row in rows:
        for v in row:
            if isinstance(v, MStrArray):
                items.extend(v.cells.ravel(order="F"))
            elif isinstance(v, str):
                items.append(MString(v))
            else:
                raise ip.fail(line, f"a string array '[...]' cannot hold {describe(v)}")
    _check_size(ip, line, len(items))
    cells = np.empty((1, len(items)), dtype=object)
    for k, v in enumerate(items):
        cells[0, k] = v
    if len(rows) > 1 and all(len(r) == 1 for r in rows):
        cells = cells.T.copy()
    return MStrArray(cells)


def cell(ip: Interpreter, node: Node) -> MCell:
    """``{a, b; c, d}``: each element in its own cell (``c{:}`` expands)."""
    rows = [_flat([ip.evaluate(n) for n in row_nodes]) for row_nodes in node.args[0]]
    rows = [r for r in rows if r]
    if not rows:
        return MCell.empty()
    widths = {len(r) for r in rows}
    if len(widths) != 1:
        raise ip.fail(node.line, "the rows of '{...}' have different lengths")
    _check_size(ip, node.line, len(rows) * len(rows[0]))
    cells = np.empty((len(rows), len(rows[0])), dtype=object)
    for i, r in enumerate(rows):
        for j, v in enumerate(r):
            cells[i, j] = v
    return MCell(cells)


def _join_cells(ip: Interpreter, rows: list[list[Any]], line: int) -> MCell:
    """``[c1, c2]`` of cell arrays: one cell array (as MATLAB joins them)."""
    out_rows = []
    for items in rows:
        if not all(isinstance(v, MCell) for v in items):
            raise ip.fail(line, "cannot join cell arrays and other values in '[...]'")
        parts = [v.cells for v in items if v.cells.size]
        if parts:
            if len({p.shape[0] for p in parts}) != 1:
                raise ip.fail(line, "cell arrays in a row of '[...]' differ in height")
            out_rows.append(np.hstack(parts))
    if not out_rows:
        return MCell.empty()
    if len({r.shape[1] for r in out_rows}) != 1:
        raise ip.fail(line, "cell arrays in '[...]' differ in width")
    return MCell(np.vstack(out_rows))
