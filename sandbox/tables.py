"""DH table files (TOML): reading with precise errors, and writing.

Owns the file format of ``docs/contract.md`` and the built-in arms in
``sandbox/robots/``.  Values are converted to metres and radians here, at the
boundary, through ``sandbox.units``; a :class:`~sandbox.dh.DHRobot` never sees
a millimetre or a degree.

Every problem is a :class:`~sandbox.errors.TableError` that names the file,
the link, the field, what was expected and what was found.
"""

from __future__ import annotations

import difflib
import math
import os
import re
import sys
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

from sandbox._io import atomic_write_text
from sandbox.dh import CONVENTIONS, JOINT_KINDS, DHLink, DHRobot, check_robot
from sandbox.errors import TableError
from sandbox.spatial import rpy_from_matrix
from sandbox.units import (
    ANGLE_PLAUSIBLE_RAD,
    ANGLE_UNITS,
    LENGTH_UNITS,
    QLIM_PLAUSIBLE_RAD,
    check_plausible_angle,
    check_plausible_length,
    m_from_length,
    parse_pi,
    rad_from_angle,
    strict_units,
)

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib

__all__ = [
    "list_robots",
    "load_robot",
    "loads",
    "load_configs",
    "dumps",
    "save",
    "pose_from_xyz_rpy",
    "xyz_rpy_from_pose",
]

_TOP_KEYS = (
    "name",
    "convention",
    "source",
    "units",
    "links",
    "tool",
    "base",
    "configs",
)
_LINK_KEYS = (
    "a",
    "alpha",
    "d",
    "theta",
    "type",
    "qlim",
    "vmax",
    "amax",
    "jmax",
    "flip",
)
_UNIT_KEYS = ("length", "angle")
_POSE_KEYS = ("xyz", "rpy")
#: Per-link rates: not held to the units policy (a rate may exceed a turn).
_RATE_KEYS = ("vmax", "amax", "jmax")


# -- built-ins -------------------------------------------------------------------
def _robot_files() -> dict[str, Any]:
    folder = resources.files("sandbox.robots")
    return {
        entry.name[: -len(".toml")]: entry
        for entry in folder.iterdir()
        if entry.name.endswith(".toml")
    }


def list_robots() -> list[str]:
    """Names of the built-in arms, sorted.

    Examples
    --------
    >>> "ur5" in list_robots()
    True
    """
    return sorted(_robot_files())


def load_robot(robot: str | os.PathLike[str], *, strict: bool = False) -> DHRobot:
    """Load a built-in arm by name, or a table file by path.

    Parameters
    ----------
    robot : str or path
        A name from :func:`list_robots` (``"ur5"``, in any case: ``"UR5"``)
        or a ``.toml`` file.
    strict : bool
        Values that look like the wrong unit (the policy of
        :mod:`sandbox.units`) raise :class:`~sandbox.errors.UnitWarning`
        instead of warning.

    Raises
    ------
    TableError
        Unknown name, missing file, or a malformed table.

    Warns
    -----
    UnitWarning
        A value that looks like degrees in a radian field, or millimetres in
        a metre field (an error with ``strict=True``).

    Examples
    --------
    >>> load_robot("ur5").n
    6
    """
    with strict_units(strict):
        return _load_robot(robot)


def _load_robot(robot: str | os.PathLike[str]) -> DHRobot:
    if not isinstance(robot, (str, os.PathLike)):
        raise TableError(
            f"robot: expected a built-in name or a path to a .toml table, got "
            f"{type(robot).__name__} {robot!r:.60}"
        )
    text = os.fspath(robot)
    builtins = _robot_files()
    if not text.strip():
        raise TableError(
            f"robot: expected a built-in name ({', '.join(sorted(builtins))}) or "
            f"a path to a .toml table, got {text!r}"
        )
    path = Path(text)
    if text not in builtins and text.lower() in builtins and not path.exists():
        text = text.lower()  # messages call the arm 'UR5'; the name is 'ur5'
    if text in builtins:
        return loads(builtins[text].read_text(encoding="utf-8"), f"robots/{text}.toml")
    if path.is_file():
        try:
            content = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            raise TableError(
                f"{text}: not a text file (expected a TOML DH table)"
            ) from None
        except OSError as exc:
            raise TableError(f"{text}: cannot read the file ({exc.strerror})") from None
        return loads(content, text)
    if path.is_dir():
        raise TableError(
            f"{text}: is a folder, expected a built-in name or a .toml file"
        )
    if path.suffix or os.sep in text or "/" in text:
        raise TableError(f"{text}: no such file")
    close = difflib.get_close_matches(text.lower(), builtins, n=1)
    hint = f" Did you mean {close[0]!r}?" if close else ""
    raise TableError(
        f"unknown robot {text!r}: expected a built-in name "
        f"({', '.join(sorted(builtins))}) or a path to a .toml table.{hint}"
    )


