"""MathWorks' Robotics System Toolbox objects: ``rigidBodyTree``, ``rigidBody``,
``rigidBodyJoint``, ``setFixedTransform`` and ``addBody``.

Package-private helper of :mod:`sandbox.matlab` (see its docstring for the
semantics).  ``body.Joint = jnt`` and ``addBody`` copy, as in MATLAB.
"""

from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np

from sandbox.dh import DHLink, DHRobot
from sandbox.matlab._eval import Interpreter
from sandbox.matlab._tools import (
    _dhlink,
    _dhrobot,
    _mdh,
    _options,
    _pose,
    _qlim,
    _sdh,
    _text,
)
from sandbox.matlab._values import MCell, MObject, Opaque, describe, num, scalar

# -- MathWorks' Robotics System Toolbox ------------------------------------------
_JOINT_TYPES = ("revolute", "prismatic", "fixed")


class RBJoint(MObject):
    """A ``rigidBodyJoint`` (value snapshot taken when attached)."""

    kind = "rigidBodyJoint"

    def __init__(self, name: str, jtype: str, line: int) -> None:
        self.name = name
        self.type = jtype
        self.line = line
        self.jtp = np.eye(4)
        self.ctj = np.eye(4)
        self.row: tuple[str, float, float, float, float] | None = None
        self.qlim: tuple[float, float] | None = None
        self.fixed_line = line

    def get(self, name: str, ip: Interpreter, line: int) -> Any:
        if name == "Name":
            return self.name
        if name == "Type":
            return self.type
        if name == "JointToParentTransform":
            return self.jtp.copy()
        if name == "ChildToJointTransform":
            return self.ctj.copy()
        if name == "JointAxis":
            return num([0.0, 0.0, 1.0])
        if name == "PositionLimits":
            default = (-math.pi, math.pi) if self.type == "revolute" else (-0.5, 0.5)
            return num(list(self.qlim or default))
        return super().get(name, ip, line)

    def set(self, name: str, value: Any, ip: Interpreter, line: int) -> None:
        if name == "PositionLimits":
            self.qlim = _qlim(value, ip, line, f"joint {self.name!r} PositionLimits")
        elif name == "HomePosition":
            scalar(value, ip, line, "HomePosition")
            ip.note(
                line,
                f"joint {self.name!r} HomePosition ignored: it is a configuration, "
                "not an offset",
            )
        elif name == "JointAxis":
            if not (isinstance(value, np.ndarray) and value.size == 3):
                raise ip.fail(
                    line, f"JointAxis: expected [x y z], got {describe(value)}"
                )
            axis = value.ravel()
            norm = float(np.linalg.norm(axis))
            if not (norm > 0 and np.allclose(axis / norm, [0, 0, 1], atol=1e-12)):
                raise ip.fail(
                    line,
                    f"joint {self.name!r}: JointAxis {axis.tolist()} is not [0 0 "
                    "1]; a DH "
                    "joint turns or slides about z",
                )
        elif name == "Name":
            self.name = _text(value, ip, line, "joint Name")
        elif name == "Type":
            raise ip.fail(
                line,
                "a joint's Type is read-only; give it to rigidBodyJoint(name, type)",
            )
        else:
            super().set(name, value, ip, line)

    def method(self, name: str, args: list[Any], ip: Interpreter, line: int) -> Any:
        if name == "setFixedTransform":
            return _set_fixed_transform(ip, [self, *args], line)
        return NotImplemented


class RBody(MObject):
    """A ``rigidBody``."""

    kind = "rigidBody"

    def __init__(self, name: str, line: int) -> None:
        self.name = name
        self.line = line
        self.joint = RBJoint(f"{name}_jnt", "fixed", line)
        self.live_joint: RBJoint | None = None  # the object assigned to .Joint

    def get(self, name: str, ip: Interpreter, line: int) -> Any:
        if name == "Name":
            return self.name
        if name == "Joint":
            return self.joint
        return super().get(name, ip, line)

    def set(self, name: str, value: Any, ip: Interpreter, line: int) -> None:
        if name == "Joint":
            if not isinstance(value, RBJoint):
                raise ip.fail(
                    line,
                    "rigidBody.Joint: expected a rigidBodyJoint, got "
                    f"{describe(value)}",
                )
            self.joint = copy.deepcopy(value)
            self.live_joint = value
        elif name in ("Mass", "CenterOfMass", "Inertia"):
            ip.note(
                line,
                f"rigidBody.{name} (dynamics) ignored: the sandbox models kinematics",
            )
        elif name == "Name":
            self.name = _text(value, ip, line, "rigidBody Name")
        else:
            super().set(name, value, ip, line)

    def method(self, name: str, args: list[Any], ip: Interpreter, line: int) -> Any:
        if name in ("addVisual", "addCollision", "clearVisual", "clearCollision"):
            ip.note(line, f"{name}(...) ignored: it does not change the kinematics")
            return num(np.zeros((0, 0)))
        return NotImplemented


