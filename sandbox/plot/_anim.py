"""The moving arm (GIF) and the simulator's own picture next to ours.

Private module behind :mod:`sandbox.plot`.
"""

from __future__ import annotations

import io
import os
import tempfile
from pathlib import Path
from typing import Any, cast

import numpy as np
import numpy.typing as npt
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Line3D
from PIL import Image

from sandbox._io import atomic_write_bytes
from sandbox.dh import DHRobot
from sandbox.errors import SandboxError, ShapeError
from sandbox.plot._arm import robot as draw_robot
from sandbox.plot._common import (
    DPI,
    FONT,
    SERIES_COLOURS,
    finish,
    format_q_deg,
    new_figure,
    one_q,
    path_q,
    reach,
)
from sandbox.plot._draw3d import (
    axes3d,
    draw_arm,
    draw_frame,
    equal_3d,
)

#: Most frames a GIF holds; longer trajectories are subsampled evenly.
MAX_FRAMES = 120
#: Shortest frame duration [ms]: many viewers slow down faster GIFs anyway.
MIN_FRAME_MS = 20


def check_png_size(width: int, height: int) -> tuple[int, int]:
    """``width`` and ``height`` [pixels] checked to be whole numbers, 16 to 4096."""
    for name, v in (("width", width), ("height", height)):
        if (
            isinstance(v, bool)
            or not isinstance(v, (int, np.integer))
            or not (16 <= v <= 4096)
        ):
            raise SandboxError(
                f"{name}: expected a whole number of pixels from 16 to 4096, got {v!r}"
            )
    return int(width), int(height)


def _frame_indices(m: int, max_frames: int) -> npt.NDArray[np.intp]:
    k = min(m, max_frames)
    return np.unique(np.round(np.linspace(0, m - 1, k)).astype(np.intp))


def _gif_path(path: str | os.PathLike[str], max_frames: int) -> Path:
    """``path`` checked to name a ``.gif``, and ``max_frames`` to be 2 to 120."""
    path = Path(path)
    if path.suffix.lower() != ".gif":
        raise SandboxError(
            f"animation file {str(path)!r}: expected a .gif name, got {path.suffix!r}"
        )
    if (
        isinstance(max_frames, bool)
        or not isinstance(max_frames, (int, np.integer))
        or not 2 <= max_frames <= MAX_FRAMES
    ):
        raise SandboxError(
            f"max_frames: expected a whole number from 2 to {MAX_FRAMES}, "
            f"got {max_frames!r}"
        )
    return path


def _sample_times(m: int, t: npt.ArrayLike | None) -> npt.NDArray[np.float64]:
    """``t`` checked to be ``m`` strictly increasing times [s]; default 0.1 s apart."""
    if t is None:
        return np.arange(m, dtype=np.float64) * 0.1
    tt = np.asarray(t, dtype=np.float64)
    if tt.shape != (m,) or not np.all(np.isfinite(tt)):
        raise ShapeError(f"t needs shape ({m},) (one time per sample), got {tt.shape}")
    if np.any(np.diff(tt) <= 0):
        raise ShapeError("t must increase strictly from sample to sample")
    return tt


def _render_frames(
    robot: DHRobot,
    q: npt.NDArray[np.float64],
    tt: npt.NDArray[np.float64],
    idx: npt.NDArray[np.intp],
    size: tuple[int, int],
) -> list[Image.Image]:
    """One RGB image per sample ``idx``: the arm, its tool triad and the tool
    path so far, over a fixed base triad and fixed limits."""
    fig = new_figure(size[0] / DPI, size[1] / DPI)
    canvas = cast(FigureCanvasAgg, fig.canvas)
    ax = axes3d(fig, 1, 1, 1)
    fig.subplots_adjust(left=0.0, right=0.93, bottom=0.02, top=0.9)
    s = 0.09 * reach(robot)
    tool_p = robot.fkine(q)[:, :3, 3]
    F = robot.fkine_all(q[idx])
    equal_3d(ax, np.concatenate([F[:, :, :3, 3].reshape(-1, 3), tool_p]), zoom=0.88)
    draw_frame(ax, robot.fkine_all(q[0])[0], s, None, "base")
    trail = cast(Line3D, ax.plot([], [], [], color=SERIES_COLOURS[1], linewidth=2)[0])
    name = robot.name or "robot"
    frames: list[Image.Image] = []
    moving: list[Any] = []
    for k, i in enumerate(idx):
        for artist in moving:
            artist.remove()
        before = set(ax.lines) | set(ax.texts)
        draw_arm(
            ax,
            robot,
            q[i],
            colour=SERIES_COLOURS[0],
            label=None,
            gid="arm",
            frames=False,
            linewidth=3.5,
        )
        draw_frame(ax, robot.fkine(q[i]), 0.8 * s, None, "tool", linewidth=2.5)
        moving = [a for a in list(ax.lines) + list(ax.texts) if a not in before]
        trail.set_data_3d(tool_p[: i + 1, 0], tool_p[: i + 1, 1], tool_p[: i + 1, 2])
        ax.set_title(
            f"{name}   t = {tt[i] - tt[0]:.2f} s   ({k + 1}/{len(idx)})",
            fontsize=FONT["label"],
        )
        canvas.draw()
        rgba = np.asarray(canvas.buffer_rgba())
        frames.append(Image.fromarray(rgba[..., :3].copy()))
    return frames