# -- reading -----------------------------------------------------------------------
class _Reader:
    """Converts one parsed table, remembering where it is for the messages."""

    def __init__(self, where: str) -> None:
        self.where = where

    def fail(self, field: str, message: str) -> TableError:
        return TableError(f"{self.where}, {field}: {message}")

    def check_keys(self, table: Any, allowed: tuple[str, ...], field: str) -> None:
        if not isinstance(table, dict):
            raise self.fail(field, f"expected a table, got {table!r}")
        for key in table:
            if key not in allowed:
                close = difflib.get_close_matches(key, allowed, n=1)
                hint = f" Did you mean {close[0]!r}?" if close else ""
                raise self.fail(
                    f"{field}.{key}" if field else key,
                    f"unknown key; expected one of {', '.join(allowed)}.{hint}",
                )

    def number(self, value: Any, field: str, unit: str, angle: bool) -> float:
        """A value in the declared unit (scaled to SI) or a pi string (radians)."""
        if isinstance(value, str):
            if not angle:
                raise self.fail(
                    field, f"expected a number in the length unit, got {value!r}"
                )
            try:
                si = parse_pi(value)
            except ValueError as exc:
                raise self.fail(field, str(exc)) from None
            self.plausible(si, field, "rad", angle)
            return si
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            kind = "a number or a pi expression such as 'pi/2'" if angle else "a number"
            raise self.fail(field, f"expected {kind}, got {value!r}")
        if not math.isfinite(value):
            raise self.fail(field, f"expected a finite number, got {value!r}")
        si = (
            rad_from_angle(float(value), unit)
            if angle
            else m_from_length(float(value), unit)
        )
        self.plausible(si, field, unit, angle)
        return si

    def plausible(self, si: float, field: str, unit: str, angle: bool) -> None:
        """The units policy (:mod:`sandbox.units`) on a value read in SI."""
        if field.endswith(_RATE_KEYS):
            return  # a rate may exceed a turn or a few metres per second
        where = f"{self.where}, {field}"
        if angle and unit == "rad":
            bound = QLIM_PLAUSIBLE_RAD if ".qlim" in field else ANGLE_PLAUSIBLE_RAD
            check_plausible_angle(
                si, where, 'set angle = "deg" under [units]', bound=bound
            )
        elif not angle and unit == "m":
            check_plausible_length(si, where, 'set length = "mm" under [units]')

    def pose(
        self, table: Any, field: str, lunit: str, aunit: str
    ) -> npt.NDArray[np.float64]:
        self.check_keys(table, _POSE_KEYS, field)
        parts = []
        for key, unit, angle in (("xyz", lunit, False), ("rpy", aunit, True)):
            value = table.get(key, [0, 0, 0])
            if not isinstance(value, list) or len(value) != 3:
                raise self.fail(
                    f"{field}.{key}", f"expected a list of 3 numbers, got {value!r}"
                )
            parts.append(
                [
                    self.number(v, f"{field}.{key}[{i}]", unit, angle)
                    for i, v in enumerate(value)
                ]
            )
        return pose_from_xyz_rpy(parts[0], parts[1])


