"""``sandbox teach`` in a real PyBullet GUI window, under a private Xvfb.

Skipped only where Xvfb is not installed (``.ci/run`` installs it).  The
window is drawn by Mesa's software OpenGL (llvmpipe), so no GPU is needed.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest
from PIL import Image

import sandbox
from sandbox.cli import main
from tests.interactive._helpers import ROOT, run_sandbox, sandbox_env
from tests.tolerances import BULLET_F32_ATOL_RAD, FK_ATOL_M

#: A UR5 pose with the arm spread out in the view [rad].
Q_SHOWN = [0.3, -1.2, 1.4, -0.6, 1.57, 0.0]

#: Fewest orange link pixels (URDF colour 0.95 0.55 0.1, shaded) that make
#: "the arm is in the picture"; measured about 2000 at 1024x768.
MIN_ARM_PIXELS = 300


def _orange(pixels: np.ndarray) -> np.ndarray:
    r, g, b = (pixels[..., k].astype(int) for k in range(3))
    return (r > 90) & (r > 1.3 * g) & (g > 1.5 * b)


def test_screenshot_shows_the_arm(xvfb, tmp_path):
    png = tmp_path / "teach.png"
    proc = run_sandbox(
        [
            "teach",
            "ur5",
            *map(str, Q_SHOWN),
            "--screenshot",
            str(png),
            "--frames",
            "30",
        ],
        xvfb,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == "", proc.stderr  # no GUI chatter, no banner
    pixels = np.asarray(Image.open(png).convert("RGB"))
    assert pixels.shape == (768, 1024, 3)
    assert pixels.std() > 20, "the window looks blank"
    arm = _orange(pixels)
    assert arm.sum() >= MIN_ARM_PIXELS, f"{arm.sum()} arm pixels"
    # The last line printed is a 'sandbox fk' command: paste it back.
    fk_line = next(ln for ln in proc.stdout.splitlines() if ln.startswith("sandbox fk"))
    argv = fk_line.split("#")[0].split()[1:]
    assert argv[:2] == ["fk", "ur5"]
    np.testing.assert_allclose([float(v) for v in argv[2:]], Q_SHOWN, atol=1e-6)
    assert main(argv) == 0


_SLIDER_SCRIPT = """
import json, sys
import numpy as np
import sandbox
from sandbox.bullet import pb
from sandbox.interactive import TeachSession

robot = sandbox.load_robot("ur5")
target = np.array(json.loads(sys.argv[2]))
with TeachSession(robot, np.zeros(6), target=target, out=sys.stderr) as s:
    s.run(frames=3)
    arm = s.arm
    def link_state():
        st = pb.getLinkState(arm.body, arm.ee_index, computeForwardKinematics=True,
                             physicsClientId=arm.client)
        return list(st[0]), list(st[1])
    before = link_state()
    s.set_sliders(json.loads(sys.argv[1]))
    s.run(frames=3)
    q = s.read_q().tolist()
    after = link_state()
    branches = []
    for _ in range(len(s.solutions)):  # what the n key does
        s.next_solution()
        s.run(frames=1)
        branches.append({"q": s.read_q().tolist(), "pos": link_state()[0]})
