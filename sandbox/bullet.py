"""PyBullet DIRECT sessions on an arm: FK, replay and snapshots through PyBullet.

Owns :class:`BulletArm`, a context manager around one PyBullet client in
DIRECT mode (no window, no GUI thread).  Does not own the URDF text
(:mod:`sandbox.urdf`) or the statistics comparing PyBullet with our FK
(:mod:`sandbox.compare`).

Usage::

    with BulletArm(robot) as arm:                # DHRobot -> to_urdf -> loadURDF
        T = arm.fk(q)                            # (4, 4) T_world_tool0
        frames = arm.link_frames(q)              # (n, 4, 4): DH frames 1..n
    with BulletArm.from_urdf("pybullet_data:franka_panda/panda.urdf",
                             ee_link="panda_link8") as arm:
        T = arm.fk(q, exact=False)

Attributes of an open session: ``client`` (the ``physicsClientId``), ``body``
(the body id), ``n`` (movable joints on the chain to the end effector),
``joint_indices`` (their PyBullet joint indices, base to tip),
``dof_indices`` (every movable joint of the body in index order, a vendor
URDF's gripper fingers included: what ``calculateInverseKinematics`` takes and
returns one value for; read once when the body is loaded), ``arm_in_dofs``
(where ``joint_indices`` sit in ``dof_indices``), ``ee_index`` (the
end-effector link index), ``frame_indices`` (the links after joints 1..n),
``qlim`` (n, 2) as PyBullet read it, and ``link_index(name)``.  Code
that calls PyBullet itself takes the id from ``client_id()`` (which refuses a
closed session) and checks joint vectors with ``check_q(q)``.

Rules it follows (STYLE.md section 8):

* one ``connect(DIRECT)`` per session; every PyBullet call passes
  ``physicsClientId``; :meth:`close` (and ``__exit__``, also on an exception
  or KeyboardInterrupt) always disconnects; there is no module-level client;
* link poses are read with ``computeForwardKinematics=True``, otherwise
  ``getLinkState`` may return the state before the last joint reset;
* **two readings** of a link pose.  ``exact=True`` (default) reads the
  centre-of-mass fields 0/1 of ``getLinkState``, which PyBullet returns in
  double precision, and removes the link's local inertial frame (from
  ``getDynamicsInfo``); in a URDF from :func:`sandbox.urdf.to_urdf` that frame
  is the identity, so the COM fields *are* the link frames.  ``exact=False``
  reads the URDF link-frame fields 4/5, which come back rounded to single
  precision (a 0.088 m offset reads 0.08799999952): about 1e-7 m and rad.
  PyBullet quaternions are x, y, z, w and are converted at this boundary.

A URDF path may be written ``pybullet_data:<relative path>`` to refer to the
files shipped with PyBullet (``pybullet_data.getDataPath()``), for example
``pybullet_data:kuka_iiwa/model.urdf``.
"""

from __future__ import annotations

import importlib
import io
import os
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType, TracebackType

import numpy as np
import numpy.typing as npt

from sandbox._io import atomic_write_bytes, atomic_write_text
from sandbox.dh import DHRobot, check_q
from sandbox.errors import BulletError, ShapeError
from sandbox.spatial import invert_pose, pose_from_xyz_quat_xyzw
from sandbox.urdf import to_urdf


def _import_pybullet() -> ModuleType:
    """Import pybullet without its "pybullet build time" banner.

    The banner is a C-level print to file descriptor 2 when the extension
    loads; a command's stderr would then hold two lines where the CLI
    contract promises one.  Only that import is silenced: fd 2 is restored
    right after, and nothing is redirected while the sandbox runs.
    """
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 2)
            return importlib.import_module("pybullet")
    finally:
        os.dup2(saved, 2)
        os.close(saved)


pb = _import_pybullet()


__all__ = ["BulletArm", "resolve_urdf_path", "PYBULLET_DATA_PREFIX"]

#: Prefix of URDF paths inside PyBullet's own data folder.
PYBULLET_DATA_PREFIX = "pybullet_data:"

#: Time step of the position-controlled replay [s] (PyBullet's default).
REPLAY_TIME_STEP = 1.0 / 240.0


