"""The Jacobian-transpose method."""

import numpy as np


def dls_step(J, e, damping):
    return np.asarray(J).T @ np.asarray(e)
