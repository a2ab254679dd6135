"""Allocates far more memory than any solution needs."""

import numpy as np


def link_transform(a, alpha, d, theta):
    big = np.ones((1024, 1024, 1024, 4))  # 32 GB
    return big[0, 0, :4].reshape(2, 2)
