"""``sandbox import-matlab``: the table it writes loads back to the same arm."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import sandbox
from sandbox import dh
from sandbox.cli import main
from sandbox.matlab import MatlabImportWarning, read
from sandbox.tables import loads
from tests.tolerances import FK_ATOL_M

FIXTURES = Path(__file__).parent / "fixtures"
NAMES = sorted(p.name for p in FIXTURES.glob("*.m"))


def quiet_read(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MatlabImportWarning)
        return read(path).robot


@pytest.mark.parametrize("name", NAMES)
def test_import_writes_a_table_that_loads_back(name, tmp_path, capsys, rng):
    out = tmp_path / "arm.toml"
    assert main(["import-matlab", str(FIXTURES / name), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    arm = quiet_read(FIXTURES / name)
    back = sandbox.load_robot(out)
    assert (back.links, back.convention, back.name) == (
        arm.links,
        arm.convention,
        arm.name,
    )
    # base and tool go through xyz/rpy in the table: equal to about 1e-16
    np.testing.assert_allclose(back.base, arm.base, rtol=0, atol=1e-15)
    np.testing.assert_allclose(back.tool, arm.tool, rtol=0, atol=1e-15)
    assert back.source == f"MATLAB file {name}"
    q = dh.random_q(arm, rng, 100)
    np.testing.assert_allclose(back.fkine(q), arm.fkine(q), rtol=0, atol=FK_ATOL_M)
    # the show output of the written table, then where it went
    assert f"({arm.n} joints, {arm.convention} DH)" in printed
    assert printed.rstrip().endswith(f"wrote {out}")


def test_without_output_prints_the_toml_table(capsys):
    assert main(["import-matlab", str(FIXTURES / "stanford.m")]) == 0
    captured = capsys.readouterr()
    arm = loads(captured.out, "stdout")
    assert arm == quiet_read(FIXTURES / "stanford.m")
    assert arm.links[2].kind == "prismatic"


def test_notes_and_warnings_go_to_stderr(capsys):
    assert main(["import-matlab", str(FIXTURES / "puma560_rtb10.m")]) == 0
    err = capsys.readouterr().err
    assert "note: " in err and "dynamics options" in err
    assert main(["import-matlab", "--quiet", str(FIXTURES / "puma560_rtb10.m")]) == 0
    assert "note:" not in capsys.readouterr().err
    assert main(["import-matlab", str(FIXTURES / "unusual_rst.m")]) == 0
    err = capsys.readouterr().err
    assert err.count("warning: ") == 2
    assert "ignores theta = 0.3" in err


def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.m"
    bad.write_text("L = Link([0 0 1 0]);\nf = @(q) q;\n", encoding="utf-8")
    assert main(["import-matlab", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "bad.m, line 2: function handles" in err
    assert main(["import-matlab", str(tmp_path / "none.m")]) == 2
    assert "none.m, line 0: no such file" in capsys.readouterr().err


def test_unwritable_output_is_one_line_and_exit_2(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x", encoding="utf-8")
    target = blocker / "arm.toml"  # a folder that is a file
    assert main(["import-matlab", str(FIXTURES / "stanford.m"), "-o", str(target)]) == 2
    err = capsys.readouterr().err
    assert f"error: cannot write {target}" in err
    assert err.count("\n") == 1


def test_robot_option_picks_one_of_several(tmp_path, capsys):
    two = tmp_path / "two.m"
    two.write_text(
        "a = SerialLink(Link([0 0 1 0]));\nb = SerialLink(Link([0 0 2 0]), 'name', "
        "'bee');\n",
        encoding="utf-8",
    )
    assert main(["import-matlab", str(two)]) == 2
    assert "several robots are defined" in capsys.readouterr().err
    assert main(["import-matlab", str(two), "--robot", "b"]) == 0
    assert 'name = "bee"' in capsys.readouterr().out
