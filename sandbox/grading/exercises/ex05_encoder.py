"""Exercise 5, ``encoder``: a joint angle in encoder counts.

The student writes ``counts_from_angle(q, counts_per_rev, gear_ratio)``:
the nearest integer count of a motor encoder for joint angle q [rad], with
the encoder on the motor side of a gearbox.
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.grading.spec import Case, ExerciseSpec, Mistake
from sandbox.units import EncoderConverter

#: Tolerance in counts: integer answers must match exactly; the slack only
#: absorbs float64 rounding of an unrounded (fractional) answer.
COUNTS_ATOL = 1e-6


def reference(q, counts_per_rev, gear_ratio):
    """``EncoderConverter(counts_per_rev, gear_ratio).counts_from_q(q)``."""
    enc = EncoderConverter(counts_per_rev=counts_per_rev, gear_ratio=gear_ratio)
    return int(enc.counts_from_q(q))


def _scaled(q, cpr, gear):
    return q * cpr * gear / (2 * math.pi)


def fmt_args(args) -> str:
    q, cpr, gear = args
    return f"q = {q:.6g} rad, counts_per_rev = {cpr}, gear_ratio = {gear:g}"


def cases(rng: np.random.Generator) -> list[Case]:
    """Zero, small negative angles, direct drive, then random joints."""
    out = [
        Case("q = 0", (0.0, 4096, 100.0)),
        Case("a small negative angle", (-0.001, 4096, 100.0)),
        Case("a small positive angle", (0.0013, 4096, 100.0)),
        Case("direct drive (gear 1), negative angle", (-2.5, 2048, 1.0)),
        Case("one radian through a 160:1 gearbox", (1.0, 1024, 160.0)),
    ]
    for k in range(10):
        q = float(rng.uniform(-math.pi, math.pi))
        cpr = int(rng.choice([1024, 2048, 4096, 16384]))
        gear = float(rng.choice([1.0, 50.0, 100.0, 120.0, 160.0]))
        out.append(Case(f"random joint {k + 1}", (q, cpr, gear)))
    return out


MISTAKES = (
    Mistake(
        "truncation-bias",
        "truncated toward zero (int()) instead of rounded to the nearest count",
        "int() drops the fraction, pulling every angle toward zero by up to "
        "one count; use round() (or np.rint).",
        1,
        lambda q, c, g: math.trunc(_scaled(q, c, g)),
    ),
    Mistake(
        "truncation-bias",
        "rounded down (floor) instead of to the nearest count",
        "floor() biases every angle down by up to one count; use round().",
        1,
        lambda q, c, g: math.floor(_scaled(q, c, g)),
    ),
    Mistake(
        "not-rounded",
        "without rounding: the counts have a fraction",
        "an encoder reads whole counts: round to the nearest integer.",
        1,
        lambda q, c, g: _scaled(q, c, g),
    ),
    Mistake(
        "degrees-for-radians",
        "with q read as degrees (counts per degree, not per radian)",
        "q is in radians: one turn is 2*pi, not 360.",
        1,
        lambda q, c, g: round(q * c * g / 360.0),
    ),
    Mistake(
        "gear-ratio-ignored",
        "without the gear ratio (counts of the joint, not of the motor)",
        "the encoder sits on the motor, which turns gear_ratio times per "
        "joint turn: multiply by gear_ratio.",
        1,
        lambda q, c, g: round(q * c / (2 * math.pi)),
    ),
    Mistake(
        "gear-ratio-ignored",
        "with the gear ratio divided instead of multiplied",
        "the motor turns gear_ratio times per joint turn: multiply by it.",
        1,
        lambda q, c, g: round(q * c / (g * 2 * math.pi)),
    ),
)

SPEC = ExerciseSpec(
    name="encoder",
    number=5,
    title="a joint angle in motor encoder counts, through a gearbox",
    function="counts_from_angle",
    signature="counts_from_angle(q, counts_per_rev, gear_ratio) -> int",
    template="ex05_encoder.py",
    reference=reference,
    cases=cases,
    atol=COUNTS_ATOL,
    lesson=1,
    mistakes=MISTAKES,
    fmt_args=fmt_args,
    loose_atol=None,  # counts are integers: off by one is a mistake
)
