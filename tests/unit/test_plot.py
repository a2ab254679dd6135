"""sandbox.plot: the data drawn, the pictures written, and the error messages.

Each figure is checked through its artists (every element carries a gid):
the skeleton's vertices are the origins of ``fkine_all``, the triads are the
rotation columns, limit lines sit at the table's limits, histogram counts are
``numpy.histogram``'s.  PNG bytes are checked for size, content and
repeatability.
"""

from __future__ import annotations

import io
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from matplotlib.figure import Figure
from PIL import Image

import sandbox
import sandbox.plot as plot
from sandbox.dh import condition_number, convert, manipulability, random_q
from sandbox.errors import SandboxError, ShapeError
from sandbox.plot import _labels
from sandbox.plot._data import ERROR_FLOOR

#: Coordinates handed to matplotlib are the float64 arrays we computed;
#: matplotlib keeps them unchanged, so they agree to rounding [m].
DRAWN_ATOL_M = 1e-12

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def lines_by_gid(fig: Figure) -> dict[str, object]:
    out = {}
    for ax in fig.axes:
        for line in ax.lines:
            if line.get_gid():
                out[line.get_gid()] = line
    return out


def xyz(line) -> np.ndarray:
    """Vertices of a 3D line, shape (k, 3)."""
    return np.column_stack(line.get_data_3d()).astype(np.float64)


def png_image(data: bytes) -> Image.Image:
    assert data[:8] == PNG_SIGNATURE
    im = Image.open(io.BytesIO(data))
    im.load()
    return im


def distinct_colours(im: Image.Image) -> int:
    return len(np.unique(np.asarray(im.convert("RGB")).reshape(-1, 3), axis=0))


@pytest.fixture
def ur5() -> sandbox.DHRobot:
    return sandbox.load_robot("ur5")


Q_UR5 = np.array([0.3, -1.2, 1.4, -0.5, 1.2, 0.4])


# -- the arm at q --
def test_skeleton_and_triads_are_fkine_all(builtin_robot, rng):
    q = random_q(builtin_robot, rng)
    fig = plot.robot(builtin_robot, q)
    lines = lines_by_gid(fig)
    frames = builtin_robot.fkine_all(q)
    name = builtin_robot.name
    np.testing.assert_allclose(
        xyz(lines["arm0:skeleton"]),
        frames[:, :3, 3],
        rtol=0,
        atol=DRAWN_ATOL_M,
        err_msg=f"robot={name} q={q}",
    )
    tool = xyz(lines["arm0:tool-link"])
    np.testing.assert_allclose(tool[0], frames[-1, :3, 3], rtol=0, atol=DRAWN_ATOL_M)
    np.testing.assert_allclose(
        tool[1], builtin_robot.fkine(q)[:3, 3], rtol=0, atol=DRAWN_ATOL_M
    )
    for i in range(builtin_robot.n + 1):
        for k, axis in enumerate("xyz"):
            seg = xyz(lines[f"arm0:frame{i}:{axis}"])
            np.testing.assert_allclose(
                seg[0], frames[i, :3, 3], rtol=0, atol=DRAWN_ATOL_M
            )
            direction = (seg[1] - seg[0]) / np.linalg.norm(seg[1] - seg[0])
            np.testing.assert_allclose(
                direction,
                frames[i, :3, k],
                rtol=0,
                atol=1e-9,
                err_msg=f"robot={name} frame {i} axis {axis}",
            )
    # The triads are pytransform3d's Frame artist: x red, y green, z blue.
    assert lines["arm0:frame0:x"].get_color() == "r"
    assert lines["arm0:frame0:z"].get_color() == "b"
    ax = fig.axes[0]
    assert ax.get_xlabel() == "x [m]" and ax.get_zlabel() == "z [m]"
    assert name in ax.get_title() and "deg" in ax.get_title()


def test_equal_3d_scaling(ur5):
    ax = plot.robot(ur5, Q_UR5).axes[0]
    spans = [np.ptp(lim) for lim in (ax.get_xlim(), ax.get_ylim(), ax.get_zlim())]
    np.testing.assert_allclose(spans, spans[0], rtol=1e-12)
    np.testing.assert_allclose(ax.get_box_aspect() / ax.get_box_aspect()[0], 1.0)


