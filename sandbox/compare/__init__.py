"""Handwritten kinematics against independent oracles: statistics and reports.

Owns the agreement statistics between :meth:`DHRobot.fkine` /
:meth:`DHRobot.fkine_all` and

* PyBullet on the URDF from :func:`sandbox.urdf.to_urdf`, through either
  reading of ``getLinkState`` (exact centre-of-mass fields 0/1, or the
  single-precision link-frame fields 4/5; see :mod:`sandbox.bullet`);
* pytransform3d's ``UrdfTransformManager`` on the same URDF (double
  precision, a different parser and a different chain product);
* a *vendor* URDF whose frames differ from the DH frames by constant
  transforms (:func:`compare_vendor`): this is how a published DH table is
  checked against a manufacturer's model;

and the IK methods side by side (:func:`ik_methods`), every answer judged
by :func:`sandbox.ik.judge`.

Does not own the sessions (:mod:`sandbox.bullet`) or the CLI
(:mod:`sandbox.cli.compare`).  Every result says which oracle and which
reading it used, and carries its own tolerance and verdict.  The private
modules: ``_fk`` (FK oracles), ``_vendor`` (vendor URDFs), ``_ik`` (IK
methods).

Reproduce the numbers quoted here with ``sandbox compare ROBOT --samples N``.
"""

from __future__ import annotations

from typing import Any

from sandbox.compare._fk import (
    READINGS,
    FKAgreement,
    fk_agreement,
    fk_vs_bullet,
    fk_vs_pytransform3d,
    format_agreement,
)
from sandbox.compare._fk import TOLERANCES as TOLERANCES
from sandbox.compare._ik import COMPARED_SETTINGS as COMPARED_SETTINGS
from sandbox.compare._ik import (
    IKMethodStats,
    format_ik_methods,
    ik_methods,
)
from sandbox.compare._vendor import VENDOR_TOL as VENDOR_TOL
from sandbox.compare._vendor import (
    VendorComparison,
    compare_vendor,
    format_vendor,
)
from sandbox.compare._vendor import hand_eye as hand_eye

__all__ = [
    "FKAgreement",
    "VendorComparison",
    "fk_vs_bullet",
    "fk_vs_pytransform3d",
    "fk_agreement",
    "compare_vendor",
    "format_agreement",
    "format_vendor",
    "READINGS",
    "IKMethodStats",
    "ik_methods",
    "format_ik_methods",
]


def __getattr__(name: str) -> Any:
    # BULLET_IK_SETTINGS: name -> bullet_ik keywords of the compared rows of
    # sandbox.ik.pybullet_ik.SETTINGS (read lazily: that imports pybullet).
    if name == "BULLET_IK_SETTINGS":
        from sandbox.compare import _ik

        return _ik._bullet_settings()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
