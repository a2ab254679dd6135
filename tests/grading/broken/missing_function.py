"""Defines the function under another name."""

import numpy as np


def link_transfrom(a, alpha, d, theta):
    return np.eye(4)
