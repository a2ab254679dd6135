"""Resources and files: PyBullet clients released, writes atomic, paths contained,
student files untouched.

Faults are injected with ``monkeypatch``: a ``KeyboardInterrupt`` or an
``OSError`` in the middle of writing a file's bytes, or inside a PyBullet call.
After each, the folder must hold either the complete old file or nothing (no
stub, no ``.tmp`` left behind), and every PyBullet client opened must be
disconnected.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np
import pybullet as pb
import pytest

import sandbox
from sandbox import _io
from sandbox.errors import SandboxError

UR5 = sandbox.load_robot("ur5")
PANDA = sandbox.load_robot("panda")


# -- PyBullet clients -----------------------------------------------------------------
@pytest.fixture
def clients(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """Every client id ``pybullet.connect`` hands out during the test."""
    opened: list[int] = []
    real = pb.connect

    def connect(*args, **kwargs):
        cid = real(*args, **kwargs)
        opened.append(cid)
        return cid

    monkeypatch.setattr(pb, "connect", connect)
    yield opened
    for cid in opened:  # leave no client behind even when the test failed
        if pb.isConnected(physicsClientId=cid):
            pb.disconnect(physicsClientId=cid)


def leaked(opened: list[int]) -> list[int]:
    return [cid for cid in opened if pb.isConnected(physicsClientId=cid)]


@pytest.mark.parametrize("error", [ValueError, KeyboardInterrupt])
def test_bullet_arm_released_when_the_body_raises(clients, error):
    from sandbox.bullet import BulletArm

    with pytest.raises(error):
        with BulletArm(UR5, visuals=False) as arm:
            assert arm.client is not None
            raise error("stop")
    assert len(clients) == 1 and leaked(clients) == []


@pytest.mark.parametrize("error", [RuntimeError, KeyboardInterrupt])
def test_bullet_arm_released_when_loading_fails(clients, monkeypatch, error):
    from sandbox.bullet import BulletArm

    def load(*args, **kwargs):
        raise error("interrupted while loading")

    monkeypatch.setattr(pb, "loadURDF", load)
    with pytest.raises(error):
        BulletArm(UR5, visuals=False)
    assert len(clients) == 1 and leaked(clients) == []


def test_bullet_arm_released_on_a_bad_urdf(clients, tmp_path):
    from sandbox.bullet import BulletArm
    from sandbox.errors import BulletError

    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'>", encoding="utf-8")
    with pytest.raises(BulletError):
        BulletArm.from_urdf(bad)
    assert leaked(clients) == []


def test_compare_releases_its_client_when_interrupted(clients, monkeypatch):
    from sandbox import compare

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(pb, "getLinkState", interrupted)
    monkeypatch.setattr(pb, "getLinkStates", interrupted)
    with pytest.raises(KeyboardInterrupt):
        compare.fk_vs_bullet(UR5, samples=3, rng=0)
    assert clients and leaked(clients) == []


def test_public_bullet_users_release_their_clients(clients):
    """compare, PyBullet IK and trajectory replay: every client closed after."""
    from sandbox import compare, trajectory
    from sandbox.bullet import BulletArm
    from sandbox.ik.pybullet_ik import bullet_ik

    compare.fk_vs_bullet(UR5, samples=3, rng=0)
    with BulletArm(UR5, visuals=False) as arm:
        bullet_ik(arm, UR5.fkine(np.full(6, 0.3)))
    wp = np.array(
        [[0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0], [0.3, 0.2, 0, -1.3, 0, 1.7, 0.2]]
    )
    trajectory.replay(PANDA, trajectory.plan(PANDA, wp))
    assert len(clients) >= 3 and leaked(clients) == []


# -- atomic writes ------------------------------------------------------------------
class _Interrupting:
    """A file object that writes half of the bytes, then raises ``error``."""

    def __init__(self, fh, error):
        self.fh, self.error = fh, error

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.fh.close()

    def write(self, data):
        self.fh.write(data[: len(data) // 2])
        self.fh.flush()
        raise self.error


@pytest.fixture(params=[KeyboardInterrupt, OSError])
def interrupt_writes(request, monkeypatch):
    """Make every atomic write fail half-way through its bytes."""
    error = request.param
    real = os.fdopen

    def fdopen(fd, *args, **kwargs):
        return _Interrupting(real(fd, *args, **kwargs), error("disk pulled"))

    monkeypatch.setattr(_io.os, "fdopen", fdopen)
    return KeyboardInterrupt if error is KeyboardInterrupt else SandboxError


def _writers(folder: Path):
    """(name, file it writes, call) for every kind of output the sandbox writes."""
    from sandbox import plot, tables, trajectory

    t = np.linspace(0.0, 1.0, 5)
    q = np.zeros((5, 7))
    return [
        ("plot.robot png", folder / "arm.png",
         lambda p: plot.robot(UR5, np.zeros(6), path=p)),
        ("plot.trajectory png", folder / "traj.png",
         lambda p: plot.trajectory(t, q, q, q, path=p)),
        ("trajectory.write_csv", folder / "traj.csv",
         lambda p: trajectory.write_csv(p, PANDA, t, q, q, q)),
        ("tables.save toml", folder / "arm.toml", lambda p: tables.save(UR5, p)),
        ("animation gif", folder / "anim.gif",
         lambda p: plot.animation(UR5, np.zeros((2, 6)), path=p)),
    ]  # fmt: skip


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


@pytest.mark.parametrize("which", range(5))
def test_interrupted_write_leaves_no_partial_file(tmp_path, interrupt_writes, which):
    name, target, call = _writers(tmp_path)[which]
    with pytest.raises(interrupt_writes):
        call(target)
    assert not target.exists(), f"{name}: a partial {target.name} was left"
    assert _leftovers(tmp_path) == [], name


@pytest.mark.parametrize("which", [0, 2, 3, 4])  # 1 renders like 0, only slower
def test_interrupted_overwrite_keeps_the_old_file(tmp_path, monkeypatch, which):
    name, target, call = _writers(tmp_path)[which]
    call(target)  # a complete file first
    before = target.read_bytes()
    real = os.fdopen
    monkeypatch.setattr(
        _io.os,
        "fdopen",
        lambda fd, *a, **k: _Interrupting(real(fd, *a, **k), KeyboardInterrupt()),
    )
    with pytest.raises(KeyboardInterrupt):
        call(target)
    assert target.read_bytes() == before, name
    assert _leftovers(tmp_path) == [], name


def test_interrupted_lesson_all_leaves_no_half_written_file(
    tmp_path, monkeypatch, capsys
):
    """Ctrl-C in the 4th file of ``sandbox lesson all``: exit 130, whole files."""
    from PIL import Image

    from sandbox.cli import main

    real = os.fdopen
    calls = {"n": 0}

    def fdopen(fd, *args, **kwargs):
        calls["n"] += 1
        fh = real(fd, *args, **kwargs)
        return _Interrupting(fh, KeyboardInterrupt()) if calls["n"] == 4 else fh

    monkeypatch.setattr(_io.os, "fdopen", fdopen)
    out = tmp_path / "out"
    code = main(["lesson", "all", "--quick", "--quiet", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 130 and "interrupted" in err
    # after the interrupted write, only the index of what finished: 2 files
    assert calls["n"] == 4 + 2 and (out / "index.html").is_file()
    files = [p for p in out.rglob("*") if p.is_file()]
    assert not [p for p in files if p.name.endswith(".tmp")]
    for p in files:  # every file there is whole
        if p.suffix == ".png":
            with Image.open(p) as im:
                im.verify()
        elif p.suffix == ".json":
            json.loads(p.read_text(encoding="utf-8"))
        elif p.suffix == ".html":  # plotly's pages end without a newline
            assert p.read_text(encoding="utf-8").rstrip().endswith("</html>"), p
        elif p.suffix != ".js":
            assert p.read_text(encoding="utf-8").endswith("\n"), p


# -- output paths stay in their folder ----------------------------------------------
@pytest.mark.parametrize(
    "name",
    ["../escape.png", "../../escape.png", "/tmp/escape.png", "sub/../../escape.png"],
)
def test_lesson_file_names_cannot_escape_the_folder(tmp_path, name):
    from sandbox.lesson import Narrator

    nr = Narrator(lesson="l99_test", out_dir=tmp_path / "lesson", quiet=True)
    with pytest.raises(SandboxError, match="plain names"):
        nr.path(name)
    with pytest.raises(SandboxError, match="plain names"):
        nr.write_text(name, "x\n")
    assert not (tmp_path / "escape.png").exists()


@pytest.mark.parametrize("name", ["..", "", "."])  # found here, fixed in lesson.py
def test_lesson_file_name_dotdot_is_refused(tmp_path, name):
    from sandbox.lesson import Narrator

    nr = Narrator(lesson="l99_test", out_dir=tmp_path / "lesson", quiet=True)
    with pytest.raises(SandboxError):
        nr.path(name)


# -- the grader reads student files, never writes them --------------------------------
RIGHT = Path(__file__).resolve().parents[1] / "grading"


def _digest(folder: Path) -> dict[str, str]:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def test_grader_never_modifies_student_files(tmp_path):
    import shutil

    from sandbox.grading import grade

    folder = tmp_path / "students"
    shutil.copytree(RIGHT / "right", folder / "right")
    shutil.copytree(RIGHT / "wrong", folder / "wrong")
    before = _digest(folder)
    stats = {p: p.stat().st_mtime_ns for p in folder.rglob("*.py")}
    graded = 0
    for p in (
        sorted((folder / "right").glob("link-sdh*.py"))
        + sorted((folder / "wrong" / "link-sdh").glob("*.py"))[:3]
    ):
        grade("link-sdh", p)
        graded += 1
    assert graded >= 2
    assert _digest(folder) == before
    assert {p: p.stat().st_mtime_ns for p in folder.rglob("*.py")} == stats
    assert not list(folder.rglob("__pycache__")), (
        "bytecode written next to a student file"
    )


def test_folder_outputs_stay_inside_the_folder(tmp_path, capsys):
    """urdf --all and a graded folder write only inside the folder they were given."""
    import shutil

    from sandbox.cli import main

    students = tmp_path / "class"
    students.mkdir()
    shutil.copy(RIGHT / "right" / "link-sdh.py", students / "ana.py")
    shutil.copy(RIGHT / "right" / "link-sdh.py", students / "ben.py")
    before = {p for p in tmp_path.parent.rglob("*") if p.is_file()}
    hashes = _digest(students)
    assert main(["urdf", "--all", "-o", str(tmp_path / "urdf")]) == 0
    assert main(["grade", "link-sdh", str(students)]) == 0
    capsys.readouterr()
    new = {p for p in tmp_path.parent.rglob("*") if p.is_file()} - before
    assert new and all(
        p.is_relative_to(tmp_path / "urdf") or p.is_relative_to(students) for p in new
    ), sorted(map(str, new))
    assert {p.suffix for p in new} <= {".urdf", ".csv"}
    # folder grading adds its CSV and leaves every submission as it was
    assert {k: v for k, v in _digest(students).items() if k.endswith(".py")} == hashes
