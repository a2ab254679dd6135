"""Import MATLAB robot definitions into a :class:`~sandbox.dh.DHRobot`.

Owns reading the ``.m`` files people write for Peter Corke's Robotics Toolbox
(``Link``, ``Revolute``, ``Prismatic``, ``RevoluteMDH``, ``PrismaticMDH``,
``SerialLink``, ``transl``/``trotx``/``rpy2tr`` for base and tool) and for
MathWorks' Robotics System Toolbox (a ``dhparams`` matrix with
``setFixedTransform(jnt, dhparams(i,:), "dh" | "mdh")`` in the documented
loop over ``rigidBody``/``rigidBodyJoint``/``addBody``).  Does not own the
MATLAB syntax (``sandbox.matlab._parse``) or its evaluation
(``sandbox.matlab._eval``), and never runs MATLAB code: a whitelist of
constructs is interpreted, anything else is refused with the file, the line
and the construct named.

Semantics, as the toolboxes define them:

* **Corke** ``Link([theta d a alpha sigma offset])``: the joint variable is
  added to ``offset``.  For a revolute link the given ``theta`` is ignored and
  our ``theta = offset``; for a prismatic link (``sigma = 1``) the given ``d``
  is ignored, our ``d = offset`` and our ``theta`` is the given ``theta``.
  Ignoring a nonzero value warns (:class:`MatlabImportWarning`).  With more
  than six numbers the vector is the legacy ``dyn`` row (element 6 is a mass,
  not an offset).  ``Link('theta', ...)`` makes a prismatic link and
  ``Link('d', ...)`` a revolute one, as in the toolbox.  Dynamics options
  (``'m'``, ``'I'``, ``'r'``, ``'Jm'``, ``'G'``, ``'B'``, ``'Tc'``) are
  accepted and ignored with a note.
* **Corke** ``rpy2tr(roll, pitch, yaw)`` is ``Rz(yaw) Ry(pitch) Rx(roll)``
  (order ``'zyx'``, the default of toolbox 10 and of spatialmath-python);
  ``'xyz'`` gives ``Rx(yaw) Ry(pitch) Rz(roll)``, ``'yxz'``
  ``Ry(yaw) Rx(pitch) Rz(roll)``.  Older toolbox releases used other
  defaults, so a call without an order is noted.
* **MathWorks** ``setFixedTransform(jnt, [a alpha d theta], "dh")`` sets
  ``ChildToJointTransform`` (the body moves as ``Rz(q)`` then the DH
  transform) and ``"mdh"`` sets ``JointToParentTransform``.  The documented
  rule: theta is ignored for revolute joints and d for prismatic ones, so the
  imported arm has theta = 0 (or d = 0) as MATLAB's does; a nonzero discarded
  value warns.  Fixed bodies before the first joint become ``base``, after
  the last joint ``tool``.

What real files carry is read as MATLAB runs it: cell arrays, structs, string
arrays, ``while``/``switch``, ``SE3`` poses, function files run by name (no
inputs: ``nargin = nargout = 0``; an input used before it is assigned is an
error naming it; local functions are not run).  A value the reader cannot
compute (``robot.fkine(q)``, a plot, ``jtraj``, a local function) is
*opaque*: it may be displayed, combined, looped over or ignored, and the
import fails only if one reaches the arm's definition, naming where it came
from.  Cosmetic options (``'configs'``, ``plotopt``, ``model3d``,
``ikineType``, comments) are accepted and noted; named configurations
(``qz``, ``qr`` and the ``'configs'`` option) are returned in
:attr:`MatlabImport.configs`.  Corke's ``'flip'`` option maps to
``DHLink(flip=True)``.
"""

from __future__ import annotations

import os
import re
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sandbox.dh import DHRobot
from sandbox.errors import MatlabError
from sandbox.matlab._builtins import BUILTINS
from sandbox.matlab._corke import CorkeRobot, _build_corke, _serial_link
from sandbox.matlab._corke_links import LinkClass
from sandbox.matlab._eval import Interpreter
from sandbox.matlab._parse import parse
from sandbox.matlab._rst import (
    RBTree,
    _add_body,
    _build_tree,
    _rigid_body,
    _rigid_body_joint,
    _rigid_body_tree,
    _set_fixed_transform,
)
from sandbox.matlab._tools import (
    SE3_FUNCTIONS,
    _eul,
    _eul2tform,
    _r2t,
    _rpy,
    _t2r,
    _transl,
    _trot,
    _trvec2tform,
)
from sandbox.matlab._values import MObject, MStruct, num

