"""The link table: a DH arm's per-link constants in the forms the fast paths read.

A :class:`LinkTable` is a frozen value computed once from the links of a
:class:`~sandbox.dh.DHRobot` (which holds it as ``robot.table``).  The batch
chain (``sandbox.dh._chain``), its compiled twin (``sandbox.dh._numba``), the
IK kernels and the plots take it instead of reaching into the robot.  It
imports nothing from the sandbox (a leaf), so every kernel can depend on it
without a circle.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = ["LinkTable", "link_table"]


def _frozen(values: Any, dtype: Any = np.float64) -> npt.NDArray[Any]:
    out = np.array(values, dtype=dtype)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class LinkTable:
    """Per-link constants of one arm; arrays are read-only, shape (n,).

    Attributes
    ----------
    n : int
        Number of joints.
    standard : bool
        True for SDH (joint i moves about z of frame i-1), False for MDH.
    a, alpha, d, theta : ndarray
        The DH columns [m, rad]; ``d`` and ``theta`` are the values at q = 0.
    cos_alpha, sin_alpha : ndarray
        ``np.cos(alpha)`` and ``np.sin(alpha)``.
    prismatic : ndarray of bool
        Which joints are prismatic.
    sign : ndarray
        -1.0 for a flipped joint (joint value ``-q + offset``), else 1.0.
    twist : ndarray of bool
        ``alpha != 0``: the ``Rx(alpha)`` step is not the identity.
    z_offset : ndarray of bool
        False only for a revolute joint with ``d = 0`` (``Tz(d)`` skipped).
    any_prismatic, any_flip : bool
        Some joint is prismatic; some joint is flipped.
    base, tool : ndarray, shape (4, 4)
        ``T_world_base`` and ``T_n_tool``.
    tool_is_identity : bool
        The tool is exactly the identity (its product is skipped).
    constants : tuple
        ``(a, cos alpha, sin alpha, twist, z_offset)`` per link as Python
        floats and bools, for the loops of the chain.
    theta_list, d_list, prismatic_list, sign_list : tuple
        The columns as Python floats and bools (one configuration is faster
        on floats than on numpy arrays).
    base_rows, tool_rows : tuple
        ``base.tolist()`` and ``tool.tolist()``, rows of 4 floats.
    """

    n: int
    standard: bool
    a: npt.NDArray[np.float64]
    alpha: npt.NDArray[np.float64]
    d: npt.NDArray[np.float64]
    theta: npt.NDArray[np.float64]
    cos_alpha: npt.NDArray[np.float64]
    sin_alpha: npt.NDArray[np.float64]
    prismatic: npt.NDArray[np.bool_]
    sign: npt.NDArray[np.float64]
    twist: npt.NDArray[np.bool_]
    z_offset: npt.NDArray[np.bool_]
    any_prismatic: bool
    any_flip: bool
    base: npt.NDArray[np.float64]
    tool: npt.NDArray[np.float64]
    tool_is_identity: bool
    constants: tuple[tuple[float, float, float, bool, bool], ...]
    theta_list: tuple[float, ...]
    d_list: tuple[float, ...]
    prismatic_list: tuple[bool, ...]
    sign_list: tuple[float, ...]
    base_rows: tuple[list[float], ...]
    tool_rows: tuple[list[float], ...]


def link_table(
    links: Sequence[Any],
    convention: str,
    base: npt.NDArray[np.float64],
    tool: npt.NDArray[np.float64],
) -> LinkTable:
    """The :class:`LinkTable` of DH links (objects with ``a, alpha, d, theta,
    is_prismatic, sign``), their convention and the (4, 4) base and tool."""
    a = [lk.a for lk in links]
    alpha = [lk.alpha for lk in links]
    d = [lk.d for lk in links]
    theta = [lk.theta for lk in links]
    prismatic = [bool(lk.is_prismatic) for lk in links]
    sign = [float(lk.sign) for lk in links]
    ca = [float(np.cos(v)) for v in alpha]
    sa = [float(np.sin(v)) for v in alpha]
    twist = [v != 0.0 for v in alpha]
    z_offset = [p or v != 0.0 for p, v in zip(prismatic, d, strict=True)]
    base_arr, tool_arr = _frozen(base), _frozen(tool)
    return LinkTable(
        n=len(links),
        standard=convention == "standard",
        a=_frozen(a),
        alpha=_frozen(alpha),
        d=_frozen(d),
        theta=_frozen(theta),
        cos_alpha=_frozen(ca),
        sin_alpha=_frozen(sa),
        prismatic=_frozen(prismatic, np.bool_),
        sign=_frozen(sign),
        twist=_frozen(twist, np.bool_),
        z_offset=_frozen(z_offset, np.bool_),
        any_prismatic=any(prismatic),
        any_flip=any(s < 0 for s in sign),
        base=base_arr,
        tool=tool_arr,
        tool_is_identity=bool(np.array_equal(tool_arr, np.eye(4))),
        constants=tuple(zip(a, ca, sa, twist, z_offset, strict=True)),
        theta_list=tuple(theta),
        d_list=tuple(d),
        prismatic_list=tuple(prismatic),
        sign_list=tuple(sign),
        base_rows=tuple(base_arr.tolist()),
        tool_rows=tuple(tool_arr.tolist()),
    )