class RBTree(MObject):
    """A ``rigidBodyTree`` built as a serial chain."""

    kind = "rigidBodyTree"
    is_robot = True

    def __init__(self, line: int) -> None:
        self.line = line
        self.base_name = "base"
        self.bodies: list[tuple[RBody, str, int]] = []

    def get(self, name: str, ip: Interpreter, line: int) -> Any:
        if name == "NumBodies":
            return num(len(self.bodies))
        if name == "BaseName":
            return self.base_name
        if name == "Bodies":
            cells = np.empty((1, len(self.bodies)), dtype=object)
            for k, (body, _, _) in enumerate(self.bodies):
                cells[0, k] = body
            return MCell(cells)
        if name == "BodyNames":
            cells = np.empty((1, len(self.bodies)), dtype=object)
            for k, (body, _, _) in enumerate(self.bodies):
                cells[0, k] = body.name
            return MCell(cells)
        return super().get(name, ip, line)

    def set(self, name: str, value: Any, ip: Interpreter, line: int) -> None:
        if name == "BaseName":
            self.base_name = _text(value, ip, line, "BaseName")
        elif name in ("DataFormat", "Gravity"):
            ip.note(
                line, f"rigidBodyTree.{name} ignored: it does not change the kinematics"
            )
        else:
            super().set(name, value, ip, line)

    def method(self, name: str, args: list[Any], ip: Interpreter, line: int) -> Any:
        if name == "addBody":
            return _add_body(ip, [self, *args], line)
        if name == "getBody" and len(args) == 1 and isinstance(args[0], str):
            for body, _, _ in self.bodies:
                if body.name == str(args[0]):
                    return body
            raise ip.fail(line, f"getBody(...): no body named {str(args[0])!r}")
        if name in (
            "show",
            "showdetails",
            "homeConfiguration",
            "randomConfiguration",
            "getTransform",
        ):
            ip.note(line, f"{name}(...) ignored: the reader only reads the definition")
            return Opaque(f"{name}(...) of the tree, line {line}")
        return NotImplemented


def _rigid_body_tree(ip: Interpreter, args: list[Any], line: int) -> RBTree:
    _options(ip, args, line, "rigidBodyTree", ("DataFormat", "MaxNumBodies"), ())
    return RBTree(line)


def _rigid_body(ip: Interpreter, args: list[Any], line: int) -> RBody:
    if len(args) != 1:
        raise ip.fail(line, "rigidBody(...) takes one name")
    return RBody(_text(args[0], ip, line, "rigidBody name"), line)


def _rigid_body_joint(ip: Interpreter, args: list[Any], line: int) -> RBJoint:
    if not 1 <= len(args) <= 2:
        raise ip.fail(line, "rigidBodyJoint(...) takes a name and a type")
    name = _text(args[0], ip, line, "rigidBodyJoint name")
    jtype = (
        _text(args[1], ip, line, "rigidBodyJoint type") if len(args) == 2 else "fixed"
    )
    if jtype not in _JOINT_TYPES:
        raise ip.fail(
            line,
            f"rigidBodyJoint type {jtype!r} is not supported: expected 'revolute', "
            "'prismatic' or 'fixed'",
        )
    return RBJoint(name, jtype, line)


