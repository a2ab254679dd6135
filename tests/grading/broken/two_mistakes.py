"""Two mistakes at once: degrees for radians and a and d swapped."""

import numpy as np


def link_transform(a, alpha, d, theta):
    alpha, theta = np.radians(alpha), np.radians(theta)
    a, d = d, a
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )
