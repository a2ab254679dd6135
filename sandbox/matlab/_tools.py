"""Shared pieces of the MATLAB readers: checked values and transforms.

Package-private helper of :mod:`sandbox.matlab`: option parsing, joint
limits and poses checked with the line named, building a checked
:class:`~sandbox.dh.DHLink`/:class:`~sandbox.dh.DHRobot`, and the transform
functions of both toolboxes (``transl``, ``trotx``, ``rpy2tr``, ``eul2tr``,
``trvec2tform``, ``eul2tform``) and the two DH link transforms.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from sandbox.dh import DHLink, DHRobot
from sandbox.errors import SandboxError
from sandbox.matlab._eval import Interpreter
from sandbox.matlab._values import MObject, describe, num, scalar

# -- small helpers ---------------------------------------------------------------
_DYNAMICS = ("m", "I", "r", "Jm", "G", "B", "Tc")


def _text(value: Any, ip: Interpreter, line: int, what: str) -> str:
    if not isinstance(value, str):
        raise ip.fail(line, f"{what}: expected text, got {describe(value)}")
    return str(value)


def _qlim(
    value: Any, ip: Interpreter, line: int, what: str
) -> tuple[float, float] | None:
    if isinstance(value, np.ndarray) and value.size == 0:
        return None
    if not isinstance(value, np.ndarray) or value.size != 2:
        raise ip.fail(line, f"{what}: expected [low high], got {describe(value)}")
    low, high = (float(v) for v in value.ravel())
    if not (math.isfinite(low) and math.isfinite(high)):
        raise ip.fail(line, f"{what}: expected finite limits, got [{low!r} {high!r}]")
    if low > high:
        raise ip.fail(
            line,
            f"{what}: low must not exceed high, got [{low!r} {high!r}]. "
            "Are the limits reversed?",
        )
    return (low, high)


class SE3(MObject):
    """The toolbox's ``SE3`` pose: a value (copied when a field is set)."""

    kind = "SE3 pose"
    value_type = True

    def __init__(self, T: np.ndarray) -> None:
        self.T = T

    def copy(self) -> SE3:
        return SE3(self.T.copy())

    def get(self, name: str, ip: Interpreter, line: int) -> Any:
        if name == "t":
            return self.T[:3, [3]].copy()
        if name == "R":
            return self.T[:3, :3].copy()
        if name == "T":
            return self.T.copy()
        if name in ("n", "o", "a"):
            return self.T[:3, ["noa".index(name)]].copy()
        return super().get(name, ip, line)

    def set(self, name: str, value: Any, ip: Interpreter, line: int) -> None:
        if name == "t":
            if not isinstance(value, np.ndarray) or value.size != 3:
                raise ip.fail(line, f"SE3.t: expected [x; y; z], got {describe(value)}")
            t = value.ravel()
            if not np.all(np.isfinite(t)):
                raise ip.fail(line, "SE3.t: the translation must be finite")
            self.T[:3, 3] = t
        elif name == "R":
            if not isinstance(value, np.ndarray) or value.shape != (3, 3):
                raise ip.fail(
                    line, f"SE3.R: expected a 3x3 rotation, got {describe(value)}"
                )
            self.T = _pose(_homog(value, self.T[:3, 3]), ip, line, "SE3.R")
        elif name == "T":
            self.T = _pose(value, ip, line, "SE3.T")
        else:
            super().set(name, value, ip, line)

    def method(self, name: str, args: list[Any], ip: Interpreter, line: int) -> Any:
        if name == "inv" and not args:
            R = self.T[:3, :3]
            return SE3(_homog(R.T, -R.T @ self.T[:3, 3]))
        if name == "double" and not args:
            return self.T.copy()
        if name == "transl" and not args:
            return num(self.T[:3, 3])
        if name in ("plot", "print", "display", "animate", "disp"):
            ip.note(line, f"SE3 {name}(...) ignored: it does not change the arm")
            return num(np.zeros((0, 0)))
        return NotImplemented

    def binop(self, op: str, left: Any, right: Any, ip: Interpreter, line: int) -> Any:
        if op != "*":
            raise ip.fail(
                line, f"{op!r} of an SE3 pose is not supported; compose with '*'"
            )
        a = left.T if isinstance(left, SE3) else left
        b = right.T if isinstance(right, SE3) else right
        for side in (a, b):
            if not (isinstance(side, np.ndarray) and side.shape == (4, 4)):
                raise ip.fail(
                    line, f"an SE3 pose times {describe(side)}: expected a pose"
                )
        return SE3(a @ b)


