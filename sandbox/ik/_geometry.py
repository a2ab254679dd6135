"""Which closed form an arm admits, decided from its geometry (never its name).

Owns the detection of the two closed-form families of
:mod:`sandbox.ik.closed_form` and the constants their solvers need.  Does not
own the solvers themselves.

Every arm is first rewritten in the standard (SDH) convention with
:func:`sandbox.dh.convert`, so an MDH table of an arm and its SDH table give
the same geometry and the same solutions.  In SDH, joint i turns about
``z_{i-1}`` and row i relates ``z_{i-1}`` to ``z_i``: the two axes are
parallel when ``sin(alpha_i) = 0``, perpendicular when ``cos(alpha_i) = 0``,
and ``a_i`` is the length of their common normal.

Families (conditions on the SDH form, to :data:`GEOMETRY_ATOL`):

``"ur"`` -- Universal Robots layout (Hawkins 2013):
    axes 2, 3, 4 parallel (``sin alpha2 = sin alpha3 = 0``), axis 1
    perpendicular to axis 2 (``cos alpha1 = 0``), axes 5 and 6 each
    perpendicular to the previous one (``cos alpha4 = cos alpha5 = 0``) and
    ``a5 = 0``; any ``a1, a4, d1 .. d5`` and any theta offsets.
``"spherical-wrist"`` -- Pieper's criterion (Pieper 1968; Craig ch. 4;
    Siciliano et al. sec. 2.12): axes 4, 5, 6 meet in one point
    (``a4 = a5 = d5 = 0``) with an orthogonal wrist (``cos alpha4 = cos alpha5
    = 0``), axis 1 perpendicular to axis 2 and axis 2 parallel to axis 3;
    any shoulder offset ``a1``, lateral offsets ``d2, d3``, elbow offset
    ``a3``, ``d4`` and twist ``alpha3``.

The sixth row's constant part ``Tz(d6) Tx(a6) Rx(alpha6)`` and the tool are
moved to the target side, so neither family constrains them.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from sandbox.dh import DHRobot, check_robot, convert, sdh_transform
from sandbox.errors import NoClosedForm

__all__ = ["Geometry", "geometry", "closed_form_family", "FAMILIES"]

#: Families with a closed form here, in the order they are tried.
FAMILIES = ("spherical-wrist", "ur")

#: [m, or unitless sin/cos of a twist] how close a table entry must be to the
#: value a family needs (0, or +-1).  The solvers take those values as exact,
#: so a miss of x shows up as a tool error of about x times the reach: 1e-12
#: keeps it below the 1e-10 the solutions promise.  Twists typed as ``"pi/2"``
#: miss by 6e-17; a twist typed with 7 digits (1.5707963) misses by 2.7e-8 and
#: is rejected with a message saying so.
GEOMETRY_ATOL = 1e-12

# -- the solvers' tolerances (sandbox.ik.closed_form and its compiled twin) ----
TAU = 2.0 * math.pi

#: [unitless] how far past +-1 the cosine of the elbow angle, or how far below
#: zero the shoulder discriminant (relative to r^2 + h^2), may be and still
#: count as reachable (then clamped).  Rounding of a reachable target
#: produces about 1e-16; clamping 1e-12 moves the tool by under 1e-12 m.
REACH_RTOL = 1e-12
# [m^2] absolute floor of that test, for p on axis 1 with h = 0: clamping
# r^2 - h^2 = -1e-30 moves the point by at most sqrt(1e-30) = 1e-15 m.
_REACH_FLOOR_M2 = 1e-30
#: [unitless] inside the reachable range, an elbow cosine within this of +-1,
#: or a shoulder discriminant below this (relative to r^2 + h^2), is snapped
#: onto the singularity, so that its two branches become one solution instead
#: of two that differ by ~sqrt(eps) = 1.5e-8 rad, the noise of arccos there.
#: Snapping moves the tool by under 1e-13 m for arms up to a few metres.
SNAP_RTOL = 1e-13
#: [rad] two solutions whose joints all agree to this (modulo 2 pi) are one.
DUPLICATE_ATOL = 1e-9
#: [rad] a solution this far outside a joint limit is clipped onto it.
LIMIT_SLACK = 1e-12


@dataclass(frozen=True)
class Geometry:
    """Constants of one arm's closed form (SDH form; metres, radians).

    ``sa_i = sin(alpha_i)`` and ``ca_i = cos(alpha_i)`` are exact +-1 where
    the family needs them (``sa1, ca2, sa4, sa5``; ``ca3`` for ``"ur"``);
    ``sa3, ca3`` are the general twist of row 3 for ``"spherical-wrist"``.
    ``pre`` and ``post`` strip base, tool and the constant part of row 6:
    ``M = pre @ T @ post = A1 A2 A3 A4 A5 Rz(theta6)``.
    """

    family: str
    name: str
    a: tuple[float, ...]
    d: tuple[float, ...]
    offset: npt.NDArray[np.float64]  # theta_i at q = 0, shape (6,)
    sa1: float
    ca2: float
    sa3: float
    ca3: float
    sa4: float
    sa5: float
    h: float  # distance along axis 2 of the wrist point from frame 1 [m]
    L3: float  # length of the planar second link of the 2R arm [m]
    phi3: float  # its angle at theta3 = 0 [rad]
    pre: npt.NDArray[np.float64]
    post: npt.NDArray[np.float64]
    # Limits of the unflipped joint values sign * q, shape (6, 2): the solvers
    # work on those and multiply by ``sign`` last.
    qlim: npt.NDArray[np.float64]
    limited: tuple[int, ...]  # joints whose limits do not hold all of [-pi, pi]
    offset_list: tuple[float, ...]  # the same as Python floats, for speed
    has_offset: bool  # some theta offset is not 0
    qlim_list: tuple[tuple[float, float], ...]
    pre_is_identity: bool
    sign: npt.NDArray[np.float64]  # -1 for a flipped joint, shape (6,)
    any_flip: bool


def _rigid_inverse(T: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Inverse of a rigid transform, ``[R^T, -R^T p]`` (exact, no LU)."""
    out = np.eye(4)
    out[:3, :3] = T[:3, :3].T
    out[:3, 3] = -T[:3, :3].T @ T[:3, 3]
    return out


