"""Whitelist evaluator for the MATLAB subset: the interpreter and its workspace.

Package-private helper of :mod:`sandbox.matlab`.  Owns walking the syntax
tree of :mod:`sandbox.matlab._parse`, through tables with one function per
kind: statements in :mod:`~sandbox.matlab._statements`, expressions in
:mod:`~sandbox.matlab._expressions` (``[...]``/``{...}`` in
:mod:`~sandbox.matlab._brackets`), indexing and assignment in
:mod:`~sandbox.matlab._indexing`; values are in
:mod:`~sandbox.matlab._values` (numeric matrices always 2-D float64, as in
MATLAB), operators in :mod:`~sandbox.matlab._ops`.  Robot objects (links,
arms, rigid bodies) are defined in :mod:`sandbox.matlab` and plugged in
through :class:`~sandbox.matlab._values.MObject` and the ``functions``
table.  Nothing is ever passed to Python's ``eval`` or ``exec``.

Every failure is a :class:`~sandbox.errors.MatlabError` naming the file and
line.  A step budget and a size limit bound the time any input can take.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from sandbox.errors import MatlabError
from sandbox.matlab import _indexing
from sandbox.matlab._expressions import EXPRESSIONS
from sandbox.matlab._parse import Node
from sandbox.matlab._statements import STATEMENTS
from sandbox.matlab._values import MAX_STEPS, MAX_WORK, Opaque, describe

__all__ = ["Interpreter"]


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
        #: The values being indexed, innermost last, with the subscript's
        #: position and count: what ``end`` stands for.
        self.end_holders: list[tuple[Any, int, int]] = []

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
        run = STATEMENTS.get(node.kind)
        if run is None:  # pragma: no cover - the parser makes no other kinds
            raise self.fail(node.line, f"unsupported statement {node.kind!r}")
        run(self, node)

    def truth(self, value: Any, line: int) -> bool:
        """A condition: true when it is a non-empty matrix of nonzero numbers."""
        if isinstance(value, Opaque):
            raise self.fail(
                line, f"a condition on {describe(value)}: the reader cannot decide it"
            )
        if isinstance(value, np.ndarray):
            return bool(value.size) and bool(np.all(value != 0))
        raise self.fail(line, f"a condition must be a number, got {describe(value)}")

    # -- expressions, indexing and assignment --------------------------------
    def evaluate(self, node: Node) -> Any:
        value = EXPRESSIONS.get(node.kind)
        if value is None:  # pragma: no cover - the parser makes no other kinds
            raise self.fail(node.line, f"unsupported expression {node.kind!r}")
        return value(self, node)

    def assign(self, target: Node, value: Any, line: int) -> None:
        _indexing.assign(self, target, value, line)

    def indices(self, holder: Any, arg_nodes: tuple[Node, ...]) -> list[Any]:
        return _indexing.indices(self, holder, arg_nodes)

    def positions(
        self, index: Any, extent: int, line: int, grow: bool = False
    ) -> list[int]:
        """0-based positions from a 1-based MATLAB subscript."""
        return _indexing.positions(self, index, extent, line, grow)

    def index_value(self, value: Any, idx: list[Any], line: int) -> Any:
        return _indexing.index_value(self, value, idx, line)