def _matrix(value: Any) -> Any:
    """A 4x4 matrix for an SE3 pose, any other value as it is."""
    return value.T.copy() if isinstance(value, SE3) else value


def _pose(value: Any, ip: Interpreter, line: int, what: str) -> np.ndarray:
    value = _matrix(value)
    if not isinstance(value, np.ndarray) or value.shape != (4, 4):
        raise ip.fail(
            line, f"{what}: expected a 4x4 homogeneous transform, got {describe(value)}"
        )
    R = value[:3, :3]
    if not (
        np.all(np.isfinite(value))
        and np.allclose(value[3], [0, 0, 0, 1], atol=1e-12)
        and np.allclose(R @ R.T, np.eye(3), atol=1e-9)
        and np.linalg.det(R) > 0
    ):
        raise ip.fail(
            line, f"{what}: expected a homogeneous transform (rotation and translation)"
        )
    return value.copy()


def _options(
    ip: Interpreter,
    args: list[Any],
    line: int,
    fn: str,
    keys: tuple[str, ...],
    flags: tuple[str, ...],
) -> tuple[dict[str, Any], list[str]]:
    """Key/value pairs and flags of a toolbox call; unknown ones refused."""
    values: dict[str, Any] = {}
    seen: list[str] = []
    k = 0
    while k < len(args):
        key = args[k]
        if not isinstance(key, str):
            raise ip.fail(
                line, f"{fn}(...): expected an option name, got {describe(key)}"
            )
        key = str(key)
        if key in flags:
            seen.append(key)
            k += 1
            continue
        if key not in keys:
            raise ip.fail(
                line,
                f"{fn}(...): unknown option {key!r}; known: "
                + ", ".join(repr(x) for x in keys + flags),
            )
        if k + 1 >= len(args):
            raise ip.fail(line, f"{fn}(...): option {key!r} needs a value")
        values[key] = args[k + 1]
        k += 2
    return values, seen


def _dhlink(
    ip: Interpreter, line: int, k: int, fields: dict[str, Any], qlim: Any
) -> DHLink:
    try:
        return DHLink(qlim=qlim, **fields)
    except SandboxError as exc:
        raise ip.fail(line, f"link {k}: {exc}") from None


def _dhrobot(
    ip: Interpreter,
    line: int,
    links: list[DHLink],
    convention: str,
    name: str,
    base: np.ndarray,
    tool: np.ndarray,
    source: str,
) -> DHRobot:
    try:
        return DHRobot(
            links,
            convention=convention,  # type: ignore[arg-type]
            name=name,
            base=base,
            tool=tool,
            source=source,
        )
    except SandboxError as exc:
        raise ip.fail(line, str(exc)) from None


# -- transforms (both toolboxes) -------------------------------------------------
def _rot(axis: str, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=np.float64)
    if axis == "y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], dtype=np.float64)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], dtype=np.float64)


def _homog(R: np.ndarray | None = None, t: Any = None) -> np.ndarray:
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if t is not None:
        T[:3, 3] = t
    return T


