"""Exercise 6, ``quintic``: one rest-to-rest joint-space quintic segment.

The student writes ``quintic(q0, q1, T, t)`` returning ``(q, qd, qdd)`` at
time t of the quintic from q0 to q1 in T seconds with zero velocity and
acceleration at both ends (MATLAB's ``jtraj`` for one joint).
"""

from __future__ import annotations

import numpy as np

from sandbox.grading.spec import Case, ExerciseSpec, Mistake

#: Tolerance in rad, rad/s and rad/s^2: the polynomial is exact to ~1e-14.
QUINTIC_ATOL = 1e-9


def _profile(u, quintic=True):
    """s(u), s'(u), s''(u) of the normalized profile (quintic or cubic)."""
    if quintic:
        return (
            10 * u**3 - 15 * u**4 + 6 * u**5,
            30 * u**2 - 60 * u**3 + 30 * u**4,
            60 * u - 180 * u**2 + 120 * u**3,
        )
    return 3 * u**2 - 2 * u**3, 6 * u - 6 * u**2, 6 - 12 * u


def _segment(q0, q1, T, t, *, quintic=True, normalize=True, vel_pow=1, acc_pow=2):
    u = t / T if normalize else t
    s, ds, dds = _profile(u, quintic)
    scale = T if normalize else 1.0
    dq = q1 - q0
    return np.array([q0 + dq * s, dq * ds / scale**vel_pow, dq * dds / scale**acc_pow])


def reference(q0, q1, T, t):
    """``q = q0 + (q1 - q0) s(t/T)``, ``s(u) = 10u^3 - 15u^4 + 6u^5``."""
    return _segment(q0, q1, T, t)


def fmt_args(args) -> str:
    q0, q1, T, t = args
    return f"q0 = {q0:.6g} rad, q1 = {q1:.6g} rad, T = {T:.6g} s, t = {t:.6g} s"


def cases(rng: np.random.Generator) -> list[Case]:
    """Start, middle and end of segments of several durations, then random."""
    out = [
        Case("unit segment, half way", (0.0, 1.0, 1.0, 0.5)),
        Case("T = 2 s, at the start", (0.2, -1.3, 2.0, 0.0)),
        Case("T = 2 s, at the end", (0.2, -1.3, 2.0, 2.0)),
        Case("T = 2 s, a quarter of the way", (0.2, -1.3, 2.0, 0.5)),
        Case("a short segment, T = 0.5 s", (-0.5, 1.5, 0.5, 0.1)),
        Case("no motion (q0 = q1)", (1.0, 1.0, 3.0, 1.2)),
    ]
    for k in range(8):
        q0, q1 = (float(v) for v in rng.uniform(-np.pi, np.pi, 2))
        T = float(rng.uniform(0.5, 4.0))
        t = float(rng.uniform(0.0, T))
        out.append(Case(f"random segment {k + 1}", (q0, q1, T, t)))
    return out


MISTAKES = (
    Mistake(
        "cubic-instead-of-quintic",
        "with the cubic 3u^2 - 2u^3 instead of the quintic",
        "a cubic stops with zero velocity but not zero acceleration; use "
        "s(u) = 10u^3 - 15u^4 + 6u^5.",
        9,
        lambda q0, q1, T, t: _segment(q0, q1, T, t, quintic=False),
    ),
    Mistake(
        "missing-chain-rule",
        "with the derivatives taken in u = t/T and not divided by T and T^2",
        "qd = (q1 - q0) s'(u) / T and qdd = (q1 - q0) s''(u) / T^2 (chain rule).",
        9,
        lambda q0, q1, T, t: _segment(q0, q1, T, t, vel_pow=0, acc_pow=0),
    ),
    Mistake(
        "missing-chain-rule",
        "with the acceleration divided by T instead of T^2",
        "qdd = (q1 - q0) s''(u) / T^2: each derivative in t brings one 1/T.",
        9,
        lambda q0, q1, T, t: _segment(q0, q1, T, t, acc_pow=1),
    ),
    Mistake(
        "time-not-normalized",
        "with t used in place of u = t/T (the segment as if T were 1 s)",
        "normalize time first: u = t / T runs from 0 to 1 over the segment.",
        9,
        lambda q0, q1, T, t: _segment(q0, q1, T, t, normalize=False),
    ),
)

SPEC = ExerciseSpec(
    name="quintic",
    number=6,
    title="one rest-to-rest quintic segment: position, velocity, acceleration",
    function="quintic",
    signature="quintic(q0, q1, T, t) -> (q, qd, qdd)",
    template="ex06_quintic.py",
    reference=reference,
    cases=cases,
    atol=QUINTIC_ATOL,
    lesson=9,
    mistakes=MISTAKES,
    fmt_args=fmt_args,
    element_names=("q", "qd", "qdd"),
)
