"""Exercise 7 (dls-step): one damped-least-squares step of numeric IK.

Write ``dls_step(J, e, damping)`` returning the joint step::

    dq = J^T (J J^T + damping^2 I)^-1 e

for a task error e (target minus current) and an m x n Jacobian J.  Solve
the linear system (``np.linalg.solve``) rather than forming the inverse.
The damping keeps the step finite at a singularity, where the plain
pseudo-inverse step explodes.  Lessons 5 (numeric IK) and 6 (singularities)
explain why.

Grade it::

    sandbox grade dls-step ex07_dls_step.py
"""

import numpy as np  # noqa: F401  (you will need it)


def dls_step(J, e, damping):
    """One damped-least-squares step.

    Parameters
    ----------
    J : list of lists, shape (m, n)
        Jacobian at the current joint values (rows are task directions).
    e : list of float, length m
        Task error, target minus current (m and rad).
    damping : float
        Damping factor lambda > 0, in the units of J.

    Returns
    -------
    dq : array, shape (n,)
        Joint step [rad, or m for prismatic joints].
    """
    raise NotImplementedError("ex07: write one damped-least-squares step")
