"""Input gates that belong to no model type: random generators and output folders.

Each ``check_*`` returns a clean value or raises a precise
:class:`~sandbox.errors.SandboxError`.  The gates of the model types live
beside them: :func:`sandbox.dh.check_q` and :func:`sandbox.dh.check_robot`
next to ``DHRobot``, :func:`sandbox.spatial.check_pose` next to the pose
helpers.  This module imports only ``sandbox.errors`` (a leaf).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sandbox.errors import SandboxError


def check_rng(rng: np.random.Generator | int | None) -> np.random.Generator:
    """Return a ``numpy.random.Generator`` from a generator, a seed or None."""
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is None or (
        isinstance(rng, (int, np.integer)) and not isinstance(rng, bool)
    ):
        return np.random.default_rng(rng)
    raise SandboxError(
        f"rng must be a numpy Generator, an int seed or None, got {rng!r}"
    )


def check_out_dir(path: str | Path) -> Path:
    """Return ``path`` as a directory that exists (created if needed)."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise SandboxError(f"output folder {str(out)!r} exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    return out
