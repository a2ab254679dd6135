"""Exercise 4 (jacobian): the geometric Jacobian of a DH table.

Write ``jacobian(rows, q, convention)`` returning the 6 x n geometric
Jacobian of an arm of revolute joints at the origin p of the last DH frame,
in frame 0, with the linear rows first: ``[v; w] = J @ qd``.

Column i is ``[z_i x (p - o_i); z_i]`` where z_i and o_i are the axis and
origin of joint i in frame 0.  Careful: in the standard convention joint i
turns about z of frame i-1 (frame 0 for the first joint); in the modified
convention about z of frame i.  Rows and conventions are as in exercise 3
(``fkine``), whose solution you can reuse.  Lessons 2 (SDH vs MDH) and
6 (singularities) use this Jacobian.

Grade it::

    sandbox grade jacobian ex04_jacobian.py
"""

import numpy as np  # noqa: F401  (you will need it)


def jacobian(rows, q, convention):
    """Geometric Jacobian ``[v; w]`` at the origin of the last DH frame.

    Parameters
    ----------
    rows : list of (a, alpha, d, theta)
        One revolute row per joint, base to tip; metres and radians.
    q : list of float, length n
        Joint angles [rad], added to each row's theta.
    convention : {"standard", "modified"}
        How to read the rows.

    Returns
    -------
    J : array, shape (6, n)
        Rows 0-2: linear velocity [m/s per rad/s]; rows 3-5: angular
        velocity [rad/s per rad/s]; both in frame 0.
    """
    raise NotImplementedError("ex04: write the geometric Jacobian")
