"""No code path sets Ruckig's intermediate waypoints or opens a network socket.

Ruckig's PyPI wheel sends a problem with ``intermediate_positions`` (a Ruckig
Pro feature) over plain HTTP to a cloud service.  Two proofs:

* a scan of the syntax trees of every module in ``sandbox/``: no attribute,
  keyword or string naming a waypoint or per-section field of Ruckig's input,
  and no import of a networking module (the scanner is shown to catch both);
* the Ruckig baseline and ``sandbox traj --baseline ruckig`` (which runs the
  side-by-side comparison) run in a child process whose Python socket calls raise
  (an audit hook) and, where the machine allows, under ``strace`` (no
  ``AF_INET``/``AF_INET6`` socket is created, in Ruckig's C++ code either)
  or in a fresh network namespace with no network at all.
"""

from __future__ import annotations

import ast
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

# Ruckig is the optional "jerk" extra of the package but part of the test
# extra: without it this file fails, as tests/test_test_extra.py says.
import ruckig  # noqa: F401  (imported for the failure, not used)

ROOT = Path(__file__).resolve().parents[2]
#: Fields of ruckig.InputParameter that describe intermediate waypoints.
FORBIDDEN = {
    "intermediate_positions",
    "per_section_max_velocity",
    "per_section_max_acceleration",
    "per_section_max_jerk",
    "per_section_min_velocity",
    "per_section_min_acceleration",
    "per_section_max_position",
    "per_section_min_position",
    "per_section_minimum_duration",
}
#: Modules through which Python code reaches the network.
NETWORK_MODULES = {"socket", "http", "urllib", "requests", "httpx", "ssl", "ftplib"}


def offences(source: str) -> list[str]:
    """Every use of a forbidden name or networking import in the source."""
    found = []
    for node in ast.walk(ast.parse(source)):
        names: list[str] = []
        if isinstance(node, ast.Attribute):
            names = [node.attr]
        elif isinstance(node, ast.keyword) and node.arg:
            names = [node.arg]
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            names = [w.strip("'\"`.,()") for w in node.value.split()]
            if len(names) > 1:  # a docstring or message may name the trap
                names = [node.value.strip()]
        elif isinstance(node, ast.Import):
            found += [
                f"import {a.name}"
                for a in node.names
                if a.name.split(".")[0] in NETWORK_MODULES
            ]
        elif isinstance(node, ast.ImportFrom) and node.module:
            if node.module.split(".")[0] in NETWORK_MODULES:
                found.append(f"from {node.module} import")
        found += [f"{n} (line {node.lineno})" for n in names if n in FORBIDDEN]
    return found


def test_the_scanner_catches_waypoints_and_sockets() -> None:
    bad = textwrap.dedent(
        """
        import socket
        from urllib import request
        inp.intermediate_positions = [[0.0]]
        setattr(inp, "per_section_max_jerk", [1.0])
        make(intermediate_positions=[1])
        """
    )
    assert len(offences(bad)) == 5, offences(bad)
    prose = '"""Never set intermediate_positions: a cloud call."""\n'
    assert offences(prose) == []


def test_no_module_in_sandbox_sets_waypoints_or_imports_networking() -> None:
    files = sorted((ROOT / "sandbox").rglob("*.py"))
    assert len(files) > 40
    found = {
        str(f.relative_to(ROOT)): hits
        for f in files
        if (hits := offences(f.read_text(encoding="utf-8")))
    }
    assert found == {}


CHILD = """
import sys

def refuse(event, args):
    if event in ("socket.connect", "socket.getaddrinfo", "socket.gethostbyname",
                 "socket.__new__", "urllib.Request", "http.client.connect"):
        raise RuntimeError(f"network call attempted: {event} {args!r}")

sys.addaudithook(refuse)
import numpy as np
import sandbox
from sandbox import trajectory as tr
from sandbox.cli import main

panda = sandbox.load_robot("panda")
wp = np.array([[0, 0, 0, -1.5, 0, 1.5, 0], [0.8, -0.4, 0.3, -2.0, 0.5, 2.0, 0.4],
               [-0.5, 0.3, -0.2, -1.0, -0.4, 1.2, -0.3]])
b = tr.ruckig_stops(panda, wp)
path = sys.argv[1]
with open(path, "w") as fh:
    fh.write("q1,q2,q3,q4,q5,q6,q7\\n")
    fh.writelines(",".join(map(repr, map(float, row))) + "\\n" for row in wp)
rc = main(["traj", "panda", path, "--baseline", "ruckig"])
print(f"OK {b.duration:.6f} rc={rc}")
"""


def _run(prefix: list[str], tmp_path: Path) -> str:
    out = subprocess.run(
        [*prefix, sys.executable, "-c", CHILD, str(tmp_path / "wp.csv")],
        capture_output=True,
        text=True,
        timeout=240,
        cwd=ROOT,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    line = [x for x in out.stdout.splitlines() if x.startswith("OK ")]
    assert line and line[0].endswith("rc=0"), out.stdout[-2000:]
    return line[0]


def test_ruckig_paths_run_with_python_sockets_refused(tmp_path) -> None:
    """The audit hook alone: one child process (the default run's check)."""
    _run([], tmp_path)


@pytest.mark.slow  # two or three more child processes (4-13 s in all)
def test_ruckig_paths_run_with_the_network_refused(tmp_path) -> None:
    plain = _run([], tmp_path)
    if shutil.which("strace"):
        log = tmp_path / "strace.log"
        probe = subprocess.run(
            ["strace", "-o", str(log), "true"], capture_output=True, timeout=30
        )
        if probe.returncode == 0:
            # The trace sees a socket when there is one (a control) ...
            subprocess.run(
                ["strace", "-f", "-e", "trace=socket", "-o", str(log),
                 sys.executable, "-c", "import socket; socket.socket().close()"],
                check=True, timeout=60,
            )  # fmt: skip
            assert "AF_INET" in log.read_text()
            # ... and none in the Ruckig paths.
            traced = _run(
                ["strace", "-f", "-e", "trace=socket,connect", "-o", str(log)],
                tmp_path,
            )
            assert traced == plain
            calls = log.read_text()
            assert "AF_INET" not in calls, calls[-2000:]  # AF_INET6 too
    if shutil.which("unshare"):
        probe = subprocess.run(["unshare", "-rn", "true"], capture_output=True)
        if probe.returncode == 0:  # a namespace without any network
            assert _run(["unshare", "-rn"], tmp_path) == plain
