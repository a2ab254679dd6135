"""Recursive-descent parser for the MATLAB subset of robot files.

Package-private helper of :mod:`sandbox.matlab`.  Owns turning the tokens of
``sandbox.matlab._lex`` into a small syntax tree of :class:`Node`; does not
own what the tree means (``sandbox.matlab._eval`` and ``sandbox.matlab``).
Nothing here runs code: there is no ``eval`` or ``exec``, only a whitelist of
syntax.

The subset: ``%`` and ``%{ ... %}`` comments, ``...`` continuations, ``;`` and
``,`` separators, numbers, ``'char'`` and ``"string"`` literals, matrices
(whitespace separates elements inside brackets, so ``[1 -2]`` has two
elements and ``[1 - 2]`` one), arithmetic, comparisons and logic, ranges,
indexing and fields, assignment, ``for`` and ``if`` blocks, and a few command
words (``clear all``).  Anything else raises :class:`~sandbox.errors.MatlabError`
naming the line and the construct.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from sandbox.errors import MatlabError
from sandbox.matlab._lex import (
    _KEYWORDS,
    _REFUSED_KEYWORDS,
    COMMAND_WORDS,
    Token,
    _fail,
    tokenize,
)

__all__ = ["MAX_DEPTH", "Node", "parse"]

#: Deepest nesting of expressions and blocks accepted (guards the recursion).
MAX_DEPTH = 40
#: Words that open a block closed by ``end`` (to skip a local function).
_BLOCK_OPENERS = {"for", "parfor", "while", "if", "switch", "try", "spmd"}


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
        while self.tok.kind == "NL" or self.is_op(";", ","):
            self.next()
        if self.tok.kind == "ID" and self.tok.value == "function":
            return self.function_file()
        body = self.block(("function",))
        local = self.local_functions()
        if self.tok.kind != "EOF":
            raise self.fail(f"unexpected {_show(self.tok)}")
        if local:
            body.insert(0, Node("local", body[0].line if body else 1, tuple(local)))
        return body

    def header(self) -> tuple[str, list[str], list[str], int]:
        """``function [outs] = name(ins)``: name, outputs, inputs, line."""
        line = self.next().line
        outputs: list[str] = []
        if self.is_op("["):
            self.next()
            while not self.is_op("]"):
                if self.tok.kind != "ID":
                    raise self.fail(f"expected an output name, got {_show(self.tok)}")
                outputs.append(self.next().value)
                if self.is_op(","):
                    self.next()
            self.next()
            self.expect("=", "after the function outputs")
        elif self.peek().kind == "OP" and self.peek().value == "=":
            if self.tok.kind != "ID":
                raise self.fail(f"expected an output name, got {_show(self.tok)}")
            outputs.append(self.next().value)
            self.next()
        if self.tok.kind != "ID" or self.tok.value in _KEYWORDS:
            raise self.fail(f"expected a function name, got {_show(self.tok)}")
        name = self.next().value
        inputs: list[str] = []
        if self.is_op("("):
            self.next()
            while not self.is_op(")"):
                if self.tok.kind != "ID" and not self.is_op("~"):
                    raise self.fail(f"expected an input name, got {_show(self.tok)}")
                inputs.append(str(self.next().value))
                if self.is_op(","):
                    self.next()
                elif not self.is_op(")"):
                    raise self.fail(f"expected ',' or ')', got {_show(self.tok)}")
            self.next()
        self.end_of_statement()
        return name, outputs, inputs, line

    def local_functions(self) -> list[str]:
        """Skip local functions (``function`` after the main body); their names.

        The reader never runs them: a call gives an opaque value.
        """
        names = []
        while self.tok.kind == "ID" and self.tok.value == "function":
            name, _, _, _ = self.header()
            names.append(name)
            self.skip_function_body()
            while self.tok.kind == "NL" or self.is_op(";", ","):
                self.next()
        return names

    def skip_function_body(self) -> None:
        depth = 0
        brackets = 0
        while self.tok.kind != "EOF":
            tok = self.tok
            if tok.kind == "OP" and tok.value in "([{":
                brackets += 1
            elif tok.kind == "OP" and tok.value in ")]}":
                brackets -= 1
            elif tok.kind == "ID" and brackets == 0:
                if tok.value == "function" and depth == 0:
                    return
                if tok.value in _BLOCK_OPENERS:
                    depth += 1
                elif tok.value == "end":
                    if depth == 0:
                        self.next()
                        return
                    depth -= 1
            self.next()

    def function_file(self) -> list[Node]:
        """A function file, read as MATLAB runs it by name (toolbox 10 ``mdl_*``).

        No inputs are given: ``nargin`` and ``nargout`` are 0, and an input
        used before it is assigned is an error naming it.  Local functions
        after the main one are skipped (a call gives an opaque value).
        """
        name, outputs, inputs, line = self.header()
        body = self.block(("end", "function"))
        if self.tok.kind == "ID" and self.tok.value == "end":
            self.next()
            while self.tok.kind == "NL" or self.is_op(";", ","):
                self.next()
        local = self.local_functions()
        if self.tok.kind != "EOF":
            raise self.fail(f"unexpected {_show(self.tok)} after the function")
        return [
            Node("function", line, (name, tuple(outputs), tuple(inputs), tuple(local))),
            *body,
        ]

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
            if word in ("for", "if", "while", "switch"):
                self.depth += 1
                if self.depth > MAX_DEPTH:
                    raise self.fail(f"blocks nested more than {MAX_DEPTH} levels deep")
                try:
                    if word == "for":
                        return self.for_statement()
                    if word == "while":
                        return self.while_statement()
                    if word == "switch":
                        return self.switch_statement()
                    return self.if_statement()
                finally:
                    self.depth -= 1
            if word in ("end", "elseif", "else"):
                raise self.fail(f"{word!r} without a matching 'for' or 'if'")
            if word in ("case", "otherwise"):
                raise self.fail(f"{word!r} without a matching 'switch'")
            if word == "syms" and self.is_command():
                raise self.fail(
                    "symbolic models are not supported ('syms'): the reader "
                    "needs numbers; give each symbolic length or angle a value"
                )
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
            is_multi = self.is_op("=") and not (
                self.peek().kind == "OP" and self.peek().value == "="
            )
            self.pos = save
            if is_multi:
                return self.multiple_assignment()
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

    def multiple_assignment(self) -> Node:
        """``[a, ~, c] = f(...)``: targets (None for ``~``) and the call."""
        line = self.next().line
        targets: list[Node | None] = []
        while not self.is_op("]"):
            if self.is_op(","):
                self.next()
                continue
            if self.is_op("~"):
                self.next()
                targets.append(None)
                continue
            target = self.postfix(True)
            if not _assignable(target):
                raise self.fail(
                    "each target of '[a, b] = ...' must be a name, an indexed name "
                    "or a field"
                )
            targets.append(target)
        self.next()
        self.expect("=", "after the targets")
        value = self.expression()
        self.end_of_statement()
        return Node("massign", line, (tuple(targets), value))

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

    def while_statement(self) -> Node:
        line = self.next().line
        cond = self.expression()
        body = self.block(("end",))
        if self.tok.kind == "EOF":
            raise _fail(self.where, line, "'while' without a matching 'end'")
        self.next()
        self.end_of_statement()
        return Node("while", line, (cond, tuple(body)))

    def switch_statement(self) -> Node:
        line = self.next().line
        subject = self.expression()
        self.end_of_statement()
        while self.tok.kind == "NL" or self.is_op(";", ","):
            self.next()
        cases: list[tuple[Node, tuple[Node, ...]]] = []
        orelse: tuple[Node, ...] = ()
        while True:
            tok = self.tok
            if tok.kind == "EOF":
                raise _fail(self.where, line, "'switch' without a matching 'end'")
            if tok.kind != "ID" or tok.value not in ("case", "otherwise", "end"):
                raise self.fail(
                    "expected 'case', 'otherwise' or 'end' in a switch, got "
                    f"{_show(tok)}"
                )
            self.next()
            if tok.value == "end":
                break
            if tok.value == "case":
                value = self.expression()
                body = self.block(("case", "otherwise", "end"))
                cases.append((value, tuple(body)))
            else:
                orelse = tuple(self.block(("case", "otherwise", "end")))
        self.end_of_statement()
        return Node("switch", line, (subject, tuple(cases), orelse))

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


def _assignable(node: Node) -> bool:
    if node.kind == "name":
        return True
    if node.kind in ("call", "brace"):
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
    body = _Parser(tokenize(text, where), where).program()
    _check_depth(body, where)
    return body


#: Deepest syntax tree accepted: long chains such as ``1+1+...+1`` nest
#: left-deep, and the evaluator recurses along them.
MAX_TREE_DEPTH = 150


def _check_depth(body: list[Node], where: str) -> None:
    """Refuse statements whose tree is deeper than :data:`MAX_TREE_DEPTH`."""
    stack: list[tuple[Any, int, int]] = [(node, 1, node.line) for node in body]
    while stack:
        item, depth, line = stack.pop()
        if depth > MAX_TREE_DEPTH:
            raise _fail(
                where,
                line,
                f"an expression or block more than {MAX_TREE_DEPTH} levels deep "
                "(split a long chain of operators into several statements)",
            )
        if isinstance(item, Node):
            for child in item.args:
                stack.append((child, depth + 1, getattr(child, "line", line)))
        elif isinstance(item, tuple):
            for child in item:
                stack.append((child, depth, getattr(child, "line", line)))