def test_frame_labels_title_and_merged_coincident_origins(ur5):
    fig = plot.robot(ur5, Q_UR5)
    texts = {t.get_gid(): t.get_text() for t in fig.axes[0].texts}
    assert texts["arm0:frame0:label"] == "0 base"
    assert texts["arm0:frame3:label"] == "3"
    assert texts["arm0:frame6:label"] == "6 tool"  # UR5 has no tool offset
    title = fig.axes[0].get_title()
    assert "UR5: standard DH (SDH)" in title
    assert "[17.2, -68.8, 80.2, -28.6, 68.8, 22.9] deg" in title
    # Puma 560: SDH frames 4, 5 and 6 share one origin (spherical wrist).
    puma = sandbox.load_robot("puma560")
    fig = plot.robot(puma, np.zeros(6))
    labels = [t.get_text() for t in fig.axes[0].texts if t.get_gid()]
    assert "4,5,6 tool" in labels


def test_tool_and_world_frames_drawn_when_not_identity(rng):
    panda = sandbox.load_robot("panda")
    q = random_q(panda, rng)
    lines = lines_by_gid(plot.robot(panda, q))
    if not np.allclose(panda.tool, np.eye(4)):
        seg = xyz(lines["arm0:tool:z"])
        np.testing.assert_allclose(
            seg[0], panda.fkine(q)[:3, 3], rtol=0, atol=DRAWN_ATOL_M
        )
    base = np.eye(4)
    base[:3, 3] = [0.5, 0.0, 0.2]
    moved = sandbox.DHRobot(panda.links, convention="modified", name="m", base=base)
    lines = lines_by_gid(plot.robot(moved, q))
    np.testing.assert_allclose(xyz(lines["arm0:world:x"])[0], 0.0, atol=0)
    np.testing.assert_allclose(
        xyz(lines["arm0:frame0:x"])[0], [0.5, 0.0, 0.2], rtol=0, atol=DRAWN_ATOL_M
    )


def test_two_configurations_overlaid_with_labels(ur5):
    q_deg = np.array([17.0, -69.0, 80.0, -29.0, 69.0, 23.0])  # degrees, read as rad
    fig = plot.robot(
        ur5, [Q_UR5, q_deg], labels=["radians (right)", "degrees as radians"]
    )
    lines = lines_by_gid(fig)
    for i, q in enumerate((Q_UR5, q_deg)):
        np.testing.assert_allclose(
            xyz(lines[f"arm{i}:skeleton"]),
            ur5.fkine_all(q)[:, :3, 3],
            rtol=0,
            atol=DRAWN_ATOL_M,
        )
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert legend[0].startswith("radians (right): q = [17.2,")
    assert legend[1].startswith("degrees as radians: q = [974.0,")
    assert lines["arm0:skeleton"].get_color() != lines["arm1:skeleton"].get_color()
    # the shared base is labelled once; the second arm's own frames are labelled
    texts = {t.get_gid(): t.get_text() for t in fig.axes[0].texts if t.get_gid()}
    # (frame 1 sits 9 cm above the base: on screen the two share one label)
    assert texts["arm0:frame0:label"] in ("0 base", "0,1 base")
    assert "arm1:frame0:label" not in texts and texts["arm1:frame2:label"] == "2"


def _frame_numbers(label: str) -> list[str]:
    return label.split(" ")[0].split(",")


@pytest.mark.parametrize("name", ["ur5", "puma560", "panda"])
def test_visible_frame_labels_name_every_frame_once_without_overlap(name, rng):
    robot = sandbox.load_robot(name)
    fig = plot.robot(robot, random_q(robot, rng))
    renderer = fig.canvas.get_renderer()
    ax = fig.axes[0]
    shown = [
        t for t in ax.texts
        if t.get_visible() and str(t.get_gid()).endswith(":label")
    ]  # fmt: skip
    numbers = [n for t in shown for n in _frame_numbers(t.get_text()) if n.isdigit()]
    assert sorted(numbers, key=int) == [str(i) for i in range(robot.n + 1)]
    boxes = [_labels._box(ax, t, renderer) for t in shown]
    for i, a in enumerate(boxes):
        for b in boxes[i + 1 :]:
            apart = a[2] <= b[0] or b[2] <= a[0] or a[3] <= b[1] or b[3] <= a[1]
            assert apart, (a, b)


