"""Inverse kinematics: closed form where the geometry allows, numeric otherwise.

* :func:`analytic` -- every closed-form solution (UR family; 6R arms with a
  spherical wrist satisfying Pieper's criterion), ``(k, n)`` with ``k <= 8``.
* :func:`numeric` -- damped least squares / Levenberg-Marquardt on the full
  pose error, with joint limits and seeded restarts; returns an
  :class:`IKResult`.
* :func:`judge` -- whether answers are good: our FK within tolerances of the
  target and the joints within limits (an :class:`IKVerdict`); the one rule
  every comparison of IK methods applies.
* ``select`` -- choosing among solutions (limits, nearest, branch-consistent).
* ``pybullet_ik`` -- PyBullet's ``calculateInverseKinematics``, called the way
  it needs to be, and verified with our own FK.

Names are resolved lazily so that each part imports only what it needs.
"""

from __future__ import annotations

import importlib
from typing import Any

from sandbox.ik.result import IKResult

__all__ = [
    "IKResult",
    "IKVerdict",
    "analytic",
    "analytic_batch",
    "analytic_info",
    "closed_form_family",
    "classify_singularity",
    "numeric",
    "numeric_batch",
    "judge",
    "IK_TOL_POS",
    "IK_TOL_ROT",
]

# public name -> module that defines it
_WHERE = {
    "analytic": "closed_form",
    "analytic_batch": "closed_form",
    "analytic_info": "closed_form",
    "closed_form_family": "closed_form",
    "classify_singularity": "closed_form",
    "numeric": "numerical",
    "numeric_batch": "numerical",
    "judge": "_judge",
    "IKVerdict": "_judge",
    "IK_TOL_POS": "_judge",
    "IK_TOL_ROT": "_judge",
}
_SUBMODULES = {"closed_form", "numerical", "select", "pybullet_ik", "result"}


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        value = getattr(importlib.import_module(f"sandbox.ik.{_WHERE[name]}"), name)
        # Bind it here, so later look-ups skip this hook (it costs about 3 us
        # per call, a tenth of a closed-form solve).
        globals()[name] = value
        return value
    if name in _SUBMODULES:
        return importlib.import_module(f"sandbox.ik.{name}")
    raise AttributeError(f"module 'sandbox.ik' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_WHERE) | _SUBMODULES)
