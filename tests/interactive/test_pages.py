"""Offline plotly pages: plot --html, traj --html, the lesson index's views."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import sandbox
import sandbox.plot
from sandbox.cli import main
from sandbox.lesson import LessonInfo, Narrator, write_index
from tests.interactive._pages import external, figure_of, loaded_urls

#: [m] pages round coordinates to 10 um (sandbox/interactive/_page.py).
PAGE_ATOL_M = 0.5e-5 + 1e-12

Q = [0.3, -1.2, 1.4, -0.6, 1.57, 0.0]

_PLOTLY = ("plotly", "plotly.graph_objects", "plotly.io", "plotly.offline")


def _self_contained(page: Path) -> None:
    urls, inline = loaded_urls(page)
    assert urls == [], f"{page.name} loads {urls}"
    assert inline >= 2  # plotly.js itself and the figure
    assert page.stat().st_size > 3_000_000  # plotly.js is inlined


def test_plot_html_is_the_arm_with_its_frames(tmp_path, capsys):
    page = tmp_path / "arm.html"
    assert main(["plot", "ur5", *map(str, Q), "--html", str(page)]) == 0
    assert capsys.readouterr().out.strip() == str(page)
    _self_contained(page)
    fig = figure_of(page)
    skeleton, *axes = fig["data"]
    robot = sandbox.load_robot("ur5")
    want = np.concatenate([robot.fkine_all(Q), robot.fkine(Q)[None]])[:, :3, 3]
    got = np.array([skeleton["x"], skeleton["y"], skeleton["z"]]).T
    np.testing.assert_allclose(got, want, rtol=0, atol=PAGE_ATOL_M)
    assert [a["name"] for a in axes] == ["x axes", "y axes", "z axes"]
    assert "frame 3" in skeleton["text"][3] and "xyz = " in skeleton["text"][3]
    assert fig["layout"]["scene"]["aspectmode"] == "cube"
    assert fig["config"]["displaylogo"] is False


def test_plot_html_slides_over_every_ik_solution(tmp_path, capsys):
    page = tmp_path / "ik.html"
    argv = ["plot", "ur5", "--solutions", "--xyz", "0.4", "0.2", "0.3", "--rpy",
            "180", "0", "0", "--deg", "--html", str(page)]  # fmt: skip
    assert main(argv) == 0
    fig = figure_of(page)
    robot = sandbox.load_robot("ur5")
    steps = fig["layout"]["sliders"][0]["steps"]
    assert len(steps) == len(fig["frames"]) == 8
    target = sandbox.tables.pose_from_xyz_rpy([0.4, 0.2, 0.3], [np.pi, 0, 0])
    for frame in fig["frames"]:
        tool = [frame["data"][0][k][-1] for k in "xyz"]
        np.testing.assert_allclose(tool, target[:3, 3], rtol=0, atol=PAGE_ATOL_M)
    assert (
        steps[0]["label"]
        == sandbox.plot.branch_labels(robot, sandbox.ik.analytic(robot, target))[0]
    )


def test_traj_html_has_a_time_slider_and_play(tmp_path, capsys):
    wp = tmp_path / "wp.csv"
    wp.write_text("q1,q2,q3,q4,q5,q6\n0,0,0,0,0,0\n1,-1,1,0,1,0\n")
    page = tmp_path / "traj.html"
    argv = ["traj", "ur5", str(wp), "--vmax", "1", "--amax", "2", "--html", str(page)]
    assert main(argv) == 0
    _self_contained(page)
    fig = figure_of(page)
    labels = [s["label"] for s in fig["layout"]["sliders"][0]["steps"]]
    assert labels[0] == "t = 0.00 s" and 2 <= len(labels) <= 200
    duration = float(labels[-1].split()[2])
    assert duration > 1.0
    buttons = fig["layout"]["updatemenus"][0]["buttons"]
    assert [b["label"] for b in buttons] == ["play", "pause"]
    # Real time: the frames' durations add up to the trajectory's.
    per_frame = buttons[0]["args"][1]["frame"]["duration"]
    assert per_frame * (len(labels) - 1) == pytest.approx(1000 * duration, rel=0.02)
    assert fig["data"][-1]["name"] == "tool path"


def test_shared_plotly_js_page_points_at_the_file(tmp_path):
    view = sandbox.interactive
    robot = sandbox.load_robot("puma560")
    js = view.write_plotly_js(tmp_path)
    page = view.arm_page(robot, np.zeros(6), tmp_path / "a" / "p.html",
                         plotly_js="../plotly.min.js")  # fmt: skip
    urls, _ = loaded_urls(page)
    assert urls == ["../plotly.min.js"] and (page.parent / urls[0]).resolve() == js
    assert page.stat().st_size < 200_000


def test_lesson_index_links_an_interactive_view(tmp_path):
    nr = Narrator(tmp_path / "l99_demo", lesson="l99_demo", quiet=True)
    nr.step("frames")
    robot = sandbox.load_robot("puma560")
    nr.save(sandbox.plot.conventions(robot, np.zeros(6)), "frames.png")
    nr.save(sandbox.plot.trajectory(
        np.linspace(0, 1, 5), np.zeros((5, 6)), np.zeros((5, 6)), np.zeros((5, 6))
    ), "curves.png")  # fmt: skip
    frames, curves = nr.images
    assert frames["interactive"] == "frames.html" and "interactive" not in curves
    assert (tmp_path / "l99_demo" / "frames.png").is_file()  # the PNG stays
    assert not (tmp_path / "plotly.min.js").exists()  # the index writes it
    nr.finish()
    info = LessonInfo(99, "l99_demo", "lessons.l99_demo", "Demo", (), "")
    _, index = write_index(tmp_path, [info])
    assert 'href="l99_demo/frames.html">interactive 3D view</a>' in index.read_text()
    assert (tmp_path / "plotly.min.js").stat().st_size > 3_000_000
    fig = figure_of(tmp_path / "l99_demo" / "frames.html")
    assert len(fig["layout"]["sliders"][0]["steps"]) == 2  # SDH, MDH panels
    assert "standard" in fig["layout"]["sliders"][0]["steps"][0]["label"]


def test_without_plotly_the_commands_say_which_extra(tmp_path, capsys, monkeypatch):
    for name in _PLOTLY:
        monkeypatch.setitem(sys.modules, name, None)
    page = tmp_path / "arm.html"
    assert main(["plot", "ur5", *map(str, Q), "--html", str(page)]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and not page.exists()
    assert 'pip install "dh-sandbox[interactive]"' in err
    wp = tmp_path / "wp.csv"
    wp.write_text("q1,q2,q3,q4,q5,q6\n0,0,0,0,0,0\n1,-1,1,0,1,0\n")
    argv = ["traj", "ur5", str(wp), "--vmax", "1", "--html", str(tmp_path / "t.html")]
    assert main(argv) == 2
    assert "dh-sandbox[interactive]" in capsys.readouterr().err
    # The lesson keeps its PNG and simply has no view.
    nr = Narrator(tmp_path / "l99_demo", lesson="l99_demo", quiet=True)
    nr.save(sandbox.plot.robot(sandbox.load_robot("ur5"), Q), "arm.png")
    assert "interactive" not in nr.images[0]
    assert sorted(p.name for p in (tmp_path / "l99_demo").iterdir()) == ["arm.png"]


def test_the_checker_finds_an_external_source(tmp_path):
    page = tmp_path / "bad.html"
    page.write_text(
        '<html><script src="https://cdn.plot.ly/plotly-2.js"></script>'
        '<link rel="stylesheet" href="//fonts.example/x.css">'
        '<img src="local.png"></html>'
    )
    urls, _ = loaded_urls(page)
    assert external(urls) == [
        "https://cdn.plot.ly/plotly-2.js",
        "//fonts.example/x.css",
    ]


def test_video_writes_a_gif_at_real_time(tmp_path, capsys):
    from PIL import Image

    robot = sandbox.load_robot("ur5")
    t = np.linspace(0.0, 1.0, 101)
    q = np.outer(t, Q)
    path = sandbox.interactive.video(robot, t, q, tmp_path / "m.gif", width=160,
                                     height=120)  # fmt: skip
    with Image.open(path) as gif:
        assert gif.n_frames == 11  # 1 s at 10 frames a second, both ends
        delays, first = [], np.asarray(gif.convert("RGB"))
        for k in range(gif.n_frames):
            gif.seek(k)
            delays.append(gif.info["duration"])
        last = np.asarray(gif.convert("RGB"))
    assert sum(delays[:-1]) == 1000  # real time from the first to the last frame
    assert np.abs(first.astype(int) - last.astype(int)).sum() > 0, (
        "the arm did not move"
    )