def _is(value: float, target: float) -> bool:
    return abs(value - target) <= GEOMETRY_ATOL


def _sign(value: float) -> float:
    return 1.0 if value > 0 else -1.0


def _snap(x: float) -> float:
    """``x`` with values within GEOMETRY_ATOL of 0 or +-1 made exact."""
    for exact in (0.0, 1.0, -1.0):
        if _is(x, exact):
            return exact
    return x


def _fmt(x: float) -> str:
    return f"{x:.10g}"


def _problems(sdh: DHRobot, family: str) -> list[str]:
    """Why ``sdh`` (standard form) is not in ``family``; empty if it is."""
    a = [lk.a for lk in sdh.links]
    d = [lk.d for lk in sdh.links]
    al = [lk.alpha for lk in sdh.links]
    s = [math.sin(x) for x in al]
    c = [math.cos(x) for x in al]
    out = []

    def perpendicular(i: int, what: str) -> None:
        if not _is(c[i], 0.0):
            out.append(f"{what} (alpha{i + 1} = {_fmt(al[i])} rad, need +-pi/2)")

    def parallel(i: int, what: str) -> None:
        if not _is(s[i], 0.0):
            out.append(f"{what} (alpha{i + 1} = {_fmt(al[i])} rad, need 0 or pi)")

    def zero(values: list[float], i: int, sym: str, what: str) -> None:
        if not _is(values[i], 0.0):
            out.append(f"{what} ({sym}{i + 1} = {_fmt(values[i])} m, need 0)")

    if family == "spherical-wrist":
        zero(a, 3, "a", "axes 4 and 5 do not meet")
        zero(a, 4, "a", "axes 5 and 6 do not meet")
        zero(d, 4, "d", "axes 4, 5, 6 do not meet in one point")
        perpendicular(3, "the wrist is not orthogonal")
        perpendicular(4, "the wrist is not orthogonal")
        perpendicular(0, "axis 1 is not perpendicular to axis 2")
        parallel(1, "axes 2 and 3 are not parallel")
    else:
        parallel(1, "axes 2 and 3 are not parallel")
        parallel(2, "axes 3 and 4 are not parallel")
        perpendicular(0, "axis 1 is not perpendicular to axis 2")
        perpendicular(3, "axis 5 is not perpendicular to axis 4")
        perpendicular(4, "axis 6 is not perpendicular to axis 5")
        zero(a, 4, "a", "axes 5 and 6 do not meet")
    if not out:
        L3 = math.hypot(a[2], d[3] * s[2]) if family == "spherical-wrist" else a[2]
        if _is(a[1], 0.0) or _is(L3, 0.0):
            out.append(
                f"the upper arm or forearm has zero length (a2 = {_fmt(a[1])} m, "
                f"forearm {_fmt(L3)} m)"
            )
    return out


