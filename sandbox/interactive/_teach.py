"""``robot.teach()`` for the sandbox: one slider per joint in a GUI window.

Owns the teach loop: sliders within the joint limits, the DH frames (our
own FK, so a triad off its link would show a disagreement with PyBullet),
the tool pose and joint values as live text, a line for ``sandbox fk``
printed on Enter, and the IK target with its solutions cycled by ``n``.
Does not own the window (:class:`~sandbox.interactive._gui.GuiArm`).
"""

from __future__ import annotations

import sys
from pathlib import Path
from types import TracebackType
from typing import TextIO

import numpy as np
import numpy.typing as npt

from sandbox.bullet import pb
from sandbox.dh import DHRobot, check_q
from sandbox.errors import NoClosedForm, SandboxError
from sandbox.interactive._gui import GuiArm
from sandbox.tables import xyz_rpy_from_pose
from sandbox.units import deg_from_rad, rad_from_deg

#: Keys the window answers (PyBullet key codes).
KEY_PRINT = pb.B3G_RETURN
KEY_NEXT = ord("n")

#: Two IK solutions closer than this in every joint are the same one [rad, m].
SAME_SOLUTION = 1e-6

#: Seeded starts of numeric IK when the arm has no closed form.
NUMERIC_STARTS = 8


def ik_solutions(
    robot: DHRobot, T: npt.ArrayLike, q_start: npt.ArrayLike
) -> npt.NDArray[np.float64]:
    """Every IK solution of ``T`` within the limits, shape (k, n).

    The closed form (:func:`sandbox.ik.analytic`) where the arm has one;
    otherwise numeric IK (:func:`sandbox.ik.numeric`) from ``q_start`` and
    from :data:`NUMERIC_STARTS` seeded starts spread over the limits,
    duplicates dropped.
    """
    from sandbox import ik

    try:
        found = np.asarray(ik.analytic(robot, T), dtype=np.float64)
    except NoClosedForm:
        # Seeded starts spread over the limits: a redundant arm (7 joints)
        # reaches one pose along a whole family of configurations.
        rng = np.random.default_rng(0)
        starts = rng.uniform(
            robot.qlim[:, 0], robot.qlim[:, 1], (NUMERIC_STARTS, robot.n)
        )
        results = [ik.numeric(robot, T, q0=q0, rng=0) for q0 in (q_start, *starts)]
        found = np.array([r.q for r in results if r.success]).reshape(-1, robot.n)
    lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
    found = found[np.all((found >= lo) & (found <= hi), axis=1)]
    unique: list[npt.NDArray[np.float64]] = []
    for q in found:
        if all(np.max(np.abs(q - u)) > SAME_SOLUTION for u in unique):
            unique.append(q)
    return np.array(unique).reshape(-1, robot.n)