def loads(text: str, where: str = "<table>", *, strict: bool = False) -> DHRobot:
    """Build a robot from the text of a TOML DH table.

    Parameters
    ----------
    text : str
        The file content.
    where : str
        The file name to put in error messages.
    strict : bool
        Values that look like the wrong unit raise instead of warning.

    Raises
    ------
    TableError

    Warns
    -----
    UnitWarning
        A value that looks like the wrong unit (see :mod:`sandbox.units`).
    """
    with strict_units(strict):
        return _loads(text, where)


def _loads(text: str, where: str) -> DHRobot:
    data = _parse_toml(text, where)
    rd = _Reader(where)
    rd.check_keys(data, _TOP_KEYS, "")
    lu, au = _units(rd, data)
    convention = data.get("convention", "standard")
    if convention not in CONVENTIONS:
        raise rd.fail(
            "convention", f"expected 'standard' or 'modified', got {convention!r}"
        )
    for key in ("name", "source"):
        if not isinstance(data.get(key, ""), str):
            raise rd.fail(key, f"expected a string, got {data[key]!r}")

    rows = data.get("links")
    if rows is None:
        raise rd.fail("links", "missing; add one [[links]] table per joint")
    if not isinstance(rows, list) or not rows:
        raise rd.fail("links", f"expected at least one [[links]] table, got {rows!r}")
    links = [
        _link(rd, row, f"links[{i}] (joint {i + 1})", lu, au)
        for i, row in enumerate(rows)
    ]

    _configs(rd, data, links, lu, au)
    poses = {
        key: rd.pose(data[key], key, lu, au) if key in data else None
        for key in ("base", "tool")
    }
    return DHRobot(
        links,
        convention=convention,
        name=data.get("name", Path(where).stem),
        base=poses["base"],
        tool=poses["tool"],
        source=data.get("source", ""),
    )


def _parse_toml(text: str, where: str) -> dict[str, Any]:
    """The TOML text as a dict; a wrong type or a syntax error is a TableError."""
    if not isinstance(text, str):
        raise TableError(
            f"{where}: expected the TOML text as a str, got {type(text).__name__}"
            + (
                " (decode it first: data.decode('utf-8'))"
                if isinstance(text, bytes)
                else ""
            )
        )
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise TableError(f"{where}: TOML syntax error: {exc}") from None


def _units(rd: _Reader, data: dict[str, Any]) -> tuple[str, str]:
    """The ``[units]`` section: the (length, angle) unit of the file."""
    units = data.get("units", {})
    rd.check_keys(units, _UNIT_KEYS, "units")
    length_unit = units.get("length", "m")
    angle_unit = units.get("angle", "rad")
    if not isinstance(length_unit, str) or length_unit not in LENGTH_UNITS:
        raise rd.fail("units.length", f"expected 'm' or 'mm', got {length_unit!r}")
    if not isinstance(angle_unit, str) or angle_unit not in ANGLE_UNITS:
        raise rd.fail("units.angle", f"expected 'rad' or 'deg', got {angle_unit!r}")
    return length_unit, angle_unit


# -- one [[links]] row -----------------------------------------------------------------
def _link(rd: _Reader, row: Any, field: str, lu: str, au: str) -> DHLink:
    """One ``[[links]]`` table as a DHLink, every value in SI units."""
    rd.check_keys(row, _LINK_KEYS, field)
    kind = row.get("type", "revolute")
    if kind not in JOINT_KINDS:
        raise rd.fail(
            f"{field}.type", f"expected 'revolute' or 'prismatic', got {kind!r}"
        )
    for key in ("a", "alpha", "d"):
        if key not in row:
            raise rd.fail(f"{field}.{key}", "missing; every link needs a, alpha and d")
    a = rd.number(row["a"], f"{field}.a", lu, False)
    alpha = rd.number(row["alpha"], f"{field}.alpha", au, True)
    d = rd.number(row["d"], f"{field}.d", lu, False)
    theta = rd.number(row.get("theta", 0.0), f"{field}.theta", au, True)
    # Joint quantities use the joint's unit: angle if revolute, length if prismatic.
    junit, jangle = (lu, False) if kind == "prismatic" else (au, True)
    qlim = _qlim(rd, row, field, junit, jangle) if "qlim" in row else None
    limits = _rate_limits(rd, row, field, junit, jangle)
    flip = row.get("flip", False)
    if not isinstance(flip, bool):
        raise rd.fail(f"{field}.flip", f"expected true or false, got {flip!r}")
    return DHLink(
        a=a,
        alpha=alpha,
        d=d,
        theta=theta,
        kind=kind,
        qlim=qlim,
        flip=flip,
        **limits,
    )


