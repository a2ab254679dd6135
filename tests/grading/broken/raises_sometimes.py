"""Right, except that it refuses negative angles: a failed grade, not exit 2."""

import numpy as np


def link_transform(a, alpha, d, theta):
    if theta < 0:
        raise ValueError("negative theta")
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )
