"""Trajectories to watch: played in the GUI at real time, or as a GIF.

Owns :func:`play` (a :class:`~sandbox.interactive._gui.GuiArm` stepping
through samples by the wall clock) and :func:`video` (a DIRECT session
rendered with TinyRenderer, so a GIF needs no display).
"""

from __future__ import annotations

import io
import math
import os
import time
from pathlib import Path

import numpy as np
import numpy.typing as npt

from sandbox._io import atomic_write_bytes
from sandbox.bullet import BulletArm, pb
from sandbox.dh import DHRobot, check_q
from sandbox.errors import ShapeError

#: GIF frame rate [1/s] and the most frames one GIF holds.
VIDEO_FPS = 10
VIDEO_MAX_FRAMES = 150

#: A GIF's frame delay is counted in hundredths of a second [ms].
GIF_TICK_MS = 10

#: Segments of the tool path drawn in the GUI (debug lines cost a round trip).
PATH_SEGMENTS = 60


def _checked(
    robot: DHRobot, t: npt.ArrayLike, q: npt.ArrayLike
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    t = np.asarray(t, dtype=np.float64)
    q = check_q(robot, q)
    if t.ndim != 1 or t.size < 1 or q.shape != (t.size, robot.n):
        raise ShapeError(
            f"a trajectory needs t (m,) and q (m, {robot.n}), got {t.shape} and "
            f"{q.shape}"
        )
    if np.any(np.diff(t) < 0) or not np.all(np.isfinite(t)):
        raise ShapeError("a trajectory's t must be finite and non-decreasing")
    return t, q


def play(
    robot: DHRobot,
    t: npt.ArrayLike,
    q: npt.ArrayLike,
    *,
    frames: int | None = None,
    screenshot: str | os.PathLike[str] | None = None,
    period: float = 1.0 / 30.0,
) -> Path | None:
    """Play ``q(t)`` in PyBullet's GUI at real time, looping.

    Until the window is closed, or for ``frames`` steps (then the window is
    saved to ``screenshot`` if given, and the path returned).  The DH frames
    follow the arm and the tool path is drawn as a line.  Call
    :func:`~sandbox.interactive.require_display` first.
    """
    from sandbox.interactive._gui import GuiArm

    t, q = _checked(robot, t, q)
    duration = float(t[-1] - t[0])
    tool = robot.fkine(q)[:, :3, 3]
    with GuiArm(robot) as arm:
        cid = arm.client_id()
        idx = np.unique(np.linspace(0, len(t) - 1, PATH_SEGMENTS + 1).round()).astype(
            int
        )
        for a, b in zip(idx[:-1], idx[1:], strict=True):
            pb.addUserDebugLine(
                tool[a].tolist(), tool[b].tolist(), lineColorRGB=[0.58, 0.4, 0.74],
                lineWidth=2.0, physicsClientId=cid,
            )  # fmt: skip
        start, k = time.monotonic(), 0
        try:
            while frames is None or k < frames:
                clock = (time.monotonic() - start) % duration if duration > 0 else 0.0
                i = min(int(np.searchsorted(t, t[0] + clock)), len(t) - 1)
                with arm.batch():
                    arm.set_q(q[i])
                    frames_T = robot.fkine_all(q[i])
                    arm.draw_frames(np.concatenate([frames_T, robot.fkine(q[i])[None]]))
                    arm.text("t", f"t = {t[i] - t[0]:.2f} s of {duration:.2f} s", 0)
                arm.step(period)
                k += 1
        except pb.error:  # the window was closed
            return None
        return arm.screenshot(screenshot) if screenshot else None


def video(
    robot: DHRobot,
    t: npt.ArrayLike,
    q: npt.ArrayLike,
    path: str | os.PathLike[str],
    *,
    width: int = 480,
    height: int = 360,
    fps: int = VIDEO_FPS,
) -> Path:
    """Write a GIF of ``q(t)`` at real time (``fps`` frames a second).

    Rendered in a DIRECT session with TinyRenderer, so no display is needed;
    a long trajectory is shown in at most :data:`VIDEO_MAX_FRAMES` frames
    (each frame then lasts longer, keeping real time).
    """
    from PIL import Image

    t, q = _checked(robot, t, q)
    duration = float(t[-1] - t[0])
    # GIF delays are whole centiseconds: pick one, then the frames that fit.
    ms = max(GIF_TICK_MS, GIF_TICK_MS * round(1000.0 / fps / GIF_TICK_MS))
    ms = max(
        ms,
        GIF_TICK_MS * math.ceil(1000 * duration / (VIDEO_MAX_FRAMES - 1) / GIF_TICK_MS),
    )
    count = max(2, int(round(1000 * duration / ms)) + 1)
    times = np.linspace(t[0], t[-1], count)
    picks = np.minimum(np.searchsorted(t, times), len(t) - 1)
    with BulletArm(robot) as arm:
        cid = arm.client_id()
        from sandbox.interactive._gui import reach

        r = reach(robot)
        view = pb.computeViewMatrixFromYawPitchRoll(
            [0.0, 0.0, 0.3 * r], 2.0 * r, 50.0, -25.0, 0.0, 2, physicsClientId=cid
        )
        proj = pb.computeProjectionMatrixFOV(
            45.0, width / height, 0.01, 100.0, physicsClientId=cid
        )
        images = []
        for i in picks:
            arm.set_q(q[i])
            _, _, rgba, _, _ = pb.getCameraImage(
                width, height, viewMatrix=view, projectionMatrix=proj,
                renderer=pb.ER_TINY_RENDERER, physicsClientId=cid,
            )  # fmt: skip
            pixels = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)
            images.append(Image.fromarray(pixels[..., :3]).quantize(colors=64))
    buffer = io.BytesIO()
    images[0].save(
        buffer, format="GIF", save_all=True, append_images=images[1:],
        duration=ms, loop=0, optimize=True,
    )  # fmt: skip
    return atomic_write_bytes(path, buffer.getvalue())
