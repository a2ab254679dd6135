"""Tokenizer and recursive-descent parser for the MATLAB subset of robot files.

Package-private helper of :mod:`sandbox.matlab`.  Owns turning MATLAB text
into a small syntax tree (tuples of :class:`Node`); does not own what the
tree means (``sandbox._matlab_eval`` and ``sandbox.matlab``).  Nothing here
runs code: there is no ``eval`` or ``exec``, only a whitelist of syntax.

The subset: ``%`` and ``%{ ... %}`` comments, ``...`` continuations, ``;`` and
``,`` separators, numbers, ``'char'`` and ``"string"`` literals, matrices
(whitespace separates elements inside brackets, so ``[1 -2]`` has two
elements and ``[1 - 2]`` one), arithmetic, comparisons and logic, ranges,
indexing and fields, assignment, ``for`` and ``if`` blocks, and a few command
words (``clear all``).  Anything else raises :class:`~sandbox.errors.MatlabError`
naming the line and the construct.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from sandbox.errors import MatlabError

__all__ = ["Node", "Token", "tokenize", "parse"]

#: Deepest nesting of expressions accepted (guards the recursion).
MAX_DEPTH = 40

_KEYWORDS = {"for", "if", "elseif", "else", "end"}
_REFUSED_KEYWORDS = {
    "function": "function definitions",
    "while": "while loops",
    "switch": "switch blocks",
    "case": "switch blocks",
    "otherwise": "switch blocks",
    "try": "try/catch blocks",
    "catch": "try/catch blocks",
    "global": "global variables",
    "persistent": "persistent variables",
    "return": "return",
    "break": "break",
    "continue": "continue",
    "parfor": "parfor loops",
    "classdef": "class definitions",
    "spmd": "spmd blocks",
    "do": "do loops",
}
#: Words used in command syntax (``clear all``, ``format long``) that the
#: reader skips: they do not change the arm.
COMMAND_WORDS = {"clear", "clc", "close", "format", "hold", "clf", "more", "warning"}

_NUMBER = re.compile(r"(\d+\.?\d*|\.\d+)([eEdD][+-]?\d+)?", re.ASCII)
_IDENT = re.compile(r"[A-Za-z][A-Za-z0-9_]*", re.ASCII)
_DIGITS = "0123456789"
_OPERATORS = (
    "==",
    "~=",
    "!=",
    "<=",
    ">=",
    "&&",
    "||",
    ".*",
    "./",
    ".\\",
    ".^",
    ".'",
    "+",
    "-",
    "*",
    "/",
    "\\",
    "^",
    "<",
    ">",
    "&",
    "|",
    "~",
    "!",
    "=",
    ",",
    ";",
    ":",
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    ".",
    "@",
)
_CLOSERS = {")": "(", "]": "[", "}": "{"}


@dataclass(frozen=True)
class Token:
    """One token: ``kind`` is NUM, STR, DQSTR, ID, OP, NL or EOF."""

    kind: str
    value: Any
    line: int
    space: bool = False  # whitespace just before the token


@dataclass(frozen=True)
class Node:
    """A syntax-tree node: ``kind``, its ``line`` and its children ``args``."""

    kind: str
    line: int
    args: tuple[Any, ...] = ()


def _fail(where: str, line: int, message: str) -> MatlabError:
    return MatlabError(f"{where}, line {line}: {message}")


def _value_end(tok: Token | None) -> bool:
    if tok is None:
        return False
    if tok.kind == "ID":
        return (
            tok.value not in _KEYWORDS - {"end"} and tok.value not in _REFUSED_KEYWORDS
        )
    if tok.kind in ("NUM", "STR", "DQSTR"):
        return True
    return tok.kind == "OP" and tok.value in (")", "]", "}", "'", ".'")


def tokenize(text: str, where: str = "<text>") -> list[Token]:
    """Split MATLAB text into tokens (comments and continuations removed).

    Newlines inside ``[]`` or ``{}`` become ``;`` row separators; elsewhere
    they are NL tokens.

    Raises
    ------
    MatlabError
        Unterminated string, unbalanced bracket, unexpected character.
    """
    text = text.replace("\r\n", "\n").replace("\r", "\n")
    toks: list[Token] = []
    stack: list[tuple[str, int]] = []
    i, n, line = 0, len(text), 1
    space = False
    at_line_start = True
    while i < n:
        c = text[i]
        if at_line_start:
            at_line_start = False
            j = text.find("\n", i)
            stripped = text[i : n if j < 0 else j].strip()
            if stripped == "%{":
                start = line
                depth = 0
                while True:
                    j = text.find("\n", i)
                    row = text[i : n if j < 0 else j].strip()
                    if row == "%{":
                        depth += 1
                    elif row == "%}":
                        depth -= 1
                    if depth == 0:
                        i = n if j < 0 else j
                        break
                    if j < 0:
                        raise _fail(where, start, "block comment '%{' is never closed")
                    i = j + 1
                    line += 1
                continue
        if c in " \t\f\v":
            space = True
            i += 1
            continue
        if c == "%":
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        if text.startswith("...", i):
            j = text.find("\n", i)
            if j < 0:
                i = n
            else:
                i = j + 1
                line += 1
            space = True
            continue
        if c == "\n":
            if stack and stack[-1][0] in "[{":
                toks.append(Token("OP", ";", line, space))
            else:
                toks.append(Token("NL", "\n", line, space))
            line += 1
            i += 1
            space = False
            at_line_start = True
            continue
        prev = toks[-1] if toks else None
        if c in _DIGITS or (c == "." and i + 1 < n and text[i + 1] in _DIGITS):
            m = _NUMBER.match(text, i)
            if m is None:  # pragma: no cover - the first character is a digit
                raise _fail(where, line, f"unexpected character {c!r}")
            num = m.group(0)
            end = m.end()
            if num.endswith(".") and end < n and text[end] in "*/\\^'":
                num, end = num[:-1], end - 1
            if end < n and (text[end].isalnum() or text[end] == "_"):
                if text[end] in "ij" and not (
                    end + 1 < n and (text[end + 1].isalnum() or text[end + 1] == "_")
                ):
                    raise _fail(where, line, f"complex number {text[i : end + 1]!r}")
                raise _fail(
                    where,
                    line,
                    f"unexpected {text[i : end + 1]!r}: a number directly followed "
                    "by a name (write 2*pi, not 2pi)",
                )
            toks.append(
                Token(
                    "NUM", float(num.replace("d", "e").replace("D", "e")), line, space
                )
            )
            i = end
            space = False
            continue
        m = _IDENT.match(text, i)
        if m is not None:
            toks.append(Token("ID", m.group(0), line, space))
            i = m.end()
            space = False
            continue
        if (
            c == "'"
            and _value_end(prev)
            and not (space and stack and stack[-1][0] in "[{")
        ):
            toks.append(Token("OP", "'", line, space))
            i += 1
            space = False
            continue
        if c in "'\"":
            j = i + 1
            chars = []
            while True:
                if j >= n or text[j] == "\n":
                    raise _fail(
                        where,
                        line,
                        f"string starting {text[i : i + 12]!r} is never closed",
                    )
                if text[j] == c:
                    if j + 1 < n and text[j + 1] == c:
                        chars.append(c)
                        j += 2
                        continue
                    break
                chars.append(text[j])
                j += 1
            toks.append(
                Token("STR" if c == "'" else "DQSTR", "".join(chars), line, space)
            )
            i = j + 1
            space = False
            continue
        for op in _OPERATORS:
            if text.startswith(op, i):
                break
        else:
            raise _fail(where, line, f"unexpected character {c!r}")
        if op in "([{":
            stack.append((op, line))
        elif op in _CLOSERS:
            if not stack or stack[-1][0] != _CLOSERS[op]:
                raise _fail(where, line, f"unbalanced {op!r}")
            stack.pop()
        toks.append(Token("OP", op, line, space))
        i += len(op)
        space = False
    if stack:
        opener, opened = stack[-1]
        raise _fail(where, opened, f"{opener!r} is never closed")
    toks.append(Token("NL", "\n", line, False))
    toks.append(Token("EOF", None, line, False))
    return toks


_BINARY_LEVELS: tuple[tuple[str, ...], ...] = (
    ("||",),
    ("&&",),
    ("|",),
    ("&",),
    ("==", "~=", "!=", "<", "<=", ">", ">="),
)
_STARTS = ("NUM", "ID", "STR", "DQSTR")


class _Parser:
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

    # -- statements ----------------------------------------------------------
    def program(self) -> list[Node]:
        body = self.block(())
        if self.tok.kind != "EOF":
            raise self.fail(f"unexpected {_show(self.tok)}")
        return body

    def block(self, enders: tuple[str, ...]) -> list[Node]:
        body: list[Node] = []
        while True:
            while self.tok.kind == "NL" or self.is_op(";", ","):
                self.next()
            tok = self.tok
            if tok.kind == "EOF":
                return body
            if tok.kind == "ID" and tok.value in enders:
                return body
            body.append(self.statement())

    def end_of_statement(self) -> None:
        if self.tok.kind in ("NL", "EOF") or self.is_op(";", ","):
            return
        raise self.fail(f"unexpected {_show(self.tok)} after a complete statement")

    def statement(self) -> Node:
        tok = self.tok
        if tok.kind == "ID":
            word = tok.value
            if word in _REFUSED_KEYWORDS:
                raise self.describe_refused(word)
            if word in ("for", "if"):
                self.depth += 1
                if self.depth > MAX_DEPTH:
                    raise self.fail(f"blocks nested more than {MAX_DEPTH} levels deep")
                try:
                    if word == "for":
                        return self.for_statement()
                    return self.if_statement()
                finally:
                    self.depth -= 1
            if word in ("end", "elseif", "else"):
                raise self.fail(f"{word!r} without a matching 'for' or 'if'")
            if word in COMMAND_WORDS and self.is_command():
                words = []
                self.next()
                while self.tok.kind not in ("NL", "EOF") and not self.is_op(";", ","):
                    words.append(str(self.next().value))
                return Node("command", tok.line, (word, tuple(words)))
        if self.is_op("["):
            save = self.pos
            # "[a, b] = f(...)" is a multiple assignment: refuse it by name.
            depth = 0
            while True:
                t = self.next()
                if t.kind == "OP" and t.value in "([{":
                    depth += 1
                elif t.kind == "OP" and t.value in ")]}":
                    depth -= 1
                    if depth == 0:
                        break
                if t.kind == "EOF":
                    break
            is_multi = self.is_op("=")
            self.pos = save
            if is_multi:
                raise self.fail("multiple assignment '[a, b] = ...' is not supported")
        expr = self.expression()
        if self.is_op("="):
            eq = self.next()
            if not _assignable(expr):
                raise self.fail(
                    "the left side of '=' must be a name, an indexed name or a "
                    "field (such as L(2).qlim)",
                    eq,
                )
            value = self.expression()
            self.end_of_statement()
            return Node("assign", tok.line, (expr, value))
        self.end_of_statement()
        return Node("expr", tok.line, (expr,))

    def is_command(self) -> bool:
        nxt = self.peek()
        if nxt.kind in ("NL", "EOF") or (nxt.kind == "OP" and nxt.value in ";,"):
            return True
        return nxt.kind == "ID" and nxt.space

    def for_statement(self) -> Node:
        line = self.next().line
        paren = self.is_op("(")
        if paren:
            self.next()
        if self.tok.kind != "ID" or self.tok.value in _KEYWORDS:
            raise self.fail(
                f"expected a loop variable after 'for', got {_show(self.tok)}"
            )
        var = self.next().value
        self.expect("=", "after the loop variable")
        rng = self.expression()
        if paren:
            self.expect(")", "closing 'for ('")
        body = self.block(("end",))
        if self.tok.kind == "EOF":
            raise _fail(self.where, line, "'for' without a matching 'end'")
        self.next()
        self.end_of_statement()
        return Node("for", line, (var, rng, tuple(body)))

    def if_statement(self) -> Node:
        line = self.next().line
        clauses = []
        cond = self.expression()
        body = self.block(("elseif", "else", "end"))
        clauses.append((cond, tuple(body)))
        orelse: tuple[Node, ...] = ()
        while True:
            tok = self.tok
            if tok.kind == "EOF":
                raise _fail(self.where, line, "'if' without a matching 'end'")
            self.next()
            if tok.value == "elseif":
                cond = self.expression()
                body = self.block(("elseif", "else", "end"))
                clauses.append((cond, tuple(body)))
            elif tok.value == "else":
                orelse = tuple(self.block(("end",)))
                if self.tok.kind == "EOF":
                    raise _fail(self.where, line, "'if' without a matching 'end'")
                self.next()
                break
            else:
                break
        self.end_of_statement()
        return Node("if", line, (tuple(clauses), orelse))

    # -- expressions ---------------------------------------------------------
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
                raise self.fail("cell indexing '{...}' is not supported")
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
            raise self.fail("cell arrays '{...}' are not supported")
        if self.is_op("@"):
            raise self.fail("function handles ('@') are not supported")
        raise self.fail(f"expected a value, got {_show(tok)}")

    def matrix(self) -> Node:
        start = self.next()
        rows: list[tuple[Node, ...]] = []
        row: list[Node] = []
        while True:
            if self.is_op("]"):
                self.next()
                if row:
                    rows.append(tuple(row))
                return Node("matrix", start.line, (tuple(rows),))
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
                raise self.fail("'[' is never closed", start)
            if row and not self.tok.space and not self.toks[self.pos - 1].value == ",":
                raise self.fail(f"unexpected {_show(self.tok)} inside '[...]'")
            row.append(self.expression(matrix=True))


def _assignable(node: Node) -> bool:
    if node.kind == "name":
        return True
    if node.kind == "call":
        return _assignable(node.args[0])
    if node.kind == "field":
        return _assignable(node.args[0])
    return False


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


def parse(text: str, where: str = "<text>") -> list[Node]:
    """Parse MATLAB text into a list of statement nodes.

    Parameters
    ----------
    text : str
        The MATLAB source.
    where : str
        File name used in error messages.

    Returns
    -------
    list of Node
        Statements: ``assign``, ``expr``, ``for``, ``if``, ``command``.

    Raises
    ------
    MatlabError
        Any syntax outside the subset, with the file and line.
    """
    return _Parser(tokenize(text, where), where).program()