def test_configurations_side_by_side(ur5):
    Q = np.stack([Q_UR5, -Q_UR5, np.zeros(6)])
    fig = plot.configurations(ur5, Q, labels=["a", "b", "c"])
    assert len(fig.axes) == 3
    for i, ax in enumerate(fig.axes):
        (skel,) = [ln for ln in ax.lines if ln.get_gid() == f"arm{i}:skeleton"]
        np.testing.assert_allclose(
            xyz(skel), ur5.fkine_all(Q[i])[:, :3, 3], rtol=0, atol=DRAWN_ATOL_M
        )
        assert ax.get_title().startswith("abc"[i] + "\nq = [")
    # the same cube in every panel, so that sizes compare
    assert len({ax.get_xlim() for ax in fig.axes}) == 1


def test_conventions_side_by_side_frames_and_same_tool(builtin_robot, rng):
    q = random_q(builtin_robot, rng)
    fig = plot.conventions(builtin_robot, q)
    lines = lines_by_gid(fig)
    for gid, conv in (("sdh", "standard"), ("mdh", "modified")):
        r = convert(builtin_robot, conv)
        np.testing.assert_allclose(
            xyz(lines[f"{gid}:skeleton"]),
            r.fkine_all(q)[:, :3, 3],
            rtol=0,
            atol=DRAWN_ATOL_M,
            err_msg=f"robot={builtin_robot.name} {conv}",
        )
    np.testing.assert_allclose(
        xyz(lines["sdh:tool-link"])[1],
        xyz(lines["mdh:tool-link"])[1],
        rtol=0,
        atol=1e-12,
    )
    assert "SDH" in fig.axes[0].get_title() and "MDH" in fig.axes[1].get_title()


def test_conventions_differ_where_they_should(ur5):
    lines = lines_by_gid(plot.conventions(ur5, Q_UR5))
    # MDH frame 1 sits where SDH frame 0 (base) is lifted by d1; SDH frame 1 too,
    # but SDH frame 2 is at the elbow while MDH frame 2 is still at the shoulder.
    sdh, mdh = xyz(lines["sdh:skeleton"]), xyz(lines["mdh:skeleton"])
    assert np.linalg.norm(sdh[2] - mdh[2]) > 0.3


# -- IK gallery --
def _branches(q: np.ndarray) -> np.ndarray:
    """q and its wrist-flip partner (spherical wrist: same tool pose)."""
    flipped = q + np.array([0, 0, 0, np.pi, 0, np.pi])
    flipped[4] = -q[4]
    return np.stack([q, flipped])


def test_ik_gallery_draws_each_solution_and_the_target():
    puma = sandbox.load_robot("puma560")  # spherical wrist: the flip is exact
    Q = _branches(Q_UR5)
    T = puma.fkine(Q_UR5)
    np.testing.assert_allclose(puma.fkine(Q[1]), T, atol=1e-12)  # same tool pose
    fig = plot.ik_solutions(puma, T, Q)
    assert len(fig.axes) == 2
    lines = lines_by_gid(fig)
    for i in range(2):
        np.testing.assert_allclose(
            xyz(lines[f"arm{i}:skeleton"]),
            puma.fkine_all(Q[i])[:, :3, 3],
            rtol=0,
            atol=DRAWN_ATOL_M,
        )
        np.testing.assert_allclose(
            xyz(lines[f"arm{i}:target:x"])[0], T[:3, 3], rtol=0, atol=DRAWN_ATOL_M
        )
    titles = [ax.get_title() for ax in fig.axes]
    assert titles[0].startswith("1: ") and "wrist +" in titles[0]
    assert titles[1].startswith("2: ") and "wrist -" in titles[1]
    assert "|dp| = " in titles[0] and titles[0].endswith(" m")
    assert "2 branches" in fig.texts[0].get_text() or "2 branches" in (
        fig._suptitle.get_text()
    )


def test_ik_gallery_custom_labels_and_unreachable(ur5):
    T = ur5.fkine(Q_UR5)
    fig = plot.ik_solutions(ur5, T, Q_UR5[None], labels=["only"])
    assert fig.axes[0].get_title().startswith("only\n")
    far = np.eye(4)
    far[:3, 3] = [5.0, 0.0, 0.0]
    fig = plot.ik_solutions(ur5, far, np.zeros((0, 6)))
    assert "unreachable" in fig.axes[0].get_title()
    assert "target:x" in lines_by_gid(fig)