__all__ = ["MatlabImport", "MatlabImportWarning", "load", "read"]


class MatlabImportWarning(UserWarning):
    """A MATLAB definition gives a value that the toolbox itself discards."""


@dataclass(frozen=True)
class MatlabImport:
    """The result of :func:`read`.

    Attributes
    ----------
    robot : DHRobot
        The arm.
    variable : str
        The MATLAB variable that held it.
    notes : tuple of str
        What was accepted and ignored (dynamics, display calls), by line.
    warnings : tuple of str
        Values the toolbox discards (also issued as warnings).
    configs : dict of str to tuple of float
        Named joint configurations of the arm (the ``'configs'`` option, then
        workspace rows ``qz``, ``qr``, ... with one value per joint), in the
        file's joint units.
    """

    robot: DHRobot
    variable: str
    notes: tuple[str, ...]
    warnings: tuple[str, ...]
    configs: dict[str, tuple[float, ...]] = field(default_factory=dict)


# -- refused with a reason -------------------------------------------------------
def _refuse(message: str) -> Callable[..., Any]:
    def f(ip: Interpreter, args: list[Any], line: int) -> Any:
        raise ip.fail(line, message)

    return f


def _ignored(name: str) -> Callable[..., Any]:
    def f(ip: Interpreter, args: list[Any], line: int) -> Any:
        ip.note(line, f"{name}(...) ignored: the reader only reads the definition")
        return num(np.zeros((0, 0)))

    f.ignores_args = True  # type: ignore[attr-defined]
    return f


#: Every function a MATLAB file may call: numeric builtins and both toolboxes.
FUNCTIONS: dict[str, Callable[..., Any]] = {
    **BUILTINS,
    "Link": LinkClass("Link", None, False),
    "Revolute": LinkClass("Revolute", "revolute", False),
    "Prismatic": LinkClass("Prismatic", "prismatic", False),
    "RevoluteMDH": LinkClass("RevoluteMDH", "revolute", True),
    "PrismaticMDH": LinkClass("PrismaticMDH", "prismatic", True),
    "SerialLink": _serial_link,
    "transl": _transl,
    "trotx": _trot("x", True),
    "troty": _trot("y", True),
    "trotz": _trot("z", True),
    "rotx": _trot("x", False),
    "roty": _trot("y", False),
    "rotz": _trot("z", False),
    "rpy2tr": _rpy(True),
    "rpy2r": _rpy(False),
    "eul2tr": _eul(True),
    "eul2r": _eul(False),
    "r2t": _r2t,
    "t2r": _t2r,
    "rotm2tform": _r2t,
    "trvec2tform": _trvec2tform,
    "eul2tform": _eul2tform,
    "rigidBodyTree": _rigid_body_tree,
    "rigidBody": _rigid_body,
    "rigidBodyJoint": _rigid_body_joint,
    "robotics.RigidBodyTree": _rigid_body_tree,
    "robotics.RigidBody": _rigid_body,
    "robotics.Joint": _rigid_body_joint,
    "setFixedTransform": _set_fixed_transform,
    "addBody": _add_body,
    "show": _ignored("show"),
    "showdetails": _ignored("showdetails"),
    "link": _refuse(
        "link(...) is the toolbox 7 constructor, whose vector order is "
        "[alpha A theta D sigma]; rewrite it as Link([theta d a alpha sigma])"
    ),
    "robot": _refuse("robot(...) is the toolbox 7 constructor; use SerialLink(...)"),
    "loadrobot": _refuse(
        "loadrobot(...) loads a MathWorks model, not a DH definition in this file"
    ),
    "importrobot": _refuse(
        "importrobot(...) reads a URDF, not a DH definition in this file"
    ),
    **SE3_FUNCTIONS,
}


#: The functions that build the arm: an opaque argument is an error there.
STRICT = frozenset(
    {
        "Link",
        "Revolute",
        "Prismatic",
        "RevoluteMDH",
        "PrismaticMDH",
        "SerialLink",
        "rigidBodyTree",
        "rigidBody",
        "rigidBodyJoint",
        "robotics.RigidBodyTree",
        "robotics.RigidBody",
        "robotics.Joint",
        "setFixedTransform",
        "addBody",
    }
)

