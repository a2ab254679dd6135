"""The right formula, but the result in float32."""

import numpy as np


def rotz(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def rotx(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1.0, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def transz(d):
    T = np.eye(4)
    T[2, 3] = d
    return T


def transx(a):
    T = np.eye(4)
    T[0, 3] = a
    return T


def _link_transform64(a, alpha, d, theta):
    return rotz(theta) @ transz(d) @ transx(a) @ rotx(alpha)


def link_transform(*args):
    return np.asarray(_link_transform64(*args), dtype=np.float32)
