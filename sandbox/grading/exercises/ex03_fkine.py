"""Exercise 3, ``fkine``: forward kinematics of a revolute DH table.

The student writes ``fkine(rows, q, convention)``: rows are ``(a, alpha, d,
theta)`` revolute rows, ``theta`` the offset at q = 0, and the answer is the
pose of the last DH frame in frame 0 (no base, no tool).
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.dh import DHLink, DHRobot
from sandbox.grading.exercises._common import OTHER, chain, fmt_rows_q, random_table
from sandbox.grading.exercises._common import transposed as _t
from sandbox.grading.spec import Case, ExerciseSpec, Mistake
from sandbox.tables import load_robot

#: Elementwise tolerance of a pose (rotation entries and metres): float64
#: chains of six links agree to about 1e-15.
FK_ATOL = 1e-9


def reference(rows, q, convention):
    """The sandbox's FK of the table: ``DHRobot(...).fkine(q)``."""
    links = [DHLink(a=a, alpha=al, d=d, theta=th) for a, al, d, th in rows]
    return DHRobot(links, convention=convention).fkine(q)


def _rows(name: str) -> list[list[float]]:
    robot = load_robot(name)
    return [[lk.a, lk.alpha, lk.d, lk.theta] for lk in robot.links]


def cases(rng: np.random.Generator) -> list[Case]:
    """UR5 and the MDH Puma 560, a planar arm with offsets, random tables."""
    ur5, puma = _rows("ur5"), _rows("puma560_mdh")
    out = [
        Case("UR5 (standard) at q = 0", (ur5, [0.0] * 6, "standard")),
        Case(
            "UR5 (standard) at a random q",
            (ur5, rng.uniform(-math.pi, math.pi, 6).tolist(), "standard"),
        ),
        Case(
            "Puma 560, Craig's MDH table (modified), at a random q",
            (puma, rng.uniform(-math.pi, math.pi, 6).tolist(), "modified"),
        ),
        Case(
            "planar 2R with theta offsets (standard)",
            (
                [[0.5, 0.0, 0.0, math.pi / 2], [0.3, 0.0, 0.0, -math.pi / 4]],
                [0.3, 0.6],
                "standard",
            ),
        ),
    ]
    for k in range(8):
        convention = ("standard", "modified")[k % 2]
        n = int(rng.integers(3, 7))
        rows = random_table(rng, n)
        q = rng.uniform(-math.pi, math.pi, n).tolist()
        out.append(
            Case(f"random {n}-link table {k + 1} ({convention})", (rows, q, convention))
        )
    return out


_DEG_FIX = (
    "rows and q are already in radians: remove the conversion "
    "(np.radians, np.deg2rad or *pi/180)."
)

MISTAKES = (
    Mistake(
        "degrees-for-radians",
        "with the joint values q read as degrees",
        _DEG_FIX,
        1,
        lambda r, q, c: chain(r, q, c, q_deg=True),
    ),
    Mistake(
        "degrees-for-radians",
        "with alpha read as degrees",
        _DEG_FIX,
        1,
        lambda r, q, c: chain(r, q, c, alpha_deg=True),
    ),
    Mistake(
        "degrees-for-radians",
        "with every angle (alpha, theta, q) read as degrees",
        _DEG_FIX,
        1,
        lambda r, q, c: chain(r, q, c, q_deg=True, alpha_deg=True, theta_deg=True),
    ),
    Mistake(
        "convention-swapped",
        "computed in the other convention (standard and modified swapped)",
        "use the link transform the convention argument names: "
        "'standard' is Rz(theta) Tz(d) Tx(a) Rx(alpha), 'modified' is "
        "Rx(alpha) Tx(a) Rz(theta) Tz(d).",
        2,
        lambda r, q, c: chain(r, q, OTHER[c]),
    ),
    Mistake(
        "convention-ignored",
        "always computed in the standard convention, whatever the convention "
        "argument says",
        "read the convention argument: 'modified' rows need the modified link "
        "transform Rx(alpha) Tx(a) Rz(theta) Tz(d).",
        2,
        lambda r, q, c: chain(r, q, "standard"),
    ),
    Mistake(
        "convention-ignored",
        "always computed in the modified convention, whatever the convention "
        "argument says",
        "read the convention argument: 'standard' rows need the standard link "
        "transform Rz(theta) Tz(d) Tx(a) Rx(alpha).",
        2,
        lambda r, q, c: chain(r, q, "modified"),
    ),
    Mistake(
        "reversed-order",
        "with the links multiplied in reverse order (A_n ... A_1)",
        "the pose of frame n in frame 0 is A_1 @ A_2 @ ... @ A_n: start "
        "from the base and multiply on the right.",
        3,
        lambda r, q, c: chain(r, q, c, reverse=True),
    ),
    Mistake(
        "alpha-sign",
        "with the sign of every twist alpha flipped",
        "check the signs of the sin(alpha) entries of your link transform.",
        2,
        lambda r, q, c: chain(r, q, c, alpha_scale=-1.0),
    ),
    Mistake(
        "theta-offset-ignored",
        "with the theta column ignored (joint angle q instead of q + theta)",
        "theta in a row is the joint angle at q = 0: use q_i + theta_i "
        "as the joint angle.",
        2,
        lambda r, q, c: chain(r, q, c, theta_offset=False),
    ),
    Mistake(
        "transposed-rotation",
        "with the rotation of the result transposed",
        "the rotation block of T is R, not R.T: check how you build or read it.",
        3,
        lambda r, q, c: _t(chain(r, q, c)),
    ),
    Mistake(
        "transposed-rotation",
        "with the rotation of every link transform transposed",
        "your link transform writes the rotation row by row where the "
        "formula goes column by column: transpose its 3x3 block.",
        3,
        lambda r, q, c: chain(r, q, c, link_map=_t),
    ),
)

SPEC = ExerciseSpec(
    name="fkine",
    number=3,
    title="forward kinematics of a revolute DH table, either convention",
    function="fkine",
    signature="fkine(rows, q, convention) -> (4, 4) array",
    template="ex03_fkine.py",
    reference=reference,
    cases=cases,
    atol=FK_ATOL,
    lesson=3,
    mistakes=MISTAKES,
    homogeneous=True,
    fmt_args=fmt_rows_q,
)
