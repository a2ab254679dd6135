"""Garbage in, a clean MatlabError naming a line out, always within a time bound.

Truncations of every fixture (at every line in the default run, at every
character under ``-m slow``), single-character mutations, random token soup
and random text.  The reader may accept an input (a truncated file can still
define an arm) or refuse it, but it must never raise anything except
:class:`~sandbox.errors.MatlabError`, the message must start with the place
and a line number, and it must not be the defensive "internal error" (which
would mean a gap in the whitelist evaluator).
"""

from __future__ import annotations

import re
import time
import warnings
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sandbox.dh import DHRobot
from sandbox.errors import MatlabError
from sandbox.matlab import MatlabImportWarning, load

FIXTURES = Path(__file__).parent / "fixtures"
TEXTS = {p.name: p.read_text(encoding="utf-8") for p in sorted(FIXTURES.glob("*.m"))}
#: [s of CPU time] no input may take longer than this (the step and work
#: budgets bound it).
#: CPU time of this process, not wall time: a loaded machine (CPU steal, other
#: processes) stretches the wall clock of one case, never its CPU time, so the
#: bound keeps a wide margin over a typical case and still catches a
#: runaway loop.
TIME_BOUND_S = 2.0
CLEAN = re.compile(r"^<text>, line \d+: \S")


def check(text: str) -> str:
    """Load ``text``; return "ok" or the error message, failing on anything else."""
    start = time.process_time()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", MatlabImportWarning)
            robot = load(text)
    except MatlabError as exc:
        message = str(exc)
        assert CLEAN.match(message), message
        assert "internal error" not in message, message
        outcome = message
    else:
        assert isinstance(robot, DHRobot)
        outcome = "ok"
    elapsed = time.process_time() - start
    assert elapsed < TIME_BOUND_S, f"{elapsed:.2f} s for {text[:200]!r}"
    return outcome


def _line_cuts(text: str) -> list[int]:
    return [0] + [i + 1 for i, c in enumerate(text) if c == "\n"]


@pytest.mark.parametrize("name", sorted(TEXTS))
def test_truncated_at_every_line(name):
    text = TEXTS[name]
    outcomes = [check(text[:cut]) for cut in _line_cuts(text)]
    assert outcomes[-1] == "ok"  # the whole file imports
    assert outcomes[0].startswith("<text>, line 1: no robot defined")


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(TEXTS))
def test_truncated_at_every_character(name):
    text = TEXTS[name]
    for cut in range(len(text) + 1):
        check(text[:cut])


@given(data=st.data())
def test_truncated_at_random_characters(data):
    name = data.draw(st.sampled_from(sorted(TEXTS)))
    text = TEXTS[name]
    cut = data.draw(st.integers(0, len(text)))
    check(text[:cut])


@given(data=st.data())
def test_single_character_mutations(data):
    name = data.draw(st.sampled_from(sorted(TEXTS)))
    text = TEXTS[name]
    pos = data.draw(st.integers(0, len(text) - 1))
    new = data.draw(
        st.sampled_from(list("()[]{}'\";,.%:=+-*/^~@ \n0123456789eE")) | st.characters()
    )
    kind = data.draw(st.sampled_from(["replace", "insert", "delete"]))
    if kind == "replace":
        text = text[:pos] + new + text[pos + 1 :]
    elif kind == "insert":
        text = text[:pos] + new + text[pos:]
    else:
        text = text[:pos] + text[pos + 1 :]
    check(text)


TOKENS = [
    "L",
    "L(1)",
    "L(end+1)",
    "x",
    "robot",
    "=",
    "==",
    "Link",
    "Revolute",
    "Prismatic",
    "RevoluteMDH",
    "PrismaticMDH",
    "SerialLink",
    "rigidBodyTree",
    "rigidBody",
    "rigidBodyJoint",
    "setFixedTransform",
    "addBody",
    "transl",
    "trotz",
    "rpy2tr",
    "pi",
    "deg",
    "end",
    "for",
    "if",
    "else",
    "elseif",
    "k",
    "1:3",
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    ",",
    ";",
    "\n",
    " ",
    "...",
    "%",
    "%{\n",
    "\n%}\n",
    "'",
    '"',
    "'d'",
    "'a'",
    "'alpha'",
    "'theta'",
    "'offset'",
    "'qlim'",
    "'modified'",
    "'prismatic'",
    '"dh"',
    "'mdh'",
    "'revolute'",
    "'base'",
    "0",
    "1",
    "-1",
    "0.5",
    "1e-3",
    "2",
    "-pi/2",
    "+",
    "-",
    "*",
    "/",
    "^",
    ".^",
    ".*",
    "'",
    ".",
    "@",
    ":",
    "~",
    "&&",
    "||",
    ".qlim",
    ".base",
    ".tool",
    ".Joint",
    ".PositionLimits",
    "eval",
    "function",
    "while",
    "inf",
    "NaN",
    "1e308",
    "1e309",
    "zeros(3)",
    "eye(4)",
    "sqrt",
    "deg2rad",
    "function r = f()\n",
    "nargout",
    "nargin",
    "assignin('caller', 'r', ",
    "SE3",
    "SE3.Rz(",
    "SE3(1, 2, 3)",
    "num2str(",
    "sprintf('%d', ",
    "'%'",
    '"a" + ',
]


@given(st.lists(st.sampled_from(TOKENS), max_size=60))
def test_token_soup(tokens):
    check("".join(tokens))


@given(st.lists(st.sampled_from(TOKENS), max_size=60), st.sampled_from(sorted(TEXTS)))
def test_token_soup_appended_to_a_fixture(tokens, name):
    check(TEXTS[name] + "\n" + " ".join(tokens))


@given(st.text(max_size=300))
def test_random_text(text):
    check(text)


@pytest.mark.slow
@settings(max_examples=3000)
@given(st.lists(st.sampled_from(TOKENS), max_size=120))
def test_token_soup_long_run(tokens):
    check(" ".join(tokens))
