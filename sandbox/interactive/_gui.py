"""A :class:`~sandbox.bullet.BulletArm` in PyBullet's GUI window.

Owns the window: connecting in GUI mode, the camera, the DH-frame triads and
text drawn as debug items, and saving the window as a PNG.  Does not own the
loop that reads sliders (:mod:`sandbox.interactive._teach`) or trajectories
(:mod:`sandbox.interactive._play`).  Call
:func:`~sandbox.interactive.require_display` before opening one: without a
display ``connect(GUI)`` ends the interpreter.
"""

from __future__ import annotations

import contextlib
import ctypes
import io
import os
import shutil
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import numpy.typing as npt

from sandbox._io import atomic_write_bytes
from sandbox.bullet import BulletArm, pb  # pybullet, imported without its banner
from sandbox.dh import DHRobot
from sandbox.errors import BulletError

#: Axis colours of a triad: x red, y green, z blue (as sandbox.plot draws them).
AXIS_RGB = ((0.85, 0.1, 0.1), (0.1, 0.65, 0.1), (0.1, 0.2, 0.9))

#: Window size [pixels] unless asked otherwise.
WINDOW = (1024, 768)

#: Title of PyBullet's window, used to find it on the screen.
WINDOW_NAME = "Bullet Physics"


@contextlib.contextmanager
def _quiet_stdout() -> Iterator[None]:
    """Send fds 1 and 2 to /dev/null: the GUI's C code prints thread and GL
    chatter ("ven = Mesa/X.org", "stopping threads").

    Only around connect and disconnect, so that what the commands print
    (the pasteable ``sandbox fk`` line) stays the only output.
    """
    import sys

    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 1)
            os.dup2(null.fileno(), 2)
            yield
    finally:
        # C's stdio buffers what the GUI printed: flush it into /dev/null.
        ctypes.CDLL(None).fflush(None)
        for fd, copy in zip((1, 2), saved, strict=True):
            os.dup2(copy, fd)
            os.close(copy)


def reach(robot: DHRobot) -> float:
    """Upper bound of the arm's size [m]: the sum of |a| and |d| (at least 0.2)."""
    total = sum(abs(link.a) + abs(link.d) for link in robot.links)
    if robot.tool is not None:
        total += float(np.linalg.norm(np.asarray(robot.tool)[:3, 3]))
    return max(total, 0.2)