def _set_fixed_transform(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    if len(args) not in (2, 3) or not isinstance(args[0], RBJoint):
        raise ip.fail(
            line,
            "setFixedTransform(...) takes a rigidBodyJoint, then a 4x4 transform "
            'or [a alpha d theta] with "dh" or "mdh"',
        )
    joint, params = args[0], args[1]
    if len(args) == 2:
        joint.jtp = _pose(params, ip, line, "setFixedTransform(jnt, tform)")
        joint.ctj = np.eye(4)
        joint.row = None
        joint.fixed_line = line
        return num(np.zeros((0, 0)))
    kind = _text(args[2], ip, line, "setFixedTransform type").lower()
    if kind not in ("dh", "mdh"):
        raise ip.fail(
            line, f'setFixedTransform(...): type must be "dh" or "mdh", got {kind!r}'
        )
    if not isinstance(params, np.ndarray) or params.size != 4:
        raise ip.fail(
            line,
            f"setFixedTransform(..., {kind!r}): expected [a alpha d theta], got "
            f"{describe(params)}",
        )
    a, alpha, d, theta = (float(v) for v in params.ravel())
    if not all(math.isfinite(v) for v in (a, alpha, d, theta)):
        raise ip.fail(line, "setFixedTransform(...): the DH parameters must be finite")
    if joint.type == "revolute" and theta != 0.0:
        ip.warn(
            line,
            f"setFixedTransform(..., {kind!r}) on revolute joint {joint.name!r} "
            "ignores "
            f"theta = {theta!r}, as MATLAB documents (the joint angle replaces "
            "it); the "
            "imported arm has theta = 0 like MATLAB's",
        )
        theta = 0.0
    if joint.type == "prismatic" and d != 0.0:
        ip.warn(
            line,
            f"setFixedTransform(..., {kind!r}) on prismatic joint {joint.name!r} "
            "ignores "
            f"d = {d!r}, as MATLAB documents (the joint position replaces it); the "
            "imported arm has d = 0 like MATLAB's",
        )
        d = 0.0
    if kind == "dh":
        joint.jtp, joint.ctj = np.eye(4), _sdh(a, alpha, d, theta)
    else:
        joint.jtp, joint.ctj = _mdh(a, alpha, d, theta), np.eye(4)
    joint.row = (kind, a, alpha, d, theta)
    joint.fixed_line = line
    return num(np.zeros((0, 0)))


def _add_body(ip: Interpreter, args: list[Any], line: int) -> np.ndarray:
    if (
        len(args) != 3
        or not isinstance(args[0], RBTree)
        or not isinstance(args[1], RBody)
    ):
        raise ip.fail(
            line,
            "addBody(...) takes a rigidBodyTree, a rigidBody and the parent's name",
        )
    tree, body = args[0], args[1]
    parent = _text(args[2], ip, line, "addBody parent name")
    names = [b.name for b, _, _ in tree.bodies]
    if body.name in names or body.name == tree.base_name:
        raise ip.fail(
            line, f"addBody(...): a body named {body.name!r} is already in the tree"
        )
    expected = names[-1] if names else tree.base_name
    if parent != expected:
        known = parent in names or parent == tree.base_name
        raise ip.fail(
            line,
            f"addBody(...): parent {parent!r} "
            + (
                f"makes a branch; only serial chains are read (expected {expected!r})"
                if known
                else f"is not in the tree (expected {expected!r})"
            ),
        )
    live = body.live_joint
    if live is not None and _joint_state(live) != _joint_state(body.joint):
        ip.note(
            line,
            f"joint {live.name!r} changed after 'Joint = ' gave it to body "
            f"{body.name!r}; the body keeps the joint as it was then",
        )
    snapshot = copy.copy(body)
    snapshot.joint = copy.deepcopy(body.joint)
    snapshot.live_joint = None
    tree.bodies.append((snapshot, parent, line))
    return num(np.zeros((0, 0)))


def _joint_state(joint: RBJoint) -> tuple[Any, ...]:
    return (joint.type, joint.jtp.tobytes(), joint.ctj.tobytes(), joint.row, joint.qlim)


def _build_tree(ip: Interpreter, tree: RBTree, variable: str, source: str) -> DHRobot:
    if not tree.bodies:
        raise ip.fail(tree.line, f"{variable}: the rigidBodyTree has no bodies")
    movable = [k for k, (b, _, _) in enumerate(tree.bodies) if b.joint.type != "fixed"]
    if not movable:
        raise ip.fail(
            tree.line,
            f"{variable}: the rigidBodyTree has no revolute or prismatic joints",
        )
    base, tool = np.eye(4), np.eye(4)
    rows: list[tuple[str | None, DHLink]] = []
    for k, (body, _, line) in enumerate(tree.bodies):
        jnt = body.joint
        if jnt.type == "fixed":
            T = jnt.jtp @ jnt.ctj
            if k < movable[0]:
                base = base @ T
            elif k > movable[-1]:
                tool = tool @ T
            else:
                raise ip.fail(
                    line,
                    f"fixed body {body.name!r} sits between two joints; a DH table "
                    "cannot hold a fixed transform there",
                )
            continue
        if jnt.row is None:
            if not (
                np.array_equal(jnt.jtp, np.eye(4))
                and np.array_equal(jnt.ctj, np.eye(4))
            ):
                raise ip.fail(
                    jnt.fixed_line,
                    f"joint {jnt.name!r}: setFixedTransform(jnt, tform) on a "
                    'moving joint has no DH row; use [a alpha d theta] with "dh" '
                    'or "mdh"',
                )
            conv, a, alpha, d, theta = None, 0.0, 0.0, 0.0, 0.0
        else:
            conv, a, alpha, d, theta = jnt.row
        link = _dhlink(
            ip,
            jnt.fixed_line,
            len(rows) + 1,
            dict(a=a, alpha=alpha, d=d, theta=theta, kind=jnt.type),
            jnt.qlim,
        )
        rows.append((conv, link))
    conventions = {c for c, _ in rows if c is not None}
    if len(conventions) > 1:
        raise ip.fail(tree.line, f'{variable}: joints mix "dh" and "mdh" parameters')
    convention = "modified" if conventions == {"mdh"} else "standard"
    return _dhrobot(
        ip, tree.line, [lk for _, lk in rows], convention, variable, base, tool, source
    )
