"""The same step from the normal equations (J^T J + l^2 I) dq = J^T e."""

import numpy as np


def dls_step(J, e, damping):
    J = np.asarray(J, dtype=float)
    n = J.shape[1]
    return np.linalg.solve(J.T @ J + damping**2 * np.eye(n), J.T @ np.asarray(e))
