"""Exercise 7, ``dls-step``: one damped-least-squares step of numeric IK.

The student writes ``dls_step(J, e, damping)`` returning
``dq = J^T (J J^T + damping^2 I)^-1 e`` (Nakamura & Hanafusa 1986, Wampler
1986; Buss, "Introduction to inverse kinematics ...", 2004, eq. 11), the
step that moves the task error e toward zero without blowing up near a
singularity.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from sandbox.grading.spec import Case, ExerciseSpec, Mistake
from sandbox.tables import load_robot

#: Tolerance of dq [rad]: the cases keep cond(J J^T + damping^2 I) below
#: about 1e6, so float64 solutions agree to ~1e-10.
DLS_ATOL = 1e-8


def _arr(x) -> npt.NDArray[np.float64]:
    return np.asarray(x, dtype=np.float64)


def _dls(J, e, lam2: float) -> npt.NDArray[np.float64]:
    J, e = _arr(J), _arr(e)
    m = J.shape[0]
    return J.T @ np.linalg.solve(J @ J.T + lam2 * np.eye(m), e)


def reference(J, e, damping):
    """``J^T (J J^T + damping^2 I)^-1 e``."""
    return _dls(J, e, damping**2)


def _fmt_matrix(J) -> str:
    def num(v: float) -> str:
        return "0" if abs(v) < 1e-12 else f"{v:.4g}"

    return "[" + "; ".join(", ".join(num(v) for v in row) for row in J) + "]"


def fmt_args(args) -> str:
    J, e, damping = args
    shape = f"{len(J)}x{len(J[0])}"
    return (
        f"J ({shape}) = {_fmt_matrix(J)}, e = [{', '.join(f'{v:.4g}' for v in e)}], "
        f"damping = {damping:g}"
    )


def cases(rng: np.random.Generator) -> list[Case]:
    """A square and a redundant arm, two singular ones, random Jacobians."""
    ur5 = load_robot("ur5").jacobian([0.3, -1.2, 1.4, -0.5, 1.1, 0.2]).tolist()
    panda = load_robot("panda").jacobian([0.1, -0.4, 0.2, -2.0, 0.1, 1.6, 0.7]).tolist()
    stretched = [[0.0, 0.0], [1.5, 0.7]]  # planar 2R, arm straight: rank 1
    wrist = load_robot("ur5").jacobian([0.3, -1.2, 1.4, -0.5, 0.0, 0.2]).tolist()
    out = [
        Case(
            "UR5 Jacobian (6x6), damping 0.1",
            (ur5, [0.01, -0.02, 0.03, 0.1, 0.0, -0.05], 0.1),
        ),
        Case(
            "Panda Jacobian (6x7, redundant), damping 0.05",
            (panda, [0.02, 0.01, -0.03, 0.0, 0.05, 0.02], 0.05),
        ),
        Case(
            "planar 2R stretched out (singular), damping 0.2",
            (stretched, [0.1, 0.05], 0.2),
        ),
        Case(
            "UR5 at a wrist singularity (q5 = 0), damping 0.01",
            (wrist, [0.0, 0.01, 0.0, 0.02, -0.01, 0.03], 0.01),
        ),
    ]
    for k in range(6):
        m = int(rng.choice([2, 3, 6]))
        n = m + int(rng.integers(0, 2))
        J = rng.normal(0.0, 0.5, (m, n)).tolist()
        e = rng.normal(0.0, 0.05, m).tolist()
        damping = float(rng.choice([0.05, 0.1, 0.3, 0.5]))
        out.append(Case(f"random {m}x{n} Jacobian {k + 1}", (J, e, damping)))
    return out


MISTAKES = (
    Mistake(
        "damping-not-squared",
        "with damping instead of damping^2 added to J J^T",
        "the damped matrix is J J^T + damping**2 * I.",
        5,
        lambda J, e, lam: _dls(J, e, lam),
    ),
    Mistake(
        "damping-ignored",
        "without damping (the plain pseudo-inverse step pinv(J) e)",
        "add damping**2 * I to J J^T: without it the step explodes near a singularity.",
        6,
        lambda J, e, lam: np.linalg.pinv(_arr(J)) @ _arr(e),
    ),
    Mistake(
        "jacobian-transpose",
        "replaced by the Jacobian-transpose step J^T e (no inverse at all)",
        "solve (J J^T + damping**2 I) x = e, then dq = J^T x.",
        5,
        lambda J, e, lam: _arr(J).T @ _arr(e),
    ),
    Mistake(
        "error-sign",
        "with the opposite sign (a step away from the target)",
        "e is target minus current: the step is +J^T (J J^T + damping^2 I)^-1 e.",
        5,
        lambda J, e, lam: -_dls(J, e, lam**2),
    ),
)

SPEC = ExerciseSpec(
    name="dls-step",
    number=7,
    title="one damped-least-squares IK step dq = J^T (J J^T + l^2 I)^-1 e",
    function="dls_step",
    signature="dls_step(J, e, damping) -> (n,) array",
    template="ex07_dls_step.py",
    reference=reference,
    cases=cases,
    atol=DLS_ATOL,
    lesson=5,
    mistakes=MISTAKES,
    fmt_args=fmt_args,
)
