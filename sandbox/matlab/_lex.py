"""Tokenizer for the MATLAB subset of robot files.

Package-private helper of :mod:`sandbox.matlab` (through
``sandbox.matlab._parse``): comments (``%``, ``%{ ... %}``) and ``...``
continuations removed, numbers, text literals and operators split, and the
transpose quote told apart from a text quote.  Newlines inside ``[]`` become
row separators; inside brackets the whitespace before each token is kept,
because ``[1 -2]`` has two elements and ``[1 - 2]`` one.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from sandbox.errors import MatlabError

__all__ = ["Token", "tokenize"]


_KEYWORDS = {
    "for",
    "if",
    "elseif",
    "else",
    "end",
    "while",
    "switch",
    "case",
    "otherwise",
}
_REFUSED_KEYWORDS = {
    "function": "function definitions",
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
COMMAND_WORDS = {
    "clear",
    "clearvars",
    "clc",
    "close",
    "format",
    "hold",
    "clf",
    "more",
    "warning",
    "startup_rvc",
}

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
    return _Lexer(text.replace("\r\n", "\n").replace("\r", "\n"), where).run()


class _Lexer:
    """One pass over the text: a method per kind of token."""

    def __init__(self, text: str, where: str) -> None:
        self.text = text
        self.n = len(text)
        self.where = where
        self.i = 0
        self.line = 1
        self.space = False  # whitespace seen since the last token
        self.at_line_start = True
        self.toks: list[Token] = []
        self.stack: list[tuple[str, int]] = []  # open brackets and their lines

    def run(self) -> list[Token]:
        while self.i < self.n:
            if self.at_line_start:
                self.at_line_start = False
                if self.text[self.i : self._line_end()].strip() == "%{":
                    self.block_comment()
                    continue
            self.step()
        if self.stack:
            opener, opened = self.stack[-1]
            raise _fail(self.where, opened, f"{opener!r} is never closed")
        self.toks.append(Token("NL", "\n", self.line, False))
        self.toks.append(Token("EOF", None, self.line, False))
        return self.toks

    def step(self) -> None:
        """Read one token (or skip blanks, a comment or a continuation)."""
        text, i = self.text, self.i
        c = text[i]
        if c in " \t\f\v":
            self.space = True
            self.i += 1
        elif c == "%":
            self.i = self._line_end()
        elif text.startswith("...", i):
            self.continuation()
        elif c == "\n":
            self.newline()
        elif c in _DIGITS or (c == "." and i + 1 < self.n and text[i + 1] in _DIGITS):
            self.number()
        elif (m := _IDENT.match(text, i)) is not None:
            self.emit("ID", m.group(0), m.end() - i)
        elif c == "'" and self._is_transpose():
            self.emit("OP", "'", 1)
        elif c in "'\"":
            self.string(c)
        else:
            self.operator(c)

    # -- helpers ---------------------------------------------------------------
    def _line_end(self) -> int:
        j = self.text.find("\n", self.i)
        return self.n if j < 0 else j

    def fail(self, message: str) -> MatlabError:
        return _fail(self.where, self.line, message)

    def emit(self, kind: str, value: Any, width: int) -> None:
        self.toks.append(Token(kind, value, self.line, self.space))
        self.i += width
        self.space = False

    def _is_transpose(self) -> bool:
        """A quote after a value is the transpose, but not ``[a 'text']``."""
        prev = self.toks[-1] if self.toks else None
        in_brackets = bool(self.stack) and self.stack[-1][0] in "[{"
        return _value_end(prev) and not (self.space and in_brackets)

    # -- one method per kind -----------------------------------------------------
    def block_comment(self) -> None:
        """``%{`` ... ``%}`` on lines of their own, nested."""
        start = self.line
        depth = 0
        while True:
            j = self.text.find("\n", self.i)
            row = self.text[self.i : self.n if j < 0 else j].strip()
            if row == "%{":
                depth += 1
            elif row == "%}":
                depth -= 1
            if depth == 0:
                self.i = self.n if j < 0 else j
                return
            if j < 0:
                raise _fail(self.where, start, "block comment '%{' is never closed")
            self.i = j + 1
            self.line += 1

    def continuation(self) -> None:
        """``...``: the rest of the line is a comment and the line goes on."""
        j = self.text.find("\n", self.i)
        if j < 0:
            self.i = self.n
        else:
            self.i = j + 1
            self.line += 1
        self.space = True

    def newline(self) -> None:
        if self.stack and self.stack[-1][0] in "[{":
            self.toks.append(Token("OP", ";", self.line, self.space))
        else:
            self.toks.append(Token("NL", "\n", self.line, self.space))
        self.line += 1
        self.i += 1
        self.space = False
        self.at_line_start = True

    def number(self) -> None:
        text, n, i = self.text, self.n, self.i
        m = _NUMBER.match(text, i)
        if m is None:  # pragma: no cover - the first character is a digit
            raise self.fail(f"unexpected character {text[i]!r}")
        digits, end = m.group(0), m.end()
        if digits.endswith(".") and end < n and text[end] in "*/\\^'":
            digits, end = digits[:-1], end - 1  # 2.*x is 2 .* x
        if end < n and (text[end].isalnum() or text[end] == "_"):
            if text[end] in "ij" and not (
                end + 1 < n and (text[end + 1].isalnum() or text[end + 1] == "_")
            ):
                raise self.fail(f"complex number {text[i : end + 1]!r}")
            raise self.fail(
                f"unexpected {text[i : end + 1]!r}: a number directly followed "
                "by a name (write 2*pi, not 2pi)"
            )
        value = float(digits.replace("d", "e").replace("D", "e"))
        self.emit("NUM", value, end - i)

    def string(self, quote: str) -> None:
        """``'text'`` or ``"text"``; a doubled quote stands for itself."""
        text, n, i = self.text, self.n, self.i
        j = i + 1
        chars = []
        while True:
            if j >= n or text[j] == "\n":
                raise self.fail(f"string starting {text[i : i + 12]!r} is never closed")
            if text[j] == quote:
                if j + 1 < n and text[j + 1] == quote:
                    chars.append(quote)
                    j += 2
                    continue
                break
            chars.append(text[j])
            j += 1
        self.emit("STR" if quote == "'" else "DQSTR", "".join(chars), j + 1 - i)

    def operator(self, c: str) -> None:
        op = next((op for op in _OPERATORS if self.text.startswith(op, self.i)), None)
        if op is None:
            raise self.fail(f"unexpected character {c!r}")
        if op in "([{":
            self.stack.append((op, self.line))
        elif op in _CLOSERS:
            if not self.stack or self.stack[-1][0] != _CLOSERS[op]:
                raise self.fail(f"unbalanced {op!r}")
            self.stack.pop()
        self.emit("OP", op, len(op))
