"""DH table -> URDF text, so that PyBullet and other URDF readers see our arm.

Owns :func:`to_urdf` (the public contract) and the small pieces it needs
(plain-float formatting, visual segments; roll-pitch-yaw comes from
:func:`sandbox.spatial.rpy_from_matrix`, re-exported here).  Does
not own loading the URDF into PyBullet (:mod:`sandbox.bullet`) or comparing
the two (:mod:`sandbox.compare`).

Structure of the generated file, for ``n`` joints::

    base_link --base_joint (fixed, origin = robot.base)--> link0      DH frame 0
    link{i-1} --j{i} (revolute | prismatic)--> ...                     i = 1..n
    link{n}   --tool_joint (fixed, origin = robot.tool)--> tool0

* **Modified DH** (Craig): joint i turns about z_i, the z axis of frame i, so
  the movable joint ``j{i}`` goes straight from ``link{i-1}`` to ``link{i}``
  with origin ``Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)`` (the link
  transform at q = 0) and axis ``0 0 1``.  This works because the joint
  motion ``Rz(q)`` (or ``Tz(q)``) commutes with ``Tz(d)`` (or ``Rz(theta)``).
* **Standard DH**: joint i turns about z_{i-1}, the z axis of the *previous*
  frame, and frame i sits a distance ``a_i`` away from that axis.  A URDF
  joint always turns about an axis through its child's origin, so DH frame i
  cannot be the child of ``j{i}`` when ``a_i != 0``.  The file therefore puts
  a link ``link{i}_axis`` on the axis (origin ``Rz(theta_i) Tz(d_i)``, axis
  ``0 0 1``) and hangs DH frame i on it with a fixed joint ``link{i}_dh``
  whose origin is ``Tx(a_i) Rx(alpha_i)``.

In both conventions link ``link{i}`` *is* DH frame i (``robot.fkine_all(q)``
row i, base included) and ``tool0`` is ``robot.fkine(q)``; the URDF joint
value is exactly our ``q`` (the offsets ``theta``/``d`` are in the origins),
so the URDF limits are the table's ``qlim``.

Pitfalls this module handles, which users of other generators meet:

* **numpy 2 reprs.**  ``repr(np.float64(-0.425))`` is ``'np.float64(-0.425)'``
  and PyBullet's URDF parser silently reads it as 0 (every joint origin
  collapses, no warning).  Every number here goes through :func:`_num`, which
  writes ``repr(float(x))``: the shortest text that reads back to the same
  double.
* **Centre of mass vs link frame.**  PyBullet's ``getLinkState`` returns the
  centre-of-mass frame (fields 0/1, exact) and the URDF link frame (fields
  4/5, rounded to single precision).  Every ``<inertial>`` here has its origin
  at the link frame (identity), so the exact COM fields *are* the link frames.
  A vendor URDF usually has its COM elsewhere: read fields 4/5 there.
* **Sane inertia.**  Links that move carry 1 kg and a diagonal inertia of
  0.01 kg m^2 (a solid ball of 0.16 m radius); fixed helper links 0.01 kg and
  1e-5 kg m^2, so a position-controlled replay in PyBullet is stable.
* **Limits.**  ``effort`` is a placeholder (:data:`DEFAULT_EFFORT`); ``velocity``
  is the table's ``vmax`` or :data:`DEFAULT_VELOCITY`.

Visual geometry: a cylinder along each joint axis (grey, at the joint) and a
thin cylinder along every non-zero ``a`` and ``d`` offset (orange), so the
drawing is the DH table made visible.  There are no collision shapes.
"""

from __future__ import annotations

import math
from xml.sax.saxutils import quoteattr

import numpy as np
import numpy.typing as npt

from sandbox.dh import DHRobot, check_robot, mdh_transform, sdh_transform
from sandbox.spatial import rpy_from_matrix  # re-exported: sandbox.urdf.rpy_from_matrix

__all__ = ["to_urdf", "rpy_from_matrix", "DEFAULT_EFFORT", "DEFAULT_VELOCITY"]

#: Placeholder joint effort limits written when the table has none [N m, N].
DEFAULT_EFFORT = {"revolute": 100.0, "prismatic": 1000.0}
#: Joint velocity limits written when the table has no ``vmax`` [rad/s, m/s].
DEFAULT_VELOCITY = {"revolute": math.pi, "prismatic": 1.0}

_MOVING_MASS = 1.0  # kg
_MOVING_INERTIA = 0.01  # kg m^2
_HELPER_MASS = 0.01  # kg
_HELPER_INERTIA = 1e-5  # kg m^2
_SEGMENT_MIN = 1e-9  # m: shorter a/d offsets get no visual


