"""Pieces shared by the exercise specs: case inputs, formatting, DH chains.

The chain helpers here build the *mistaken* solutions (reversed order,
offsets ignored, ...); the references come from ``sandbox.dh``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
import numpy.typing as npt

from sandbox.dh import mdh_transform, sdh_transform
from sandbox.units import rad_from_deg

Row = tuple[float, float, float, float]
LinkFn = Callable[..., npt.NDArray[np.float64]]

TRANSFORM: dict[str, LinkFn] = {"standard": sdh_transform, "modified": mdh_transform}
OTHER = {"standard": "modified", "modified": "standard"}


def fmt_angle(x: float) -> str:
    """An angle in radians, as a multiple of pi/12 when it is one.

    Examples
    --------
    >>> fmt_angle(-math.pi / 2), fmt_angle(3 * math.pi / 4), fmt_angle(0.5)
    ('-pi/2', '3*pi/4', '0.5')
    """
    k = x / (math.pi / 12)
    if abs(k - round(k)) < 1e-9 and round(k) != 0:
        num, den = int(round(k)), 12
        g = math.gcd(num, den)
        num, den = num // g, den // g
        head = {1: "", -1: "-"}.get(num, f"{num}*")
        return f"{head}pi" + ("" if den == 1 else f"/{den}")
    return f"{x:.6g}"


def fmt_num(x: float) -> str:
    return f"{x:.6g}"


def fmt_link(args: Sequence[float]) -> str:
    a, alpha, d, theta = args
    return (
        f"a = {fmt_num(a)}, alpha = {fmt_angle(alpha)}, d = {fmt_num(d)}, "
        f"theta = {fmt_angle(theta)}"
    )


def fmt_rows_q(args: Sequence[object]) -> str:
    rows, q, convention = args
    table = "; ".join(
        f"({fmt_num(a)}, {fmt_angle(al)}, {fmt_num(d)}, {fmt_angle(th)})"
        for a, al, d, th in rows  # type: ignore[attr-defined]
    )
    qs = ", ".join(fmt_angle(v) for v in q)  # type: ignore[attr-defined]
    return (
        f"convention = {convention!r}, rows (a, alpha, d, theta) = [{table}], "
        f"q = [{qs}]"
    )


def random_alpha(rng: np.random.Generator) -> float:
    """A twist: +pi/2, -pi/2, 0 or anything, as real tables have."""
    pick = int(rng.integers(4))
    if pick == 3:
        return float(rng.uniform(-math.pi, math.pi))
    return (math.pi / 2, -math.pi / 2, 0.0)[pick]


def random_link(rng: np.random.Generator, nonzero_twist: bool = False) -> Row:
    """A DH row with a != d, nonzero lengths and a nonzero joint angle."""
    a = float(rng.choice([-1, 1]) * rng.uniform(0.05, 0.6))
    d = float(rng.choice([-1, 1]) * rng.uniform(0.05, 0.6))
    alpha = random_alpha(rng)
    while nonzero_twist and alpha == 0.0:
        alpha = random_alpha(rng)
    theta = float(rng.choice([-1, 1]) * rng.uniform(0.2, 3.0))
    return (a, alpha, d, theta)


def random_table(rng: np.random.Generator, n: int) -> list[list[float]]:
    """n revolute rows with nonzero theta offsets, twists of +-pi/2 included."""
    rows = [list(random_link(rng)) for _ in range(n)]
    rows[0][1] = math.pi / 2  # every table has a quarter twist somewhere
    return rows


def transposed(T: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """The transform with its rotation block transposed, translation kept."""
    out = np.array(T, dtype=np.float64)
    out[..., :3, :3] = np.swapaxes(out[..., :3, :3], -1, -2)
    return out


def chain(
    rows: Sequence[Sequence[float]],
    q: Sequence[float],
    convention: str,
    *,
    reverse: bool = False,
    link_map: Callable[[npt.NDArray[np.float64]], npt.NDArray[np.float64]]
    | None = None,
    alpha_scale: float = 1.0,
    theta_offset: bool = True,
    q_deg: bool = False,
    theta_deg: bool = False,
    alpha_deg: bool = False,
) -> npt.NDArray[np.float64]:
    """Product of the link transforms, with switches for each mistake.

    ``chain(rows, q, convention)`` is the correct FK (no base, no tool).
    """
    A = [
        _link(
            row, qi, convention, alpha_scale, theta_offset, q_deg, theta_deg, alpha_deg
        )
        for row, qi in zip(rows, q, strict=True)
    ]
    if link_map is not None:
        A = [link_map(Ai) for Ai in A]
    T = np.eye(4)
    for Ai in reversed(A) if reverse else A:
        T = T @ Ai
    return T


def _link(
    row: Sequence[float],
    qi: float,
    convention: str,
    alpha_scale: float,
    theta_offset: bool,
    q_deg: bool,
    theta_deg: bool,
    alpha_deg: bool,
) -> npt.NDArray[np.float64]:
    a, alpha, d, theta = (float(v) for v in row)
    qi = float(rad_from_deg(qi)) if q_deg else float(qi)
    theta = float(rad_from_deg(theta)) if theta_deg else theta
    alpha = float(rad_from_deg(alpha)) if alpha_deg else alpha
    angle = qi + theta if theta_offset else qi
    return TRANSFORM[convention](a, alpha_scale * alpha, d, angle)


def frames(
    rows: Sequence[Sequence[float]], q: Sequence[float], convention: str
) -> list[npt.NDArray[np.float64]]:
    """Frame 0 (identity) and DH frames 1..n."""
    out = [np.eye(4)]
    for row, qi in zip(rows, q, strict=True):
        a, alpha, d, theta = (float(v) for v in row)
        out.append(out[-1] @ TRANSFORM[convention](a, alpha, d, float(qi) + theta))
    return out
