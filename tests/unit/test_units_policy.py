"""The one units policy (sandbox.units): every door warns on the same bounds.

Each bound is checked on both sides, the warning names the field, the value,
the likely unit and the fix, and ``strict`` turns it into an error that is a
``SandboxError`` (so the CLI answers it with exit 2 and one line).
"""

from __future__ import annotations

import math
import warnings

import pytest

import sandbox
from sandbox import units
from sandbox.errors import SandboxError, UnitWarning
from sandbox.tables import _robot_files, loads

UR5_TEXT = _robot_files()["ur5"].read_text(encoding="utf-8")


def test_bounds_on_both_sides() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        units.check_plausible_angle(2 * math.pi, "alpha", "fix")  # one turn: fine
        units.check_plausible_angle(
            -4 * math.pi, "qlim", "fix", units.QLIM_PLAUSIBLE_RAD
        )
        units.check_plausible_length(5.0, "d", "fix")
        units.check_plausible_angle(math.inf, "alpha", "fix")  # finiteness: elsewhere
    with pytest.warns(UnitWarning, match=r"^alpha = 6\.3 rad is beyond 2\*pi"):
        units.check_plausible_angle(6.3, "alpha", "fix")
    with pytest.warns(UnitWarning, match=r"^d = 5\.01 m is beyond 5 m: .* 0\.00501 m"):
        units.check_plausible_length(5.01, "d", "fix")


def test_the_warning_is_a_sandbox_error_under_strict() -> None:
    assert issubclass(UnitWarning, SandboxError) and issubclass(UnitWarning, Warning)
    with (
        pytest.raises(UnitWarning, match="if it is, declare degrees"),
        units.strict_units(),
    ):
        units.check_plausible_angle(90.0, "alpha", "declare degrees")


def test_a_table_in_radians_with_degrees_warns_and_strict_raises() -> None:
    text = UR5_TEXT.replace('alpha = "pi/2"', "alpha = 90", 1)
    with pytest.warns(UnitWarning) as record:
        robot = loads(text, "ur5_rad.toml")
    (w,) = record
    assert str(w.message) == (
        "ur5_rad.toml, links[0] (joint 1).alpha = 90 rad is beyond 2*pi: it looks "
        'like degrees (90 deg = 1.571 rad); if it is, set angle = "deg" under [units]'
    )
    assert robot.links[0].alpha == 90.0  # a warning: the table still loads
    with pytest.raises(UnitWarning, match=r"ur5_rad\.toml, links\[0\]"):
        loads(text, "ur5_rad.toml", strict=True)


def test_millimetres_in_a_metre_table_warn() -> None:
    text = UR5_TEXT.replace("d = 0.089159", "d = 89.159", 1)
    with pytest.warns(UnitWarning, match=r'd = 89\.159 m .* set length = "mm"'):
        loads(text, "ur5_mm.toml")


def test_declared_units_and_rates_are_not_flagged() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for name in sandbox.list_robots():  # every built-in, whatever its units
            sandbox.load_robot(name, strict=True)
        text = UR5_TEXT.replace("d = 0.089159", "d = 0.089159\nvmax = 10.0", 1)
        loads(text, "rates.toml", strict=True)  # 10 rad/s is a rate, not an angle


def test_built_in_names_in_any_case() -> None:
    assert sandbox.load_robot("UR5").name == sandbox.load_robot("ur5").name
    assert sandbox.load_robot("Panda").n == 7


def test_debug_and_strict_anywhere_on_the_line(capsys) -> None:
    from sandbox.cli import main

    with pytest.raises(SandboxError, match="6 joints, got 2 values"):
        main(["fk", "ur5", "0", "0", "--debug"])  # the traceback is shown
    assert main(["fk", "--strict", "ur5", "90", "0", "0", "0", "0", "0"]) == 2
    assert "q1 = 90 rad" in capsys.readouterr().err


def test_a_closed_pipe_is_not_a_success(monkeypatch) -> None:
    """``sandbox show ur5 | head -1``: the reader left, so the exit code says
    so (141 = 128 + SIGPIPE, as a shell reports it), without a traceback."""
    import os

    from sandbox.cli import main

    read_end, write_end = os.pipe()
    os.close(read_end)  # the reader is gone before the first line
    with open(write_end, "w") as broken:
        monkeypatch.setattr("sys.stdout", broken)
        assert main(["show", "ur5"]) == 141
