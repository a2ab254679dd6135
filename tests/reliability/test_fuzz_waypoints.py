"""Fuzzing the waypoint reader: garbage in, a TrajectoryError naming the line out.

A good waypoint file cut at every offset, with characters flipped, cells
replaced by strange numbers (``1e999``, ``nan``, ``0x10``, ``1_000``, Arabic
digits), rows dropped or duplicated, and random text and bytes.
:func:`sandbox.trajectory.read_waypoints` may accept an input or refuse it,
but only with a :class:`~sandbox.errors.SandboxError` naming the file, within
:data:`TIME_BOUND_S`; what it accepts is a finite ``(m, n)`` array that the
waypoint check either accepts or refuses with a SandboxError too.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import sandbox
from sandbox.errors import SandboxError
from sandbox.trajectory import check_waypoints, read_waypoints
from tests.reliability._tally import tally

ROBOT = sandbox.load_robot("panda")
HEADER = ",".join(f"q{j}" for j in range(1, ROBOT.n + 1))
GOOD = (
    f"{HEADER}\n"
    "0,0,0,-1.5,0,1.5,0\n"
    "0.5,0.3,0,-1.2,0,1.8,0.3\n"
    "-0.4,0.6,0.2,-2.0,0.1,2.2,-0.5\n"
)
#: [s of CPU time] bound on reading one file (a typical one: 0.1 ms).
#: CPU time of this process, not wall time: a loaded machine (CPU steal, other
#: processes) stretches the wall clock of one case, never its CPU time, so the
#: bound keeps a wide margin over a typical case and still catches a
#: runaway loop.
TIME_BOUND_S = 1.0


@pytest.fixture(scope="module")
def target(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("fuzz_waypoints") / "waypoints.csv"


def check(path: Path, data: bytes) -> str:
    tally("fuzz")
    path.write_bytes(data)
    start = time.process_time()
    try:
        wp = read_waypoints(path, ROBOT, deg=False)
    except SandboxError as exc:
        assert str(path) in str(exc), str(exc)
        outcome = "refused"
    else:
        assert wp.dtype == np.float64 and wp.ndim == 2 and wp.shape[1] == ROBOT.n
        assert np.all(np.isfinite(wp))
        try:
            check_waypoints(ROBOT, wp)
        except SandboxError:
            outcome = "refused by the limits check"
        else:
            outcome = "ok"
    elapsed = time.process_time() - start
    assert elapsed < TIME_BOUND_S, f"{elapsed:.2f} s for {data[:200]!r}"
    return outcome


def test_truncated_at_every_offset(target):
    data = GOOD.encode()
    outcomes = [check(target, data[:i]) for i in range(len(data) + 1)]
    assert outcomes[0] == "refused" and outcomes[-1] == "ok"


CELLS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(
        [
            "",
            " ",
            "1e999",
            "-1e999",
            "nan",
            "NaN",
            "inf",
            "0x10",
            "1_000",
            "\u0661.\u0665",
            "pi/2",
            "90deg",
            '"0.5"',
            "1,5",
            "1.5.2",
            "--1",
            "\x00",
            "1e-400",
        ]
    ),
    st.text(max_size=8),
)


@st.composite
def mutated(draw: st.DrawFn) -> bytes:
    lines = GOOD.splitlines()
    kind = draw(st.sampled_from(["flip", "cell", "drop", "dup", "bytes", "crlf"]))
    if kind == "flip":
        text = GOOD
        i = draw(st.integers(0, len(text) - 1))
        text = text[:i] + draw(st.sampled_from(list(',.\n"\r-e\t ;q0'))) + text[i + 1 :]
        return text.encode()
    if kind == "cell":
        r = draw(st.integers(1, len(lines) - 1))
        cells = lines[r].split(",")
        cells[draw(st.integers(0, len(cells) - 1))] = draw(CELLS)
        lines[r] = ",".join(cells)
    elif kind == "drop":
        del lines[draw(st.integers(0, len(lines) - 1))]
    elif kind == "dup":
        r = draw(st.integers(0, len(lines) - 1))
        lines.insert(r, lines[r])
    elif kind == "bytes":
        data = bytearray(GOOD.encode())
        data[draw(st.integers(0, len(data) - 1))] = draw(st.integers(0, 255))
        return bytes(data)
    else:
        return ("\ufeff" + "\r\n".join(lines) + "\r\n").encode()
    return ("\n".join(lines) + "\n").encode()


@given(mutated())
def test_mutated_waypoints(target, data):
    check(target, data)


@given(st.binary(max_size=200))
def test_random_bytes(target, data):
    check(target, data)


@given(st.text(alphabet=st.sampled_from(list("q1234567,.\n-e ")), max_size=120))
def test_csv_shaped_soup(target, text):
    check(target, text.encode())
