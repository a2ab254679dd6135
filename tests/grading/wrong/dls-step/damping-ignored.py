"""The undamped pseudo-inverse."""

import numpy as np


def dls_step(J, e, damping):
    return np.linalg.pinv(np.asarray(J)) @ np.asarray(e)