def _gif_bytes(
    frames: list[Image.Image], frame_ms: int, size: tuple[int, int]
) -> bytes:
    """The frames (``size`` pixels) as one looping GIF, ``frame_ms`` [ms] each.

    One adaptive palette for all frames (from a few of them), no dithering:
    deterministic and free of flicker.
    """
    width, height = size
    picks = frames[:: max(1, len(frames) // 4)][:4]
    montage = Image.new("RGB", (width, height * len(picks)))
    for j, im in enumerate(picks):
        montage.paste(im, (0, height * j))
    palette = montage.quantize(colors=255, method=Image.Quantize.MEDIANCUT)
    gif = [im.quantize(palette=palette, dither=Image.Dither.NONE) for im in frames]
    buf = io.BytesIO()
    gif[0].save(
        buf,
        format="GIF",
        save_all=True,
        append_images=gif[1:],
        duration=frame_ms,
        loop=0,
        optimize=False,
        disposal=1,
    )
    return buf.getvalue()


def animation(
    robot: DHRobot,
    q: npt.ArrayLike,
    path: str | os.PathLike[str],
    *,
    t: npt.ArrayLike | None = None,
    max_frames: int = 40,
    width: int = 480,
    height: int = 480,
) -> Path:
    """Write an animated GIF of the arm following a joint trajectory.

    Long trajectories are subsampled evenly to at most ``max_frames``
    frames; each frame shows the skeleton, the tool triad and the tool path
    so far, with the time in the title.  The frames share one adaptive
    palette, without dithering, so the same inputs give the same bytes.

    Parameters
    ----------
    robot : DHRobot
    q : array_like, shape (m, n)
        Joint samples [rad or m], m >= 2.
    path : str or os.PathLike
        ``.gif`` file to write (atomically, parent folders created).
    t : array_like, shape (m,), optional
        Sample times [s], strictly increasing; sets the frame duration so
        the GIF plays in real time (at least 20 ms a frame).  Default 0.1 s
        a sample.
    max_frames : int
        2 to 120 (default 40).
    width, height : int
        GIF size [pixels], 16 to 4096 (default 480 x 480).

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    ShapeError
        ``q`` or ``t`` of the wrong shape, or ``t`` not increasing.
    SandboxError
        A name that is not ``.gif``, or ``max_frames``/size out of range.
    """
    q = path_q(robot, q)
    path = _gif_path(path, max_frames)
    width, height = check_png_size(width, height)
    tt = _sample_times(len(q), t)
    idx = _frame_indices(len(q), int(max_frames))
    frame_ms = max(
        MIN_FRAME_MS, int(round(1000 * (tt[-1] - tt[0]) / max(len(idx) - 1, 1), -1))
    )
    frames = _render_frames(robot, q, tt, idx, (width, height))
    return atomic_write_bytes(path, _gif_bytes(frames, frame_ms, (width, height)))


def simulator_view(
    robot: DHRobot,
    q: npt.ArrayLike,
    *,
    width: int = 480,
    height: int = 480,
    path: str | os.PathLike[str] | None = None,
) -> Figure | Path:
    """Our frame plot next to PyBullet's TinyRenderer picture of the same q.

    The right panel is ``sandbox.bullet.BulletArm(robot).snapshot(...)``,
    rendered headless (DIRECT mode) from the URDF we generate: what the
    simulator sees, to compare with the frames we computed on the left.

    Parameters
    ----------
    robot : DHRobot
    q : array_like, shape (n,)
        Joint values [rad or m].
    width, height : int
        Size of the simulator's image [pixels] (default 480 x 480).
    path : str or os.PathLike, optional
        PNG file to write; by default the Figure is returned.

    Returns
    -------
    Figure or Path
        The figure, or the path written when ``path`` is given.

    Raises
    ------
    SandboxError
        When ``sandbox.bullet`` (pybullet) is not available.
    """
    q = one_q(robot, q)
    width, height = check_png_size(width, height)
    try:
        from sandbox.bullet import BulletArm
    except ImportError as exc:
        raise SandboxError(
            "simulator_view needs sandbox.bullet and pybullet, which are not "
            f"available ({exc}); use sandbox.plot.robot for our own frame plot"
        ) from None
    with tempfile.TemporaryDirectory() as tmp:
        shot = Path(tmp) / "simulator.png"
        with BulletArm(robot) as sim:
            sim.snapshot(shot, q, width, height)
        with Image.open(shot) as im:
            pixels = np.asarray(im.convert("RGB"))
    fig = new_figure(15.0, 7.8)
    ax3 = axes3d(fig, 1, 2, 1)
    draw_robot(robot, q, ax=ax3, title="our DH frames (fkine_all)")
    ax2 = fig.add_subplot(1, 2, 2)
    ax2.imshow(pixels, interpolation="nearest")
    ax2.set_axis_off()
    ax2.set_title(
        f"what the simulator sees: PyBullet TinyRenderer, {width}x{height} px",
        fontsize=FONT["label"] + 1,
    )
    fig.suptitle(
        f"{robot.name or 'robot'} at q = {format_q_deg(robot, q)}",
        fontsize=FONT["title"],
    )
    fig.subplots_adjust(left=0.01, right=0.98, bottom=0.03, top=0.88, wspace=0.05)
    return finish(fig, path)
