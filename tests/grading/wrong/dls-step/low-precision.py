"""Float32 throughout."""

import numpy as np


def dls_step(J, e, damping):
    J = np.asarray(J, dtype=np.float32)
    e = np.asarray(e, dtype=np.float32)
    A = J @ J.T + damping**2 * np.eye(J.shape[0])
    return J.T @ np.linalg.solve(A, e)