def _angles(
    ip: Interpreter, args: list[Any], line: int, fn: str, count: int
) -> tuple[list[float], list[str]]:
    nums = [a for a in args if not isinstance(a, str)]
    opts = [str(a) for a in args if isinstance(a, str)]
    if len(nums) == 1 and isinstance(nums[0], np.ndarray) and nums[0].size == count:
        values = [float(v) for v in nums[0].ravel()]
    elif len(nums) == count:
        values = [scalar(v, ip, line, f"{fn}(...) angle") for v in nums]
    else:
        got = describe(nums[0]) if len(nums) == 1 else len(nums)
        raise ip.fail(line, f"{fn}(...) takes {count} angle(s), got {got}")
    if not all(math.isfinite(v) for v in values):
        raise ip.fail(line, f"{fn}(...): angles must be finite")
    if "deg" in opts:
        values = [v * math.pi / 180.0 for v in values]
    for o in opts:
        if o not in ("deg", "rad", "xyz", "zyx", "yxz", "arm", "vehicle", "camera"):
            raise ip.fail(line, f"{fn}(...): unknown option {o!r}")
    return values, opts


def _trot(axis: str, homogeneous: bool) -> Callable[..., Any]:
    name = ("trot" if homogeneous else "rot") + axis

    def f(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
        (angle,), _ = _angles(ip, args, line, name, 1)
        R = _rot(axis, angle)
        return _homog(R) if homogeneous else R

    return f


def _rpy(homogeneous: bool) -> Callable[..., Any]:
    name = "rpy2tr" if homogeneous else "rpy2r"

    def f(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
        (roll, pitch, yaw), opts = _angles(ip, args, line, name, 3)
        orders = [
            {"arm": "xyz", "vehicle": "zyx", "camera": "yxz"}.get(o, o)
            for o in opts
            if o not in ("deg", "rad")
        ]
        if len(orders) > 1:
            raise ip.fail(line, f"{name}(...): give one rotation order, got {orders}")
        if not orders:
            ip.note(
                line,
                f"{name}(...) read with toolbox 10's default order 'zyx', "
                "R = Rz(yaw) Ry(pitch) Rx(roll); older toolbox releases used "
                "other defaults, so check a file written for them",
            )
        order = orders[0] if orders else "zyx"
        # spatialmath-python / toolbox 10: the first named axis takes yaw.
        R = _rot(order[0], yaw) @ _rot(order[1], pitch) @ _rot(order[2], roll)
        return _homog(R) if homogeneous else R

    return f


def _eul(homogeneous: bool) -> Callable[..., Any]:
    def f(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
        (phi, theta, psi), _ = _angles(ip, args, line, "eul2tr", 3)
        R = _rot("z", phi) @ _rot("y", theta) @ _rot("z", psi)
        return _homog(R) if homogeneous else R

    return f


def _transl(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    args = [_matrix(a) for a in args]
    if len(args) == 1 and isinstance(args[0], np.ndarray) and args[0].shape == (4, 4):
        return args[0][:3, [3]].copy()
    if len(args) == 1 and isinstance(args[0], np.ndarray) and args[0].size == 3:
        t = [float(v) for v in args[0].ravel()]
    elif len(args) == 3:
        t = [scalar(v, ip, line, "transl(...)") for v in args]
    else:
        raise ip.fail(line, "transl(...) takes x, y, z or [x y z]")
    if not all(math.isfinite(v) for v in t):
        raise ip.fail(line, "transl(...): the translation must be finite")
    return _homog(t=t)


def _r2t(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    if len(args) != 1 or not isinstance(args[0], np.ndarray) or args[0].shape != (3, 3):
        raise ip.fail(line, "r2t(...)/rotm2tform(...) takes one 3x3 rotation matrix")
    return _homog(args[0])


def _t2r(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    args = [_matrix(a) for a in args]
    if len(args) != 1 or not isinstance(args[0], np.ndarray) or args[0].shape != (4, 4):
        raise ip.fail(line, "t2r(...) takes one 4x4 transform")
    return args[0][:3, :3].copy()


def _trvec2tform(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    if len(args) != 1 or not isinstance(args[0], np.ndarray) or args[0].size != 3:
        raise ip.fail(line, "trvec2tform(...) takes one [x y z] vector")
    return _homog(t=args[0].ravel())


def _eul2tform(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    if not args or not isinstance(args[0], np.ndarray) or args[0].size != 3:
        raise ip.fail(
            line, "eul2tform(...) takes one [a b c] vector and an optional sequence"
        )
    seq = "ZYX"
    if len(args) == 2:
        seq = _text(args[1], ip, line, "eul2tform sequence").upper()
    if len(args) > 2 or seq not in ("ZYX", "ZYZ", "XYZ"):
        raise ip.fail(
            line, f"eul2tform(...): sequence must be 'ZYX', 'ZYZ' or 'XYZ', got {seq!r}"
        )
    a, b, c = (float(v) for v in args[0].ravel())
    R = _rot(seq[0].lower(), a) @ _rot(seq[1].lower(), b) @ _rot(seq[2].lower(), c)
    return _homog(R)


def _se3(ip: Interpreter, args: list[Any], line: int) -> SE3:
    """``SE3()``, ``SE3(x, y, z)``, ``SE3([x y z])``, ``SE3(T)``, ``SE3(R, t)``."""
    if not args:
        return SE3(np.eye(4))
    args = [_matrix(a) for a in args]
    if len(args) == 1 and isinstance(args[0], np.ndarray) and args[0].shape == (4, 4):
        return SE3(_pose(args[0], ip, line, "SE3(T)"))
    if len(args) == 1 and isinstance(args[0], np.ndarray) and args[0].shape == (3, 3):
        return SE3(_pose(_homog(args[0]), ip, line, "SE3(R)"))
    if (
        len(args) == 2
        and isinstance(args[0], np.ndarray)
        and args[0].shape == (3, 3)
        and isinstance(args[1], np.ndarray)
        and args[1].size == 3
    ):
        return SE3(_pose(_homog(args[0], args[1].ravel()), ip, line, "SE3(R, t)"))
    return SE3(_transl(ip, args, line))


def _as_se3(fn: Callable[..., Any]) -> Callable[..., Any]:
    def f(ip: Interpreter, args: list[Any], line: int) -> SE3:
        return SE3(fn(ip, args, line))

    return f


def _se3_axis(kind: str, axis: str) -> Callable[..., Any]:
    def f(ip: Interpreter, args: list[Any], line: int) -> SE3:
        if kind == "R":
            (angle,), _ = _angles(ip, args, line, f"SE3.R{axis}", 1)
            return SE3(_homog(_rot(axis, angle)))
        if len(args) != 1:
            raise ip.fail(line, f"SE3.T{axis}(...) takes one distance")
        t = [0.0, 0.0, 0.0]
        t["xyz".index(axis)] = scalar(args[0], ip, line, f"SE3.T{axis}(...)")
        return SE3(_homog(t=t))

    return f


#: The ``SE3`` constructors the reader knows, by qualified name.
SE3_FUNCTIONS: dict[str, Callable[..., Any]] = {
    "SE3": _se3,
    **{f"SE3.R{ax}": _se3_axis("R", ax) for ax in "xyz"},
    **{f"SE3.T{ax}": _se3_axis("T", ax) for ax in "xyz"},
    "SE3.rpy": _as_se3(_rpy(True)),
    "SE3.RPY": _as_se3(_rpy(True)),
    "SE3.eul": _as_se3(_eul(True)),
    "SE3.trans": _as_se3(_transl),
}


def _sdh(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    return (
        _homog(_rot("z", theta))
        @ _homog(t=[0, 0, d])
        @ _homog(t=[a, 0, 0])
        @ _homog(_rot("x", alpha))
    )


def _mdh(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    return (
        _homog(_rot("x", alpha))
        @ _homog(t=[a, 0, 0])
        @ _homog(_rot("z", theta))
        @ _homog(t=[0, 0, d])
    )
