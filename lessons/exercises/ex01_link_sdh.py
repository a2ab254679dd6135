"""Exercise 1 (link-sdh): the standard DH link transform.

Write ``link_transform(a, alpha, d, theta)`` returning the 4x4 homogeneous
transform of one link in the *standard* DH convention (SDH: Spong, Corke,
MATLAB's ``'standard'``)::

    A = Rz(theta) @ Tz(d) @ Tx(a) @ Rx(alpha)

Rz/Rx are rotations about z/x, Tz/Tx translations along z/x.  A is the pose
of frame i in frame i-1.  Lesson 2 (SDH vs MDH) explains the convention.

Grade it::

    sandbox grade link-sdh ex01_link_sdh.py
"""

import numpy as np  # noqa: F401  (you will need it)


def link_transform(a, alpha, d, theta):
    """Standard DH link transform ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``.

    Parameters
    ----------
    a : float
        Link length [m], along x.
    alpha : float
        Link twist [rad], about x.
    d : float
        Link offset [m], along z.
    theta : float
        Joint angle [rad], about z.

    Returns
    -------
    A : array, shape (4, 4)
        ``[[R, p], [0, 0, 0, 1]]`` with R the 3x3 rotation and p the
        translation [m].  All angles are radians: do not convert them.
    """
    raise NotImplementedError("ex01: write the standard DH link transform")
