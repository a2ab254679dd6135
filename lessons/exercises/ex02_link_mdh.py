"""Exercise 2 (link-mdh): the modified (Craig) DH link transform.

Write ``link_transform(a, alpha, d, theta)`` returning the 4x4 homogeneous
transform of one link in the *modified* DH convention (MDH: Craig,
*Introduction to Robotics*, MATLAB's ``'modified'``)::

    A = Rx(alpha) @ Tx(a) @ Rz(theta) @ Tz(d)

Here ``a`` and ``alpha`` are Craig's a_{i-1} and alpha_{i-1} (the link
*before* joint i), ``d`` and ``theta`` are d_i and theta_i.  A is the pose of
frame i in frame i-1.  Lesson 2 (SDH vs MDH) compares the two conventions.

Grade it::

    sandbox grade link-mdh ex02_link_mdh.py
"""

import numpy as np  # noqa: F401  (you will need it)


def link_transform(a, alpha, d, theta):
    """Modified DH link transform ``Rx(alpha) Tx(a) Rz(theta) Tz(d)``.

    Parameters
    ----------
    a : float
        Link length a_{i-1} [m], along x of frame i-1.
    alpha : float
        Link twist alpha_{i-1} [rad], about x of frame i-1.
    d : float
        Link offset d_i [m], along z of frame i.
    theta : float
        Joint angle theta_i [rad], about z of frame i.

    Returns
    -------
    A : array, shape (4, 4)
        ``[[R, p], [0, 0, 0, 1]]``; angles are radians, lengths metres.
    """
    raise NotImplementedError("ex02: write the modified DH link transform")
