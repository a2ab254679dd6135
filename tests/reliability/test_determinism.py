"""The same seed gives the same numbers and the same image bytes, on every run.

In one process (twice in a row) and across processes (different
``PYTHONHASHSEED``): a lesson in quick mode, ``sandbox plot``, ``sandbox
traj``, numeric IK, the FK comparison and trajectory planning.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sandbox
from sandbox.cli import main

ROOT = Path(__file__).resolve().parents[2]
UR5 = sandbox.load_robot("ur5")
PANDA = sandbox.load_robot("panda")
WP = np.array(
    [
        [0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0],
        [0.5, 0.3, 0.0, -1.2, 0.0, 1.8, 0.3],
        [-0.4, 0.6, 0.2, -2.0, 0.1, 2.2, -0.5],
    ]
)


def _files(folder: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(folder)): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def _without_times(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k != "seconds"}


@pytest.mark.slow  # two lesson runs (5-11 s); image bytes repeat in the default
# run by test_plot_twice_same_bytes, lesson 1's claims by tests/lessons
def test_lesson_twice_same_numbers_and_png_bytes(tmp_path, capsys):
    runs = []
    for k in range(2):
        out = tmp_path / f"run{k}"
        code = main(
            ["lesson", "1", "--quick", "--quiet", "--seed", "7", "--out", str(out)]
        )
        assert code == 0
        runs.append(out / "l01_units")
    capsys.readouterr()
    # every file written stays inside the folder given with --out
    stray = [
        p
        for p in tmp_path.rglob("*")
        if p.is_file()
        and not any(p.is_relative_to(tmp_path / f"run{k}") for k in (0, 1))
    ]
    assert not stray, stray
    a, b = (_files(r) for r in runs)
    assert sorted(a) == sorted(b)
    pngs = [name for name in a if name.endswith(".png")]
    assert pngs, "the lesson wrote no image"
    for name in pngs:
        assert a[name] == b[name], f"{name} differs between two runs"
    sa, sb = (json.loads(x["summary.json"]) for x in (a, b))
    assert _without_times(sa) == _without_times(sb)
    assert sa["checks_total"] > 0


def test_plot_twice_same_bytes(tmp_path, capsys):
    paths = [tmp_path / f"arm{k}.png" for k in range(2)]
    for p in paths:
        assert (
            main(["plot", "ur5", "0.1", "-0.5", "0.7", "0", "0.3", "0", "-o", str(p)])
            == 0
        )
    capsys.readouterr()
    assert paths[0].read_bytes() == paths[1].read_bytes()


def test_traj_csv_twice_same_bytes(tmp_path, capsys):
    wp = tmp_path / "wp.csv"
    header = ",".join(f"q{j}" for j in range(1, 8))
    rows = "\n".join(",".join(repr(float(v)) for v in row) for row in WP)
    wp.write_text(f"{header}\n{rows}\n", encoding="utf-8")
    outs = [tmp_path / f"t{k}.csv" for k in range(2)]
    for o in outs:
        assert main(["traj", "panda", str(wp), "-o", str(o)]) == 0
    capsys.readouterr()
    assert outs[0].read_bytes() == outs[1].read_bytes()


def test_numeric_ik_same_seed_same_answer():
    import sandbox.ik as ik

    T = PANDA.fkine(WP[1])
    a = ik.numeric(PANDA, T, rng=11)
    b = ik.numeric(PANDA, T, rng=11)
    np.testing.assert_array_equal(a.q, b.q)
    assert (a.iterations, a.success, a.pos_err) == (b.iterations, b.success, b.pos_err)


def test_compare_and_plan_same_seed_same_numbers():
    from sandbox import compare, trajectory

    a = compare.fk_vs_bullet(UR5, samples=20, rng=5).to_dict()
    b = compare.fk_vs_bullet(UR5, samples=20, rng=5).to_dict()
    assert a == b
    for jmax in (None, "table"):
        ta, tb = (trajectory.plan(PANDA, WP, jmax=jmax) for _ in range(2))
        assert ta.duration == tb.duration
        for x, y in zip(ta.sample(100.0), tb.sample(100.0), strict=True):
            np.testing.assert_array_equal(x, y)


def test_plot_same_bytes_in_a_fresh_process(tmp_path, capsys):
    """A fresh interpreter (another hash seed) draws the same bytes as this one."""
    argv = ["plot", "ur5", "0.1", "-0.5", "0.7", "0", "0.3", "0"]
    here, there = tmp_path / "here.png", tmp_path / "there.png"
    assert main([*argv, "-o", str(here)]) == 0
    capsys.readouterr()
    seed = "2" if os.environ.get("PYTHONHASHSEED") == "1" else "1"
    env = dict(os.environ, PYTHONPATH=str(ROOT), PYTHONHASHSEED=seed, MPLBACKEND="Agg")
    proc = subprocess.run(
        [sys.executable, "-m", "sandbox", *argv, "-o", str(there)],
        capture_output=True, text=True, timeout=120, env=env, check=False, cwd=ROOT,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert there.read_bytes() == here.read_bytes()