def resolve_urdf_path(path: str | Path) -> Path:
    """A URDF path as a file that exists; ``pybullet_data:`` resolved.

    Raises
    ------
    BulletError
        When the file does not exist.

    Examples
    --------
    >>> resolve_urdf_path("pybullet_data:kuka_iiwa/model.urdf").name
    'model.urdf'
    """
    text = str(path)
    if text.startswith(PYBULLET_DATA_PREFIX):
        import pybullet_data

        resolved = Path(pybullet_data.getDataPath()) / text[len(PYBULLET_DATA_PREFIX) :]
    else:
        resolved = Path(text)
    if not resolved.is_file():
        raise BulletError(
            f"URDF {text!r}: expected an existing file, got no file at "
            f"{str(resolved)!r}. Use '{PYBULLET_DATA_PREFIX}<path>' for files "
            "shipped with PyBullet."
        )
    return resolved


def _pose(pos: Sequence[float], quat_xyzw: Sequence[float]) -> npt.NDArray[np.float64]:
    return pose_from_xyz_quat_xyzw(np.asarray(pos), np.asarray(quat_xyzw))


class BulletArm:
    """One arm in its own PyBullet DIRECT client (a context manager).

    Parameters
    ----------
    robot : DHRobot
        The arm; it is written with :func:`sandbox.urdf.to_urdf` and loaded
        with a fixed base.  The end effector is ``tool0`` and the frames
        ``link1..link{n}`` are the DH frames.
    visuals : bool
        Load the visual geometry (default; :meth:`snapshot` needs it).
        ``visuals=False`` saves the 15-20 ms the visuals add to loading
        the UR5 (see :func:`sandbox.urdf.to_urdf`), for kinematics only;
        ``connect`` itself costs the same either way (8 to 40 ms measured
        here, depending on the machine's load).

    Raises
    ------
    BulletError
        When PyBullet cannot connect or refuses the URDF.

    See Also
    --------
    BulletArm.from_urdf : any URDF file with a named end-effector link.

    Examples
    --------
    >>> import sandbox
    >>> robot = sandbox.load_robot("ur5")
    >>> with BulletArm(robot) as arm:
    ...     T = arm.fk([0.1, -0.5, 0.4, 0.0, 0.3, 0.2])
    >>> bool(abs(T - robot.fkine([0.1, -0.5, 0.4, 0.0, 0.3, 0.2])).max() < 1e-12)
    True
    """

    def __init__(self, robot: DHRobot, *, visuals: bool = True) -> None:
        if not isinstance(robot, DHRobot):
            raise BulletError(
                f"BulletArm: expected a DHRobot, got {type(robot).__name__}. "
                "Use BulletArm.from_urdf(path, ee_link=...) for a URDF file."
            )
        self.robot: DHRobot | None = robot
        self._visuals = visuals
        with tempfile.TemporaryDirectory(prefix="sandbox-urdf-") as tmp:
            text = to_urdf(robot, visuals=visuals)
            path = atomic_write_text(Path(tmp) / "arm.urdf", text)
            self._open(path, "tool0", [f"link{i}" for i in range(1, robot.n + 1)])
        if self.n != robot.n:  # cannot happen with to_urdf; guard the contract
            self.close()
            raise BulletError(
                f"BulletArm: {robot.name!r} has {robot.n} joints but PyBullet "
                f"found {self.n} movable joints in the generated URDF"
            )

    @classmethod
    def from_urdf(cls, path: str | Path, ee_link: str | None = None) -> BulletArm:
        """Open a session on any URDF file.

        Parameters
        ----------
        path : str or Path
            A URDF file, or ``pybullet_data:<relative path>``.
        ee_link : str, optional
            Name of the end-effector link; default the last link of the file.
            The movable joints between the root and this link, in chain
            order, are the arm's joints (a gripper's finger joints are not).

        Returns
        -------
        arm : BulletArm
            ``link_frames`` returns the child links of those joints.

        Raises
        ------
        BulletError
            When the file is missing or unreadable, or ``ee_link`` is unknown
            (the message lists the link names).
        """
        resolved = resolve_urdf_path(path)
        arm = cls.__new__(cls)
        arm.robot = None
        arm._visuals = True
        arm._open(resolved, ee_link, None)
        return arm

    # -- session ---------------------------------------------------------------
    def _open(
        self, path: Path, ee_link: str | None, frame_links: list[str] | None
    ) -> None:
        self.client: int | None = None
        client = pb.connect(pb.DIRECT)
        if client < 0:
            raise BulletError("PyBullet: could not connect a DIRECT client")
        self.client = client
        try:
            self._load(path, ee_link, frame_links)
        except BaseException:
            self.close()
            raise

    def _load(
        self, path: Path, ee_link: str | None, frame_links: list[str] | None
    ) -> None:
        cid = self.client
        try:
            self.body = pb.loadURDF(
                str(path),
                useFixedBase=True,
                flags=pb.URDF_USE_INERTIA_FROM_FILE,
                physicsClientId=cid,
            )
        except pb.error:
            raise BulletError(
                f"URDF {str(path)!r}: PyBullet could not load it (is it valid "
                "URDF? try 'check_urdf' on it)"
            ) from None
        self._names: dict[str, int] = {
            pb.getBodyInfo(self.body, physicsClientId=cid)[0].decode(): -1
        }
        infos = [
            pb.getJointInfo(self.body, j, physicsClientId=cid)
            for j in range(pb.getNumJoints(self.body, physicsClientId=cid))
        ]
        for info in infos:
            self._names[info[12].decode()] = info[0]
        self.ee_index = len(infos) - 1 if ee_link is None else self.link_index(ee_link)
        # Walk from the end effector to the root, keeping the movable joints.
        chain = []
        j = self.ee_index
        while j >= 0:
            if infos[j][2] != pb.JOINT_FIXED:
                chain.append(j)
            j = infos[j][16]
        self.joint_indices: tuple[int, ...] = tuple(reversed(chain))
        self.n = len(self.joint_indices)
        # Every movable joint of the body, in index order: the joints
        # calculateInverseKinematics takes and returns one value for (a
        # vendor URDF's gripper fingers too).  Read once per session: the body
        # never changes while the session is open.
        self.dof_indices: tuple[int, ...] = tuple(
            int(info[0]) for info in infos if info[2] != pb.JOINT_FIXED
        )
        # Where joint_indices sit inside dof_indices.
        self.arm_in_dofs: tuple[int, ...] = tuple(
            self.dof_indices.index(j) for j in self.joint_indices
        )
        self._reset_velocities = [[0.0]] * self.n
        if frame_links is None:
            self.frame_indices = self.joint_indices
        else:
            self.frame_indices = tuple(self.link_index(nm) for nm in frame_links)
        self.qlim = np.array(
            [[infos[j][8], infos[j][9]] for j in self.joint_indices], dtype=np.float64
        ).reshape(self.n, 2)
        self.max_force = np.array([infos[j][10] for j in self.joint_indices])
        # T_com_link per link (root -1 included): the inverse of the local
        # inertial frame T_link_com, to turn exact COM poses into link frames.
        self._T_com_link = {}
        for link in self._names.values():
            dyn = pb.getDynamicsInfo(self.body, link, physicsClientId=cid)
            self._T_com_link[link] = invert_pose(_pose(dyn[3], dyn[4]))

    def close(self) -> None:
        """Disconnect the client (idempotent)."""
        client, self.client = getattr(self, "client", None), None
        if client is not None and pb.isConnected(physicsClientId=client):
            pb.disconnect(physicsClientId=client)

    def __enter__(self) -> BulletArm:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:  # noqa: S110 - interpreter shutdown: nothing to do
            pass

    def client_id(self) -> int:
        """Return the open session's ``physicsClientId``.

        For direct PyBullet calls: the same value as the attribute ``client``,
        which reads None once the session is closed, whereas this method
        refuses a closed session.

        Raises
        ------
        BulletError
            If the session is closed.
        """
        if self.client is None:
            raise BulletError(
                "BulletArm: the session is closed; open a new one with "
                "'with BulletArm(robot) as arm:'"
            )
        return self.client

    # -- names -----------------------------------------------------------------
    @property
    def link_names(self) -> tuple[str, ...]:
        """All link names, root first, in PyBullet index order."""
        return tuple(sorted(self._names, key=self._names.__getitem__))

    def link_index(self, name: str | int) -> int:
        """PyBullet link index of a link name (-1 for the root link).

        Raises
        ------
        BulletError
            For an unknown name; the message lists the available names.
        """
        if isinstance(name, (int, np.integer)) and not isinstance(name, bool):
            if -1 <= int(name) < len(self._names) - 1:
                return int(name)
            raise BulletError(
                f"link index {int(name)}: expected -1..{len(self._names) - 2}, "
                f"got {int(name)}"
            )
        if name not in self._names:
            raise BulletError(
                f"link {name!r}: expected one of {list(self.link_names)}, got "
                f"{name!r}. Check the spelling in the URDF."
            )
        return self._names[name]

    # -- kinematics ------------------------------------------------------------
    def check_q(self, q: npt.ArrayLike, name: str = "q") -> npt.NDArray[np.float64]:
        """Return ``q`` as float64 of shape (..., n) for this arm, or raise.

        For an arm built from a :class:`~sandbox.dh.DHRobot` this is
        :func:`sandbox.dh.check_q` on that robot; for an arm loaded with
        :meth:`from_urdf`, the last axis must be ``n`` and every value finite.

        Raises
        ------
        ShapeError
            On a wrong last axis or non-finite values; the message names
            ``name``.
        """
        if self.robot is not None:
            arr = check_q(self.robot, q, name)
        else:
            arr = np.asarray(q, dtype=np.float64)
            if arr.shape[-1:] != (self.n,) or not np.all(np.isfinite(arr)):
                raise ShapeError(
                    f"{name} for this URDF arm needs shape (..., {self.n}) with "
                    f"finite values, got shape {arr.shape}"
                )
        return arr

    def set_q(self, q: npt.ArrayLike) -> None:
        """Reset the joints to ``q`` (shape (n,), rad or m) with zero velocity."""
        cid = self.client_id()
        q = self.check_q(q)
        if q.shape != (self.n,):
            raise ShapeError(
                f"set_q needs one configuration, shape ({self.n},), got {q.shape}"
            )
        if not self.n:
            return
        # One call for all joints (a third of the time of n resetJointState
        # calls); the same positions and zero velocities.
        pb.resetJointStatesMultiDof(
            self.body,
            self.joint_indices,
            [[v] for v in q.tolist()],
            targetVelocities=self._reset_velocities,
            physicsClientId=cid,
        )

    def _link_pose(self, link: int, exact: bool) -> npt.NDArray[np.float64]:
        cid = self.client_id()
        if link == -1:  # PyBullet places the root by its COM frame, exactly
            pos, orn = pb.getBasePositionAndOrientation(self.body, physicsClientId=cid)
            return _pose(pos, orn) @ self._T_com_link[-1]
        state = pb.getLinkState(
            self.body, link, computeForwardKinematics=True, physicsClientId=cid
        )
        if exact:
            return _pose(state[0], state[1]) @ self._T_com_link[link]
        return _pose(state[4], state[5])

    def fk(
        self, q: npt.ArrayLike, link: str | int | None = None, exact: bool = True
    ) -> npt.NDArray[np.float64]:
        """Pose of a link in the world, ``T_world_link``, shape (4, 4).

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint values [rad or m].
        link : str or int, optional
            Link name or index; default the end effector.
        exact : bool
            True: COM fields 0/1 (double precision) with the local inertial
            frame removed; False: link-frame fields 4/5 (single precision).
        """
        self.set_q(q)
        index = self.ee_index if link is None else self.link_index(link)
        return self._link_pose(index, exact)

    def link_frames(
        self, q: npt.ArrayLike, exact: bool = True
    ) -> npt.NDArray[np.float64]:
        """Frames of the links after joints 1..n, shape (n, 4, 4).

        For an arm from a DHRobot these are DH frames 1..n (compare with
        ``robot.fkine_all(q)[1:]``); for a URDF file, the child links of the
        movable joints.
        """
        self.set_q(q)
        return np.stack([self._link_pose(i, exact) for i in self.frame_indices])

    # -- trajectories ----------------------------------------------------------
    def replay(
        self,
        t: npt.ArrayLike,
        q: npt.ArrayLike,
        mode: str = "kinematic",
        exact: bool = True,
    ) -> npt.NDArray[np.float64]:
        """End-effector poses along a joint trajectory, shape (len(t), 4, 4).

        Parameters
        ----------
        t : array_like, shape (m,)
            Sample times [s], non-decreasing.
        q : array_like, shape (m, n)
            Joint values at those times [rad or m].
        mode : {"kinematic", "position"}
            ``"kinematic"`` resets the joints to every sample (exact, what a
            kinematic check wants).  ``"position"`` starts at ``q[0]`` and
            steps the simulation (time step :data:`REPLAY_TIME_STEP`, no
            gravity) under ``POSITION_CONTROL`` towards each sample with the
            URDF's effort limits; the pose is read when the simulated time
            reaches ``t[k]``, so it lags behind (gains and timing, bullet3
            issues 2333, 2140).
        """
        cid = self.client_id()
        t = np.asarray(t, dtype=np.float64)
        q = self.check_q(q)
        if t.ndim != 1 or q.shape != (t.size, self.n):
            raise ShapeError(
                f"replay needs t of shape (m,) and q of shape (m, {self.n}), got "
                f"{t.shape} and {q.shape}"
            )
        if t.size and (not np.all(np.isfinite(t)) or np.any(np.diff(t) < 0)):
            raise ShapeError("replay: t must be finite and non-decreasing")
        if mode == "kinematic":
            return (
                np.stack([self.fk(qk, exact=exact) for qk in q])
                if t.size
                else np.zeros((0, 4, 4))
            )
        if mode != "position":
            raise BulletError(
                f"replay mode: expected 'kinematic' or 'position', got {mode!r}"
            )
        if not t.size:
            return np.zeros((0, 4, 4))
        pb.setGravity(0.0, 0.0, 0.0, physicsClientId=cid)
        pb.setTimeStep(REPLAY_TIME_STEP, physicsClientId=cid)
        self.set_q(q[0])
        sim_time = float(t[0])
        poses = []
        for tk, qk in zip(t, q, strict=True):
            pb.setJointMotorControlArray(
                self.body,
                list(self.joint_indices),
                pb.POSITION_CONTROL,
                targetPositions=[float(v) for v in qk],
                forces=[float(f) for f in self.max_force],
                physicsClientId=cid,
            )
            while sim_time < tk - 1e-12:
                pb.stepSimulation(physicsClientId=cid)
                sim_time += REPLAY_TIME_STEP
            poses.append(self._link_pose(self.ee_index, exact))
        return np.stack(poses)

    def joint_positions(self) -> npt.NDArray[np.float64]:
        """Current joint values as PyBullet holds them, shape (n,)."""
        cid = self.client_id()
        states = pb.getJointStates(
            self.body, list(self.joint_indices), physicsClientId=cid
        )
        return np.array([s[0] for s in states], dtype=np.float64)

    # -- pictures --------------------------------------------------------------
    def snapshot(
        self,
        path: str | Path,
        q: npt.ArrayLike,
        width: int = 480,
        height: int = 360,
        yaw: float = 50.0,
        pitch: float = -25.0,
    ) -> Path:
        """Render the arm at ``q`` with TinyRenderer (headless) into a PNG.

        Parameters
        ----------
        path : str or Path
            PNG file to write (atomically; parent folders created).
        q : array_like, shape (n,)
            Joint values [rad or m].
        width, height : int
            Image size [pixels].
        yaw, pitch : float
            Camera direction [deg], as PyBullet's ``computeViewMatrixFromYawPitchRoll``.

        Returns
        -------
        path : Path
            The file written.
        """
        from PIL import Image

        cid = self.client_id()
        if not self._visuals:
            raise BulletError(
                "snapshot: expected a session with visual geometry, got one opened "
                "with visuals=False. Open it with BulletArm(robot)."
            )
        if (
            not (isinstance(width, int) and isinstance(height, int))
            or min(width, height) < 16
            or max(width, height) > 4096
        ):
            raise BulletError(
                f"snapshot size: expected integers 16..4096, got {width!r} x {height!r}"
            )
        self.set_q(q)
        points = [self._link_pose(i, True)[:3, 3] for i in self._names.values()]
        lo, hi = np.min(points, axis=0), np.max(points, axis=0)
        target = (lo + hi) / 2
        distance = max(float(np.linalg.norm(hi - lo)) * 1.6, 0.5)
        view = pb.computeViewMatrixFromYawPitchRoll(
            target.tolist(), distance, yaw, pitch, 0.0, 2, physicsClientId=cid
        )
        proj = pb.computeProjectionMatrixFOV(
            45.0, width / height, 0.01, 100.0, physicsClientId=cid
        )
        _, _, rgba, _, _ = pb.getCameraImage(
            width,
            height,
            viewMatrix=view,
            projectionMatrix=proj,
            renderer=pb.ER_TINY_RENDERER,
            physicsClientId=cid,
        )
        pixels = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)
        buffer = io.BytesIO()
        Image.fromarray(pixels[..., :3]).save(buffer, format="PNG")
        return atomic_write_bytes(path, buffer.getvalue())

    def __repr__(self) -> str:
        state = "closed" if self.client is None else f"client={self.client}"
        name = self.robot.name if self.robot is not None else "urdf"
        return f"<BulletArm {name!r} n={self.n} {state}>"