#: Functions that only use the robot or its results (trajectories, plots,
#: timing): not run, their result is an opaque value.
AFTERWARDS = frozenset(
    {
        *("jtraj", "ctraj", "mtraj", "tpoly", "lspb", "trinterp", "mstraj"),
        *("plot", "plot3", "xlabel", "ylabel", "zlabel", "title", "legend"),
        *("subplot", "pause", "drawnow", "tic", "toc", "rand", "randn"),
        *("trplot", "tranimate", "trprint", "tr2rpy", "tr2eul", "tr2angvec"),
        *("tform2trvec", "tform2rotm", "rotm2eul", "tform2eul", "inverseKinematics"),
        *("generalizedInverseKinematics", "homeConfiguration", "getTransform"),
        *("randomConfiguration", "geometricJacobian", "ikine", "fkine", "jacob0"),
        *("animate", "teach", "plotbotopt", "isequal", "mat2str"),
        *("startup_rvc", "addpath", "rmpath", "genpath", "savepath", "rng"),
        *("addVisual", "addCollision", "clearVisual", "clearCollision"),
        *("interactiveRigidBodyTree", "gravityTorque", "massMatrix"),
        *("collisionCylinder", "collisionBox", "collisionSphere", "collisionMesh"),
        *("checkCollision", "exampleHelperAddGripper", "openExample"),
        *("camlight", "light", "lighting", "shading", "colorbar", "patch"),
        *("surf", "mesh", "scatter", "scatter3", "quiver", "quiver3", "fill"),
        *("fill3", "line", "text", "grid", "box", "sgtitle", "saveas", "print"),
        *("perturb", "trchain", "jtraj", "qplot", "plot2", "plotp", "trplot2"),
    }
)


# -- entry points ----------------------------------------------------------------
def _names_a_file(text: object) -> bool:
    """Is this string a path (a ``.m`` name or an existing file), not code?"""
    if not isinstance(text, str) or "\n" in text or "\0" in text or len(text) > 1024:
        return False
    if text.endswith(".m"):
        return True
    try:
        return Path(text).is_file()
    except (OSError, ValueError):  # a name too long for the file system
        return False


def _source_text(path_or_text: str | os.PathLike[str]) -> tuple[str, str, str]:
    """``(text, where, source)`` for a path or for MATLAB text."""
    if isinstance(path_or_text, os.PathLike) or _names_a_file(path_or_text):
        path = Path(path_or_text)
        where = str(path)
        try:
            raw = path.read_bytes()
        except FileNotFoundError:
            raise MatlabError(f"{where}, line 0: no such file") from None
        except OSError as exc:
            raise MatlabError(
                f"{where}, line 0: cannot read the file ({exc.strerror})"
            ) from None
        try:
            text = raw.decode("utf-8-sig")
        except UnicodeDecodeError:
            text = raw.decode("latin-1")  # MATLAB editors often save Windows-1252
        return text, where, f"MATLAB file {path.name}"
    if not isinstance(path_or_text, str):
        raise MatlabError(
            "<text>, line 0: expected a path or MATLAB text, got "
            f"{type(path_or_text).__name__}"
        )
    return path_or_text, "<text>", "MATLAB text"


def _configs(ip: Interpreter, obj: MObject, n: int) -> dict[str, tuple[float, ...]]:
    """Named configurations: the 'configs' option, then q* rows of n numbers."""
    found: dict[str, tuple[float, ...]] = {}
    given = obj.configs if isinstance(obj, CorkeRobot) else {}
    named = [(name, value, True) for name, value in given.items()]
    # A function file hands its caller only what it exports (assignin, outputs).
    visible = [n for n in ip.exported if n in ip.vars] if ip.is_function else ip.vars
    named += [(name, ip.vars[name], False) for name in visible]
    for name, value, option in named:
        if name in found or not (option or re.fullmatch(r"q(?!lim)\w*", name)):
            continue
        if isinstance(value, np.ndarray) and value.size == n and min(value.shape) == 1:
            if np.all(np.isfinite(value)):
                found[name] = tuple(float(v) for v in value.ravel())
        elif option:
            where = getattr(obj, "line", 0)
            ip.note(where, f"configuration {name!r} ignored: not {n} numbers")
    return found