print(json.dumps({"before": before, "after": after, "q": q, "branches": branches}))
"""


@pytest.mark.slow  # a second GUI window (7-18 s); the screenshot test above is
# the default run's GUI check, and test_teach_ik.py the branches without a window
def test_a_slider_moves_the_arm(xvfb):
    """Sliders set programmatically, and by the IK key; the arm follows (FK
    of the read-back values vs the GUI's link state)."""
    robot = sandbox.load_robot("ur5")
    target = robot.fkine([0.7, -1.5, -2.0, -1.2, 1.6, -0.9])
    proc = subprocess.run(
        [sys.executable, "-c", _SLIDER_SCRIPT, json.dumps(Q_SHOWN),
         json.dumps(target.tolist())],
        capture_output=True, text=True, timeout=240, cwd=ROOT, env=xvfb, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    got = json.loads(proc.stdout.strip().splitlines()[-1])
    # PyBullet keeps a slider's value in single precision.
    np.testing.assert_allclose(got["q"], Q_SHOWN, atol=BULLET_F32_ATOL_RAD)
    for name, q in (("before", np.zeros(6)), ("after", got["q"])):
        pos, quat_xyzw = got[name]
        T = robot.fkine(q)
        # COM fields 0/1 are double precision; the inertial origin is the
        # link origin in our URDF, so they are the link frame.
        np.testing.assert_allclose(
            pos, T[:3, 3], rtol=0, atol=FK_ATOL_M, err_msg=f"{name}: q={q}"
        )
        want = sandbox.spatial.quat_xyzw_from_matrix(T[:3, :3])
        assert (
            min(
                np.abs(np.subtract(quat_xyzw, want)).max(),
                np.abs(np.add(quat_xyzw, want)).max(),
            )
            < 1e-12
        ), f"{name}: {quat_xyzw} vs {want}"
    moved = np.linalg.norm(np.subtract(got["after"][0], got["before"][0]))
    assert moved > 0.1, f"the tool moved only {moved} m"
    # n cycles through every closed-form branch; each reaches the target.
    want = sandbox.ik.analytic(robot, target)
    assert len(got["branches"]) == len(want) == 8
    for k, branch in enumerate(got["branches"]):
        np.testing.assert_allclose(
            branch["q"], want[k], rtol=0, atol=BULLET_F32_ATOL_RAD, err_msg=f"{k}"
        )
        np.testing.assert_allclose(
            branch["pos"], robot.fkine(branch["q"])[:3, 3], rtol=0, atol=FK_ATOL_M
        )


_DRAG_SCRIPT = """
import json, sys
import numpy as np
import sandbox
from sandbox.bullet import pb
from sandbox.interactive import TeachSession

robot = sandbox.load_robot("ur5")
with TeachSession(robot, np.zeros(6), out=sys.stderr) as s:
    s.run(frames=3)
    print("READY", flush=True)
    sys.stdin.readline()
    s.run(frames=5)
    arm = s.arm
    st = pb.getLinkState(arm.body, arm.ee_index, computeForwardKinematics=True,
                         physicsClientId=arm.client)
    print(json.dumps({"q": s.read_q().tolist(), "pos": list(st[0])}), flush=True)
"""

#: Where PyBullet 3.2.7 puts the q1 slider in a 1024x768 window at (0, 0):
#: its track runs from about x = 790 to 990 at y = 105 [pixels].
Q1_SLIDER = ((890, 105), (960, 105))


@pytest.mark.slow
def test_dragging_a_slider_with_xdotool_moves_the_arm(xvfb):
    """A real mouse drag on the q1 slider: q1 grows, the arm follows."""
    if shutil.which("xdotool") is None:
        pytest.skip("xdotool is not installed (apt-get install xdotool; .ci/run does)")
    with subprocess.Popen(
        [sys.executable, "-c", _DRAG_SCRIPT], stdin=subprocess.PIPE,
        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, cwd=ROOT,
        env=xvfb,
    ) as child:  # fmt: skip
        assert child.stdout is not None and child.stdin is not None
        assert child.stdout.readline().strip() == "READY"
        (x0, y0), (x1, y1) = Q1_SLIDER
        for argv in (["mousemove", str(x0), str(y0)], ["mousedown", "1"],
                     ["mousemove", str((x0 + x1) // 2), str(y1)],
                     ["mousemove", str(x1), str(y1)], ["mouseup", "1"]):  # fmt: skip
            subprocess.run(["xdotool", *argv], env=xvfb, check=True, timeout=30)
            time.sleep(0.3)
        child.stdin.write("go\n")
        child.stdin.flush()
        got = json.loads(child.stdout.readline())
        child.wait(timeout=120)
    q = np.array(got["q"])
    assert q[0] > 1.0 and np.all(q[1:] == 0.0), f"after the drag q = {q}"
    robot = sandbox.load_robot("ur5")
    np.testing.assert_allclose(
        got["pos"], robot.fkine(q)[:3, 3], rtol=0, atol=FK_ATOL_M, err_msg=f"q={q}"
    )


_KEYS_SCRIPT = """
import sys
import numpy as np
import sandbox
from sandbox.interactive import TeachSession

class Tee:
    printed = False
    def write(self, text):
        sys.stdout.write(text)
        self.printed |= text.startswith("sandbox fk")
    def flush(self):
        sys.stdout.flush()

robot = sandbox.load_robot("ur5")
T = robot.fkine([0.7, -1.5, -2.0, -1.2, 1.6, -0.9])
out = Tee()
with TeachSession(robot, np.zeros(6), target=T, name="ur5", out=out) as s:
    s.run(frames=3)
    print("READY", flush=True)
    for _ in range(int(sys.argv[1])):  # until Enter printed the line
        s.run(frames=1)
        if out.printed:
            break
"""


@pytest.mark.slow
def test_keys_n_and_enter_in_the_window(xvfb):
    """xdotool presses n (next IK solution) and Enter (print the fk line)."""
    if shutil.which("xdotool") is None:
        pytest.skip("xdotool is not installed (apt-get install xdotool; .ci/run does)")
    # The child stops as soon as Enter printed its line; the frame budget (30 s
    # or more: a frame is at least 1/30 s) only ends a run whose keys never
    # came, so it is set far above the 2-3 s of key presses at any load.
    with subprocess.Popen(
        [sys.executable, "-c", _KEYS_SCRIPT, "900"], stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL, text=True, cwd=ROOT, env=xvfb,
    ) as child:  # fmt: skip
        assert child.stdout is not None
        assert child.stdout.readline().strip() == "READY"
        # No window manager: keys go to the window under the pointer.
        subprocess.run(["xdotool", "mousemove", "500", "300"], env=xvfb, check=True)
        for key in ("n", "Return"):
            time.sleep(1.0)
            subprocess.run(["xdotool", "key", key], env=xvfb, check=True, timeout=30)
        out = child.stdout.read()
        child.wait(timeout=120)
    lines = out.splitlines()
    assert any(ln.startswith("IK solution 1/8: sandbox fk ur5 ") for ln in lines), out
    printed = [ln for ln in lines if ln.startswith("sandbox fk ur5 ")]
    assert printed, out
    # The printed line runs, and lands on the target (solution 1).
    argv = printed[-1].split("#")[0].split()[1:]
    assert main(argv) == 0


def test_no_display_exits_2_with_one_line():
    env = sandbox_env()
    env.pop("DISPLAY", None)
    proc = run_sandbox(["teach", "ur5"], env, timeout=120)
    assert proc.returncode == 2
    assert proc.stdout == ""
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("sandbox teach: error: PyBullet's GUI needs a display")
    assert "xvfb-run" in lines[0] and "sandbox plot" in lines[0]


def test_a_display_that_is_not_there_exits_2_with_one_line():
    """DISPLAY names no X server: the child probe fails, this process lives."""
    proc = run_sandbox(["teach", "ur5"], sandbox_env(DISPLAY=":987"), timeout=120)
    assert proc.returncode == 2 and proc.stdout == ""
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    assert "cannot open a window on DISPLAY=':987'" in lines[0]
    assert "xvfb-run" in lines[0]


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["teach", "ur5", "0", "0"], "has 6 joints, got 2 values"),
        (["teach", "ur5", "--frames", "0"], "--frames must be a positive"),
        (["teach", "ur5", "--screenshot", "a.jpg"], "expected a .png file name"),
        (["teach", "ur5", "--rpy", "0", "0", "0"], "add --target"),
        (["teach", "panda", *["0"] * 7], "within the joint limits"),
    ],
)
def test_bad_input_is_refused_before_any_window(argv, match, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert match in err and len(err.splitlines()) == 1, err


def test_importing_the_sandbox_opens_no_gui_and_no_plotly():
    code = (
        "import sys, sandbox, sandbox.plot, sandbox.bullet, sandbox.cli\n"
        "import pybullet\n"
        "bad = [m for m in sys.modules if m.split('.')[0] == 'plotly'\n"
        "       or m.startswith('sandbox.interactive')]\n"
        "print(bad, pybullet.isConnected(0))\n"
    )
    env = sandbox_env()
    env.pop("DISPLAY", None)
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
        cwd=ROOT, env=env, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[] 0"


@pytest.mark.slow
def test_traj_gui_plays_and_saves_the_window(xvfb, tmp_path):
    wp = tmp_path / "wp.csv"
    wp.write_text("q1,q2,q3,q4,q5,q6\n0,-1,1,0,1,0\n1,-1.5,1.5,0,1,0\n")
    png = tmp_path / "play.png"
    proc = run_sandbox(
        ["traj", "ur5", str(wp), "--vmax", "1", "--amax", "2", "--gui",
         "--screenshot", str(png), "--frames", "20"],
        xvfb,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    pixels = np.asarray(Image.open(png).convert("RGB"))
    assert _orange(pixels).sum() >= MIN_ARM_PIXELS
