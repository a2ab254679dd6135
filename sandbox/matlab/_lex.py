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
