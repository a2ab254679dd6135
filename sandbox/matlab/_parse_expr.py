"""Expressions of the MATLAB subset: the recursive-descent rules, one per level.

Package-private helper of :mod:`sandbox.matlab` (through
:mod:`sandbox.matlab._parse`, whose statement parser builds on
:class:`_ExpressionParser`).  Precedence, loosest first: ``||``, ``&&``,
``|``, ``&``, comparisons, ranges ``a:b:c``, ``+ -``, ``* /``, unary
``- ~``, ``^``, postfix (calls, ``{}``, fields, transposes), primaries.
Inside brackets whitespace can end an element (``[1 -2]``), which the
``matrix`` flag passed down the levels tells.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from sandbox.errors import MatlabError
from sandbox.matlab._lex import _KEYWORDS, _REFUSED_KEYWORDS, Token, _fail

__all__ = ["MAX_DEPTH", "Node"]

#: Deepest nesting of expressions and blocks accepted (guards the recursion).
MAX_DEPTH = 40


@dataclass(frozen=True)
class Node:
    """A syntax-tree node: ``kind``, its ``line`` and its children ``args``."""

    kind: str
    line: int
    args: tuple[Any, ...] = ()


_BINARY_LEVELS: tuple[tuple[str, ...], ...] = (
    ("||",),
    ("&&",),
    ("|",),
    ("&",),
    ("==", "~=", "!=", "<", "<=", ">", ">="),
)


class _TokenReader:
    """The token list and a position in it, with the parser's messages."""

    def __init__(self, toks: list[Token], where: str) -> None:
        self.toks = toks
        self.pos = 0
        self.where = where
        self.depth = 0

    # -- helpers -------------------------------------------------------------
    @property
    def tok(self) -> Token:
        return self.toks[self.pos]

    def peek(self, k: int = 1) -> Token:
        return self.toks[min(self.pos + k, len(self.toks) - 1)]

    def fail(self, message: str, tok: Token | None = None) -> MatlabError:
        return _fail(self.where, (tok or self.tok).line, message)

    def is_op(self, *values: str) -> bool:
        return self.tok.kind == "OP" and self.tok.value in values

    def next(self) -> Token:
        tok = self.tok
        if tok.kind != "EOF":
            self.pos += 1
        return tok

    def expect(self, value: str, context: str) -> Token:
        if not self.is_op(value):
            raise self.fail(f"expected {value!r} {context}, got {_show(self.tok)}")
        return self.next()

    def describe_refused(self, word: str) -> MatlabError:
        return self.fail(
            f"{_REFUSED_KEYWORDS[word]} ({word!r}) are outside the supported "
            "MATLAB subset"
        )