class TeachSession:
    """Sliders per joint, DH triads and the live tool pose (a context manager).

    Parameters
    ----------
    robot : DHRobot
        The arm.
    q0 : array_like, shape (n,), optional
        Start configuration [rad, m] within the limits; default zeros
        (clipped into the limits).
    deg : bool
        Sliders, text and the printed line in degrees for revolute joints.
    target : ndarray, shape (4, 4), optional
        IK target ``T_base_tool``: drawn as a marker, its solutions cycled
        with the ``n`` key or the button.
    name : str
        How the robot is named in the printed ``sandbox fk`` line.
    out : file, optional
        Where printed lines go (default ``sys.stdout``).
    size : (int, int)
        Window size [pixels].
    """

    def __init__(
        self,
        robot: DHRobot,
        q0: npt.ArrayLike | None = None,
        *,
        deg: bool = False,
        target: npt.ArrayLike | None = None,
        name: str = "",
        out: TextIO | None = None,
        size: tuple[int, int] = (1024, 768),
    ) -> None:
        self.robot, self.deg = robot, deg
        self.name = name or robot.name
        self.out = out or sys.stdout
        lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
        if q0 is None:
            q = np.clip(np.zeros(robot.n), lo, hi)
        else:
            q = check_q(robot, q0, "q0")
            if np.any(q < lo) or np.any(q > hi):
                raise SandboxError(
                    f"q0 for {robot.name!r}: expected values within the joint "
                    f"limits {robot.qlim.tolist()}, got {q.tolist()}"
                )
        self.arm = GuiArm(robot, width=size[0], height=size[1])
        self.target = None if target is None else np.asarray(target, dtype=float)
        self.solutions = np.zeros((0, robot.n))
        self.choice = -1
        if self.target is not None:
            self.arm.marker(self.target)
            self.solutions = ik_solutions(robot, self.target, q)
        self._last: npt.NDArray[np.float64] | None = None
        self.set_sliders(q)

    # -- controls ---------------------------------------------------------------
    def _shown(self, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Joint values as the sliders show them (deg for revolute with --deg)."""
        q = np.asarray(q, dtype=np.float64)
        if not self.deg:
            return q
        return np.where(self.robot.is_prismatic, q, deg_from_rad(q))

    def set_sliders(self, q: npt.ArrayLike) -> None:
        """Put every slider at ``q`` [rad, m] (PyBullet cannot move a slider,
        so the controls are made again) and move the arm there."""
        with self.arm.batch():
            self._make_controls(q)
            self.update()

    def _make_controls(self, q: npt.ArrayLike) -> None:
        cid = self.arm.client_id()
        pb.removeAllUserParameters(physicsClientId=cid)
        shown, lims = self._shown(q), self._shown(self.robot.qlim.T).T
        self.sliders = []
        for j in range(self.robot.n):
            unit = "m" if self.robot.is_prismatic[j] else ("deg" if self.deg else "rad")
            self.sliders.append(
                pb.addUserDebugParameter(
                    f"q{j + 1} [{unit}]",
                    lims[j, 0],
                    lims[j, 1],
                    shown[j],
                    physicsClientId=cid,
                )
            )
        self.buttons = {
            "print": pb.addUserDebugParameter(
                "print 'sandbox fk' line (Enter)", 1, 0, 0, physicsClientId=cid
            )
        }
        if self.target is not None:
            self.buttons["next"] = pb.addUserDebugParameter(
                "next IK solution (n)", 1, 0, 0, physicsClientId=cid
            )
        self._pressed = dict.fromkeys(self.buttons, 0.0)

    def read_q(self) -> npt.NDArray[np.float64]:
        """The sliders' values as joint values [rad, m], shape (n,)."""
        cid = self.arm.client_id()
        shown = np.array(
            [pb.readUserDebugParameter(s, physicsClientId=cid) for s in self.sliders]
        )
        if not self.deg:
            return shown
        return np.where(self.robot.is_prismatic, shown, rad_from_deg(shown))

    # -- what the window shows -------------------------------------------------------
    def fk_line(self, q: npt.ArrayLike) -> str:
        """``sandbox fk NAME Q1 .. Qn [--deg]``: paste it to check the pose."""
        values = " ".join(f"{v:.6g}" for v in self._shown(q))
        return f"sandbox fk {self.name} {values}" + (" --deg" if self.deg else "")

    def pose_text(self, q: npt.ArrayLike) -> str:
        """``tool xyz = [...] m  rpy = [...] deg`` at ``q``."""
        xyz, rpy = xyz_rpy_from_pose(self.robot.fkine(q))
        return (
            f"tool xyz = [{', '.join(f'{v:.4f}' for v in xyz)}] m   rpy = ["
            + ", ".join(f"{round(v, 1) + 0.0:.1f}" for v in deg_from_rad(rpy))
            + "] deg"
        )

    def update(self) -> npt.NDArray[np.float64]:
        """Read the sliders, put the arm there; redraw when they moved.

        The joints are reset on every step, so a mouse drag on a link in the
        3D view (PyBullet's picking) cannot leave the arm away from its
        sliders and its text.
        """
        q = self.read_q()
        self.arm.set_q(q)
        if self._last is not None and np.array_equal(q, self._last):
            return q
        self._last = q
        frames = np.concatenate([self.robot.fkine_all(q), self.robot.fkine(q)[None]])
        self.arm.draw_frames(frames)
        unit = "deg" if self.deg else "rad"
        shown = ", ".join(f"{v:.3f}" for v in self._shown(q))
        xyz_text, rpy_text = self.pose_text(q).split("   ")
        self.arm.text("xyz", xyz_text, 0)
        self.arm.text("rpy", f"     {rpy_text}", 1)
        self.arm.text("q", f"q = [{shown}] {unit}", 2)
        return q

    # -- keys and buttons -----------------------------------------------------------
    def _triggered(self) -> set[str]:
        cid = self.arm.client_id()
        asked = set()
        keys = pb.getKeyboardEvents(physicsClientId=cid)
        # On release: a quick press and release between two polls reports
        # only the release (state 4), and a slow one reports it once too.
        for code, what in ((KEY_PRINT, "print"), (KEY_NEXT, "next")):
            if keys.get(code, 0) & pb.KEY_WAS_RELEASED:
                asked.add(what)
        for what, button in self.buttons.items():
            value = pb.readUserDebugParameter(button, physicsClientId=cid)
            if value > self._pressed[what]:
                self._pressed[what] = value
                asked.add(what)
        return asked

    def next_solution(self) -> str:
        """Move to the next IK solution of the target; return what was done."""
        if self.target is None:
            return "no --target given: no IK solution to show"
        k = len(self.solutions)
        if k == 0:
            return "the target is unreachable: no IK solution within the limits"
        self.choice = (self.choice + 1) % k
        q = self.solutions[self.choice]
        self.set_sliders(q)
        err = float(np.max(np.abs(self.robot.fkine(q) - self.target)))
        label = f"IK solution {self.choice + 1}/{k}"
        self.arm.text("ik", f"{label} (press n for the next)", 3, rgb=(0.7, 0.3, 0))
        return f"{label}: {self.fk_line(q)}   (max |T - target| = {err:.1e})"

    def handle_input(self) -> None:
        """Answer Enter / ``n`` and the buttons, printing to ``out``."""
        asked = self._triggered()
        if "next" in asked:
            self.out.write(self.next_solution() + "\n")
        if "print" in asked:
            q = self.read_q()
            self.out.write(f"{self.fk_line(q)}   # {self.pose_text(q)}\n")
        self.out.flush()

    def run(
        self,
        frames: int | None = None,
        screenshot: str | Path | None = None,
        period: float = 1.0 / 30.0,
    ) -> Path | None:
        """Loop until the window closes (or ``frames`` steps); save a PNG."""
        k = 0
        try:
            while frames is None or k < frames:
                with self.arm.batch():
                    self.update()
                    self.handle_input()
                self.arm.step(period)
                k += 1
        except pb.error:  # the window was closed
            return None
        return self.arm.screenshot(screenshot) if screenshot else None

    def close(self) -> None:
        self.arm.close()

    def __enter__(self) -> TeachSession:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
