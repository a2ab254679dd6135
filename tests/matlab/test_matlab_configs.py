"""Named configurations (``qz``, ``qr``, ...): kept by the MATLAB import, stored
in a table's ``[configs]`` section and usable as ``sandbox fk ur5 qr``."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import sandbox
from sandbox.cli import main
from sandbox.errors import TableError
from sandbox.tables import dumps, load_configs, loads

FIXTURES = Path(__file__).parent / "fixtures"
PI = math.pi
TABLE = """name = "two"
[units]
length = "mm"
angle = "deg"
[[links]]
a = 100
alpha = 0
d = 0
[[links]]
a = 0
alpha = 0
d = 0
type = "prismatic"
[configs]
up = [90, 250]
"""


def test_configs_are_read_in_the_table_units(tmp_path):
    path = tmp_path / "two.toml"
    path.write_text(TABLE)
    np.testing.assert_allclose(load_configs(path)["up"], [PI / 2, 0.25], atol=1e-15)


@pytest.mark.parametrize(
    ("section", "match"),
    [
        ("up = [90]", r"configs.up: expected 2 joint values \(one per link\)"),
        ("up = [90, 'x']", r"configs.up\[1\]"),
        ("up = 3", r"configs.up: expected 2 joint values"),
    ],
)
def test_bad_configs_name_the_field(section, match):
    with pytest.raises(TableError, match=match):
        loads(TABLE.replace("up = [90, 250]", section), "two.toml")


def test_dumps_writes_configs_that_load_back(tmp_path):
    arm = loads(TABLE)
    path = tmp_path / "back.toml"
    path.write_text(dumps(arm, {"up": [PI / 2, 0.25], "qz": [0, 0]}))
    back = load_configs(path)
    assert list(back) == ["up", "qz"]
    np.testing.assert_allclose(back["up"], [PI / 2, 0.25], rtol=0, atol=0)


def test_builtin_configs_are_corkes():
    np.testing.assert_allclose(load_configs("ur5")["qr"], [PI, 0, 0, 0, PI / 2, 0])
    np.testing.assert_allclose(
        load_configs("puma560")["qr"], [0, PI / 2, -PI / 2, 0, 0, 0], atol=1e-15
    )


def test_fk_takes_a_configuration_name(capsys):
    assert main(["fk", "ur5", "qr"]) == 0
    named = capsys.readouterr().out
    assert main(["fk", "ur5", str(PI), "0", "0", "0", str(PI / 2), "0"]) == 0
    assert capsys.readouterr().out == named
    assert main(["fk", "ur5", "qx"]) == 2
    err = capsys.readouterr().err
    assert "'qx' is neither joint values nor a named configuration" in err
    assert "configs: qz, qr" in err


def test_import_matlab_keeps_configs_in_the_table(tmp_path, capsys):
    out = tmp_path / "jaco.toml"
    assert main(["import-matlab", str(FIXTURES / "kinova_flip.m"), "-o", str(out)]) == 0
    assert "named configurations kept in [configs]: qr" in capsys.readouterr().err
    np.testing.assert_allclose(
        load_configs(out)["qr"], np.deg2rad([270, 180, 180, 0, 0, 0]), atol=1e-15
    )
    assert sandbox.load_robot(out).links[0].flip
