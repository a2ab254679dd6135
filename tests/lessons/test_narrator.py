"""The Narrator, the lesson registry, the runner, the index and ``sandbox lesson``."""

from __future__ import annotations

import io
import json
import textwrap
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

from sandbox import lesson
from sandbox.cli import main as cli_main
from sandbox.errors import SandboxError
from sandbox.lesson import Narrator, parse_docstring


def _narrator(tmp_path: Path, **kw) -> tuple[Narrator, io.StringIO]:
    stream = io.StringIO()
    return Narrator(
        tmp_path / "l99_demo", lesson="l99_demo", stream=stream, **kw
    ), stream


def test_check_records_and_never_raises(tmp_path: Path) -> None:
    nr, stream = _narrator(tmp_path)
    nr.step("first")
    assert nr.check(True, "true holds") is True
    assert nr.check(np.array([1.0, 2.0]) > 0, "arrays: all must hold") is True
    assert nr.check(False, "false fails") is False
    assert nr.check(np.array([1.0, np.nan]) > 0, "one element fails") is False
    assert (nr.passed, nr.failed) == (2, 2)
    assert nr.finish() == 1
    text = stream.getvalue()
    assert "Step 1. first" in text and "FAILED: false fails" in text
    summary = json.loads((tmp_path / "l99_demo" / "summary.json").read_text())
    assert summary["checks_passed"] == 2 and summary["checks_total"] == 4
    assert summary["checks"][0] == {"claim": "true holds", "passed": True, "step": 1}


def test_all_claims_holding_exits_0(tmp_path: Path) -> None:
    nr, _ = _narrator(tmp_path)
    nr.check(1 + 1 == 2, "arithmetic")
    assert nr.finish() == 0


def test_quiet_prints_only_failures_and_the_verdict(tmp_path: Path) -> None:
    nr, stream = _narrator(tmp_path, quiet=True)
    nr.step("a step")
    nr.say("a paragraph")
    nr.show_value("x", 1.0, "m")
    nr.check(True, "fine")
    nr.check(False, "broken")
    nr.finish()
    lines = stream.getvalue().strip().splitlines()
    assert len(lines) == 2 and "broken" in lines[0] and "1/2 checks" in lines[1]
    transcript = (tmp_path / "l99_demo" / "transcript.txt").read_text()
    assert "a paragraph" in transcript  # the transcript keeps everything


def test_show_value_rounds_with_units(tmp_path: Path) -> None:
    nr, _ = _narrator(tmp_path)
    assert nr.show_value("err", 0.000123456, "m") == "  err = 0.0001235 m"
    assert nr.show_value("p", [1.0, -1e-17, 2.5], "m") == "  p = [1, 0, 2.5] m"
    text = nr.show_value("T", np.eye(4), "m")
    assert text.startswith("  T [m] =\n") and text.count("\n") == 4
    assert nr.show_value("n", np.int64(7)) == "  n = 7"


def test_say_wraps_and_block_keeps_layout(tmp_path: Path) -> None:
    nr, stream = _narrator(tmp_path)
    nr.say("word " * 60)
    nr.block("[ a  b ]\n[ c  d ]")
    lines = stream.getvalue().splitlines()
    assert max(len(line) for line in lines) <= lesson.WIDTH
    assert "    [ a  b ]" in lines and "    [ c  d ]" in lines


def test_save_writes_png_and_records_it(tmp_path: Path) -> None:
    nr, _ = _narrator(tmp_path)
    nr.step("draw")
    fig = Figure(figsize=(2, 2))
    fig.add_subplot().plot([0, 1], [0, 1])
    path = nr.save(fig, "line.png", caption="a line")
    assert path == tmp_path / "l99_demo" / "line.png"
    assert path.read_bytes()[:4] == b"\x89PNG"
    assert nr.images == [{"file": "line.png", "caption": "a line", "step": 1}]
    again = nr.save(path, "line.png")  # a file already written is only recorded
    assert again == path and nr.files == ["line.png"]
    assert not list((tmp_path / "l99_demo").glob(".*.tmp"))
    with pytest.raises(SandboxError, match="plain names"):
        nr.save(fig, "../escape.png")


def test_parse_docstring() -> None:
    doc = textwrap.dedent(
        """Lesson 4: Closed-form IK.

        Learning goals
        --------------
        1. one
        2. two, which goes
           on a second line
        3. three

        MATLAB habit being unlearned
        ----------------------------
        Calling ikine for
        everything.
        """
    )
    parsed = parse_docstring(doc)
    assert parsed["title"] == "Closed-form IK"
    assert parsed["goals"] == ["one", "two, which goes on a second line", "three"]
    assert parsed["habit"] == "Calling ikine for everything."


def test_select() -> None:
    infos = lesson.discover()
    assert [i.number for i in lesson.select("1", infos)] == [1]
    assert lesson.select("l01_units", infos)[0].number == 1
    assert lesson.select("all", infos) == infos
    with pytest.raises(SandboxError, match="no lesson '99'; available: 1"):
        lesson.select("99", infos)


