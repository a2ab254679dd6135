"""Forgets to return."""

import numpy as np


def link_transform(a, alpha, d, theta):
    T = np.eye(4)
    T[0, 3] = a