def _elbow_partner(robot: sandbox.DHRobot, q: np.ndarray) -> np.ndarray:
    """The other planar 2R solution of joints 2-3 (same wrist, same tool pose)."""
    a2, a3 = robot.links[1].a, robot.links[2].a
    phi = np.arctan2(a3 * np.sin(q[2]), a2 + a3 * np.cos(q[2]))
    out = q.copy()
    out[1], out[2] = q[1] + 2 * phi, -q[2]
    out[3] = q[3] + (q[1] + q[2]) - (out[1] + out[2])
    return out


def test_branch_labels_name_the_branches(ur5):
    q = np.array([0.3, -1.0, 1.2, -0.5, 1.0, 0.4])
    elbow = _elbow_partner(ur5, q)
    np.testing.assert_allclose(ur5.fkine(elbow), ur5.fkine(q), atol=1e-12)
    labels = plot.branch_labels(ur5, np.stack([q, _branches(q)[1], elbow]))
    words = [lab.split(": ", 1)[1].split(", ") for lab in labels]
    assert words[0][2] == "wrist +" and words[1][2] == "wrist -"
    assert words[0][:2] == words[1][:2]  # the wrist flip keeps shoulder and elbow
    assert words[0][0] == words[2][0]  # the elbow partner keeps the shoulder
    assert {words[0][1], words[2][1]} == {"elbow up", "elbow down"}
    panda = sandbox.load_robot("panda")
    assert plot.branch_labels(panda, np.zeros((2, 7))) == ["solution 1", "solution 2"]


# -- trajectories --
def _cosine(robot: sandbox.DHRobot, m: int = 120):
    t = np.linspace(0.0, 3.0, m)
    q0, q1 = np.zeros(robot.n), np.linspace(0.5, 1.5, robot.n)
    s = 0.5 - 0.5 * np.cos(np.pi * t / 3)
    sd = 0.5 * np.pi / 3 * np.sin(np.pi * t / 3)
    sdd = 0.5 * (np.pi / 3) ** 2 * np.cos(np.pi * t / 3)
    d = q1 - q0
    return t, q0 + np.outer(s, d), np.outer(sd, d), np.outer(sdd, d)


def test_trajectory_limit_lines_are_the_tables_limits():
    puma = sandbox.load_robot("puma560")
    t, q, qd, qdd = _cosine(puma)
    vmax, amax = np.full(6, 0.6), np.linspace(0.3, 0.8, 6)
    fig = plot.trajectory(t, q, qd, qdd, qlim=puma.qlim, vmax=vmax, amax=amax)
    lines = lines_by_gid(fig)
    for j in range(6):
        lo, hi = (lines[f"limit:q:{j + 1}:{w}"].get_ydata() for w in ("low", "high"))
        np.testing.assert_array_equal(lo, [puma.qlim[j, 0]] * 2)
        np.testing.assert_array_equal(hi, [puma.qlim[j, 1]] * 2)
        np.testing.assert_array_equal(
            lines[f"limit:qd:{j + 1}:high"].get_ydata(), [vmax[j]] * 2
        )
        np.testing.assert_array_equal(
            lines[f"limit:qdd:{j + 1}:low"].get_ydata(), [-amax[j]] * 2
        )
        for name, data in (("q", q), ("qd", qd), ("qdd", qdd)):
            line = lines[f"{name}:{j + 1}"]
            np.testing.assert_array_equal(line.get_xdata(), t)
            np.testing.assert_array_equal(line.get_ydata(), data[:, j])
    peaks = {
        tx.get_gid(): tx.get_text()
        for ax in fig.axes
        for tx in ax.texts
        if tx.get_gid()
    }
    want = 100 * np.abs(qd[:, 5]).max() / vmax[5]
    assert peaks["peak:qd:6"] == f"peak {want:.1f}%"
    assert fig.axes[0].get_title() == "joint 1"
    ylabels = [ax.get_ylabel() for ax in fig.axes]
    assert "q1 [rad]" in ylabels and "qd1 [rad/s]" in ylabels
    assert "qdd1 [rad/s^2]" in ylabels
    assert fig.axes[-1].get_xlabel() == "t [s]"