def _fake_package(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> str:
    pkg = tmp_path / "fake_lessons"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    good = (
        '"""Lesson 1: Good.\n\nLearning goals\n--------------\n1. a\n"""\n'
        "from sandbox.lesson import Narrator\n\n\n"
        "def main(argv=None):\n"
        "    nr = Narrator.from_argv(argv, __file__, __doc__)\n"
        '    nr.check(True, "holds")\n'
        "    return nr.finish()\n"
    )
    bad = good.replace("Good", "Bad").replace("check(True", "check(False")
    boom = (
        '"""Lesson 3: Boom."""\n\n\n'
        'def main(argv=None):\n    raise RuntimeError("kaboom")\n'
    )
    (pkg / "l01_good.py").write_text(good)
    (pkg / "l02_bad.py").write_text(bad)
    (pkg / "l03_boom.py").write_text(boom)
    (pkg / "helper.py").write_text("")  # not a lesson: ignored
    monkeypatch.syspath_prepend(str(tmp_path))
    return "fake_lessons"


def test_package_folders_finds_the_package_without_importing_it(
    tmp_path, monkeypatch
) -> None:
    import sys

    name = _fake_package(tmp_path, monkeypatch)
    assert lesson.package_folders(name) == [str(tmp_path / name)]
    assert name not in sys.modules
    for missing in ("no_such_lessons_pkg", "json.decoder"):  # absent; not a package
        with pytest.raises(
            SandboxError,
            match=rf"the lessons package '{missing}' is not installed; reinstall",
        ):
            lesson.package_folders(missing)


def test_runner_reports_failures_and_errors(tmp_path, monkeypatch, capsys) -> None:
    infos = lesson.discover(_fake_package(tmp_path, monkeypatch))
    assert [(i.number, i.title) for i in infos] == [
        (1, "Good"),
        (2, "Bad"),
        (3, "Boom"),
    ]
    runs = lesson.run_lessons(infos, tmp_path / "out", quiet=True)
    assert [r.exit_code for r in runs] == [0, 1, 1]
    assert runs[2].error == "RuntimeError: kaboom"
    captured = capsys.readouterr()
    assert "kaboom" in captured.err and "[1/3] lesson 1: Good" in captured.out
    table = lesson.format_table(runs)
    assert "2 lesson(s) failed" in table and " 1/1 " in table and " 0/1 " in table
    md, html = lesson.write_index(tmp_path / "out", infos)
    assert "## Lesson 2: Bad" in md.read_text() and "[FAIL] holds" in md.read_text()
    assert "Boom" in html.read_text() and "Not run yet" not in md.read_text()[:40]


def test_cli_lesson_runs_and_writes_the_index(tmp_path: Path, capsys) -> None:
    out = tmp_path / "site"
    code = cli_main(["lesson", "1", "--out", str(out), "--quick", "--quiet"])
    printed = capsys.readouterr().out
    assert code == 0, printed
    assert "[1/1] lesson 1:" in printed and "total" in printed
    html = (out / "index.html").read_text()
    summary = json.loads((out / "l01_units" / "summary.json").read_text())
    for image in summary["images"]:
        assert f'src="l01_units/{image["file"]}"' in html  # relative, inline
        assert (out / "l01_units" / image["file"]).is_file()
    md = (out / "index.md").read_text()
    assert "## Lesson 1: Radians everywhere" in md
    # the handout of the lessons asked for: no stubs for the others
    assert "Not run yet" not in md and "## Lesson 2" not in md


def test_cli_lesson_bad_input_exits_2(tmp_path: Path, capsys) -> None:
    assert cli_main(["lesson", "99", "--out", str(tmp_path)]) == 2
    assert "no lesson '99'" in capsys.readouterr().err


def test_cli_lesson_list(capsys) -> None:
    assert cli_main(["lesson", "--list"]) == 0
    assert "Radians everywhere" in capsys.readouterr().out


def test_a_lesson_runs_as_a_file_too(tmp_path: Path) -> None:
    import subprocess
    import sys

    import lessons

    script = Path(lessons.__file__).parent / "l01_units.py"
    out = tmp_path / "by_path"
    proc = subprocess.run(
        [sys.executable, "-W", "error", str(script), "--out", str(out), "--quick"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "Step 1. " in proc.stdout and (out / "summary.json").is_file()


def test_index_renders_docstring_literals(tmp_path: Path) -> None:
    info = lesson.LessonInfo(
        number=1,
        slug="l01_x",
        module="x",
        title="T",
        goals=("use ``int()`` with care",),
        habit="``deg2rad`` everywhere",
    )
    md, html = lesson.write_index(tmp_path, [info])
    assert "- use `int()` with care" in md.read_text()
    assert "<code>deg2rad</code> everywhere" in html.read_text()
    assert "Not run yet" in md.read_text()
