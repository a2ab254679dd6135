"""Adds damping, not its square."""

import numpy as np


def dls_step(J, e, damping):
    J = np.asarray(J, dtype=float)
    e = np.asarray(e, dtype=float)
    A = J @ J.T + damping * np.eye(J.shape[0])
    return J.T @ np.linalg.solve(A, e)