def test_trajectory_units_of_prismatic_joints_and_missing_limits():
    stanford = sandbox.load_robot("stanford")
    t, q, qd, qdd = _cosine(stanford, 30)
    fig = plot.trajectory(
        t, q, qd, qdd, qlim=stanford.qlim, prismatic=stanford.is_prismatic
    )
    ylabels = [ax.get_ylabel() for ax in fig.axes]
    assert "q3 [m]" in ylabels and "qd3 [m/s]" in ylabels
    gids = lines_by_gid(fig)
    assert "limit:q:3:high" in gids
    assert not any(g.startswith("limit:qd") for g in gids)  # no vmax given


def test_tool_path_is_fkine(ur5):
    _, q, _, _ = _cosine(ur5, 50)
    fig = plot.tool_path(ur5, q)
    lines = lines_by_gid(fig)
    np.testing.assert_allclose(
        xyz(lines["tool-path"]), ur5.fkine(q)[:, :3, 3], rtol=0, atol=DRAWN_ATOL_M
    )
    np.testing.assert_allclose(
        xyz(lines["arm1:skeleton"]),
        ur5.fkine_all(q[-1])[:, :3, 3],
        rtol=0,
        atol=DRAWN_ATOL_M,
    )
    assert "length" in fig.axes[0].get_title()


# -- comparisons --
def test_error_histograms_counts_on_log_bins(rng):
    errors = {
        "handwritten vs PyBullet": np.abs(rng.normal(0, 3e-16, 500)),
        "float32 fields": np.abs(rng.normal(0, 3e-8, 300)),
        "exact": np.zeros(7),
    }
    fig = plot.error_histograms(errors, xlabel="position error [m]", bins=30)
    ax = fig.axes[0]
    assert ax.get_xscale() == "log"
    assert ax.get_xlabel() == "position error [m] (log scale)"
    for label, values in errors.items():
        (patch,) = [p for p in ax.patches if p.get_gid() == f"hist:{label}"]
        verts = patch.get_xy()
        # a step outline: (edge, count) pairs; edges are the log bins
        edges = np.unique(verts[:, 0])
        assert len(edges) == 31
        np.testing.assert_allclose(
            np.diff(np.log10(edges)), np.log10(edges[1] / edges[0])
        )
        counts, _ = np.histogram(np.maximum(values, ERROR_FLOOR), edges)
        tops = verts[1:-1:2, 1][: len(counts)]
        np.testing.assert_array_equal(tops, counts)
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert legend[2].startswith("exact: N=7") and "7 at or below 1e-17" in legend[2]


def test_path_metrics_are_manipulability_and_condition(ur5):
    t, q, _, _ = _cosine(ur5, 60)
    fig = plot.path_metrics(ur5, q + 0.1, t=t)
    lines = lines_by_gid(fig)
    m = [v for k, v in lines.items() if k.startswith("series:manip")][0]
    c = [v for k, v in lines.items() if k.startswith("series:condition")][0]
    np.testing.assert_allclose(m.get_ydata(), manipulability(ur5, q + 0.1), rtol=1e-15)
    np.testing.assert_allclose(
        c.get_ydata(), condition_number(ur5, q + 0.1), rtol=1e-15
    )
    assert fig.axes[1].get_yscale() == "log"
    assert fig.axes[-1].get_xlabel() == "t [s]"


def test_along_path_marks_infinite_samples():
    s = np.linspace(0, 1, 5)
    fig = plot.along_path(s, {"kappa": [1.0, 2.0, np.inf, 2.0, 1.0]}, logy=["kappa"])
    ax = fig.axes[0]
    (line,) = [ln for ln in ax.lines if ln.get_gid() == "series:kappa"]
    assert np.isnan(line.get_ydata()[2])
    marks = [ln for ln in ax.lines if ln.get_gid() is None]
    assert [ln.get_xdata()[0] for ln in marks] == [0.5]
    assert "1 samples infinite" in ax.texts[0].get_text()


# -- files: PNG size, content, determinism --
#: Each kind renders twice (bytes repeat) at full size: 1-4 s each idle.  The
#: default run keeps a 3D and a 2D figure (one saving path for all); every kind
#: is drawn headless in the default run by test_no_pyplot_and_no_display_needed.
_SLOW = pytest.mark.slow


