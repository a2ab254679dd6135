"""Exercise 4, ``jacobian``: the geometric Jacobian of a revolute DH table.

The student writes ``jacobian(rows, q, convention)``: the 6 x n geometric
Jacobian at the origin of the last DH frame, in frame 0, rows ``[v; w]``.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from sandbox.dh import DHLink, DHRobot
from sandbox.grading.exercises._common import OTHER, fmt_rows_q, frames, random_table
from sandbox.grading.exercises.ex03_fkine import _rows
from sandbox.grading.spec import Case, ExerciseSpec, Mistake
from sandbox.units import rad_from_deg

#: Elementwise tolerance (m/rad for linear rows, dimensionless for angular
#: rows): float64 Jacobians of six links agree to about 1e-15.
JAC_ATOL = 1e-9


def reference(rows, q, convention):
    """The sandbox's ``DHRobot(...).jacobian(q)`` (no tool: last DH frame)."""
    links = [DHLink(a=a, alpha=al, d=d, theta=th) for a, al, d, th in rows]
    return DHRobot(links, convention=convention).jacobian(q)


def _jacobian(
    rows,
    q,
    convention: str,
    *,
    axis_rule: str | None = None,
    cross_sign: float = 1.0,
    angular_first: bool = False,
) -> npt.NDArray[np.float64]:
    """Columns ``[z x (p - o); z]`` with switches for each mistake."""
    F = frames(rows, q, convention)
    p = F[-1][:3, 3]
    axes = F[:-1] if (axis_rule or convention) == "standard" else F[1:]
    v = [cross_sign * np.cross(A[:3, 2], p - A[:3, 3]) for A in axes]
    w = [A[:3, 2] for A in axes]
    top, bottom = (w, v) if angular_first else (v, w)
    return np.vstack([np.array(top).T, np.array(bottom).T])


def cases(rng: np.random.Generator) -> list[Case]:
    """UR5, the MDH Puma 560, a planar 2R arm, random tables."""
    out = [
        Case(
            "UR5 (standard) at a random q",
            (_rows("ur5"), rng.uniform(-math.pi, math.pi, 6).tolist(), "standard"),
        ),
        Case(
            "Puma 560, Craig's MDH table (modified), at a random q",
            (
                _rows("puma560_mdh"),
                rng.uniform(-math.pi, math.pi, 6).tolist(),
                "modified",
            ),
        ),
        Case(
            "planar 2R (standard), q = [0.3, 0.6]",
            ([[0.5, 0.0, 0.0, 0.0], [0.3, 0.0, 0.0, 0.0]], [0.3, 0.6], "standard"),
        ),
    ]
    for k in range(6):
        convention = ("standard", "modified")[k % 2]
        n = int(rng.integers(3, 7))
        q = rng.uniform(-math.pi, math.pi, n).tolist()
        out.append(
            Case(
                f"random {n}-link table {k + 1} ({convention})",
                (random_table(rng, n), q, convention),
            )
        )
    return out


MISTAKES = (
    Mistake(
        "angular-first",
        "with the angular rows on top ([w; v] instead of [v; w])",
        "rows 0-2 are the linear velocity v, rows 3-5 the angular velocity w.",
        6,
        lambda r, q, c: _jacobian(r, q, c, angular_first=True),
    ),
    Mistake(
        "axis-off-by-one",
        "with each joint's axis and origin taken from the wrong frame "
        "(frame i instead of i-1 in SDH, i-1 instead of i in MDH)",
        "in SDH joint i turns about z of frame i-1; in MDH about z of frame i.",
        2,
        lambda r, q, c: _jacobian(r, q, c, axis_rule=OTHER[c]),
    ),
    Mistake(
        "cross-product-order",
        "with the cross product in the wrong order ((p - o) x z), which flips "
        "every linear column",
        "the linear part of column i is z_i x (p - o_i), axis first.",
        6,
        lambda r, q, c: _jacobian(r, q, c, cross_sign=-1.0),
    ),
    Mistake(
        "convention-swapped",
        "computed in the other convention (standard and modified swapped)",
        "build the frames with the link transform the convention argument "
        "names, and take the axes as that convention says.",
        2,
        lambda r, q, c: _jacobian(r, q, OTHER[c]),
    ),
    Mistake(
        "convention-ignored",
        "always computed in the standard convention, whatever the convention "
        "argument says",
        "read the convention argument: 'modified' rows need the modified link "
        "transform and the axes of frames 1..n.",
        2,
        lambda r, q, c: _jacobian(r, q, "standard"),
    ),
    Mistake(
        "convention-ignored",
        "always computed in the modified convention, whatever the convention "
        "argument says",
        "read the convention argument: 'standard' rows need the standard link "
        "transform and the axes of frames 0..n-1.",
        2,
        lambda r, q, c: _jacobian(r, q, "modified"),
    ),
    Mistake(
        "degrees-for-radians",
        "with the joint values q read as degrees",
        "q is already in radians: remove the conversion.",
        1,
        lambda r, q, c: _jacobian(r, rad_from_deg(q).tolist(), c),
    ),
)

SPEC = ExerciseSpec(
    name="jacobian",
    number=4,
    title="geometric Jacobian [v; w] at the last DH frame, either convention",
    function="jacobian",
    signature="jacobian(rows, q, convention) -> (6, n) array",
    template="ex04_jacobian.py",
    reference=reference,
    cases=cases,
    atol=JAC_ATOL,
    lesson=6,
    mistakes=MISTAKES,
    fmt_args=fmt_rows_q,
)
