"""Recursive-descent parser for the MATLAB subset of robot files.

Package-private helper of :mod:`sandbox.matlab`.  Owns turning the tokens of
``sandbox.matlab._lex`` into a small syntax tree of :class:`Node`; does not
own what the tree means (``sandbox.matlab._eval`` and ``sandbox.matlab``).
Statements and blocks are parsed here, expressions in
``sandbox.matlab._parse_expr``.  Nothing here runs code: there is no ``eval``
or ``exec``, only a whitelist of syntax.

The subset: ``%`` and ``%{ ... %}`` comments, ``...`` continuations, ``;`` and
``,`` separators, numbers, ``'char'`` and ``"string"`` literals, matrices
(whitespace separates elements inside brackets, so ``[1 -2]`` has two
elements and ``[1 - 2]`` one), arithmetic, comparisons and logic, ranges,
indexing and fields, assignment, ``for`` and ``if`` blocks, and a few command
words (``clear all``).  Anything else raises :class:`~sandbox.errors.MatlabError`
naming the line and the construct.
"""

from __future__ import annotations

from typing import Any

from sandbox.matlab._lex import (
    _KEYWORDS,
    _REFUSED_KEYWORDS,
    COMMAND_WORDS,
    _fail,
    tokenize,
)
from sandbox.matlab._parse_expr import MAX_DEPTH, Node, _ExpressionParser, _show

__all__ = ["MAX_DEPTH", "Node", "parse"]

#: Words that open a block closed by ``end`` (to skip a local function).
_BLOCK_OPENERS = {"for", "parfor", "while", "if", "switch", "try", "spmd"}


class _Parser(_ExpressionParser):
    """Statements and blocks; expressions come from :class:`_ExpressionParser`."""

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


def _assignable(node: Node) -> bool:
    if node.kind == "name":
        return True
    if node.kind in ("call", "brace"):
        return _assignable(node.args[0])
    if node.kind == "field":
        return _assignable(node.args[0])
    return False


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