class _ExpressionParser(_TokenReader):
    def expression(self, matrix: bool = False) -> Node:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise self.fail(f"expression nested more than {MAX_DEPTH} levels deep")
        try:
            return self.binary(0, matrix)
        finally:
            self.depth -= 1

    def binary(self, level: int, matrix: bool) -> Node:
        if level == len(_BINARY_LEVELS):
            return self.range_(matrix)
        left = self.binary(level + 1, matrix)
        while self.is_op(*_BINARY_LEVELS[level]):
            op = self.next()
            right = self.binary(level + 1, matrix)
            left = Node("binop", op.line, (op.value.replace("!=", "~="), left, right))
        return left

    def range_(self, matrix: bool) -> Node:
        first = self.additive(matrix)
        if not self.is_op(":"):
            return first
        line = self.next().line
        second = self.additive(matrix)
        if self.is_op(":"):
            self.next()
            third = self.additive(matrix)
            return Node("range", line, (first, second, third))
        return Node("range", line, (first, None, second))

    def element_break(self, matrix: bool) -> bool:
        """Inside brackets, does whitespace end the current element here?"""
        if not matrix or not self.tok.space:
            return False
        if self.is_op("+", "-"):
            return not self.peek().space
        return False

    def additive(self, matrix: bool) -> Node:
        left = self.multiplicative(matrix)
        while self.is_op("+", "-") and not self.element_break(matrix):
            op = self.next()
            right = self.multiplicative(matrix)
            left = Node("binop", op.line, (op.value, left, right))
        return left

    def multiplicative(self, matrix: bool) -> Node:
        left = self.unary(matrix)
        while self.is_op("*", "/", "\\", ".*", "./", ".\\"):
            op = self.next()
            right = self.unary(matrix)
            left = Node("binop", op.line, (op.value, left, right))
        return left

    def unary(self, matrix: bool) -> Node:
        if self.is_op("+", "-", "~", "!"):
            op = self.next()
            self.depth += 1
            if self.depth > MAX_DEPTH:
                raise self.fail(f"expression nested more than {MAX_DEPTH} levels deep")
            try:
                operand = self.unary(matrix)
            finally:
                self.depth -= 1
            return Node("unop", op.line, (op.value.replace("!", "~"), operand))
        return self.power(matrix)

    def power(self, matrix: bool) -> Node:
        base = self.postfix(matrix)
        while self.is_op("^", ".^"):
            op = self.next()
            if self.is_op("+", "-", "~", "!"):
                sign = self.next()
                exponent = Node("unop", sign.line, (sign.value, self.postfix(matrix)))
            else:
                exponent = self.postfix(matrix)
            base = Node("binop", op.line, (op.value, base, exponent))
        return base

    def postfix(self, matrix: bool) -> Node:
        node = self.primary()
        while True:
            tok = self.tok
            if matrix and tok.space and self.is_op("(", "{"):
                return node
            if self.is_op("("):
                self.next()
                args = self.arguments(")")
                node = Node("call", tok.line, (node, tuple(args)))
            elif self.is_op("{"):
                self.next()
                args = self.arguments("}")
                node = Node("brace", tok.line, (node, tuple(args)))
            elif self.is_op(".") and self.peek().kind == "ID" and not self.peek().space:
                self.next()
                name = self.next().value
                node = Node("field", tok.line, (node, name))
            elif (
                self.is_op(".")
                and self.peek().kind == "OP"
                and self.peek().value == "("
            ):
                raise self.fail("dynamic field names '.(name)' are not supported")
            elif self.is_op("'", ".'"):
                self.next()
                node = Node("transpose", tok.line, (node,))
            else:
                return node

    def arguments(self, closer: str) -> list[Node]:
        args: list[Node] = []
        if self.is_op(closer):
            self.next()
            return args
        while True:
            if (
                self.is_op(":")
                and self.peek().kind == "OP"
                and self.peek().value in (",", closer)
            ):
                args.append(Node("colon", self.next().line))
            elif (
                closer == ")"
                and self.tok.kind == "ID"
                and self.peek().kind == "OP"
                and self.peek().value == "="
            ):
                # name=value arguments (MATLAB R2021a) mean 'name', value
                key = self.next()
                self.next()
                args.append(Node("str", key.line, (key.value, False)))
                args.append(self.expression())
            else:
                args.append(self.expression())
            if self.is_op(","):
                self.next()
                continue
            self.expect(closer, "closing the argument list")
            return args

    def primary(self) -> Node:
        tok = self.tok
        if tok.kind == "NUM":
            self.next()
            return Node("num", tok.line, (tok.value,))
        if tok.kind in ("STR", "DQSTR"):
            self.next()
            return Node("str", tok.line, (tok.value, tok.kind == "DQSTR"))
        if tok.kind == "ID":
            if tok.value == "end":
                self.next()
                return Node("end", tok.line)
            if tok.value in _REFUSED_KEYWORDS:
                raise self.describe_refused(tok.value)
            if tok.value in _KEYWORDS:
                raise self.fail(f"unexpected keyword {tok.value!r} in an expression")
            self.next()
            return Node("name", tok.line, (tok.value,))
        if self.is_op("("):
            self.next()
            inner = self.expression()
            self.expect(")", "closing '('")
            return Node("paren", tok.line, (inner,))
        if self.is_op("["):
            return self.matrix()
        if self.is_op("{"):
            return self.matrix("}", "cell")
        if self.is_op("@"):
            raise self.fail("function handles ('@') are not supported")
        raise self.fail(f"expected a value, got {_show(tok)}")

    def matrix(self, closer: str = "]", kind: str = "matrix") -> Node:
        start = self.next()
        rows: list[tuple[Node, ...]] = []
        row: list[Node] = []
        while True:
            if self.is_op(closer):
                self.next()
                if row:
                    rows.append(tuple(row))
                return Node(kind, start.line, (tuple(rows),))
            if self.is_op(";"):
                self.next()
                if row:
                    rows.append(tuple(row))
                row = []
                continue
            if self.is_op(","):
                self.next()
                continue
            if self.tok.kind in ("NL", "EOF"):
                raise self.fail(f"{start.value!r} is never closed", start)
            if row and not self.tok.space and not self.toks[self.pos - 1].value == ",":
                raise self.fail(
                    f"unexpected {_show(self.tok)} inside '{start.value}...{closer}'"
                )
            row.append(self.expression(matrix=True))


def _show(tok: Token) -> str:
    if tok.kind == "EOF":
        return "the end of the file"
    if tok.kind == "NL":
        return "the end of the line"
    if tok.kind in ("STR", "DQSTR"):
        return f"the string {tok.value!r}"
    if tok.kind == "NUM":
        return f"the number {tok.value!r}"
    return repr(tok.value)
