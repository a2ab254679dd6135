"""Every command against the classic mistakes: exit 2 and one line, never a traceback.

The matrix lives in ``_bad_inputs.py`` (shared with ``figures.py``). Cases run
in-process through :func:`sandbox.cli.main` (fast, and warnings are errors
here, so a stray warning also fails); a handful run through a real
``python -m sandbox`` to prove what a user's terminal shows.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from sandbox.cli import main
from tests.reliability._bad_inputs import CLI_CASES, CliCase, make_files, verdict
from tests.reliability._tally import tally

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    return make_files(tmp_path_factory.mktemp("bad_inputs"))


def run_in_process(argv: list[str], capsys: pytest.CaptureFixture[str]):
    try:
        code: object = main(argv)
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("case", CLI_CASES, ids=[c.id for c in CLI_CASES])
def test_cli_answers_bad_input(case: CliCase, files, capsys):
    tally("bad_input_cli")
    argv = case.expand(files)
    code, out, err = run_in_process(argv, capsys)
    problem = verdict(case, code, out, err)
    assert not problem, f"sandbox {' '.join(argv)}: {problem}"
    tally("bad_input_cli_ok")


def test_matrix_covers_every_command():
    """Each sub-command of docs/contract.md has at least two bad inputs."""
    commands = [c.argv[0] for c in CLI_CASES]
    for name in (
        "robots",
        "show",
        "fk",
        "ik",
        "urdf",
        "compare",
        "plot",
        "traj",
        "lesson",
        "grade",
        "import-matlab",
        "import-urdf",
        "bench",
    ):
        assert commands.count(name) >= 2, name


def _subprocess(argv: list[str]) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    return subprocess.run(
        [sys.executable, "-m", "sandbox", *argv],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
        env=env,
        check=False,
    )


SUBPROCESS_IDS = (
    "show-png",
    "compare-urdf-png",  # PyBullet imported: its build-time banner must not show
    "fk-too-few",
    "traj-nan",
    "urdf-out-under-file",
    "grade-syntax-error",
    "ik-unreachable",
    "import-urdf-floating",
)


@pytest.mark.parametrize("case_id", SUBPROCESS_IDS)
def test_real_process_one_line_no_traceback(case_id: str, files):
    tally("bad_input_cli")
    case = next(c for c in CLI_CASES if c.id == case_id)
    argv = case.expand(files)
    proc = _subprocess(argv)
    problem = verdict(case, proc.returncode, proc.stdout, proc.stderr)
    assert not problem, f"sandbox {' '.join(argv)}: {problem}"
    tally("bad_input_cli_ok")


@pytest.mark.slow  # a fresh interpreter; test_contract.py's twin runs by default
def test_debug_shows_the_traceback(files):
    proc = _subprocess(["--debug", "show", str(files["png"])])
    assert proc.returncode != 0
    assert "Traceback" in proc.stderr
    assert "TableError" in proc.stderr


def test_pybullet_ik_prints_no_banner():
    """A verdict run through PyBullet: stdout has the verdict, stderr stays empty."""
    proc = _subprocess(
        ["ik", "ur5", "--xyz", "5", "0", "0", "--rpy", "0", "0", "0", "--method",
         "pybullet"]
    )  # fmt: skip
    assert proc.returncode == 1
    assert proc.stderr == "", proc.stderr