def _build(robot: DHRobot, sdh: DHRobot, family: str) -> Geometry:
    links = sdh.links
    a = tuple(lk.a for lk in links)
    d = tuple(lk.d for lk in links)
    al = [lk.alpha for lk in links]
    sa1 = _sign(math.sin(al[0]))
    ca2 = _sign(math.cos(al[1]))
    sa4 = _sign(math.sin(al[3]))
    sa5 = _sign(math.sin(al[4]))
    if family == "ur":
        sa3, ca3 = 0.0, _sign(math.cos(al[2]))
        # Every d from row 2 on lies along the parallel axes (d5 along z4,
        # which is perpendicular to them, does not): Hawkins' d4 term.
        h = d[1] + ca2 * d[2] + ca2 * ca3 * d[3]
        L3, phi3 = a[2], 0.0
    else:
        # a general twist, but exact where it is 0, +-pi/2 or pi: cos(pi/2) is
        # 6e-17 in floating point, and d4 * 6e-17 would fake a lateral offset
        sa3, ca3 = (_snap(f(al[2])) for f in (math.sin, math.cos))
        # The wrist centre in frame 2 is Rz(theta3) (a3, -sa3 d4, d3 + ca3 d4).
        h = d[1] + ca2 * (d[2] + ca3 * d[3])
        bx, by = a[2], -ca2 * sa3 * d[3]
        L3, phi3 = math.hypot(bx, by), math.atan2(by, bx)
    # Row 6 is Rz(theta6) C6 with C6 = Tz(d6) Tx(a6) Rx(alpha6), a constant.
    C6 = sdh_transform(a[5], al[5], d[5], 0.0)
    # A flipped joint's value is -q: solve for the unflipped value, whose
    # limits are (-high, -low), and negate at the end.
    sign = np.array([lk.sign for lk in links])
    qlim = np.sort(robot.qlim * sign[:, None], axis=1)
    return Geometry(
        family=family,
        name=robot.name,
        a=a,
        d=d,
        offset=np.array([lk.theta for lk in links]),
        sa1=sa1,
        ca2=ca2,
        sa3=sa3,
        ca3=ca3,
        sa4=sa4,
        sa5=sa5,
        h=h,
        L3=L3,
        phi3=phi3,
        pre=_rigid_inverse(np.asarray(sdh.base)),
        post=_rigid_inverse(C6 @ np.asarray(sdh.tool)),
        qlim=qlim,
        limited=tuple(
            j for j, (lo, hi) in enumerate(qlim) if lo > -math.pi or hi < math.pi
        ),
        offset_list=tuple(lk.theta for lk in links),
        has_offset=any(lk.theta != 0.0 for lk in links),
        qlim_list=tuple((float(lo), float(hi)) for lo, hi in qlim),
        pre_is_identity=bool(np.array_equal(sdh.base, np.eye(4))),
        sign=sign,
        any_flip=bool(np.any(sign < 0)),
    )


def _detect(robot: DHRobot) -> Geometry:
    label = repr(robot.name) if robot.name else "this arm"
    hint = " Use sandbox.ik.numeric."
    if robot.n != 6:
        raise NoClosedForm(
            f"{label} ({robot.n} joints) has no closed-form IK: the closed forms "
            f"here are for 6-joint arms only.{hint}"
        )
    if robot.is_prismatic.any():
        j = int(np.flatnonzero(robot.is_prismatic)[0]) + 1
        raise NoClosedForm(
            f"{label} has no closed-form IK here: joint {j} is prismatic and the "
            f"closed forms need six revolute joints.{hint}"
        )
    sdh = convert(robot, "standard")
    why = {}
    for family in FAMILIES:
        why[family] = _problems(sdh, family)
        if not why[family]:
            return _build(robot, sdh, family)
    raise NoClosedForm(
        f"{label} has no closed-form IK here: in its standard-DH form it has no "
        f"spherical wrist ({'; '.join(why['spherical-wrist'])}) and is not the "
        f"UR layout ({'; '.join(why['ur'])}).{hint}"
    )


# Detection converts the table and builds matrices (about 100 us); the fast
# single-target path needs it once per arm.  DHRobot is frozen but unhashable,
# so cache by id and check the weak reference still points at the same arm.
_CACHE: dict[int, tuple[weakref.ref[DHRobot], Geometry]] = {}
_CACHE_MAX = 64


def geometry(robot: DHRobot) -> Geometry:
    """The closed-form constants of ``robot`` (cached per arm object).

    Raises
    ------
    NoClosedForm
        When the arm is in neither family; the message says which condition
        fails, with the offending table value.
    """
    hit = _CACHE.get(id(robot))
    if hit is not None and hit[0]() is robot:  # (so robot is a DHRobot)
        return hit[1]
    robot = check_robot(robot)
    geo = _detect(robot)
    if len(_CACHE) >= _CACHE_MAX:
        _CACHE.clear()
    _CACHE[id(robot)] = (weakref.ref(robot), geo)
    return geo


def closed_form_family(robot: DHRobot) -> str:
    """Name the closed-form family of ``robot``, decided from its geometry.

    Parameters
    ----------
    robot : DHRobot
        Any table, standard or modified, with any base and tool.

    Returns
    -------
    family : {"spherical-wrist", "ur"}
        ``"spherical-wrist"`` for Pieper arms (Puma 560, ABB IRB 140, KUKA
        KR), ``"ur"`` for the Universal Robots layout.

    Raises
    ------
    NoClosedForm
        Otherwise, naming the failing condition and the table value.

    Examples
    --------
    >>> import sandbox
    >>> closed_form_family(sandbox.load_robot("puma560_mdh"))
    'spherical-wrist'
    >>> closed_form_family(sandbox.load_robot("ur5e"))
    'ur'
    """
    return geometry(robot).family