def _qlim(
    rd: _Reader, row: Any, field: str, junit: str, jangle: bool
) -> tuple[float, float]:
    """A link's ``qlim = [low, high]`` in SI units, low not above high."""
    value = row["qlim"]
    if not isinstance(value, list) or len(value) != 2:
        raise rd.fail(f"{field}.qlim", f"expected [low, high], got {value!r}")
    low, high = (
        rd.number(v, f"{field}.qlim[{j}]", junit, jangle) for j, v in enumerate(value)
    )
    if low > high:
        raise rd.fail(
            f"{field}.qlim",
            f"low must not exceed high, got {value!r}. Are the limits reversed?",
        )
    return (low, high)


def _rate_limits(
    rd: _Reader, row: Any, field: str, junit: str, jangle: bool
) -> dict[str, float]:
    """A link's optional ``vmax``/``amax``/``jmax``, each positive, in SI units."""
    limits = {}
    for key in ("vmax", "amax", "jmax"):
        if key in row:
            value = rd.number(row[key], f"{field}.{key}", junit, jangle)
            if value <= 0:
                raise rd.fail(
                    f"{field}.{key}",
                    f"expected a positive number, got {row[key]!r}",
                )
            limits[key] = value
    return limits


# -- named configurations --------------------------------------------------------------
def _configs(
    rd: _Reader, data: dict[str, Any], links: list[DHLink], lu: str, au: str
) -> dict[str, npt.NDArray[np.float64]]:
    """The ``[configs]`` section: name -> one value per joint, in SI units."""
    table = data.get("configs", {})
    if not isinstance(table, dict):
        raise rd.fail("configs", f"expected a table of name = [q1, ...], got {table!r}")
    out = {}
    for name, row in table.items():
        field = f"configs.{name}"
        if not isinstance(row, list) or len(row) != len(links):
            raise rd.fail(
                field, f"expected {len(links)} joint values (one per link), got {row!r}"
            )
        out[name] = np.array(
            [
                rd.number(
                    v,
                    f"{field}[{j}]",
                    *((lu, False) if lk.is_prismatic else (au, True)),
                )
                for j, (v, lk) in enumerate(zip(row, links, strict=True))
            ]
        )
    return out


def load_configs(robot: str | os.PathLike[str]) -> dict[str, npt.NDArray[np.float64]]:
    """The named configurations (``[configs]``) of a built-in arm or table file.

    Values are in radians and metres, one per joint, in table order.

    Examples
    --------
    >>> load_configs("ur5")["qz"]
    array([0., 0., 0., 0., 0., 0.])
    """
    arm = load_robot(robot)  # resolves the name and checks the whole table
    text = os.fspath(robot)
    builtins = _robot_files()
    source = builtins[text] if text in builtins else Path(text)
    data = tomllib.loads(source.read_text(encoding="utf-8"))
    units = data.get("units", {})
    rd = _Reader(text)
    lu, au = units.get("length", "m"), units.get("angle", "rad")
    return _configs(rd, data, list(arm.links), lu, au)


# -- poses ---------------------------------------------------------------------------
def pose_from_xyz_rpy(
    xyz: npt.ArrayLike, rpy: npt.ArrayLike
) -> npt.NDArray[np.float64]:
    """Homogeneous transform from a translation [m] and roll-pitch-yaw [rad].

    Roll, pitch and yaw turn about the *fixed* x, y and z axes in that order,
    ``R = Rz(yaw) Ry(pitch) Rx(roll)``, as in URDF.

    Examples
    --------
    >>> pose_from_xyz_rpy([1, 2, 3], [0, 0, 0])[:3, 3]
    array([1., 2., 3.])
    """
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler(
        "xyz", np.asarray(rpy, dtype=np.float64)
    ).as_matrix()
    T[:3, 3] = np.asarray(xyz, dtype=np.float64)
    return T