@pytest.mark.parametrize(
    ("kind", "size"),
    [
        ("robot", (900, 800)),
        pytest.param("conventions", (1500, 780), marks=_SLOW),
        pytest.param("gallery", (1600, 890), marks=_SLOW),
        pytest.param("trajectory", (1620, 800), marks=_SLOW),
        pytest.param("histogram", (1000, 750), marks=_SLOW),
        ("metrics", (1000, 640)),
    ],
)
def test_png_size_content_and_repeatable_bytes(kind, size, ur5, tmp_path, rng):
    t, q, qd, qdd = _cosine(ur5, 40)
    Q8 = random_q(ur5, 3, size=8)

    def make(path=None):
        if kind == "robot":
            return plot.robot(ur5, Q_UR5, path=path)
        if kind == "conventions":
            return plot.conventions(ur5, Q_UR5, path=path)
        if kind == "gallery":
            return plot.ik_solutions(ur5, ur5.fkine(Q8[0]), Q8, path=path)
        if kind == "trajectory":
            return plot.trajectory(t, q, qd, qdd, qlim=ur5.qlim, path=path)
        if kind == "histogram":
            return plot.error_histograms(
                {"e": np.geomspace(1e-16, 1e-8, 50)}, path=path
            )
        return plot.path_metrics(ur5, q + 0.2, path=path)

    out = make(tmp_path / "sub" / f"{kind}.png")
    assert out == tmp_path / "sub" / f"{kind}.png"
    data = out.read_bytes()
    im = png_image(data)
    assert im.size == size
    assert distinct_colours(im) > 50  # lines, text, antialiasing: not a blank
    assert plot.png_bytes(make()) == data  # identical inputs, identical bytes
    assert b"Software" not in data and b"tIME" not in data


def test_save_refuses_other_suffixes(ur5, tmp_path):
    with pytest.raises(SandboxError, match=r"expected a \.png name, got '\.jpg'"):
        plot.robot(ur5, Q_UR5, path=tmp_path / "a.jpg")
    assert not list(tmp_path.iterdir())


# -- animation --
def test_animation_gif_bounded_moving_and_repeatable(ur5, tmp_path):
    t, q, _, _ = _cosine(ur5, 90)
    out = plot.animation(
        ur5, q, tmp_path / "a.gif", t=t, max_frames=12, width=320, height=240
    )
    with Image.open(out) as im:
        assert im.format == "GIF" and im.size == (320, 240)
        assert im.n_frames == 12
        assert im.info["duration"] == 270  # 3 s over 11 intervals, to 10 ms
        frames = []
        for k in (0, 11):
            im.seek(k)
            frames.append(np.asarray(im.convert("RGB")))
    assert distinct_colours(Image.fromarray(frames[0])) > 20
    assert np.count_nonzero(np.any(frames[0] != frames[1], axis=-1)) > 500  # it moves
    again = plot.animation(
        ur5, q, tmp_path / "b.gif", t=t, max_frames=12, width=320, height=240
    )
    assert again.read_bytes() == out.read_bytes()


def test_animation_short_trajectory_uses_every_sample(ur5, tmp_path):
    q = np.stack([Q_UR5, Q_UR5 + 0.2, Q_UR5 + 0.4])
    out = plot.animation(ur5, q, tmp_path / "s.gif", width=200, height=200)
    with Image.open(out) as im:
        assert im.n_frames == 3


# -- the simulator's view --
def test_simulator_view_shows_the_tinyrenderer_picture(ur5):
    fig = plot.simulator_view(ur5, Q_UR5, width=200, height=150)
    ax3, ax2 = fig.axes
    (image,) = ax2.images
    pixels = np.asarray(image.get_array())
    assert pixels.shape == (150, 200, 3)
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 10  # the arm is there
    lines = lines_by_gid(fig)
    np.testing.assert_allclose(
        xyz(lines["arm0:skeleton"]), ur5.fkine_all(Q_UR5)[:, :3, 3], atol=DRAWN_ATOL_M
    )