class GuiArm(BulletArm):
    """One arm in a PyBullet GUI window (a context manager, like BulletArm).

    Parameters
    ----------
    robot : DHRobot
        The arm, loaded from its generated URDF (:func:`sandbox.urdf.to_urdf`).
    width, height : int
        Window size [pixels].
    """

    def __init__(
        self, robot: DHRobot, *, width: int = WINDOW[0], height: int = WINDOW[1]
    ) -> None:
        self.size = (int(width), int(height))
        self._triads: dict[int, list[int]] = {}
        self._texts: dict[str, int] = {}
        super().__init__(robot)
        self.scale = reach(robot)
        self.fit_camera()

    def _open(
        self, path: Path, ee_link: str | None, frame_links: list[str] | None
    ) -> None:
        self.client = None
        width, height = self.size
        with _quiet_stdout():
            client = pb.connect(pb.GUI, options=f"--width={width} --height={height}")
            if client < 0:
                raise BulletError("PyBullet: could not connect a GUI client")
            self.client = client
            for flag in (
                pb.COV_ENABLE_RGB_BUFFER_PREVIEW,
                pb.COV_ENABLE_DEPTH_BUFFER_PREVIEW,
                pb.COV_ENABLE_SEGMENTATION_MARK_PREVIEW,
            ):
                pb.configureDebugVisualizer(flag, 0, physicsClientId=client)
            try:
                self._load(path, ee_link, frame_links)
                # The GUI thread prints its GL vendor when it first draws.
                pb.stepSimulation(physicsClientId=client)
                time.sleep(0.2)
            except BaseException:
                self.close()
                raise

    def __enter__(self) -> GuiArm:
        return self

    def close(self) -> None:
        with _quiet_stdout():
            super().close()

    @contextlib.contextmanager
    def batch(self) -> Iterator[None]:
        """Pause drawing while many debug items change.

        Each PyBullet call waits for the GUI thread, which answers between
        two drawn frames; with drawing off they are answered at once
        (measured: switching to an IK solution, 8 sliders and 24 triad lines,
        3.7 s -> 0.95 s under Mesa's software OpenGL on a loaded machine).
        """
        cid = self.client_id()
        pb.configureDebugVisualizer(pb.COV_ENABLE_RENDERING, 0, physicsClientId=cid)
        try:
            yield
        finally:
            if self.is_open:
                pb.configureDebugVisualizer(
                    pb.COV_ENABLE_RENDERING, 1, physicsClientId=cid
                )

    @property
    def is_open(self) -> bool:
        """False once the window was closed (by its user or :meth:`close`)."""
        return self.client is not None and bool(
            pb.isConnected(physicsClientId=self.client)
        )

    def fit_camera(self, yaw: float = 50.0, pitch: float = -25.0) -> None:
        """Aim the camera at the arm's workspace (yaw, pitch in deg)."""
        r, cid = self.scale, self.client_id()
        target, distance = np.array([0.0, 0.0, 0.3 * r]), 1.7 * r
        pb.resetDebugVisualizerCamera(
            cameraDistance=distance,
            cameraYaw=yaw,
            cameraPitch=pitch,
            cameraTargetPosition=target.tolist(),
            physicsClientId=cid,
        )
        camera = pb.getDebugVisualizerCamera(physicsClientId=cid)
        right, up = np.array(camera[6]), np.array(camera[7])
        right, up = right / np.linalg.norm(right), up / np.linalg.norm(up)
        # Text lines start at the upper left of the view, one below the other.
        self._text_origin = target - 0.52 * distance * right + 0.36 * distance * up
        self._text_step = -0.045 * distance * up

    def draw_triad(self, key: int, T: npt.ArrayLike, length: float) -> None:
        """Draw (or move) the x/y/z axes of pose ``T`` as three debug lines."""
        T = np.asarray(T, dtype=np.float64)
        origin = T[:3, 3]
        ids = self._triads.get(key, [-1, -1, -1])
        for axis in range(3):
            tip = origin + length * T[:3, axis]
            ids[axis] = pb.addUserDebugLine(
                origin.tolist(),
                tip.tolist(),
                lineColorRGB=AXIS_RGB[axis],
                lineWidth=3.0,
                replaceItemUniqueId=ids[axis],
                physicsClientId=self.client_id(),
            )
        self._triads[key] = ids

    def draw_frames(self, T_all: npt.ArrayLike) -> None:
        """Draw every pose in ``T_all`` (k, 4, 4) as a triad (DH frames, tool)."""
        for k, T in enumerate(np.asarray(T_all, dtype=np.float64)):
            self.draw_triad(k, T, 0.12 * self.scale)

    def text(
        self,
        key: str,
        text: str,
        line: int,
        rgb: tuple[float, float, float] = (0, 0, 0),
    ) -> None:
        """Show (or replace) text as line ``line`` (0 at the top) of the view."""
        position = self._text_origin + line * self._text_step
        self._texts[key] = pb.addUserDebugText(
            text,
            position.tolist(),
            textColorRGB=rgb,
            textSize=1.0,
            replaceItemUniqueId=self._texts.get(key, -1),
            physicsClientId=self.client_id(),
        )

    def marker(self, T: npt.ArrayLike, radius: float = 0.025) -> int:
        """A translucent sphere and a triad at pose ``T`` (an IK target)."""
        cid = self.client_id()
        T = np.asarray(T, dtype=np.float64)
        shape = pb.createVisualShape(
            pb.GEOM_SPHERE,
            radius=radius,
            rgbaColor=[1, 0.5, 0, 0.6],
            physicsClientId=cid,
        )
        body = pb.createMultiBody(
            baseMass=0.0,
            baseVisualShapeIndex=shape,
            basePosition=T[:3, 3].tolist(),
            physicsClientId=cid,
        )
        self.draw_triad(-1, T, 0.08 * self.scale)
        return int(body)

    def step(self, seconds: float = 0.0) -> None:
        """Let the window redraw (no dynamics: joints are reset, not driven)."""
        pb.stepSimulation(physicsClientId=self.client_id())
        if seconds > 0:
            time.sleep(seconds)

    def screenshot(self, path: str | os.PathLike[str]) -> Path:
        """Save the window as a PNG: the X screen's pixels, else the 3D view.

        The window is grabbed from the X display (sliders, triads and text
        included), at the place ``xdotool`` reports or the top-left corner;
        where that is not possible, ``getCameraImage`` with the OpenGL
        renderer and the window's own camera draws the 3D view (the arm and
        the target, without debug lines and sliders).
        """
        self.step(0.3)  # the GUI thread draws the last changes
        try:
            image = self._grab()
        except (OSError, ImportError, ValueError):
            image = None
        if image is None:
            image = self._camera_image()
        buffer = io.BytesIO()
        image.save(buffer, format="PNG", optimize=True)
        return atomic_write_bytes(path, buffer.getvalue())

    def _window_box(self) -> tuple[int, int, int, int]:
        width, height = self.size
        if shutil.which("xdotool"):
            found = subprocess.run(
                [
                    "xdotool",
                    "search",
                    "--name",
                    WINDOW_NAME,
                    "getwindowgeometry",
                    "--shell",
                ],
                capture_output=True,
                text=True,
                timeout=10,
                check=False,
            )
            geo = dict(
                line.split("=", 1) for line in found.stdout.split() if "=" in line
            )
            if {"X", "Y", "WIDTH", "HEIGHT"} <= set(geo):
                x, y = int(geo["X"]), int(geo["Y"])
                return x, y, x + int(geo["WIDTH"]), y + int(geo["HEIGHT"])
        return 0, 0, width, height

    def _grab(self):  # -> PIL.Image.Image | None
        from PIL import ImageGrab

        display = os.environ.get("DISPLAY")
        if not display:
            return None
        image = ImageGrab.grab(bbox=self._window_box(), xdisplay=display)
        pixels = np.asarray(image)
        if pixels.size == 0 or pixels.std() < 1.0:  # nothing drawn there
            return None
        return image.convert("RGB")

    def _camera_image(self):  # -> PIL.Image.Image
        from PIL import Image

        cid = self.client_id()
        width, height = self.size
        camera = pb.getDebugVisualizerCamera(physicsClientId=cid)
        _, _, rgba, _, _ = pb.getCameraImage(
            width,
            height,
            viewMatrix=camera[2],
            projectionMatrix=camera[3],
            renderer=pb.ER_BULLET_HARDWARE_OPENGL,
            physicsClientId=cid,
        )
        pixels = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)
        return Image.fromarray(pixels[..., :3])