def xyz_rpy_from_pose(
    T: npt.ArrayLike,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Inverse of :func:`pose_from_xyz_rpy`: ``(xyz [m], rpy [rad])``.

    Exact also at gimbal lock (pitch = +-pi/2), where scipy's ``as_euler``
    warns: see :func:`sandbox.spatial.rpy_from_matrix`.
    """
    T = np.asarray(T, dtype=np.float64)
    return T[:3, 3].copy(), np.array(rpy_from_matrix(T[:3, :3]))


# -- writing -------------------------------------------------------------------------
def _angle_text(value: float) -> str:
    """A float as a pi expression when that reads back exactly, else repr."""
    if value == 0.0:
        return "0.0"
    for den in (1, 2, 3, 4, 6, 8, 12):
        num = value * den / math.pi
        k = round(num)
        if k != 0 and abs(num - k) < 1e-12:
            sign = "-" if k < 0 else ""
            k = abs(k)
            text = f"{sign}{'' if k == 1 else f'{k}*'}pi{'' if den == 1 else f'/{den}'}"
            if parse_pi(text) == value:
                return f'"{text}"'
    return repr(float(value))


def _num(value: float) -> str:
    return repr(float(value))


def _string(text: str) -> str:
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{escaped}"'


def dumps(robot: DHRobot, configs: dict[str, Any] | None = None) -> str:
    """The TOML text of a robot, in metres and radians; :func:`loads` reads it back.

    ``configs`` (name -> one value per joint, rad/m) is written as a
    ``[configs]`` section (:func:`load_configs` reads it).

    Floats are written with ``repr`` (17 significant digits where needed) so
    that saving and loading gives exactly the same links.  Base and tool go
    through xyz/rpy, which reproduces them to about 1e-16.
    """
    robot = check_robot(robot)
    lines = [
        f"name = {_string(robot.name)}",
        f"convention = {_string(robot.convention)}",
    ]
    if robot.source:
        lines.append(f"source = {_string(robot.source)}")
    lines += ["", "[units]", 'length = "m"', 'angle = "rad"']
    for link in robot.links:
        joint_text = _num if link.is_prismatic else _angle_text
        lines += [
            "",
            "[[links]]",
            f"a = {_num(link.a)}",
            f"alpha = {_angle_text(link.alpha)}",
            f"d = {_num(link.d)}",
            f"theta = {_angle_text(link.theta)}",
            f"type = {_string(link.kind)}",
        ]
        if link.qlim is not None:
            lines.append(
                f"qlim = [{joint_text(link.qlim[0])}, {joint_text(link.qlim[1])}]"
            )
        for key in ("vmax", "amax", "jmax"):
            value = getattr(link, key)
            if value is not None:
                lines.append(f"{key} = {_num(value)}")
        if link.flip:
            lines.append("flip = true")
    for key in ("base", "tool"):
        T = getattr(robot, key)
        if not np.array_equal(T, np.eye(4)):
            xyz, rpy = xyz_rpy_from_pose(T)
            lines += [
                "",
                f"[{key}]",
                f"xyz = [{', '.join(_num(v) for v in xyz)}]",
                f"rpy = [{', '.join(_angle_text(v) for v in rpy)}]",
            ]
    if configs:
        lines += ["", "[configs]"]
        for name, row in configs.items():
            values = np.asarray(row, dtype=np.float64).ravel()
            if values.size != robot.n or not re.fullmatch(r"[A-Za-z_]\w*", name):
                raise TableError(
                    f"configs.{name}: expected a name and {robot.n} joint values, "
                    f"got {values.size}"
                )
            text = ", ".join(
                _num(v) if lk.is_prismatic else _angle_text(v)
                for v, lk in zip(values, robot.links, strict=True)
            )
            lines.append(f"{name} = [{text}]")
    return "\n".join(lines) + "\n"


def save(
    robot: DHRobot, path: str | os.PathLike[str], configs: dict[str, Any] | None = None
) -> Path:
    """Write ``robot`` (and ``configs``) as a TOML table file (atomically)."""
    return atomic_write_text(path, dumps(robot, configs))
