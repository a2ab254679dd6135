"""The two link-transform exercises, built from one description.

``link-sdh`` and ``link-mdh`` ask for the same function,
``link_transform(a, alpha, d, theta)``, in the two conventions; they share
cases and mistakes, with the reference and the "other convention" swapped.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from sandbox.grading.exercises._common import (
    OTHER,
    TRANSFORM,
    fmt_link,
    random_link,
    transposed,
)
from sandbox.grading.spec import Case, ExerciseSpec, Mistake
from sandbox.units import rad_from_deg

#: Elementwise tolerance of a link transform (dimensionless rotation entries
#: and metres): a correct float64 solution is within 1e-15; 1e-9 forgives a
#: different but exact formula and no mistake.
LINK_ATOL = 1e-9

_NAMES = {"standard": "standard (SDH)", "modified": "modified (MDH)"}
_PRODUCT = {
    "standard": "Rz(theta) Tz(d) Tx(a) Rx(alpha)",
    "modified": "Rx(alpha) Tx(a) Rz(theta) Tz(d)",
}


def _deg(x: float) -> float:
    return float(rad_from_deg(x))


def link_cases(rng: np.random.Generator) -> list[Case]:
    """Fixed links (quarter twists, UR5 rows, half turns), then random ones."""
    pi = math.pi
    cases = [
        Case("all zero: the identity", (0.0, 0.0, 0.0, 0.0)),
        Case("alpha = +pi/2, nonzero a, d, theta", (0.3, pi / 2, 0.1, 0.5)),
        Case("alpha = -pi/2, negative d and theta", (0.25, -pi / 2, -0.15, -1.2)),
        Case(
            "UR5 row 1 (d = 0.089159, alpha = pi/2) at theta = 0.7",
            (0.0, pi / 2, 0.089159, 0.7),
        ),
        Case(
            "UR5 row 2 (a = -0.425, alpha = 0) at theta = 2.0", (-0.425, 0.0, 0.0, 2.0)
        ),
        Case("half turns: alpha = pi, theta = pi", (0.1, pi, 0.2, pi)),
    ]
    for k in range(8):
        cases.append(Case(f"random link {k + 1}", random_link(rng, nonzero_twist=True)))
    return cases


def make_link_spec(convention: str, number: int, template: str) -> ExerciseSpec:
    """The spec of ``link-sdh`` (``"standard"``) or ``link-mdh``."""
    ref = TRANSFORM[convention]

    def reference(a, alpha, d, theta):
        return ref(a, alpha, d, theta)

    short = "sdh" if convention == "standard" else "mdh"
    return ExerciseSpec(
        name=f"link-{short}",
        number=number,
        title=f"one {_NAMES[convention]} link transform {_PRODUCT[convention]}",
        function="link_transform",
        signature="link_transform(a, alpha, d, theta) -> (4, 4) array",
        template=template,
        reference=reference,
        cases=link_cases,
        atol=LINK_ATOL,
        lesson=2,
        mistakes=link_mistakes(convention),
        homogeneous=True,
        fmt_args=fmt_link,
    )


def link_mistakes(convention: str) -> tuple[Mistake, ...]:
    """The classic mistakes of one link transform, in the order they are tried.

    Angles read as degrees, then the other convention's product, then a
    wrong factor (a sign, a transposed block, two parameters swapped).
    """
    ref = TRANSFORM[convention]
    return (
        *_degree_mistakes(ref),
        _convention_swapped(convention),
        *_factor_mistakes(ref),
    )


def _degree_mistakes(ref: Callable[..., Any]) -> tuple[Mistake, ...]:
    """alpha and theta, theta alone, alpha alone read as degrees."""
    degrees_fix = (
        "the arguments are already in radians: remove the conversion "
        "(np.radians, np.deg2rad, math.radians or *pi/180)."
    )
    return (
        Mistake(
            "degrees-for-radians",
            "with alpha and theta read as degrees",
            degrees_fix,
            1,
            lambda a, al, d, th: ref(a, _deg(al), d, _deg(th)),
        ),
        Mistake(
            "degrees-for-radians",
            "with theta read as degrees",
            degrees_fix,
            1,
            lambda a, al, d, th: ref(a, al, d, _deg(th)),
        ),
        Mistake(
            "degrees-for-radians",
            "with alpha read as degrees",
            degrees_fix,
            1,
            lambda a, al, d, th: ref(a, _deg(al), d, th),
        ),
    )


def _convention_swapped(convention: str) -> Mistake:
    """The four factors multiplied in the other convention's order."""
    other = OTHER[convention]
    wrong = TRANSFORM[other]
    return Mistake(
        "convention-swapped",
        f"computed in the {_NAMES[other]} convention, {_PRODUCT[other]}, "
        f"instead of the {_NAMES[convention]} one (the same four factors in "
        "reverse order)",
        f"this exercise asks for the {_NAMES[convention]} link transform "
        f"{_PRODUCT[convention]}: multiply the factors in that order.",
        2,
        lambda a, al, d, th: wrong(a, al, d, th),
    )


def _factor_mistakes(ref: Callable[..., Any]) -> tuple[Mistake, ...]:
    """One factor wrong: the twist's sign, the rotation transposed, a swap."""
    return (
        Mistake(
            "alpha-sign",
            "with the sign of the twist alpha flipped",
            "check the signs of the sin(alpha) entries, as in "
            "Rx(alpha) = [[1, 0, 0], [0, c, -s], [0, s, c]].",
            2,
            lambda a, al, d, th: ref(a, -al, d, th),
        ),
        Mistake(
            "transposed-rotation",
            "with its 3x3 rotation block transposed",
            "you wrote the rotation row by row where the formula goes column "
            "by column (or used R.T): transpose your 3x3 block.",
            3,
            lambda a, al, d, th: transposed(ref(a, al, d, th)),
        ),
        Mistake(
            "a-d-swapped",
            "with the link length a and the link offset d swapped",
            "a is the distance along x (between z axes), d the distance along "
            "z: put a in Tx(a) and d in Tz(d).",
            2,
            lambda a, al, d, th: ref(d, al, a, th),
        ),
        Mistake(
            "alpha-theta-swapped",
            "with the twist alpha and the joint angle theta swapped",
            "theta turns about z, alpha about x: use Rz(theta) and Rx(alpha).",
            2,
            lambda a, al, d, th: ref(a, th, d, al),
        ),
    )