def _pick_and_build(
    ip: Interpreter, robot: str | None, where: str, source: str, last_line: int
) -> tuple[str, DHRobot, dict[str, tuple[float, ...]]]:
    """The robot variable of the workspace, built into a DHRobot."""
    found: list[tuple[str, MObject]] = []
    # Names a function file hands to its caller come first.
    for name in [n for n in ip.exported if n in ip.vars] + list(ip.vars):
        value = ip.vars[name]
        if isinstance(value, (CorkeRobot, RBTree)) and all(
            value is not v for _, v in found
        ):
            found.append((name, value))
    if robot is not None:
        value = ip.vars.get(robot)
        if not isinstance(value, (CorkeRobot, RBTree)):
            listed = ", ".join(repr(n) for n, _ in found) or "none"
            raise MatlabError(
                f"{where}, line {last_line}: no robot in variable {robot!r} "
                f"(robots defined: {listed})"
            )
        found = [(robot, value)]
    if not found:
        structs = [n for n, v in ip.vars.items() if isinstance(v, MStruct)]
        hint = (
            f" (the file defines the struct {', '.join(repr(n) for n in structs[:4])},"
            " which is not an arm)"
            if structs
            else ""
        )
        raise MatlabError(
            f"{where}, line {last_line}: no robot defined; expected SerialLink(...) or "
            f"rigidBodyTree assigned to a variable{hint}"
        )
    if len(found) > 1:
        listed = ", ".join(repr(n) for n, _ in found)
        raise MatlabError(
            f"{where}, line {last_line}: several robots are defined ({listed}); "
            "choose one with robot=NAME"
        )
    variable, obj = found[0]
    if isinstance(obj, CorkeRobot):
        arm = _build_corke(ip, obj, variable, source)
    else:
        arm = _build_tree(ip, obj, variable, source)  # type: ignore[arg-type]
    return variable, arm, _configs(ip, obj, arm.n)


def _read(
    path_or_text: str | os.PathLike[str], robot: str | None, stacklevel: int
) -> MatlabImport:
    text, where, source = _source_text(path_or_text)
    ip = Interpreter(where, FUNCTIONS, STRICT, AFTERWARDS)
    try:
        ip.run(parse(text, where))
        variable, arm, configs = _pick_and_build(
            ip, robot, where, source, text.count("\n") + 1
        )
    except MatlabError:
        raise
    except (
        ArithmeticError,
        AttributeError,
        LookupError,
        MemoryError,
        RecursionError,
        TypeError,
        ValueError,
    ) as exc:
        # Defensive: a gap in the whitelist must still name the line.
        raise MatlabError(
            f"{where}, line {ip.line}: internal error of the reader "
            f"({type(exc).__name__}: {exc}); please report it with the file"
        ) from exc
    for message in ip.warnings:
        warnings.warn(message, MatlabImportWarning, stacklevel=stacklevel + 1)
    return MatlabImport(arm, variable, tuple(ip.notes), tuple(ip.warnings), configs)


def read(
    path_or_text: str | os.PathLike[str], *, robot: str | None = None
) -> MatlabImport:
    """Read a MATLAB robot definition, with the notes on what was ignored.

    Parameters
    ----------
    path_or_text : str or path
        A ``.m`` file, or MATLAB text (anything with a newline, or a string
        that is not an existing file).
    robot : str, optional
        The variable holding the arm when the file defines several.

    Returns
    -------
    MatlabImport
        The arm, its variable, notes and warnings.

    Raises
    ------
    MatlabError
        A construct outside the supported subset, a malformed definition or
        no robot; the message names the file and line.

    Warns
    -----
    MatlabImportWarning
        A value the toolbox itself discards (theta of a revolute joint, d of
        a prismatic one).

    Examples
    --------
    >>> r = read("L = [Link([0 0 1 0]) Link([0 0 1 0])];\\narm = SerialLink(L);")
    >>> r.variable, r.robot.n
    ('arm', 2)
    """
    return _read(path_or_text, robot, stacklevel=2)


def load(path_or_text: str | os.PathLike[str], *, robot: str | None = None) -> DHRobot:
    """Build a :class:`~sandbox.dh.DHRobot` from MATLAB toolbox code.

    See :func:`read` (this returns its ``robot``) and the module docstring for
    the semantics of each toolbox.

    Examples
    --------
    >>> arm = load("arm = SerialLink([Revolute('a', 1) Revolute('a', 1)]);")
    >>> arm.fkine([0.0, 0.0])[:3, 3].round(6)
    array([2., 0., 0.])
    """
    return _read(path_or_text, robot, stacklevel=2).robot
