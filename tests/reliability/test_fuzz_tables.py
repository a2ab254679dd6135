"""Fuzzing the DH table loader: garbage in, a TableError naming the place out.

Inputs are the built-in table files cut at every offset (every 4th offset by
default, all of them under ``-m slow``), with characters flipped, lines
deleted or duplicated, keys renamed, values replaced by random TOML values,
and plain random text.  :func:`sandbox.tables.loads` may accept an input (a
cut file can still be a valid table) or refuse it, but it must never raise
anything except :class:`~sandbox.errors.SandboxError`, the message must start
with the place it was given, it must return within :data:`TIME_BOUND_S`, and
an accepted table has finite numbers only.  Every table the saver writes
loads back with equal links.
"""

from __future__ import annotations

import math
import re
import time

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sandbox.dh import DHRobot
from sandbox.errors import SandboxError
from sandbox.tables import _robot_files, dumps, loads
from tests.reliability._tally import tally
from tests.strategies import dh_robot

TEXTS = {name: p.read_text(encoding="utf-8") for name, p in _robot_files().items()}
NAMES = sorted(TEXTS)
WHERE = "<fuzz>"
#: [s of CPU time] no table may take longer than this to load or refuse (a
#: typical one: 0.3 ms).
#: CPU time of this process, not wall time: a loaded machine (CPU steal, other
#: processes) stretches the wall clock of one case, never its CPU time, so the
#: bound keeps a wide margin over a typical case and still catches a
#: runaway loop.
TIME_BOUND_S = 1.0
KEY_LINE = re.compile(r"^(\s*)([A-Za-z_][A-Za-z0-9_]*)(\s*=\s*)(.*)$")


def check(text: str) -> str:
    """Load ``text``; return "ok" or the message, failing on anything else."""
    tally("fuzz")
    start = time.process_time()
    try:
        robot = loads(text, WHERE)
    except SandboxError as exc:
        message = str(exc)
        assert message.startswith(WHERE), message
        outcome = message
    else:
        assert isinstance(robot, DHRobot)
        assert robot.n >= 1
        assert np.all(np.isfinite(robot.qlim))
        assert np.all(np.isfinite(robot.base)) and np.all(np.isfinite(robot.tool))
        for link in robot.links:
            assert all(
                math.isfinite(v) for v in (link.a, link.alpha, link.d, link.theta)
            )
        outcome = "ok"
    elapsed = time.process_time() - start
    assert elapsed < TIME_BOUND_S, f"{elapsed:.2f} s for {text[:200]!r}"
    return outcome


@pytest.mark.parametrize("name", NAMES)
def test_truncated_every_4th_offset(name):
    text = TEXTS[name]
    outcomes = {check(text[:i]) == "ok" for i in range(0, len(text) + 1, 4)}
    assert outcomes == {True, False}  # short cuts fail, the whole file loads


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_truncated_every_offset(name):
    text = TEXTS[name]
    for i in range(len(text) + 1):
        check(text[:i])


#: Characters that matter to TOML and to the pi-expression parser.
SPECIAL = st.sampled_from(
    list("\"'[]{}=.,#\n\\ -+*/()eE0123456789pi_\t\x00\u00e9\u03c0")
)
toml_values = st.one_of(
    st.integers(-(10**30), 10**30).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(
        lambda x: (
            "nan"
            if math.isnan(x)
            else ("inf" if x > 0 else "-inf")
            if math.isinf(x)
            else repr(x)
        )
    ),
    st.sampled_from(
        [
            '"pi/0"',
            '"2**1000"',
            '"pi*1e308"',
            '"pi ** pi ** pi"',
            "\"__import__('os')\"",
            '"90deg"',
            '"-pi/2"',
            '""',
            "true",
            "[]",
            "[1, 2]",
            '["-2*pi", "pi"]',
            "[[1]]",
            "{}",
            "{ a = 1 }",
            "1979-05-27",
            "07:32:00",
            '"revolute"',
            '"prismatic"',
            '"modified"',
            '"mm"',
            '"deg"',
            "1e400",
            "0x10",
            "1_000",
        ]
    ),
    st.text(max_size=20).map(
        lambda s: '"' + s.replace("\\", "").replace('"', "") + '"'
    ),
)


