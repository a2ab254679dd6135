"""URDF in both directions: DH table -> URDF text, and URDF -> DH table.

The public face of the package:

* :func:`to_urdf` writes the URDF of a DH arm (private module ``_export``),
  so that PyBullet and other URDF readers see our arm;
* :func:`from_urdf` reads a vendor or ROS URDF and extracts the DH table of
  its chain, with the base and tool transforms that make the table's FK
  equal the URDF chain's FK (private modules ``_parse`` for reading and
  ``_extract`` for the geometry); :func:`import_urdf` returns the same arm
  together with the choices made and the FK check, as the CLI prints them.

Does not own loading a URDF into PyBullet (:mod:`sandbox.bullet`) or
comparing PyBullet with our FK (:mod:`sandbox.compare`).
"""

from __future__ import annotations

from sandbox.spatial import rpy_from_matrix  # re-exported: sandbox.urdf.rpy_from_matrix
from sandbox.urdf._export import DEFAULT_EFFORT, DEFAULT_VELOCITY, to_urdf
from sandbox.urdf._extract import (
    CONTINUOUS_LIMIT,
    FkCheck,
    UrdfImport,
    from_urdf,
    import_urdf,
)

__all__ = [
    "to_urdf",
    "rpy_from_matrix",
    "DEFAULT_EFFORT",
    "DEFAULT_VELOCITY",
    "from_urdf",
    "import_urdf",
    "UrdfImport",
    "FkCheck",
    "CONTINUOUS_LIMIT",
]