def _num(x: float) -> str:
    """A number as URDF text: ``repr`` of a Python float (never ``np.float64(...)``).

    >>> _num(np.float64(-0.425))
    '-0.425'
    """
    value = float(x)
    if value == 0.0:
        return "0"  # also turns -0.0 into 0
    return repr(value)


def _origin(T: npt.ArrayLike) -> str:
    T = np.asarray(T, dtype=np.float64)
    xyz = " ".join(_num(v) for v in T[:3, 3])
    rpy = " ".join(_num(v) for v in rpy_from_matrix(T[:3, :3]))
    return f'<origin xyz="{xyz}" rpy="{rpy}"/>'


def _inertial(mass: float, inertia: float) -> list[str]:
    i = _num(inertia)
    return [
        "    <inertial>",
        '      <origin xyz="0 0 0" rpy="0 0 0"/>',
        f'      <mass value="{_num(mass)}"/>',
        f'      <inertia ixx="{i}" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{i}"/>',
        "    </inertial>",
    ]


def _cylinder(
    start: npt.ArrayLike, end: npt.ArrayLike, radius: float, material: str
) -> list[str]:
    """A visual cylinder from ``start`` to ``end`` (link coordinates, m)."""
    start, end = np.asarray(start, float), np.asarray(end, float)
    axis = end - start
    length = float(np.linalg.norm(axis))
    z = axis / length
    # A rotation taking the cylinder's own z onto the segment direction.
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0, 1.0, 0])
    y = np.cross(z, helper)
    y /= np.linalg.norm(y)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([np.cross(y, z), y, z])
    T[:3, 3] = (start + end) / 2
    return [
        "    <visual>",
        f"      {_origin(T)}",
        f'      <geometry><cylinder radius="{_num(radius)}" '
        f'length="{_num(length)}"/></geometry>',
        f'      <material name="{material}"/>',
        "    </visual>",
    ]


def _link(name: str, moving: bool, visuals: list[list[str]] | None = None) -> list[str]:
    lines = [f"  <link name={quoteattr(name)}>"]
    lines += _inertial(
        _MOVING_MASS if moving else _HELPER_MASS,
        _MOVING_INERTIA if moving else _HELPER_INERTIA,
    )
    for v in visuals or []:
        lines += v
    lines.append("  </link>")
    return lines


def _fixed(name: str, parent: str, child: str, T: npt.ArrayLike) -> list[str]:
    return [
        f'  <joint name="{name}" type="fixed">',
        f'    <parent link="{parent}"/>',
        f'    <child link="{child}"/>',
        f"    {_origin(T)}",
        "  </joint>",
    ]


def _movable(
    robot: DHRobot, i: int, parent: str, child: str, T: npt.ArrayLike
) -> list[str]:
    link = robot.links[i]
    low, high = robot.qlim[i]
    vmax = link.vmax if link.vmax is not None else DEFAULT_VELOCITY[link.kind]
    return [
        f'  <joint name="j{i + 1}" type="{link.kind}">',
        f'    <parent link="{parent}"/>',
        f'    <child link="{child}"/>',
        f"    {_origin(T)}",
        f'    <axis xyz="0 0 {-1 if link.flip else 1}"/>',  # flip: moves along -z
        f'    <limit lower="{_num(low)}" upper="{_num(high)}" '
        f'effort="{_num(DEFAULT_EFFORT[link.kind])}" velocity="{_num(vmax)}"/>',
        "  </joint>",
    ]


def _d_drawn(robot: DHRobot, i: int) -> float:
    """Length of the d offset drawn for joint i: ``d``, or ``d + q_low`` (the
    shortest extension) for a prismatic joint, whose visual cannot stretch."""
    link = robot.links[i]
    return link.d + float(robot.qlim[i, 0]) if link.is_prismatic else link.d


def _sizes(robot: DHRobot) -> tuple[float, float, float]:
    """Joint radius, joint length and link radius [m], scaled to the arm."""
    reach = sum(abs(lk.a) + abs(lk.d) for lk in robot.links)
    reach += float(np.linalg.norm(robot.tool[:3, 3]))
    s = min(max(reach, 0.2), 3.0)
    return round(0.04 * s, 4), round(0.12 * s, 4), round(0.015 * s, 4)