@st.composite
def mutated(draw: st.DrawFn) -> str:
    text = TEXTS[draw(st.sampled_from(NAMES))]
    lines = text.splitlines(keepends=True)
    kind = draw(
        st.sampled_from(["flip", "delete", "duplicate", "rename", "value", "insert"])
    )
    if kind == "flip":
        i = draw(st.integers(0, len(text) - 1))
        return text[:i] + draw(SPECIAL) + text[i + 1 :]
    k = draw(st.integers(0, len(lines) - 1))
    if kind == "delete":
        return "".join(lines[:k] + lines[k + 1 :])
    if kind == "duplicate":
        return "".join(lines[: k + 1] + lines[k:])
    if kind == "insert":
        return "".join(lines[:k] + [draw(st.text(max_size=40)) + "\n"] + lines[k:])
    keyed = [j for j, line in enumerate(lines) if KEY_LINE.match(line)]
    j = draw(st.sampled_from(keyed))
    m = KEY_LINE.match(lines[j])
    assert m is not None
    indent, key, eq, value = m.groups()
    if kind == "rename":
        new = draw(st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,8}", fullmatch=True))
        lines[j] = f"{indent}{new}{eq}{value}\n"
    else:
        lines[j] = f"{indent}{key}{eq}{draw(toml_values)}\n"
    return "".join(lines)


@given(mutated())
def test_mutated_tables(text):
    check(text)


@given(st.text(max_size=300))
def test_random_text(text):
    check(text)


@given(
    st.lists(
        st.sampled_from(
            [
                "[[links]]\n",
                "a = 0.1\n",
                'alpha = "pi/2"\n',
                "d = 0\n",
                'type = "prismatic"\n',
                "qlim = [0, 0.5]\n",
                'qlim = ["pi", "-pi"]\n',
                'convention = "standard"\n',
                'convention = "modified"\n',
                "[units]\n",
                'length = "mm"\n',
                'angle = "deg"\n',
                "[tool]\n",
                "[base]\n",
                "xyz = [0, 0, 0.1]\n",
                "rpy = [0, 0, 90]\n",
                'name = "x"\n',
                "vmax = 0\n",
                "amax = -1\n",
            ]
        ),
        max_size=25,
    )
)
def test_table_shaped_soup(lines):
    check("".join(lines))


@given(dh_robot())
def test_saved_tables_load_back_identically(robot):
    tally("fuzz")
    back = loads(dumps(robot), WHERE)
    assert back.links == robot.links
    assert back.convention == robot.convention
    assert back.name == robot.name
    np.testing.assert_allclose(back.base, robot.base, rtol=0, atol=1e-15)
    np.testing.assert_allclose(back.tool, robot.tool, rtol=0, atol=1e-15)


#: Values of every TOML type (and a few strange numbers), for the key x value grid.
EVERY_TYPE = ("[]", "{}", "{ a = 1 }", "true", "1979-05-27", '"text"', "1e400", "-0",
              "[[1]]", '["pi", "pi", "pi"]', '"pi/0"', "nan")  # fmt: skip


@pytest.mark.parametrize("name", ["ur5", "stanford", "panda"])
def test_every_key_with_every_value_type(name):
    """Each ``key = value`` line of a table, its value replaced by each type.

    Deterministic (runs every time): found ``[units] length = []`` raising
    ``TypeError: unhashable type: 'list'`` from the unit lookup.
    """
    lines = TEXTS[name].splitlines(keepends=True)
    keyed = [j for j, line in enumerate(lines) if KEY_LINE.match(line)]
    for j in keyed:
        m = KEY_LINE.match(lines[j])
        assert m is not None
        indent, key, eq, _ = m.groups()
        for value in EVERY_TYPE:
            mutated_lines = [*lines[:j], f"{indent}{key}{eq}{value}\n", *lines[j + 1 :]]
            check("".join(mutated_lines))
