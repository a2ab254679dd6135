"""Figures written to files, headless by construction.

Every function builds a ``matplotlib.figure.Figure`` with an explicit Agg
canvas (``matplotlib.pyplot`` is never imported, so no display and no
``MPLBACKEND`` are needed) and returns it, or writes it atomically as a PNG
and returns the :class:`~pathlib.Path` when given ``path=``.  Figures have a
fixed size and :data:`DPI`, so a PNG is always the same number of pixels, and
the PNG carries no software or time-stamp metadata, so identical inputs give
identical bytes.

The catalogue:

=========================  ==================================================
:func:`robot`              the arm at q (or up to 8 q overlaid): skeleton
                           through the origins of ``fkine_all``, every DH
                           frame as an x/y/z triad (red/green/blue) labelled
                           0..n, base and tool
:func:`configurations`     up to 8 configurations side by side (e.g. q in
                           radians next to the same numbers read as degrees)
:func:`conventions`        SDH and MDH frames of the same arm side by side
:func:`ik_solutions`       every IK solution for one target, one small arm
                           per branch, labelled by :func:`branch_labels`
:func:`trajectory`         q, qd, qdd against time per joint, limits dashed
:func:`tool_path`          the tool-point path of a joint trajectory in 3D
:func:`error_histograms`   errors on a log axis, one outline per label
:func:`along_path`         named values along a path, one panel each
:func:`path_metrics`       manipulability and condition number along a path
:func:`animation`          an animated GIF of the arm following q(t)
:func:`simulator_view`     our frame plot next to PyBullet's TinyRenderer
:func:`save`               write any Figure as a deterministic PNG
=========================  ==================================================

Owns pictures only: no kinematics is computed here that ``sandbox.dh`` does
not provide.  Everything drawn is in metres and radians except the joint
values printed in titles, which are in degrees for reading.

The frame triads are pytransform3d's ``Frame`` artist
(``pytransform3d.plot_utils``), added to our own axes; because importing
``pytransform3d.plot_utils`` imports ``matplotlib.pyplot``, it is imported
through ``sandbox._nopyplot`` so that pyplot never loads.  Each drawn element carries
a ``gid`` (``"arm0:skeleton"``, ``"arm0:frame3:z"``, ``"limit:qd:2:high"``,
...) so that tests, and curious students, can find the data behind it.

Examples
--------
>>> import sandbox, sandbox.plot
>>> ur5 = sandbox.load_robot("ur5")
>>> fig = sandbox.plot.robot(ur5, [0.0, -1.57, 1.57, 0.0, 1.57, 0.0])
>>> [int(v) for v in fig.get_size_inches() * sandbox.plot.DPI]
[900, 800]
"""

from __future__ import annotations

from sandbox.plot._anim import animation, simulator_view
from sandbox.plot._arm import configurations, conventions, robot, tool_path
from sandbox.plot._common import DPI, png_bytes, save
from sandbox.plot._data import along_path, error_histograms, path_metrics
from sandbox.plot._ik import branch_labels, ik_solutions
from sandbox.plot._trajectory import trajectory

__all__ = [
    "DPI",
    "along_path",
    "animation",
    "branch_labels",
    "configurations",
    "conventions",
    "error_histograms",
    "ik_solutions",
    "path_metrics",
    "png_bytes",
    "robot",
    "save",
    "simulator_view",
    "tool_path",
    "trajectory",
]
