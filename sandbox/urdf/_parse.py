"""Reading a URDF file into joints, and picking the serial chain root -> tip.

The parser is pytransform3d's (:func:`pytransform3d.urdf.parse_urdf`, a
runtime dependency, lxml underneath): it gives each joint's type, parent,
child, origin as a double-precision 4x4 (the URDF's fixed-axis roll-pitch-yaw,
``Rz(yaw) Ry(pitch) Rx(roll)``), axis and lower/upper limits, and checks that
parent and child links exist.  It does not keep the ``velocity`` limit or
``<mimic>``, and it names no joint when it refuses a ``floating`` or
``planar`` one, so those three are read here from the same lxml tree
(attributes only; no geometry is parsed by hand).  PyBullet's own reading was
the alternative: it reports joint frames relative to the parent's centre of
mass, merges ``continuous`` into ``revolute`` and prints its errors to stdout
instead of raising them, which makes precise messages impossible.

Owns :class:`UrdfJoint`, :func:`read_urdf` and :func:`serial_chain`; the DH
geometry lives in ``_extract``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from sandbox.errors import UrdfError

__all__ = ["UrdfJoint", "UrdfModel", "read_urdf", "serial_chain"]

#: Joint types a DH row can describe (``continuous`` = revolute, no limits).
MOVABLE = ("revolute", "continuous", "prismatic")
#: Joint types no DH row describes: refused with the joint named.
REFUSED = ("floating", "planar")


@dataclass(frozen=True)
class UrdfJoint:
    """One URDF joint, in the parent link's frame.

    Attributes
    ----------
    name, kind, parent, child : str
        ``kind`` is the URDF type (``revolute``, ``continuous``,
        ``prismatic`` or ``fixed``).
    origin : ndarray, shape (4, 4)
        ``T_parent_child`` at joint value 0.
    axis : ndarray, shape (3,)
        Unit joint axis in the child frame (the joint frame).
    limits : tuple of two floats or None
        ``(lower, upper)`` [rad or m] as written; None when absent.
    velocity : float or None
        The ``velocity`` limit [rad/s or m/s]; None when absent or 0.
    mimic : bool
        The joint follows another (``<mimic>``): refused in a chain.
    """

    name: str
    kind: str
    parent: str
    child: str
    origin: npt.NDArray[np.float64]
    axis: npt.NDArray[np.float64]
    limits: tuple[float, float] | None
    velocity: float | None
    mimic: bool = False

    @property
    def movable(self) -> bool:
        return self.kind in MOVABLE


@dataclass(frozen=True)
class UrdfModel:
    """The links and joints of a URDF file (``where`` names it in errors)."""

    name: str
    where: str
    links: tuple[str, ...]
    joints: tuple[UrdfJoint, ...]


def _text_of(source: str | Path) -> tuple[str, str]:
    """The XML text and a name for messages: a file, ``pybullet_data:<path>``,
    or URDF text itself (a string starting with ``<``)."""
    text = str(source)
    if isinstance(source, str) and text.lstrip().startswith("<"):
        return text, "<urdf text>"
    if text.startswith("pybullet_data:"):
        from sandbox.bullet import resolve_urdf_path
        from sandbox.errors import BulletError

        try:
            path = resolve_urdf_path(text)
        except BulletError as exc:
            raise UrdfError(str(exc)) from None
    else:
        path = Path(text)
    if not path.is_file():
        raise UrdfError(
            f"URDF {text!r}: expected an existing file, got no file at "
            f"{str(path)!r}. Use 'pybullet_data:<path>' for files shipped with "
            "PyBullet."
        )
    try:
        return path.read_text(encoding="utf-8"), str(source)
    except (OSError, UnicodeDecodeError) as exc:
        raise UrdfError(
            f"URDF {text!r}: cannot be read as UTF-8 text ({exc})"
        ) from None


def _prechecks(text: str, where: str) -> tuple[dict[str, float | None], set[str]]:
    """Well-formed XML, no refused joint types; velocity limits, mimic joints."""
    from lxml import etree

    try:
        root = etree.fromstring(text.strip().encode("utf-8"))
    except etree.XMLSyntaxError as exc:
        raise UrdfError(
            f"URDF {where!r}: expected XML, got a syntax error at line "
            f"{exc.lineno}: {exc.msg}. Is this a URDF file?"
        ) from None
    tag = etree.QName(root).localname if isinstance(root.tag, str) else ""
    if tag != "robot":
        raise UrdfError(
            f"URDF {where!r}: expected a <robot> root element, got <{tag}>. "
            "Is this a URDF file (xacro must be expanded first)?"
        )
    velocity: dict[str, float | None] = {}
    mimic: set[str] = set()
    for joint in root.findall("{*}joint"):
        name = joint.get("name", "?")
        kind = joint.get("type", "")
        if kind in REFUSED:
            raise UrdfError(
                f"URDF {where!r}, joint {name!r}: expected revolute, continuous, "
                f"prismatic or fixed joints, got type {kind!r}, which no DH row "
                "describes. Make it fixed, or drop it from the file."
            )
        if joint.find("{*}mimic") is not None:
            mimic.add(name)
        limit = joint.find("{*}limit")
        value = None if limit is None else limit.get("velocity")
        try:
            number = float(value) if value is not None else 0.0
        except ValueError:
            raise UrdfError(
                f"URDF {where!r}, joint {name!r}: expected a number for the "
                f"velocity limit, got {value!r}."
            ) from None
        velocity[name] = number if math.isfinite(number) and number > 0 else None
    return velocity, mimic


def read_urdf(source: str | Path) -> UrdfModel:
    """Read a URDF (file, ``pybullet_data:<path>`` or text) into joints.

    Raises
    ------
    UrdfError
        When the file is missing, not XML, not URDF, names a link that does
        not exist, or has a floating, planar or mimic joint.
    """
    from pytransform3d.urdf import UrdfException, parse_urdf

    text, where = _text_of(source)
    velocity, mimic = _prechecks(text, where)
    try:
        name, links, joints = parse_urdf(text, strict_check=True)
    except (UrdfException, ValueError) as exc:
        raise UrdfError(
            f"URDF {where!r}: {exc} (pytransform3d's URDF parser). Fix the file "
            "where the message points."
        ) from None
    out = []
    for j in joints:
        axis = np.asarray(j.joint_axis, dtype=np.float64)
        norm = float(np.linalg.norm(axis)) if axis.shape == (3,) else 0.0
        if j.joint_type in MOVABLE and not (math.isfinite(norm) and norm > 0):
            raise UrdfError(
                f"URDF {where!r}, joint {j.joint_name!r}: expected an axis of "
                f"three numbers, not all zero, got {axis.tolist()!r}."
            )
        origin = np.asarray(j.child2parent, dtype=np.float64)
        if origin.shape != (4, 4) or not np.all(np.isfinite(origin)):
            raise UrdfError(
                f"URDF {where!r}, joint {j.joint_name!r}: expected an origin with "
                "xyz and rpy of three finite numbers each."
            )
        low, high = (float(v) for v in j.limits)
        limits = (low, high) if math.isfinite(low) and math.isfinite(high) else None
        out.append(
            UrdfJoint(
                name=str(j.joint_name),
                kind=str(j.joint_type),
                parent=str(j.parent),
                child=str(j.child),
                origin=origin,
                axis=axis / norm if norm > 0 else axis,
                limits=limits,
                velocity=velocity.get(str(j.joint_name)),
                mimic=j.joint_name in mimic,
            )
        )
    link_names = tuple(str(lk.name) for lk in links)
    return UrdfModel(str(name), where, link_names, tuple(out))


def _leaves(children: dict[str, list[UrdfJoint]], start: str) -> list[str]:
    out, todo = [], [start]
    while todo:
        link = todo.pop()
        kids = children.get(link, [])
        if not kids:
            out.append(link)
        todo += [j.child for j in reversed(kids)]
    return out


def serial_chain(
    model: UrdfModel, root: str | None = None, tip: str | None = None
) -> tuple[str, str, list[UrdfJoint]]:
    """The joints from ``root`` to ``tip``, in order: ``(root, tip, joints)``.

    ``root`` defaults to the tree's root link, ``tip`` to its only leaf.

    Raises
    ------
    UrdfError
        No joints, a link with two parents or no root (a closed loop), an
        unknown link, ``root`` not above ``tip``, or a branching tree without
        ``tip`` (the message lists the candidate tips).
    """
    where = model.where
    if not model.joints:
        raise UrdfError(
            f"URDF {where!r}: expected a chain of joints, got no <joint> at all "
            f"({len(model.links)} link(s))."
        )
    parent_of: dict[str, UrdfJoint] = {}
    children: dict[str, list[UrdfJoint]] = {}
    for j in model.joints:
        if j.child in parent_of:
            raise UrdfError(
                f"URDF {where!r}, link {j.child!r}: expected one parent joint, got "
                f"two ({parent_of[j.child].name!r} and {j.name!r}): a closed loop, "
                "which URDF cannot describe."
            )
        parent_of[j.child] = j
        children.setdefault(j.parent, []).append(j)
    roots = [lk for lk in model.links if lk not in parent_of]
    if not roots:
        raise UrdfError(
            f"URDF {where!r}: expected a tree with one root link, got a cycle "
            "(every link is some joint's child)."
        )
    for name, what in ((root, "--root"), (tip, "--tip")):
        if name is not None and name not in model.links:
            raise UrdfError(
                f"URDF {where!r}, {what} {name!r}: expected a link of the file, "
                f"got an unknown name. Links: {', '.join(model.links)}."
            )
    if root is None:
        attached = [r for r in roots if r in children]
        if len(attached) != 1:
            raise UrdfError(
                f"URDF {where!r}: expected one tree, got {len(attached)} root links "
                f"({', '.join(attached)}). Pick one with --root."
            )
        root = attached[0]
    if tip is None:
        leaves = _leaves(children, root)
        if len(leaves) != 1:
            raise UrdfError(
                f"URDF {where!r}: the tree branches below {root!r}, expected "
                f"--tip LINK, one of: {', '.join(leaves)}."
            )
        tip = leaves[0]
    chain, link, seen = [], tip, set()
    while link != root:
        if link not in parent_of or link in seen:
            raise UrdfError(
                f"URDF {where!r}: expected --root {root!r} above --tip {tip!r}, "
                f"got a path from {tip!r} that never reaches it."
            )
        seen.add(link)
        chain.append(parent_of[link])
        link = parent_of[link].parent
    chain.reverse()
    for j in chain:
        if j.mimic:
            raise UrdfError(
                f"URDF {where!r}, joint {j.name!r}: expected independent joints "
                f"between {root!r} and {tip!r}, got a <mimic> joint (coupled to "
                "another), which no DH row describes. Pick a --tip before it."
            )
    if not any(j.movable for j in chain):
        raise UrdfError(
            f"URDF {where!r}: expected at least one revolute, continuous or "
            f"prismatic joint between {root!r} and {tip!r}, got only fixed ones."
        )
    return root, tip, chain
