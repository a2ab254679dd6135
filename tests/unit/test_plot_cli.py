"""``sandbox plot``: files written, paths printed, exit codes, one-line errors."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

import sandbox
import sandbox.ik
import sandbox.plot as plot
from sandbox.cli import main
from sandbox.units import rad_from_deg

Q_DEG = ["0", "-90", "90", "0", "90", "0"]


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(["plot", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_plot_writes_the_png_and_prints_its_path(capsys, tmp_path):
    target = tmp_path / "deep" / "ur5.png"
    code, out, err = run(capsys, "ur5", *Q_DEG, "--deg", "-o", str(target))
    assert code == 0, err
    assert out.strip() == str(target)
    ur5 = sandbox.load_robot("ur5")
    q = rad_from_deg([float(v) for v in Q_DEG])
    # the same bytes as the library call: the CLI draws what plot.robot draws
    assert target.read_bytes() == plot.png_bytes(plot.robot(ur5, q))
    with Image.open(target) as im:
        assert im.size == (900, 800)


@pytest.mark.parametrize(
    ("frames", "size"),
    [("sdh", (900, 800)), ("mdh", (900, 800)), ("both", (1500, 780))],
)
def test_plot_frames_choice(capsys, tmp_path, frames, size):
    target = tmp_path / f"{frames}.png"
    code, out, _ = run(
        capsys, "puma560", *Q_DEG, "--deg", "--frames", frames, "-o", str(target)
    )
    assert code == 0 and out.strip() == str(target)
    puma = sandbox.load_robot("puma560")
    q = rad_from_deg([float(v) for v in Q_DEG])
    if frames == "both":
        want = plot.conventions(puma, q)
    else:
        conv = {"sdh": "standard", "mdh": "modified"}[frames]
        want = plot.robot(sandbox.dh.convert(puma, conv), q)
    assert target.read_bytes() == plot.png_bytes(want)
    with Image.open(target) as im:
        assert im.size == size


def test_mdh_and_sdh_pictures_differ(capsys, tmp_path):
    for frames in ("sdh", "mdh"):
        run(
            capsys,
            "puma560",
            *Q_DEG,
            "--deg",
            "--frames",
            frames,
            "-o",
            str(tmp_path / f"{frames}.png"),
        )
    assert (tmp_path / "sdh.png").read_bytes() != (tmp_path / "mdh.png").read_bytes()


def _fake_analytic(solutions):
    calls = []

    def analytic(robot, T):
        calls.append(T)
        return solutions

    return analytic, calls


def test_solutions_gallery(capsys, tmp_path, monkeypatch):
    ur5 = sandbox.load_robot("ur5")
    q = np.array([0.3, -1.2, 1.4, -0.5, 1.2, 0.4])
    fake, calls = _fake_analytic(q[None])
    monkeypatch.setattr(sandbox.ik, "analytic", fake, raising=False)
    target = tmp_path / "ik.png"
    code, out, err = run(
        capsys,
        "ur5",
        "--solutions",
        "--xyz",
        "0.3",
        "0.2",
        "0.4",
        "--rpy",
        "180",
        "0",
        "90",
        "--deg",
        "-o",
        str(target),
    )
    assert code == 0, err
    assert out.strip() == str(target)
    (T,) = calls
    np.testing.assert_allclose(T[:3, 3], [0.3, 0.2, 0.4], atol=0)
    np.testing.assert_allclose(
        T[:3, :3], [[0, 1, 0], [1, 0, 0], [0, 0, -1]], atol=1e-15
    )  # rpy (180, 0, 90) deg, fixed axes
    assert target.read_bytes() == plot.png_bytes(plot.ik_solutions(ur5, T, q[None]))


def test_solutions_unreachable_exits_1(capsys, tmp_path, monkeypatch):
    fake, _ = _fake_analytic(np.zeros((0, 6)))
    monkeypatch.setattr(sandbox.ik, "analytic", fake, raising=False)
    target = tmp_path / "none.png"
    code, out, err = run(
        capsys,
        "ur5",
        "--solutions",
        "--xyz",
        "5",
        "0",
        "0",
        "--rpy",
        "0",
        "0",
        "0",
        "-o",
        str(target),
    )
    assert code == 1
    assert out.strip() == str(target) and target.exists()
    assert "unreachable" in err


def test_solutions_no_closed_form_exits_2(capsys, tmp_path):
    code, _, err = run(
        capsys,
        "panda",
        "--solutions",
        "--xyz",
        "0.3",
        "0",
        "0.5",
        "--rpy",
        "0",
        "0",
        "0",
        "-o",
        str(tmp_path / "p.png"),
    )
    assert code == 2
    assert err.count("\n") == 1 and "no closed-form IK" in err
    assert not (tmp_path / "p.png").exists()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["ur5", "1", "2", "-o", "x.png"], "'UR5' has 6 joints, got 2 values"),
        (["ur5", *Q_DEG, "-o", "x.jpg"], "-o 'x.jpg': expected a .png file name"),
        (["ur5", "--solutions", "-o", "x.png"], "--solutions needs both --xyz"),
        (
            [
                "ur5",
                "1",
                "--solutions",
                "--xyz",
                "0",
                "0",
                "0",
                "--rpy",
                "0",
                "0",
                "0",
                "-o",
                "x.png",
            ],
            "not joint values; got 1 values",
        ),
        (
            [
                "ur5",
                "--solutions",
                "--frames",
                "both",
                "--xyz",
                "0",
                "0",
                "0",
                "--rpy",
                "0",
                "0",
                "0",
                "-o",
                "x.png",
            ],
            "--solutions draws one convention",
        ),
        (
            ["ur5", *Q_DEG, "--xyz", "0", "0", "0", "-o", "x.png"],
            "--xyz/--rpy are for --solutions",
        ),
        (["nosuchrobot", *Q_DEG, "-o", "x.png"], "nosuchrobot"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, tmp_path, monkeypatch, argv, message):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1 and message in err
    assert not list(tmp_path.iterdir())


def test_missing_output_says_what_to_give(capsys):
    # -o is optional since --html FILE.html can stand instead; one of them.
    assert main(["plot", "ur5", *Q_DEG]) == 2
    err = capsys.readouterr().err
    assert "give -o FILE.png (a picture) and/or --html FILE.html" in err


def test_solutions_with_the_real_closed_form(capsys, tmp_path):
    ur5 = sandbox.load_robot("ur5")
    q = np.array([0.3, -1.2, 1.4, -0.5, 1.2, 0.4])
    xyz, rpy = sandbox.tables.xyz_rpy_from_pose(ur5.fkine(q))
    target = tmp_path / "ik.png"
    code, out, err = run(
        capsys,
        "ur5",
        "--solutions",
        "--xyz",
        *map(repr, xyz.tolist()),
        "--rpy",
        *map(repr, rpy.tolist()),
        "-o",
        str(target),
    )
    assert code == 0, err
    assert out.strip() == str(target)
    k = len(sandbox.ik.analytic(ur5, ur5.fkine(q)))
    with Image.open(target) as im:
        assert im.size == ((1600, 890) if k > 4 else (1600, 490))
