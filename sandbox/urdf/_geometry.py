"""DH frames from a chain of joint axes (lines in space), both conventions.

The textbook construction (Spong, Hutchinson & Vidyasagar, *Robot Modeling
and Control*, section 3.2 for standard DH; Craig, *Introduction to Robotics*,
section 3.4 for modified DH), with the choices made explicit:

* **z axes** point along each joint's URDF axis (never reversed), so the DH
  joint value is the URDF joint value and no ``flip`` is needed;
* **x axes** lie on the common normal of consecutive axes: for skew axes the
  unique one; for intersecting axes ``z_a x z_b`` through the intersection;
  for parallel axes the normal through the previous origin (so ``d = 0``);
  for coincident axes the previous x (``a = 0``, ``theta = 0``);
* **x signs** bring ``theta`` into (-pi/2, pi/2], 0 when the URDF frames
  allow it (a may come out negative, as in Franka's table);
* **frame 0** is the root frame when joint 1 lies on the root's z axis;
  otherwise it is frame 1 at q = 0 (``theta_1 = d_1 = 0``, and for MDH
  ``a_0 = alpha_0 = 0``), and the base transform places it;
* **frame n** sits on the last axis at the foot of the tip's origin, with
  ``x_n = x_{n-1}`` (``theta_n = 0``); the tool transform is the rest.

Every frame is returned as a pose in the URDF root frame at q = 0; the
caller reads the DH rows from consecutive frames.  ``lines`` are
``(point, direction)`` pairs, one per movable joint, in the root frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

Vec = npt.NDArray[np.float64]

#: [sin of angle] axes closer to parallel than this are taken as parallel:
#: the rotation this neglects (<= 1e-13 rad) stays below the 1e-12 FK check.
PARALLEL_SIN = 1e-13
#: [m] axes (or an axis and a point) closer than this are taken to meet.
MEET_M = 1e-13
#: [sin of angle] "near-parallel": below this angle (~1.1 deg) and with the
#: common normal farther than NEAR_PARALLEL_FAR times the chain's size.
NEAR_PARALLEL_SIN = 0.02
#: [1] how far (in chain sizes) the common normal of near-parallel axes may
#: lie before the pair is reported (hundreds of metres for a few mrad).
NEAR_PARALLEL_FAR = 10.0
#: [1] |cos theta| below this counts as theta = +-pi/2 (take +pi/2).
_SIGN_TIE = 1e-12


@dataclass(frozen=True)
class Pair:
    """How two consecutive joint axes sit: the common normal between them.

    ``kind`` is ``skew``, ``intersecting``, ``parallel`` or ``coincident``;
    ``foot_a``/``foot_b`` are the normal's ends on the two lines, ``x`` its
    unit direction (None when coincident), ``angle`` [rad] between the axes,
    ``far`` [m] how far the feet lie from the reference points given.
    """

    kind: str
    foot_a: Vec
    foot_b: Vec
    x: Vec | None
    angle: float
    far: float


def common_normal(a_pt: Vec, a_dir: Vec, b_pt: Vec, b_dir: Vec) -> Pair:
    """The common normal from line a to line b (unit directions)."""
    n = np.cross(a_dir, b_dir)
    s = float(np.linalg.norm(n))
    angle = float(np.arctan2(s, abs(float(a_dir @ b_dir))))
    w = b_pt - a_pt
    if s <= PARALLEL_SIN:
        foot_b = b_pt + float((a_pt - b_pt) @ b_dir) * b_dir
        v = foot_b - a_pt
        v = v - float(v @ a_dir) * a_dir
        dist = float(np.linalg.norm(v))
        if dist <= MEET_M:
            return Pair("coincident", a_pt, foot_b, None, angle, 0.0)
        return Pair("parallel", a_pt, foot_b, v / dist, angle, 0.0)
    t_a = float(np.cross(w, b_dir) @ n) / s**2
    t_b = float(np.cross(w, a_dir) @ n) / s**2
    foot_a, foot_b = a_pt + t_a * a_dir, b_pt + t_b * b_dir
    v = foot_b - foot_a
    dist = float(np.linalg.norm(v))
    far = max(abs(t_a), abs(t_b))
    # The cross product is normal to both axes to rounding; v / dist is not
    # when the axes nearly meet (its direction then is rounding noise).
    x = n / s
    if dist <= MEET_M:
        return Pair("intersecting", foot_a, foot_b, x, angle, far)
    return Pair("skew", foot_a, foot_b, x if float(v @ x) >= 0 else -x, angle, far)


def frame(origin: Vec, x: Vec, z: Vec) -> Vec:
    """A pose with axes x, y = z cross x, z at ``origin`` (x made normal to z)."""
    z = z / np.linalg.norm(z)
    x = x - float(x @ z) * z
    x = x / np.linalg.norm(x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, np.cross(z, x), z, origin
    return T


def signed(x: Vec, x_prev: Vec, z: Vec) -> Vec:
    """``x`` or ``-x``: the one at an angle in (-pi/2, pi/2] from ``x_prev``
    about ``z`` (the textbook's "theta = 0 where the frames allow")."""
    c = float(x_prev @ x)
    s = float(np.cross(x_prev, x) @ z)
    if c < -_SIGN_TIE or (abs(c) <= _SIGN_TIE and s < 0):
        return -x
    return x


def _any_normal(z: Vec, hint: Vec) -> Vec:
    """A unit vector normal to z: ``hint`` projected, else a coordinate axis."""
    for v in (hint, np.array([1.0, 0, 0]), np.array([0, 1.0, 0])):
        w = v - float(v @ z) * z
        if np.linalg.norm(w) > 1e-6:
            return w / np.linalg.norm(w)
    raise AssertionError("unreachable: x and y cannot both be parallel to z")


def root_on_first_axis(point: Vec, direction: Vec) -> bool:
    """Joint 1 lies on the root's z axis (either direction)."""
    ez = np.array([0.0, 0.0, 1.0])
    off = point - float(point @ ez) * ez
    parallel = float(np.linalg.norm(np.cross(direction, ez))) <= PARALLEL_SIN
    return parallel and float(np.linalg.norm(off)) <= MEET_M


def dh_frames(
    lines: list[tuple[Vec, Vec]], T_tip: Vec, convention: str
) -> tuple[list[Vec], list[Pair], bool]:
    """DH frames 0..n in the root frame at q = 0, the axis pairs, and whether
    frame 0 is the root frame.

    Standard DH: frame k has z along joint k+1 and sits on it; frame n has
    z_n = z_{n-1}.  Modified DH: frame k has z along joint k and sits on it.
    """
    n = len(lines)
    pts, dirs = [p for p, _ in lines], [u for _, u in lines]
    tip = T_tip[:3, 3]
    at_root = root_on_first_axis(pts[0], dirs[0])
    ex = np.array([1.0, 0.0, 0.0])
    modified = convention == "modified"
    if at_root:
        here, x_prev = np.zeros(3), ex
        F0: Vec | None = np.eye(4) if modified else frame(here, ex, dirs[0])
    else:
        here, x_prev, F0 = pts[0], None, None
    frames: list[Vec] = []
    pairs: list[Pair] = []
    for k in range(n - 1):
        pair = common_normal(here, dirs[k], pts[k + 1], dirs[k + 1])
        pairs.append(pair)
        if pair.x is None:
            x = x_prev if x_prev is not None else _any_normal(dirs[k], T_tip[:3, 0])
        else:
            x = pair.x if x_prev is None else signed(pair.x, x_prev, dirs[k])
        if modified:
            F = frame(pair.foot_a, x, dirs[k])  # frame k+1 (1-based), on joint k+1
        else:
            F = frame(pair.foot_b, x, dirs[k + 1])  # frame k+1, on joint k+2
        if F0 is None:  # frame 0 = frame 1 at q = 0
            F0 = F if modified else frame(pair.foot_a, x, dirs[0])
        frames.append(F)
        here, x_prev = pair.foot_b, x
    z = dirs[-1]
    last = here + float((tip - here) @ z) * z
    x = x_prev if x_prev is not None else _any_normal(z, T_tip[:3, 0])
    F = frame(last, x, z)
    if F0 is None:  # one joint, not on the root's z axis
        F0 = F
    frames.append(F)
    return [F0, *frames], pairs, at_root
