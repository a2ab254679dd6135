"""Exercise 3 (fkine): forward kinematics of a DH table.

Write ``fkine(rows, q, convention)`` returning the pose of the last DH frame
in frame 0, ``T_0_n = A_1 @ A_2 @ ... @ A_n``, for an arm of revolute joints.

Each row is ``(a, alpha, d, theta)``; ``theta`` is the joint angle at q = 0,
so joint i turns to ``q[i] + theta_i``.  ``convention`` is ``"standard"``
(A = Rz(theta) Tz(d) Tx(a) Rx(alpha)) or ``"modified"`` (A = Rx(alpha) Tx(a)
Rz(theta) Tz(d), rows as Craig's (a_{i-1}, alpha_{i-1}, d_i, theta_i)).
No base or tool transform.  Lessons 2 (SDH vs MDH) and 3 (FK vs PyBullet)
cover this; your link_transform of exercises 1 and 2 is a good start.

Grade it::

    sandbox grade fkine ex03_fkine.py
"""

import numpy as np  # noqa: F401  (you will need it)


def fkine(rows, q, convention):
    """Pose of DH frame n in frame 0 for revolute joints.

    Parameters
    ----------
    rows : list of (a, alpha, d, theta)
        One row per joint, base to tip; metres and radians.
    q : list of float, length n
        Joint angles [rad], added to each row's theta.
    convention : {"standard", "modified"}
        How to read the rows.

    Returns
    -------
    T : array, shape (4, 4)
        ``T_0_n``, rotation and translation [m], last row [0, 0, 0, 1].
    """
    raise NotImplementedError("ex03: write forward kinematics of the table")