# -- headless --
def test_no_pyplot_and_no_display_needed(tmp_path):
    code = textwrap.dedent(
        f"""
        import sys
        import numpy as np
        import sandbox, sandbox.plot as plot
        assert "matplotlib.pyplot" not in sys.modules, "import"
        r = sandbox.load_robot("ur5")
        q = np.array([0.3, -1.2, 1.4, -0.5, 1.2, 0.4])
        Q = np.stack([q + 0.1 * k for k in range(5)])
        t = np.linspace(0, 1, 5)
        out = {str(tmp_path)!r}
        plot.robot(r, Q[:2], labels=["a", "b"], path=out + "/a.png")
        plot.configurations(r, Q[:2], path=out + "/b.png")
        plot.conventions(r, q, path=out + "/c.png")
        plot.ik_solutions(r, r.fkine(q), Q[:1], path=out + "/d.png")
        plot.trajectory(t, Q, Q, Q, qlim=r.qlim, path=out + "/e.png")
        plot.tool_path(r, Q, path=out + "/f.png")
        plot.error_histograms({{"x": [1e-9, 1e-8]}}, path=out + "/g.png")
        plot.path_metrics(r, Q, path=out + "/h.png")
        plot.animation(r, Q, out + "/i.gif", width=100, height=100)
        try:
            import sandbox.bullet  # noqa: F401
        except ImportError:
            pass
        else:
            plot.simulator_view(r, q, width=64, height=64, path=out + "/j.png")
        assert "matplotlib.pyplot" not in sys.modules, "draw"
        print("ok")
        """
    )
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in {"MPLBACKEND", "DISPLAY", "WAYLAND_DISPLAY"}
    }
    done = subprocess.run(
        [sys.executable, "-W", "error", "-c", code],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().endswith("ok")
    assert len(list(tmp_path.iterdir())) >= 9


# -- precise errors --
def test_errors_are_precise(ur5, tmp_path):
    with pytest.raises(ShapeError, match=r"needs shape \(\.\.\., 6\), got \(5,\)"):
        plot.robot(ur5, np.zeros(5))
    with pytest.raises(ShapeError, match="can plot 1 to 8 configurations, got 9"):
        plot.robot(ur5, np.zeros((9, 6)))
    with pytest.raises(ShapeError, match=r"needs shape \(n,\) or \(k, n\)"):
        plot.robot(ur5, np.zeros((2, 2, 6)))
    with pytest.raises(SandboxError, match=r"labels: expected 2 .*, got 1"):
        plot.robot(ur5, np.zeros((2, 6)), labels=["one"])
    with pytest.raises(ShapeError, match=r"needs shape \(6,\) here, got \(2, 6\)"):
        plot.conventions(ur5, np.zeros((2, 6)))
    with pytest.raises(ShapeError, match=r"solutions for 'UR5' need shape \(k, 6\)"):
        plot.ik_solutions(ur5, np.eye(4), np.zeros((2, 5)))
    with pytest.raises(ShapeError, match=r"T needs shape \(4, 4\), got \(2, 4, 4\)"):
        plot.ik_solutions(ur5, np.stack([np.eye(4)] * 2), np.zeros((1, 6)))
    with pytest.raises(ShapeError, match=r"m >= 2 samples, got \(6,\)"):
        plot.tool_path(ur5, np.zeros(6))
    with pytest.raises(ShapeError, match=r"qd needs shape \(3, 6\), got \(3, 5\)"):
        plot.trajectory(np.arange(3.0), np.zeros((3, 6)), np.zeros((3, 5)), 0)
    with pytest.raises(ShapeError, match=r"qlim needs shape \(6, 2\)"):
        z = np.zeros((3, 6))
        plot.trajectory(np.arange(3.0), z, z, z, qlim=np.zeros(6))
    with pytest.raises(ShapeError, match="q must be finite"):
        z = np.zeros((3, 6))
        plot.trajectory(np.arange(3.0), z + np.nan, z, z)
    with pytest.raises(SandboxError, match="at least one label"):
        plot.error_histograms({})
    with pytest.raises(ShapeError, match=r"errors\['a'\] must be finite and >= 0"):
        plot.error_histograms({"a": [1e-3, -1e-3]})
    with pytest.raises(ShapeError, match=r"errors\['a'\] is empty"):
        plot.error_histograms({"a": []})
    with pytest.raises(SandboxError, match="bins: expected a whole number"):
        plot.error_histograms({"a": [1.0]}, bins=1)
    with pytest.raises(SandboxError, match=r"logy names \['k'\], which are not series"):
        plot.along_path([0, 1], {"m": [1, 2]}, logy=["k"])
    with pytest.raises(ShapeError, match=r"series\['m'\] needs shape \(2,\)"):
        plot.along_path([0, 1], {"m": [1, 2, 3]})
    with pytest.raises(SandboxError, match="series: expected at least one"):
        plot.along_path([0, 1], {})
    with pytest.raises(ShapeError, match=r"s needs shape \(m,\) with m >= 2"):
        plot.along_path([0], {"m": [1]})
    q = np.zeros((3, 6))
    with pytest.raises(SandboxError, match=r"expected a \.gif name, got '\.png'"):
        plot.animation(ur5, q, tmp_path / "a.png")
    with pytest.raises(
        SandboxError, match="max_frames: expected a whole number from 2"
    ):
        plot.animation(ur5, q, tmp_path / "a.gif", max_frames=500)
    with pytest.raises(SandboxError, match="width: expected a whole number of pixels"):
        plot.animation(ur5, q, tmp_path / "a.gif", width=5)
    with pytest.raises(ShapeError, match="t must increase strictly"):
        plot.animation(ur5, q, tmp_path / "a.gif", t=[0.0, 1.0, 1.0])
    with pytest.raises(ShapeError, match=r"t needs shape \(3,\)"):
        plot.animation(ur5, q, tmp_path / "a.gif", t=[0.0, 1.0])
    assert not list(tmp_path.iterdir())


def test_simulator_view_without_bullet_says_so(ur5, monkeypatch):
    monkeypatch.setitem(sys.modules, "sandbox.bullet", None)
    with pytest.raises(SandboxError, match="simulator_view needs sandbox.bullet"):
        plot.simulator_view(ur5, Q_UR5)


def test_public_names():
    assert sorted(plot.__all__) == plot.__all__
    assert len(set(plot.__all__)) == len(plot.__all__)
    for name in plot.__all__:
        assert getattr(plot, name) is not None


def test_ik_gallery_of_the_real_closed_form(ur5):
    T = ur5.fkine(Q_UR5)
    solutions = sandbox.ik.analytic(ur5, T)
    assert 1 <= len(solutions) <= 8
    fig = plot.ik_solutions(ur5, T, solutions)
    assert len(fig.axes) == len(solutions)
    lines = lines_by_gid(fig)
    for i, q in enumerate(solutions):
        np.testing.assert_allclose(
            xyz(lines[f"arm{i}:skeleton"]),
            ur5.fkine_all(q)[:, :3, 3],
            rtol=0,
            atol=DRAWN_ATOL_M,
        )
        # every drawn branch ends at the target (to the IK's own accuracy)
        np.testing.assert_allclose(
            xyz(lines[f"arm{i}:tool-link"])[1], T[:3, 3], rtol=0, atol=1e-9
        )
    labels = [ax.get_title().split("\n")[0] for ax in fig.axes]
    assert len(set(labels)) == len(labels)  # every branch has its own name


def test_trajectory_marks_each_waypoint_where_it_is_passed():
    t = np.linspace(0.0, 2.0, 201)
    q = np.c_[np.sin(t), t**2]  # passes W[k] at t = 0, 1, 2
    W = np.array([[0.0, 0.0], [np.sin(1.0), 1.0], [np.sin(2.0), 4.0]])
    z = np.zeros_like(q)
    fig = plot.trajectory(t, q, z, z, waypoints=W)
    lines = lines_by_gid(fig)
    for j in range(2):
        dots = lines[f"waypoint:{j + 1}"]
        np.testing.assert_allclose(dots.get_xdata(), [0.0, 1.0, 2.0], atol=1e-12)
        np.testing.assert_allclose(dots.get_ydata(), W[:, j], atol=1e-12)
    assert "3 waypoints" in fig.texts[0].get_text()
    with pytest.raises(ShapeError, match="waypoints need shape"):
        plot.trajectory(t, q, z, z, waypoints=W[:, :1])


def test_histogram_outlines_differ_in_line_style_too():
    errors = {f"s{i}": np.full(5, 10.0 ** -(i + 3)) for i in range(6)}
    ax = plot.error_histograms(errors).axes[0]
    styles = {str(p.get_linestyle()) for p in ax.patches}
    assert len(styles) == 6