def to_urdf(robot: DHRobot, *, visuals: bool = True) -> str:
    """The URDF text of a DH arm (SDH or MDH, revolute and prismatic joints).

    Parameters
    ----------
    robot : DHRobot
        Any arm; base and tool transforms become fixed joints.
    visuals : bool
        Write the visual geometry (default).  For the UR5 it adds about
        15-20 ms to PyBullet's ``loadURDF`` (medians measured here), while
        the file without it loads in well under a millisecond; this pays off
        when only kinematics are wanted.

    Returns
    -------
    urdf : str
        URDF XML.  Movable joints are named ``j1..jn``; link ``link{i}`` is
        DH frame i (``link0`` is frame 0 at ``robot.base``), the last link is
        ``tool0``; the root link ``base_link`` is the world frame.

    Notes
    -----
    See the module docstring for the structure (why SDH needs a helper link
    per joint), the plain-float rule and why the inertial origins sit at the
    link frames.

    Examples
    --------
    >>> import sandbox
    >>> text = to_urdf(sandbox.load_robot("ur5"))
    >>> text.count('type="revolute"'), 'name="tool0"' in text
    (6, True)
    """
    robot = check_robot(robot)
    r_joint, l_joint, r_link = _sizes(robot)
    joint_vis = _cylinder([0, 0, -l_joint / 2], [0, 0, l_joint / 2], r_joint, "joint")
    name = robot.name or "arm"
    lines = [
        '<?xml version="1.0"?>',
        f"<!-- {name}: generated by sandbox.urdf.to_urdf from a "
        f"{robot.convention} DH table; do not edit by hand. link<i> is DH frame i,",
        "     tool0 the tool frame. Inertial origins sit at the link frames, so",
        "     PyBullet's exact centre-of-mass fields of getLinkState (0/1) are the",
        "     link frames; its link-frame fields (4/5) are single precision. -->",
        f"<robot name={quoteattr(name)}>",
        '  <material name="joint"><color rgba="0.55 0.57 0.6 1"/></material>',
        '  <material name="link"><color rgba="0.95 0.55 0.1 1"/></material>',
        '  <material name="tool"><color rgba="0.2 0.4 0.9 1"/></material>',
    ]
    lines += _link("base_link", moving=False)
    lines += _fixed("base_joint", "base_link", "link0", robot.base)
    links = robot.links
    base_vis = _cylinder([0, 0, -0.1 * l_joint], [0, 0, 0], 2 * r_joint, "joint")

    def seg(start: list[float], end: list[float], mat: str = "link") -> list[list[str]]:
        if np.linalg.norm(np.subtract(end, start)) < _SEGMENT_MIN:
            return []
        return [_cylinder(start, end, r_link, mat)]

    if robot.convention == "modified":
        # link0 carries a_0 (along x_0); link i carries its joint, d_i along z_i
        # (ending at the origin) and a_i of the next row along x_i.
        lines += _link(
            "link0",
            moving=False,
            visuals=[base_vis] + seg([0, 0, 0], [links[0].a, 0, 0]),
        )
        for i, lk in enumerate(links):
            A = mdh_transform(lk.a, lk.alpha, lk.d, lk.theta)
            lines += _movable(robot, i, f"link{i}", f"link{i + 1}", A)
            a_next = links[i + 1].a if i + 1 < robot.n else 0.0
            vis = [joint_vis] + seg([0, 0, -_d_drawn(robot, i)], [0, 0, 0])
            vis += seg([0, 0, 0], [a_next, 0, 0])
            lines += _link(f"link{i + 1}", moving=True, visuals=vis)
    else:
        lines += _link("link0", moving=False, visuals=[base_vis])
        for i, lk in enumerate(links):
            axis = f"link{i + 1}_axis"
            lines += _movable(
                robot, i, f"link{i}", axis, sdh_transform(0.0, 0.0, lk.d, lk.theta)
            )
            vis = [joint_vis] + seg([0, 0, -_d_drawn(robot, i)], [0, 0, 0])
            vis += seg([0, 0, 0], [lk.a, 0, 0])
            lines += _link(axis, moving=True, visuals=vis)
            lines += _fixed(
                f"link{i + 1}_dh",
                axis,
                f"link{i + 1}",
                sdh_transform(lk.a, lk.alpha, 0, 0),
            )
            lines += _link(f"link{i + 1}", moving=False)
    # The tool offset, drawn in tool0 from the origin of link n to the tool.
    R, t = robot.tool[:3, :3], robot.tool[:3, 3]
    tool_vis = seg((-R.T @ t).tolist(), [0, 0, 0], "tool")
    lines += _fixed("tool_joint", f"link{robot.n}", "tool0", robot.tool)
    lines += _link("tool0", moving=False, visuals=tool_vis)
    lines.append("</robot>")
    if not visuals:
        lines = _without_visuals(lines)
    return "\n".join(lines) + "\n"


def _without_visuals(lines: list[str]) -> list[str]:
    out, inside = [], False
    for line in lines:
        if line.strip() == "<visual>":
            inside = True
        elif line.strip() == "</visual>":
            inside = False
        elif not inside:
            out.append(line)
    return out
